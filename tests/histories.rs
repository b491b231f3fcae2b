//! Load histories (SPEC §10): blocks and rests, and Miner's rule as the
//! exact check of the damage-only runs (the field is linear in the load, so
//! every contact's dY/dN at a damage state scales as amplitude^(1+β)).

use demfat::case::Case;

mod common;
use common::resumes_to_the_same_files;
use demfat::laws::damage::LoadRatio;
use demfat::model::schedule::{Block, Schedule};
use demfat::studies::fixtures::{
    at_diameter, centre_cracked_plate, four_point_beam, simulate, strain_plate, stress_plate,
    ARTICLE_PARIS,
};

/// `case` with the blocks `(cycles, amplitude)` at its own ratio, run once.
fn with_blocks(case: &Case, blocks: &[(u64, f64)]) -> Case {
    let mut c = case.clone();
    let ratio = c.loading.ratio;
    c.loading.schedule = Some(Schedule {
        blocks: blocks
            .iter()
            .map(|&(cycles, amplitude)| Block {
                cycles,
                amplitude,
                ratio,
                weight: 1.0,
                life: None,
            })
            .collect(),
        repeat: Some(1),
        reference: c.loading.amplitude,
    });
    c
}

/// The life of `case` at its stiffness stop (relative to its reference
/// cycle).
fn life(case: &Case) -> f64 {
    let r = simulate(case).unwrap();
    r.cycles_to_stiffness(
        case.stop.stiffness_ratio.unwrap_or(0.5),
        case.stop.reference_cycle,
    )
    .unwrap()
}

/// Two blocks, n1 = N1/2 cycles at `a1` then `a2` to failure, in both
/// orders: Σ n_i / N_i within 1 %.
fn assert_miner(case: &Case, a1: f64, a2: f64) {
    let at = |a: f64| {
        let mut c = case.clone();
        c.loading.amplitude = a;
        c
    };
    let (n1_life, n2_life) = (life(&at(a1)), life(&at(a2)));
    for (first, second, first_life, second_life) in
        [(a1, a2, n1_life, n2_life), (a2, a1, n2_life, n1_life)]
    {
        let n1 = (0.5 * first_life).round() as u64;
        let programme = with_blocks(case, &[(n1, first), (10_000_000, second)]);
        let total = life(&programme);
        let miner = n1 as f64 / first_life + (total - n1 as f64) / second_life;
        assert!(
            (miner - 1.0).abs() < 0.01,
            "Miner sum {miner} ({n1} at {first}, then {second}; lives {first_life}, {second_life}, total {total})"
        );
    }
}

#[test]
fn miner_is_exact_for_the_strain_plate_with_and_without_jumps() {
    let mut case = strain_plate();
    case.stop.max_cycles = 100_000;
    assert_miner(&case, 1.25e-4, 1.5e-4);
    case.solver.jump = None;
    assert_miner(&case, 1.25e-4, 1.5e-4);
}

#[test]
fn miner_is_exact_for_the_stress_plate() {
    let mut case = stress_plate();
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    case.stop.max_cycles = 1_000_000;
    assert_miner(&case, 1.25e6, 1.4e6);
}

#[test]
fn miner_is_exact_for_the_four_point_beam() {
    let mut case = at_diameter(&four_point_beam(), 0.004, |_| 0.002);
    case.stop.reference_cycle = 0;
    case.stop.stiffness_ratio = Some(0.8);
    assert_miner(&case, 1.5e-4, 1.8e-4);
}

#[test]
fn one_constant_block_is_the_constant_amplitude_run() {
    // The same rows bit for bit (the block column aside).
    let case = strain_plate();
    let plain = simulate(&case).unwrap();
    let blocks = simulate(&with_blocks(&case, &[(1000, case.loading.amplitude)])).unwrap();
    assert_eq!(plain.history.len(), blocks.history.len());
    for (a, b) in plain.history.iter().zip(&blocks.history) {
        let mut b = b.clone();
        assert_eq!(b.block, Some(1));
        b.block = None;
        assert_eq!(*a, b);
    }
}

/// The centre-cracked plate a0 = 10 mm, d = 2 mm with the article's Paris
/// law, stopped at a = `until`.
fn cracked_plate(until: f64) -> Case {
    let mut case = centre_cracked_plate(0.010, 0.002);
    case.paris = Some(ARTICLE_PARIS);
    case.stop.crack_length = Some(until);
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 400;
    case
}

#[test]
fn crack_growth_in_one_constant_block_is_the_constant_amplitude_run() {
    // The Paris clock of a block at the reference load counts cycles: the
    // same rows and ruptures bit for bit (the block column aside).
    let case = cracked_plate(0.014);
    let plain = simulate(&case).unwrap();
    let blocks = simulate(&with_blocks(&case, &[(1000, case.loading.amplitude)])).unwrap();
    assert!(
        plain.ruptures.len() >= 8,
        "{} ruptures",
        plain.ruptures.len()
    );
    assert_eq!(plain.ruptures, blocks.ruptures);
    assert_eq!(plain.history.len(), blocks.history.len());
    for (a, b) in plain.history.iter().zip(&blocks.history) {
        let mut b = b.clone();
        b.block = None;
        assert_eq!(*a, b);
    }
}

