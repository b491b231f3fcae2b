//! `demfat sweep`: a local sweep, its plan on disk, one member, the
//! collection of the members, and their submission to Slurm.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

use clap::Subcommand;

use crate::{input_error, interrupt_flag};

/// `demfat sweep --slurm` and its sbatch options.
#[derive(clap::Args, Clone, Debug, Default)]
pub(crate) struct SlurmFlags {
    /// Plan the sweep and submit it to Slurm as one job array (prints the
    /// job id).
    #[arg(long)]
    pub(crate) slurm: bool,
    /// Slurm partition.
    #[arg(long)]
    pub(crate) partition: Option<String>,
    /// Time limit per member (Slurm's formats, e.g. 1:00:00).
    #[arg(long)]
    pub(crate) time: Option<String>,
    /// At most this many members at once.
    #[arg(long)]
    pub(crate) array_parallelism: Option<usize>,
    /// CPUs per member (its worker threads).
    #[arg(long)]
    pub(crate) cpus_per_task: Option<usize>,
    /// Any other sbatch option, e.g. --sbatch-arg=--mem=2G (repeat).
    #[arg(long = "sbatch-arg", allow_hyphen_values = true)]
    pub(crate) sbatch_arg: Vec<String>,
    /// Block until the array has finished, then collect.
    #[arg(long)]
    pub(crate) wait: bool,
}

impl SlurmFlags {
    fn submission(&self) -> demfat::studies::slurm::Submission {
        demfat::studies::slurm::Submission {
            partition: self.partition.clone(),
            time: self.time.clone(),
            array_parallelism: self.array_parallelism,
            cpus_per_task: self.cpus_per_task,
            sbatch_args: self.sbatch_arg.clone(),
        }
    }
}

#[derive(Subcommand)]
pub(crate) enum SweepAction {
    /// Run member K of the plan in DIR into its folder: skipped when it has
    /// finished, resumed when it was interrupted.
    RunMember {
        /// The sweep's folder (with manifest.json).
        dir: PathBuf,
        /// The member's index (0-based, as in the manifest).
        member: usize,
    },
    /// Merge the members of DIR into DIR/sweep.csv and sweep.json, and
    /// name the members that have not finished (exit 1 if any).
    Collect {
        /// The sweep's folder (with manifest.json).
        dir: PathBuf,
        /// Submit the missing and failed members again (the folder's
        /// sweep.sbatch, its --array narrowed to them).
        #[arg(long)]
        resubmit: bool,
        /// With --resubmit: block until they have finished, then collect.
        #[arg(long)]
        wait: bool,
    },
}

