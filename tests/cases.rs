//! Input tier: every bundled case parses; every mistake a user can make in
//! a case file ends with exit code 2 and the one line its file names.
//!
//! Each `tests/bad/*.toml` starts with `# error: MESSAGE`; `demfat run FILE`
//! must print exactly `error: FILE: MESSAGE` on stderr and nothing else.

use std::path::{Path, PathBuf};
use std::process::Command;

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn bundled_cases_are_valid() {
    let cases = files("cases");
    assert!(cases.len() >= 2);
    for path in cases {
        demfat::case::Case::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn bad_cases_fail_with_their_message() {
    let bad = files("tests/bad");
    assert!(bad.len() >= 25, "only {} bad cases", bad.len());
    let out = std::env::temp_dir().join(format!("demfat-bad-{}", std::process::id()));
    for path in bad {
        let text = std::fs::read_to_string(&path).unwrap();
        let first = text.lines().next().unwrap();
        let expected = first
            .strip_prefix("# error: ")
            .unwrap_or_else(|| panic!("{}: no '# error:' line", path.display()));
        let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
            .arg("run")
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{}: {stderr}", path.display());
        assert_eq!(
            stderr,
            format!("error: {}: {expected}\n", path.display()),
            "{}",
            path.display()
        );
        assert!(run.stdout.is_empty(), "{}", path.display());
    }
    assert!(!out.join("history.csv").exists(), "a bad case wrote output");
}

#[test]
fn missing_file_is_a_clean_error() {
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["run", "no/such/case.toml", "--out", "unused", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.starts_with("error: no/such/case.toml: cannot read the case file"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1);
}

#[test]
fn the_delta_k_follows_the_within_cycle_scheme_unless_set() {
    // Without `paris.delta_k`, a quasi-static run resolved within the cycle
    // takes the elastic release; held, events or explicit, the damage path.
    // A key given is kept whatever the scheme.
    use demfat::case::Case;
    use demfat::laws::paris::DeltaK;
    let base = std::fs::read_to_string("cases/centre_crack_a0_10mm.toml").unwrap();
    let with = |solver: &str, paris: &str| {
        let text = base
            .replace("jump = true", &format!("jump = true\n{solver}"))
            .replace("m = 1.03", &format!("m = 1.03\n{paris}"));
        Case::from_toml(&text).unwrap().delta_k()
    };
    for (solver, paris, expected) in [
        ("", "", DeltaK::DamagePath),
        ("within_cycle = \"held\"", "", DeltaK::DamagePath),
        ("within_cycle = \"events\"", "", DeltaK::DamagePath),
        ("within_cycle = \"resolved\"", "", DeltaK::Elastic),
        (
            "within_cycle = \"resolved\"",
            "delta_k = \"damage_path\"",
            DeltaK::DamagePath,
        ),
        ("", "delta_k = \"elastic\"", DeltaK::Elastic),
    ] {
        assert_eq!(with(solver, paris), Some(expected), "{solver} {paris}");
    }
    let explicit = std::fs::read_to_string("cases/explicit_cracked_plate.toml").unwrap();
    let resolved = Case::from_toml(&explicit.replace(
        "kind = \"explicit\"",
        "kind = \"explicit\"\nwithin_cycle = \"resolved\"",
    ))
    .unwrap();
    assert_eq!(resolved.delta_k(), Some(DeltaK::DamagePath));
    let uncracked = std::fs::read_to_string("cases/uncracked_plate.toml").unwrap();
    assert_eq!(Case::from_toml(&uncracked).unwrap().delta_k(), None);
}

#[test]
fn an_explicit_case_without_interval_or_tolerance_gets_the_schedules_default() {
    use demfat::case::Case;
    use demfat::drive::explicit::schedule::DEFAULT_TOLERANCE;
    let text = std::fs::read_to_string("cases/explicit_small_plate.toml").unwrap();
    assert!(text.contains("damage_interval = 1 "));
    let with = |line: &str| {
        let case = Case::from_toml(&text.replace("damage_interval = 1 ", line)).unwrap();
        (case.solver.strain_tolerance, case.solver.damage_interval)
    };
    assert_eq!(with("damage_interval = 1 "), (None, 1));
    assert_eq!(with("damage_interval = 4 "), (None, 4));
    assert_eq!(with("strain_tolerance = 0.003 "), (Some(0.003), 1));
    assert_eq!(with("# no damage key "), (Some(DEFAULT_TOLERANCE), 1));
    // A quasi-static case has none.
    let uncracked = std::fs::read_to_string("cases/uncracked_plate.toml").unwrap();
    assert_eq!(
        Case::from_toml(&uncracked).unwrap().solver.strain_tolerance,
        None
    );
}