#[test]
fn a_block_at_a_scaled_load_grows_the_crack_as_that_load_does() {
    // A block at 1.1 × the reference: peaks solved at the reference, the
    // damage rates scaled by 1.1^(β+1), the Paris clock by 1.1^m and the
    // ruptures' ΔK by 1.1. The plain run at 1.1 × the amplitude breaks the
    // same contacts in the same cycles, with the same ΔK to rounding.
    let case = cracked_plate(0.014);
    let mut loud = case.clone();
    loud.loading.amplitude *= 1.1;
    let plain = simulate(&loud).unwrap();
    let blocks = simulate(&with_blocks(&case, &[(1000, loud.loading.amplitude)])).unwrap();
    assert!(
        plain.ruptures.len() >= 8,
        "{} ruptures",
        plain.ruptures.len()
    );
    assert_eq!(plain.ruptures.len(), blocks.ruptures.len());
    for (a, b) in plain.ruptures.iter().zip(&blocks.ruptures) {
        assert_eq!((a.cycle, a.contact), (b.cycle, b.contact));
        assert!(
            (a.delta_k / b.delta_k - 1.0).abs() < 1e-9,
            "{a:?} against {b:?}"
        );
        assert!((a.dadn / b.dadn - 1.0).abs() < 1e-9);
    }
}

#[test]
fn a_rest_changes_no_damage() {
    // 10 cycles, a rest of 1000, 10 cycles: the damage after them is that
    // of 20 cycles in a row.
    let mut case = strain_plate();
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 10_000;
    case.solver.jump = None;
    let a = case.loading.amplitude;
    let rested = simulate(&with_blocks(&case, &[(10, a), (1000, 0.0), (10, a)])).unwrap();
    let straight = simulate(&with_blocks(&case, &[(20, a)])).unwrap();
    let (r, s) = (
        rested.history.last().unwrap(),
        straight.history.last().unwrap(),
    );
    assert_eq!(r.cycle, 1020);
    assert_eq!(s.cycle, 20);
    assert_eq!(r.damage_max, s.damage_max);
    assert_eq!(r.damage_mean, s.damage_mean);
    // The rest is one step: no solve inside it.
    let rest_rows: Vec<_> = rested
        .history
        .iter()
        .filter(|row| row.block == Some(2))
        .collect();
    assert!(rest_rows.len() <= 2, "{} rows in the rest", rest_rows.len());
    assert_eq!(
        rested.stop,
        demfat::StopReason::EndOfLoading,
        "a finite history ends the run"
    );
}

#[test]
fn a_block_at_its_own_ratio_damages_as_that_ratio_does() {
    // One block at R = 0.5 against the case run at R = 0.5: the same lives.
    let case = strain_plate();
    let mut at_half = case.clone();
    at_half.loading.ratio = LoadRatio::new(0.5).unwrap();
    at_half.stop.max_cycles = 100_000;
    let mut blocks = with_blocks(&case, &[(100_000, case.loading.amplitude)]);
    blocks.loading.schedule.as_mut().unwrap().blocks[0].ratio = LoadRatio::new(0.5).unwrap();
    blocks.stop.max_cycles = 100_000;
    let (a, b) = (life(&at_half), life(&blocks));
    assert!((a / b - 1.0).abs() < 1e-9, "{a} against {b}");
}

