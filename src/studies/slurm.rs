//! A planned sweep ([`crate::studies::plan`]) as one Slurm job array: the
//! sbatch script `DIR/sweep.sbatch`, whose task K runs
//! `demfat sweep run-member DIR K`, submitted with `sbatch`. Slurm itself
//! schedules; demfat only writes the script and reads the job id.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The sbatch script's file name in the sweep's folder.
pub const SCRIPT: &str = "sweep.sbatch";

/// How the array is submitted (`demfat sweep --slurm` flags).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Submission {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's formats, e.g. `1:00:00`).
    pub time: Option<String>,
    /// At most this many tasks at once (`--array=...%N`).
    pub array_parallelism: Option<usize>,
    /// `--cpus-per-task` (also each member's worker threads).
    pub cpus_per_task: Option<usize>,
    /// Anything else, one sbatch option each (`--mem=2G`).
    pub sbatch_args: Vec<String>,
}

/// A quoted shell word.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The array specification of the member indices `members` (`0-5`, or
/// `1,4` for some), with `%N` when the parallelism is limited.
pub fn array_spec(members: &[usize], parallelism: Option<usize>) -> String {
    let contiguous = members.windows(2).all(|w| w[1] == w[0] + 1);
    let mut spec = match (members.first(), members.last()) {
        (Some(a), Some(b)) if contiguous && a != b => format!("{a}-{b}"),
        _ => members
            .iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(","),
    };
    if let Some(n) = parallelism {
        spec.push_str(&format!("%{n}"));
    }
    spec
}

/// Writes `dir/sweep.sbatch` for the `members` of the plan in `dir`
/// (absolute paths: the tasks may start anywhere), run by the demfat
/// binary `exe`. Returns its path.
pub fn write_script(
    dir: &Path,
    exe: &Path,
    members: &[usize],
    how: &Submission,
) -> std::io::Result<PathBuf> {
    let dir = std::path::absolute(dir)?;
    let logs = dir.join("slurm");
    std::fs::create_dir_all(&logs)?;
    let mut s = String::from(
        "#!/bin/bash\n# A demfat sweep as one job array: task K runs member K of manifest.json.\n",
    );
    s.push_str("#SBATCH --job-name=demfat-sweep\n");
    s.push_str(&format!(
        "#SBATCH --array={}\n",
        array_spec(members, how.array_parallelism)
    ));
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        logs.join("%A_%a.out").display()
    ));
    if let Some(p) = &how.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &how.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(c) = how.cpus_per_task {
        s.push_str(&format!("#SBATCH --cpus-per-task={c}\n"));
    }
    for a in &how.sbatch_args {
        s.push_str(&format!("#SBATCH {a}\n"));
    }
    s.push_str("# Each member's worker threads: the CPUs Slurm gave the task.\n");
    s.push_str("export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\n");
    s.push_str(&format!(
        "exec {} sweep run-member {} \"$SLURM_ARRAY_TASK_ID\"\n",
        quote(&exe.display().to_string()),
        quote(&dir.display().to_string())
    ));
    let path = dir.join(SCRIPT);
    std::fs::write(&path, s)?;
    Ok(path)
}

/// Submits `script` with `sbatch --parsable` (and `--wait`: returns when
/// the array has finished; `--array` from `array` overrides the script's).
/// Returns the job id.
pub fn submit(script: &Path, array: Option<&str>, wait: bool) -> Result<String, String> {
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable");
    if wait {
        cmd.arg("--wait");
    }
    if let Some(a) = array {
        cmd.arg(format!("--array={a}"));
    }
    cmd.arg(script);
    let out = cmd.output().map_err(|e| {
        format!("cannot run sbatch ({e}): is Slurm installed and on the PATH? (scripts/local-slurm start runs a local one)")
    })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let id = stdout
        .lines()
        .find(|l| !l.trim().is_empty())
        .map(|l| l.trim().split(';').next().unwrap_or("").to_string())
        .unwrap_or_default();
    if id.is_empty() {
        return Err(format!(
            "sbatch failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    // With --wait, sbatch's exit status is the array's worst task's: a
    // failed or cancelled member shows in `demfat sweep collect`.
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_are_ranges_or_lists() {
        assert_eq!(array_spec(&[0, 1, 2, 3], None), "0-3");
        assert_eq!(array_spec(&[0, 1, 2, 3], Some(2)), "0-3%2");
        assert_eq!(array_spec(&[1, 4], None), "1,4");
        assert_eq!(array_spec(&[5], None), "5");
    }

    #[test]
    fn the_script_runs_one_member_per_task() {
        let dir = std::env::temp_dir().join(format!("demfat-sbatch-{}", std::process::id()));
        let how = Submission {
            partition: Some("short".into()),
            time: Some("0:10:00".into()),
            array_parallelism: Some(3),
            cpus_per_task: Some(2),
            sbatch_args: vec!["--mem=2G".into()],
        };
        let path = write_script(&dir, Path::new("/opt/demfat"), &[0, 1, 2, 3, 4, 5], &how).unwrap();
        let s = std::fs::read_to_string(path).unwrap();
        for line in [
            "#SBATCH --array=0-5%3",
            "#SBATCH --partition=short",
            "#SBATCH --time=0:10:00",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --mem=2G",
        ] {
            assert!(s.contains(line), "{line} in\n{s}");
        }
        assert!(s.contains("exec '/opt/demfat' sweep run-member '"));
        assert!(s.trim_end().ends_with("\"$SLURM_ARRAY_TASK_ID\""));
    }
}
