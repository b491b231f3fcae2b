//! A sweep through a real Slurm (`scripts/local-slurm start`; the test
//! command starts it when it runs as root and sets DEMFAT_SLURM=1):
//! the job array gives the local sweep's table, and a member cancelled
//! mid-run is resubmitted by `collect --resubmit` and resumed bit for bit.
//! Without DEMFAT_SLURM=1 the test says it skipped.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn demfat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(args)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn fresh(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demfat-slurm-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn squeue(job: &str) -> String {
    let o = Command::new("squeue")
        .args(["-h", "-j", job, "-o", "%i %T"])
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

#[test]
fn a_cancelled_member_is_resubmitted_and_resumed() {
    if std::env::var("DEMFAT_SLURM").as_deref() != Ok("1") {
        eprintln!(
            "skipped: no local Slurm (scripts/local-slurm start as root, then DEMFAT_SLURM=1)"
        );
        return;
    }
    // Six amplitudes of the d = 2 mm plate, cycle by cycle: the first
    // member runs for seconds.
    let args = [
        "--vary",
        "loading.amplitude=1e-4,1.1e-4,1.2e-4,1.3e-4,1.4e-4,1.5e-4",
        "--vary",
        "solver.jump=false",
    ];
    let (local, cluster) = (fresh("local"), fresh("cluster"));
    let case = "cases/uncracked_plate.toml";
    let mut a = vec!["sweep", case];
    a.extend(args);
    let l = local.to_str().unwrap();
    let c = cluster.to_str().unwrap();
    let o = demfat(&[a.clone(), vec!["--out", l, "--jobs", "2"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let o = demfat(&[a, vec!["--out", c, "--slurm", "--cpus-per-task", "1"]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let out = text(&o);
    let job = out
        .split("submitted job array ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap_or_else(|| panic!("no job id in {out}"))
        .to_string();
    // The array is in the queue while it runs; member 0 is cancelled once
    // it has written 20 rows.
    let manifest = demfat::studies::plan::read(&cluster).unwrap();
    let first = cluster.join(&manifest.members[0].folder);
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut seen = false;
    while rows(&first.join("history.csv")) < 20 {
        seen |= squeue(&job).contains(&format!("{job}_"));
        assert!(Instant::now() < deadline, "member 0 did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    seen |= squeue(&job).contains(&format!("{job}_"));
    assert!(seen, "the array was never in squeue");
    let o = Command::new("scancel")
        .arg(format!("{job}_0"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    while !squeue(&job).trim().is_empty() {
        assert!(Instant::now() < deadline, "the array did not finish");
        std::thread::sleep(Duration::from_millis(100));
    }
    let o = demfat(&["sweep", "collect", c]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("missing members: 0"), "{}", text(&o));
    assert!(first.join("checkpoint.json").exists());
    let o = demfat(&["sweep", "collect", c, "--resubmit", "--wait"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read(local.join("sweep.csv")).unwrap(),
        std::fs::read(cluster.join("sweep.csv")).unwrap()
    );
    let folder = &manifest.members[0].folder;
    assert_eq!(
        std::fs::read(local.join(folder).join("history.csv")).unwrap(),
        std::fs::read(cluster.join(folder).join("history.csv")).unwrap()
    );
}