#[test]
fn a_constant_turning_point_file_is_the_constant_amplitude_run() {
    // -A, A, -A, ..., -A (200 cycles at R = -1) in `time,value` form: one
    // block of 200 cycles, the rows of the plain run bit for bit.
    let dir = std::env::temp_dir().join(format!("demfat-history-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = 1.25e-4;
    let mut text = String::from("time,strain\n");
    for k in 0..=400 {
        let v = if k % 2 == 0 { -a } else { a };
        text.push_str(&format!("{},{v:e}\n", k as f64 * 0.02));
    }
    std::fs::write(dir.join("strain.csv"), text).unwrap();
    let base = std::fs::read_to_string("cases/uncracked_plate.toml").unwrap();
    let with_file = base.replace(
        "frequency = 25.0      # Hz",
        "frequency = 25.0      # Hz\nhistory = \"strain.csv\"",
    );
    assert_ne!(with_file, base);
    let path = dir.join("case.toml");
    std::fs::write(&path, &with_file).unwrap();
    let case = Case::from_file(&path).unwrap();
    let schedule = case.loading.schedule.clone().unwrap();
    assert_eq!(schedule.blocks.len(), 1);
    assert_eq!(schedule.blocks[0].cycles, 200);
    let mut plain = strain_plate();
    plain.stop.max_cycles = 200;
    let (p, h) = (simulate(&plain).unwrap(), simulate(&case).unwrap());
    assert_eq!(p.history.len(), h.history.len());
    for (a, b) in p.history.iter().zip(&h.history) {
        let mut b = b.clone();
        b.block = None;
        assert_eq!(*a, b);
    }
    // A cell that is not a number names its line.
    std::fs::write(dir.join("strain.csv"), "0\n1e-4\nx\n").unwrap();
    let err = Case::from_file(&path).unwrap_err().to_string();
    assert_eq!(
        err,
        "key 'loading.history': strain.csv line 3: \"x\" is not a number: give one value a line, or time,value"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn demfat_miner_prints_the_sum_of_the_bundled_programme() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["miner", "cases/two_level_strain_plate.toml"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let last = text.lines().last().unwrap();
    let sum: f64 = last.rsplit(' ').next().unwrap().parse().unwrap();
    assert!((sum - 1.0).abs() < 0.01, "{last}");
    // The case gives both lives: `demfat run` records the sum, n_i counted
    // to the life (52 cycles at the first load, the rest at the second).
    let dir = std::env::temp_dir().join(format!("demfat-miner-summary-{}", std::process::id()));
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["run", "cases/two_level_strain_plate.toml", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let miner = &summary["miner"];
    let life = summary["life"]["cycles"].as_f64().unwrap();
    let loads = miner["loads"].as_array().unwrap();
    assert_eq!(loads[0]["cycles"].as_f64(), Some(52.0));
    assert_eq!(loads[1]["cycles"].as_f64(), Some(life - 52.0));
    let expected = 52.0 / 104.88 + (life - 52.0) / 42.18;
    assert!((miner["sum"].as_f64().unwrap() - expected).abs() < 1e-12);
    assert!((expected - sum).abs() < 1e-3, "{expected} against {last}");
    std::fs::remove_dir_all(&dir).ok();
    // A case without a history is refused with exit code 2.
    let plain = std::process::Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["miner", "cases/uncracked_plate.toml"])
        .output()
        .unwrap();
    assert_eq!(plain.status.code(), Some(2));
}

#[test]
fn an_interrupted_history_resumes_to_the_same_files() {
    // The four-point beam cycle by cycle through a block, a rest and a
    // second block, interrupted in the second block and resumed: the same
    // history.csv byte for byte.
    let dir = std::env::temp_dir().join(format!("demfat-history-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string("cases/four_point_bending.toml").unwrap();
    let text = base
        .replace("jump = true", "jump = false")
        .replace("max_cycles = 2000000", "max_cycles = 120")
        .replace("reference_cycle = 50", "reference_cycle = 0")
        .replace("every = 1", "every = 1\ncheckpoint_every = 7")
        .replace(
            "frequency = 10.0      # Hz",
            "frequency = 10.0      # Hz\n\n[[loading.block]]\ncycles = 30\namplitude = 1.5e-4\n\n[[loading.block]]\ncycles = 20\namplitude = 0.0\n\n[[loading.block]]\ncycles = 1000\namplitude = 1.8e-4",
        );
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    resumes_to_the_same_files(&dir, &path, "history.csv", 45);
    let whole = std::fs::read_to_string(dir.join("full").join("history.csv")).unwrap();
    assert!(whole.lines().next().unwrap().contains(",block,"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resolved_cycles_run_blocks_as_the_constant_amplitude_runs() {
    // Cycles in load steps (the first ones damage fast): one block at the
    // reference is the plain run bit for bit; a block at 0.8 × the
    // reference is the plain run at 0.8 × the amplitude to rounding.
    let mut case = strain_plate();
    case.solver.jump = None;
    case.solver.substeps.mode = demfat::case::WithinCycle::Resolved;
    case.stop.max_cycles = 5;
    let plain = simulate(&case).unwrap();
    let one = simulate(&with_blocks(&case, &[(100, case.loading.amplitude)])).unwrap();
    assert!(
        plain.history.last().unwrap().substeps > 5,
        "{:?}",
        plain.history
    );
    for (a, b) in plain.history.iter().zip(&one.history) {
        let mut b = b.clone();
        b.block = None;
        assert_eq!(*a, b);
    }
    let mut quiet = case.clone();
    quiet.loading.amplitude *= 0.8;
    let quiet = simulate(&quiet).unwrap();
    let scaled = simulate(&with_blocks(&case, &[(100, 0.8 * case.loading.amplitude)])).unwrap();
    assert_eq!(quiet.history.len(), scaled.history.len());
    for (a, b) in quiet.history.iter().zip(&scaled.history).skip(1) {
        assert_eq!(a.substeps, b.substeps);
        assert!(
            (a.damage_max / b.damage_max - 1.0).abs() < 1e-9,
            "{a:?} against {b:?}"
        );
        assert!((a.stiffness_ratio / b.stiffness_ratio - 1.0).abs() < 1e-9);
    }
}