/// `demfat sweep run-member DIR K`.
pub(crate) fn run_member(dir: &std::path::Path, k: usize) -> ExitCode {
    use demfat::studies::plan;
    let manifest = match plan::read(dir) {
        Ok(m) => m,
        Err(e) => return input_error(dir, &e),
    };
    let member = match manifest.member(k) {
        Ok(m) => m,
        Err(e) => return input_error(dir, &e),
    };
    let interrupt = interrupt_flag();
    match plan::run_member(dir, member, true, &interrupt) {
        Ok(run) => {
            let o = run.outcome();
            let how = match run {
                plan::MemberRun::Skipped(_) => "finished before, skipped",
                plan::MemberRun::Ran { resumed: true, .. } => "resumed",
                plan::MemberRun::Ran { .. } => "ran",
            };
            println!(
                "{}: member {k} ({}): {how}: {} cycles, stop {}, life {}",
                dir.display(),
                member.folder,
                o.cycles,
                o.stop,
                o.life.map_or("-".into(), |n| format!("{n:.2}"))
            );
            if interrupt.load(Ordering::SeqCst) {
                ExitCode::from(130)
            } else if o.stop.starts_with("failed") || o.stop.starts_with("input") {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("error: {}: {e}", dir.display());
            ExitCode::from(1)
        }
    }
}

/// Submits `members` of the plan in `dir` with its sbatch script (a new one
/// from `how`, or the folder's own narrowed to them), prints the job id,
/// and with `wait` collects when the array has finished.
fn submit(
    dir: &std::path::Path,
    members: &[usize],
    how: Option<&demfat::studies::slurm::Submission>,
    wait: bool,
) -> ExitCode {
    use demfat::studies::slurm;
    let script = match how {
        Some(how) => {
            let exe = std::env::current_exe().unwrap_or_else(|_| "demfat".into());
            match slurm::write_script(dir, &exe, members, how) {
                Ok(p) => p,
                Err(e) => {
                    eprintln!(
                        "error: {}: cannot write the sbatch script: {e}",
                        dir.display()
                    );
                    return ExitCode::from(1);
                }
            }
        }
        None => dir.join(slurm::SCRIPT),
    };
    if !script.exists() {
        return input_error(
            dir,
            &format!(
                "no {}: --resubmit sends the members again with the script of `demfat sweep ... --slurm`",
                slurm::SCRIPT
            ),
        );
    }
    let array = how.is_none().then(|| slurm::array_spec(members, None));
    match slurm::submit(&script, array.as_deref(), wait) {
        Ok(id) => {
            println!(
                "{}: submitted job array {id} ({} members)",
                dir.display(),
                members.len()
            );
            if wait {
                collect(dir, false, false)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("error: {}: {e}", dir.display());
            ExitCode::from(1)
        }
    }
}

/// `demfat sweep collect DIR [--resubmit [--wait]]`.
pub(crate) fn collect(dir: &std::path::Path, resubmit: bool, wait: bool) -> ExitCode {
    use demfat::studies::{plan, sweep};
    let manifest = match plan::read(dir) {
        Ok(m) => m,
        Err(e) => return input_error(dir, &e),
    };
    let members = match plan::members(dir, &manifest) {
        Ok(m) => m,
        Err(e) => return input_error(dir, &e),
    };
    let found = plan::collect(dir, &manifest);
    let missing: Vec<usize> = (0..found.len()).filter(|&k| found[k].is_none()).collect();
    let outcomes: Vec<sweep::Outcome> = found
        .into_iter()
        .map(|o| o.unwrap_or_else(|| sweep::Outcome::failed("missing".into())))
        .collect();
    if let Err(e) = sweep::write_outputs(dir, &manifest, &members, &manifest.vary(), &outcomes) {
        eprintln!(
            "error: {}: cannot write the sweep's tables: {e}",
            dir.display()
        );
        return ExitCode::from(1);
    }
    let failed: Vec<usize> = (0..outcomes.len())
        .filter(|&k| {
            outcomes[k].stop.starts_with("failed") || outcomes[k].stop.starts_with("input")
        })
        .collect();
    println!(
        "{}: {} members, {} finished, {} missing, {} failed; wrote {}",
        dir.display(),
        outcomes.len(),
        outcomes.len() - missing.len() - failed.len(),
        missing.len(),
        failed.len(),
        dir.join("sweep.csv").display()
    );
    for (what, list) in [("missing", &missing), ("failed", &failed)] {
        if !list.is_empty() {
            let names: Vec<String> = list.iter().map(|k| k.to_string()).collect();
            println!("{what} members: {}", names.join(","));
        }
    }
    if missing.is_empty() && failed.is_empty() {
        ExitCode::SUCCESS
    } else if resubmit {
        let mut again: Vec<usize> = missing.iter().chain(&failed).copied().collect();
        again.sort_unstable();
        submit(dir, &again, None, wait)
    } else {
        ExitCode::from(1)
    }
}

pub(crate) fn sweep(
    path: &std::path::Path,
    vary: &[String],
    out: &std::path::Path,
    jobs: Option<usize>,
    plan_only: bool,
    slurm: &SlurmFlags,
) -> ExitCode {
    use demfat::studies::sweep;
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return input_error(path, &format!("cannot read the case file: {e}")),
    };
    let (vary, members) = match sweep::plan(&text, vary) {
        Ok(p) => p,
        Err(e) => return input_error(path, &e),
    };
    if plan_only || slurm.slurm {
        return match demfat::studies::plan::write(out, &text, &vary, &members) {
            Ok(m) if slurm.slurm => {
                let all: Vec<usize> = (0..m.members.len()).collect();
                submit(out, &all, Some(&slurm.submission()), slurm.wait)
            }
            Ok(m) => {
                println!(
                    "{}: planned {} members; run one with `demfat sweep run-member {} K`, then `demfat sweep collect {}`",
                    out.join(demfat::studies::plan::MANIFEST).display(),
                    m.members.len(),
                    out.display(),
                    out.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {}: cannot write the plan: {e}", out.display());
                ExitCode::from(1)
            }
        };
    }
    let interrupt = interrupt_flag();
    match sweep::run(&text, &members, &vary, out, jobs, &interrupt) {
        Ok(outcomes) => {
            for (m, o) in members.iter().zip(&outcomes) {
                println!(
                    "{}: {} cycles, stop {}, life {}",
                    m.folder,
                    o.cycles,
                    o.stop,
                    o.life.map_or("-".into(), |n| format!("{n:.2}"))
                );
            }
            if let Some((slope, _)) = sweep::sn_slope(&members, &outcomes) {
                if sweep::is_amplitude_sweep(&vary) {
                    println!("S-N slope d log N / d log S = {slope:.4}");
                }
            }
            println!("wrote {}", out.join("sweep.csv").display());
            if interrupt.load(Ordering::SeqCst) {
                ExitCode::from(130)
            } else if outcomes.iter().any(|o| o.stop.starts_with("failed")) {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("error: {}: {e}", out.display());
            ExitCode::from(1)
        }
    }
}
