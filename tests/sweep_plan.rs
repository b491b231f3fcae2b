//! Sweeps planned on disk: `--plan`, `run-member` and `collect` give the
//! local sweep's table; a finished member is skipped, an interrupted one
//! resumed bit for bit; bad folders and members are named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn demfat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(args)
        .output()
        .unwrap()
}

fn fresh(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demfat-plan-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const CASE: &str = "cases/uncracked_plate.toml";
const AMPLITUDES: &str = "loading.amplitude=1.2e-4,1.3e-4,1.4e-4,1.5e-4";
const COARSE: &str = "geometry.diameter=0.004";

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn planned_members_collect_to_the_local_sweep() {
    let (local, planned) = (fresh("local"), fresh("planned"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let o = demfat(&[
        "sweep",
        CASE,
        "--vary",
        AMPLITUDES,
        "--vary",
        COARSE,
        "--out",
        &s(&local),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = demfat(&[
        "sweep",
        CASE,
        "--vary",
        AMPLITUDES,
        "--vary",
        COARSE,
        "--out",
        &s(&planned),
        "--plan",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let manifest = demfat::studies::plan::read(&planned).unwrap();
    assert_eq!(manifest.members.len(), 4);
    assert!(!planned.join("sweep.csv").exists());
    // Collecting before any member ran names them all.
    let o = demfat(&["sweep", "collect", &s(&planned)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("missing members: 0,1,2,3"));
    // Out of order, one twice: the second is skipped.
    for k in ["3", "1", "0", "2", "1"] {
        let o = demfat(&["sweep", "run-member", &s(&planned), k]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let again = demfat(&["sweep", "run-member", &s(&planned), "1"]);
    assert!(String::from_utf8_lossy(&again.stdout).contains("skipped"));
    let o = demfat(&["sweep", "collect", &s(&planned)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(local.join("sweep.csv")).unwrap(),
        std::fs::read(planned.join("sweep.csv")).unwrap()
    );
    // Provenance: the version, the hashes, and each member's stop and host.
    let provenance: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(planned.join("sweep.json")).unwrap())
            .unwrap();
    assert_eq!(provenance["case_hash"], manifest.case_hash.as_str());
    for m in provenance["members"].as_array().unwrap() {
        assert_eq!(m["stop_reason"], "stiffness_ratio");
        assert!(m["host"].as_str().is_some_and(|h| !h.is_empty()));
        assert!(m["wall_time_s"].as_f64().is_some());
    }
}

#[test]
fn an_interrupted_member_resumes_bit_for_bit() {
    let dir = fresh("resume");
    let text = std::fs::read_to_string(CASE).unwrap();
    let vary = vec![
        "geometry.diameter=0.004".to_string(),
        "solver.jump=false".to_string(),
    ];
    let (vary, members) = demfat::studies::sweep::plan(&text, &vary).unwrap();
    let manifest = demfat::studies::plan::write(&dir, &text, &vary, &members).unwrap();
    let member = &manifest.members[0];
    // An interrupt before the start stops the member after its first step,
    // with its checkpoint written.
    let stop = std::sync::atomic::AtomicBool::new(true);
    demfat::studies::plan::run_member(&dir, member, true, &stop).unwrap();
    let folder = dir.join(&member.folder);
    assert!(folder.join("checkpoint.json").exists());
    assert!(demfat::studies::plan::finished(&folder).is_none());
    let go = std::sync::atomic::AtomicBool::new(false);
    let run = demfat::studies::plan::run_member(&dir, member, true, &go).unwrap();
    assert!(matches!(
        run,
        demfat::studies::plan::MemberRun::Ran { resumed: true, .. }
    ));
    let resumed = std::fs::read(folder.join("history.csv")).unwrap();
    // The same member from the start.
    let whole = fresh("whole");
    let manifest = demfat::studies::plan::write(&whole, &text, &vary, &members).unwrap();
    demfat::studies::plan::run_member(&whole, &manifest.members[0], true, &go).unwrap();
    let expected = std::fs::read(whole.join(&member.folder).join("history.csv")).unwrap();
    assert!(expected.len() > 1000);
    assert_eq!(resumed, expected);
}

#[test]
fn bad_folders_members_and_keys_are_named() {
    let dir = fresh("bad");
    let s = dir.to_str().unwrap();
    let o = demfat(&["sweep", "run-member", s, "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no readable manifest.json"),
        "{}",
        stderr(&o)
    );
    let o = demfat(&["sweep", "collect", s]);
    assert_eq!(o.status.code(), Some(2));
    let o = demfat(&["sweep", CASE, "--vary", COARSE, "--out", s, "--plan"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = demfat(&["sweep", "run-member", s, "7"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("member 7: the manifest has 1 members (0 to 0)"),
        "{}",
        stderr(&o)
    );
    let o = demfat(&[
        "sweep",
        CASE,
        "--vary",
        "loading.amplitud=1e-4",
        "--out",
        s,
        "--plan",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("loading.amplitud"), "{}", stderr(&o));
}

#[test]
fn a_plan_of_a_thousand_members_lists_them_all() {
    let dir = fresh("thousand");
    let o = demfat(&[
        "sweep",
        "cases/aggregate_plate.toml",
        "--vary",
        "mesostructure.seed=1..1000",
        "--out",
        dir.to_str().unwrap(),
        "--plan",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let manifest = demfat::studies::plan::read(&dir).unwrap();
    assert_eq!(manifest.members.len(), 1000);
    assert_eq!(manifest.members[999].values, vec!["1000".to_string()]);
    assert!(dir
        .join(&manifest.members[999].folder)
        .join("case.toml")
        .exists());
}
