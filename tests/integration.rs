//! Integration tier: a case end to end through the binary and the library.

use std::process::Command;

use approx::assert_relative_eq;
use demfat::studies::validate::{simulate, strain_plate};

mod common;
use common::{interrupt_once, resumes_to_the_same_files, run_cli_args};

fn run_cli(case: &str, out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_demfat"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", case, "--out"])
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap()
}

/// The run succeeded; otherwise fail with its stderr.
fn assert_ok(run: &std::process::Output) {
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// A fresh temporary folder for one test.
fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("demfat-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a bundled case with text replacements (and `extra` appended) into
/// `dir/c.toml` and returns its path.
fn case_variant(
    dir: &std::path::Path,
    bundled: &str,
    replace: &[(&str, &str)],
    extra: &str,
) -> std::path::PathBuf {
    let mut text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(bundled),
    )
    .unwrap();
    for (from, to) in replace {
        assert!(text.contains(from), "{bundled} has no {from:?}");
        text = text.replace(from, to);
    }
    text.push_str(extra);
    let path = dir.join("c.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn bundled_case_writes_history_and_summary() {
    let out = std::env::temp_dir().join(format!("demfat-it-{}", std::process::id()));
    let run = run_cli("cases/uncracked_plate.toml", &out);
    assert_ok(&run);
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = history.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("cycle,stiffness_ratio,damage_mean,damage_max,crack_length,broken,"));
    for col in ["solves", "reaction_n"] {
        assert!(
            header.split(',').any(|c| c == col),
            "{col} missing from {header}"
        );
    }
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(first[0], "0");
    assert_eq!(first[1], "1");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop_reason"], "stiffness_ratio");
    assert_eq!(summary["lattice"]["particles"], 2726);
    assert_eq!(summary["case"]["geometry"]["diameter"], 0.002);
    assert_eq!(summary["history_columns"]["crack_length"], "m");
    let rows = history.lines().count() - 1;
    let solves_col = header.split(',').position(|c| c == "solves").unwrap();
    let last_solves: u64 = history
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(solves_col)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(summary["solves"].as_u64().unwrap(), last_solves);
    assert!(rows > 10);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn runs_are_deterministic() {
    let a = std::env::temp_dir().join(format!("demfat-det-a-{}", std::process::id()));
    let b = std::env::temp_dir().join(format!("demfat-det-b-{}", std::process::id()));
    assert!(run_cli("cases/uncracked_plate.toml", &a).status.success());
    assert!(run_cli("cases/uncracked_plate.toml", &b).status.success());
    let ha = std::fs::read(a.join("history.csv")).unwrap();
    let hb = std::fs::read(b.join("history.csv")).unwrap();
    assert_eq!(ha, hb);
    std::fs::remove_dir_all(&a).ok();
    std::fs::remove_dir_all(&b).ok();
}

#[test]
fn cycle_by_cycle_follows_the_homogeneous_law_early() {
    // Imposed strain, R = -1, d = 4 mm, cycle by cycle: one solve per cycle,
    // and before edge effects build up the stiffness ratio is 1 - D(N) of
    // the homogeneous L2R law within 0.1 %.
    let mut case = strain_plate();
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    case.solver.jump = None;
    case.stop.max_cycles = 10;
    case.stop.stiffness_ratio = None;
    let result = simulate(&case);
    assert_eq!(result.cycles(), 10);
    assert_eq!(result.solves, 11);
    assert_eq!(result.history.len(), 11);
    for row in &result.history[1..] {
        let d = demfat::theory::strain_damage_after(
            &case.damage,
            1.25e-4,
            case.loading.ratio,
            row.cycle as f64,
        );
        assert_relative_eq!(row.stiffness_ratio, 1.0 - d, max_relative = 1e-3);
        assert_eq!(row.solves, row.cycle + 1);
    }
}

#[test]
fn jumps_land_on_max_cycles() {
    let mut case = strain_plate();
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    case.stop.max_cycles = 77;
    case.stop.stiffness_ratio = None;
    let result = simulate(&case);
    assert_eq!(result.cycles(), 77);
    assert_eq!(result.stop, demfat::drive::history::StopReason::MaxCycles);
    assert!(result.solves < 77);
}

#[cfg(unix)]
#[test]
fn interrupt_keeps_what_was_written() {
    // SIGINT during a long cycle-by-cycle run: exit 130, a complete history
    // up to the last solved state, and a summary that says so.
    let dir = temp_dir("int");
    let path = case_variant(
        &dir,
        "uncracked_plate_stress.toml",
        &[("jump = true", "jump = false")],
        "",
    );
    let out = dir.join("out");
    interrupt_once(&path, &out, "history.csv", 6);
    let history = out.join("history.csv");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop_reason"], "interrupted");
    let text = std::fs::read_to_string(&history).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len() as u64, summary["cycles"].as_u64().unwrap() + 1);
    let columns = text.lines().next().unwrap().split(',').count();
    assert!(rows.iter().all(|r| r.split(',').count() == columns));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn initial_centre_crack_is_cut_and_measured() {
    // 80 x 120 mm, d = 4 mm, a0 = 10 mm: the contacts across the mid-height
    // gap within 10 mm of the centre start broken, the crack length reads a0,
    // and the cracked plate is more compliant than the uncracked one.
    let mut case = demfat::studies::validate::stress_plate();
    case.geometry.height = 0.12;
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    case.stop.max_cycles = 2;
    let uncracked = simulate(&case);
    case.geometry.crack_half_length = Some(0.01);
    let cracked = simulate(&case);
    let (u0, c0) = (&uncracked.history[0], &cracked.history[0]);
    assert_eq!(u0.broken, 0);
    assert_eq!(c0.broken, 10);
    assert_relative_eq!(c0.crack_length, 0.01, max_relative = 1e-12);
    assert_eq!(u0.crack_length, 0.0);
    assert!(
        c0.response > 1.005 * u0.response,
        "{} vs {}",
        c0.response,
        u0.response
    );
}

#[test]
fn stops_at_the_crack_length() {
    let mut case = demfat::studies::validate::stress_plate();
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    case.geometry.crack_half_length = Some(0.01);
    case.stop.crack_length = Some(0.01);
    let result = simulate(&case);
    assert_eq!(result.stop, demfat::drive::history::StopReason::CrackLength);
    assert_eq!(result.cycles(), 0);
}

#[test]
fn kcal_writes_its_table() {
    let dir = temp_dir("kcal");
    let path = case_variant(
        &dir,
        "uncracked_plate_stress.toml",
        &[
            ("diameter = 0.002 ", "diameter = 0.004 "),
            (
                "[material]",
                "[geometry.crack]\nhalf_length = 0.01\n\n[material]",
            ),
        ],
        "",
    );
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["kcal"])
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_ok(&run);
    let table = std::fs::read_to_string(dir.join("out/kcal.csv")).unwrap();
    let mut lines = table.lines();
    assert_eq!(lines.next().unwrap(), "a,k_lattice,k_tada,k_ratio,g");
    let a: Vec<f64> = lines
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    // From a0 = 10 mm to 0.8 W/2 = 32 mm in steps of d/2 = 2 mm.
    assert_relative_eq!(a[0], 0.010, max_relative = 1e-9);
    assert_relative_eq!(*a.last().unwrap(), 0.032, max_relative = 1e-9);
    assert_eq!(a.len(), 12);
    // An uncracked case is an input error naming the key.
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["kcal", "cases/uncracked_plate_stress.toml", "--out"])
        .arg(dir.join("out2"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr)
        .contains("key 'geometry.crack.half_length' is missing"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_crack_through_the_plate_ends_cleanly() {
    // a0 = 10 mm, d = 4 mm, no crack-length stop: the crack runs to the
    // edges and the run ends with its reason, exit 0, and all files written.
    let dir = temp_dir("through");
    let path = case_variant(
        &dir,
        "centre_crack_a0_10mm.toml",
        &[
            ("diameter = 0.002 ", "diameter = 0.004 "),
            ("crack_length = 0.030", ""),
            ("max_cycles = 400", "max_cycles = 3000"),
        ],
        "",
    );
    let run = run_cli(path.to_str().unwrap(), &dir.join("out"));
    assert_ok(&run);
    assert!(run.stderr.is_empty());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    let reason = summary["stop_reason"].as_str().unwrap();
    assert_eq!(reason, "separated");
    assert!(summary["final_crack_length"].as_f64().unwrap() > 0.025);
    let events = std::fs::read_to_string(dir.join("out/events.csv")).unwrap();
    assert_eq!(
        events.lines().next().unwrap(),
        "cycle,contact,x,y,crack_length,delta_g,delta_k,dadn"
    );
    assert_eq!(
        events.lines().count() - 1,
        summary["ruptures"].as_u64().unwrap() as usize
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn snapshots_are_written_at_their_cycles() {
    let dir = temp_dir("snap");
    let path = case_variant(
        &dir,
        "uncracked_plate_stress.toml",
        &[
            ("diameter = 0.002 ", "diameter = 0.004 "),
            ("max_cycles = 100000", "max_cycles = 300"),
        ],
        "\n[output]\nsnapshots = [7, 150, 299]\n",
    );
    let run = run_cli(path.to_str().unwrap(), &dir.join("out"));
    assert_ok(&run);
    let history = std::fs::read_to_string(dir.join("out/history.csv")).unwrap();
    for n in [7, 150, 299] {
        let snap = std::fs::read_to_string(dir.join(format!("out/damage_{n:06}.csv"))).unwrap();
        assert_eq!(snap.lines().next().unwrap(), "contact,x,y,damage,broken");
        assert_eq!(snap.lines().count() - 1, 1940);
        assert!(
            history.lines().any(|l| l.starts_with(&format!("{n},"))),
            "the jumps land on {n}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plots_damage_maps_and_vtk_are_written() {
    // A cracked plate with [output] plots and vtk: PNG and SVG figures,
    // damage maps, and VTK XML files that read back with the right counts.
    let dir = temp_dir("plots");
    let path = case_variant(
        &dir,
        "centre_crack_a0_10mm.toml",
        &[
            ("diameter = 0.002 ", "diameter = 0.004 "),
            ("max_cycles = 400", "max_cycles = 40"),
        ],
        "\n[output]\nplots = true\nvtk = true\nevery = 10\n",
    );
    let out = dir.join("out");
    let run = run_cli(path.to_str().unwrap(), &out);
    assert_ok(&run);
    for stem in ["stiffness", "damage", "crack_length", "delta_k"] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        assert!(png.len() > 10_000, "{stem}.png is {} bytes", png.len());
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("cycles N") || stem == "delta_k");
    }
    // Maps at 10, 20, 30 (a quarter, half, three quarters of 40) and the end.
    for n in [10, 20, 30, 40] {
        let png = std::fs::read(out.join(format!("damage_map_{n:06}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
    }
    let model =
        demfat::model::Model::from_case(&demfat::case::Case::from_file(&path).unwrap()).unwrap();
    let pvd = std::fs::read_to_string(out.join("history.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1))
        .map(|f| f.trim_end_matches("\"/>"))
        .collect();
    assert_eq!(files.len(), 5, "{pvd}"); // cycles 0, 10, 20, 30, 40
    for f in files {
        let vtk = vtkio::Vtk::import(out.join(f)).unwrap();
        let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("{f}: not PolyData")
        };
        let vtkio::model::Piece::Inline(piece) = &pieces[0] else {
            panic!("{f}: piece not inline")
        };
        assert_eq!(piece.num_points(), model.lattice.particles.len(), "{f}");
        let lines = piece.lines.as_ref().unwrap();
        assert_eq!(lines.num_cells(), model.lattice.contacts.len(), "{f}");
        let names: Vec<&str> = piece.data.cell.iter().map(|a| a.name()).collect();
        assert_eq!(names, ["damage", "y", "equivalent_strain", "broken", "tip"]);
    }
}

#[test]
fn amplitude_sweep_gives_the_l2r_s_n_slope() {
    // SPEC §3: under imposed strain N ∝ ε^-(1+β), so log N against log ε has
    // slope -(1+β) = -5; the sweep's fit must hit it within 1 %.
    let dir = temp_dir("sweep");
    let out = dir.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "sweep",
            "cases/uncracked_plate.toml",
            "--vary",
            "loading.amplitude=1.1e-4,1.25e-4,1.6e-4,2e-4",
            "--vary",
            "geometry.diameter=0.004",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_ok(&run);
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "loading.amplitude,geometry.diameter,cycles,stop_reason,life,final_crack_length,solves"
    );
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f[3], "stiffness_ratio", "{l}");
            (f[0].parse().unwrap(), f[4].parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 4);
    // Least squares of log N on log ε.
    let xy: Vec<(f64, f64)> = rows.iter().map(|(s, n)| (s.ln(), n.ln())).collect();
    let k = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / k,
        xy.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let slope = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / xy.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    assert!((slope / -5.0 - 1.0).abs() < 0.01, "slope {slope}");
    // One folder per member with its own history.
    for k in 0..4 {
        let entry = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .find(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(&format!("{k:03}_"))
            })
            .expect("member folder");
        assert!(entry.path().join("history.csv").exists());
    }
    // An amplitude sweep (the diameter at one value): the S-N plot.
    assert_eq!(&std::fs::read(out.join("sn.png")).unwrap()[..4], b"\x89PNG");
}

#[test]
fn a_sweep_names_the_bad_member_and_key() {
    let dir = temp_dir("sweep-bad");
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "sweep",
            "cases/uncracked_plate.toml",
            "--vary",
            "loading.amplitude=1e-4,-1",
            "--out",
        ])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&run.stderr),
        "error: cases/uncracked_plate.toml: loading.amplitude=-1: key 'loading.amplitude' = -1: must be > 0\n"
    );
}

#[test]
fn an_interrupted_run_resumes_to_the_same_files() {
    // SIGINT at an arbitrary point of a cracked-plate run (damage, ruptures,
    // resets, jumps), `--resume`, and the history and events are those of
    // an uninterrupted run, byte for byte.
    let dir = temp_dir("resume");
    let path = case_variant(
        &dir,
        "centre_crack_a0_10mm.toml",
        &[],
        "\n[output]\ncheckpoint_every = 15\nevery = 3\n",
    );
    resumes_to_the_same_files(&dir, &path, "events.csv", 4);
    // A checkpoint of another case is refused with a one-line reason.
    let other = case_variant(
        &dir,
        "centre_crack_a0_10mm.toml",
        &[("amplitude = 1.25e6", "amplitude = 1.2e6")],
        "",
    );
    let refused = run_cli_args(&other, &dir.join("part"), &["--resume"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("belongs to a different case"));
}

#[test]
fn a_run_reusing_factorisations_resumes_to_the_same_files() {
    // With factorisation reuse or updates the solves depend on which older
    // factor is in use (and which contacts its correction holds): the
    // checkpoint carries it, and the resumed run repeats them.
    for mode in ["reuse", "update"] {
        let dir = temp_dir(&format!("resume_{mode}"));
        let path = case_variant(
            &dir,
            "centre_crack_a0_10mm.toml",
            &[
                (
                    "jump = true",
                    &format!("jump = true\nfactorisation = \"{mode}\""),
                ),
                ("max_cycles = 400", "max_cycles = 80"),
            ],
            "\n[output]\ncheckpoint_every = 15\nevery = 3\n",
        );
        resumes_to_the_same_files(&dir, &path, "events.csv", 4);
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("full").join("summary.json")).unwrap(),
        )
        .unwrap();
        let (solves, factorisations) = (
            summary["solves"].as_u64().unwrap(),
            summary["factorisations"].as_u64().unwrap(),
        );
        // The older factor served at least one solve in eight (109 solves:
        // 71 factorisations with reuse, 86 with updates).
        assert!(
            factorisations * 8 < solves * 7,
            "{mode}: {factorisations} factorisations for {solves} solves"
        );
    }
}

#[test]
fn a_resumed_run_repeats_the_solves_of_an_older_factorisation() {
    // Resume from checkpoints whose current state was solved with an older
    // factor (conjugate gradients with the factor and its low-rank
    // correction; or the correction alone, the updates after events): the
    // rest of the run is the same, bit for bit (with a fresh factorisation
    // instead, or the correction rebuilt in other groups, the last bits
    // differ).
    use demfat::case::{Case, Factorisation};
    use demfat::drive::quasi_static::{QuasiStaticSaved, QuasiStaticStepper};
    use demfat::drive::run_loop::Checkpoint;
    use demfat::model::Model;
    use demfat::solver::quasi_static::{QuasiStatic, Reuse};
    for (mode, reuse) in [
        (Factorisation::Reuse, Reuse::default()),
        (Factorisation::Update, Reuse::updates()),
    ] {
        let mut case = Case::from_toml(include_str!("../cases/centre_crack_a0_10mm.toml")).unwrap();
        case.solver.factorisation = mode;
        case.stop.max_cycles = 40;
        let model = Model::from_case(&case).unwrap();
        let settings = demfat::runner::settings(&case, &model);
        let solver = || {
            let mut s = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
            s.set_reuse(Some(reuse));
            QuasiStaticStepper::new(s, case.solver.jump)
        };
        let mut first = solver();
        let (full, saved) = run_saving_every_cycle(&model, &settings, &mut first);
        assert!(
            first.solver.factorisations < first.solver.solves,
            "{mode:?}"
        );
        // Checkpoints whose state's solve could use the old factor: with
        // reuse, any whose factor was not stale; with updates, those right
        // after a cycle's events (the state's solve is the one after them).
        let after_events = |cp: &Checkpoint<QuasiStaticSaved>| {
            cp.ruptures.last().is_some_and(|r| r.cycle == cp.cycle)
                || cp.history.last().is_some_and(|row| row.resets < cp.resets)
        };
        let iterated: Vec<Checkpoint<QuasiStaticSaved>> = saved
            .into_iter()
            .filter(|cp| {
                let fresh = cp.stepper.preconditioner.as_ref().is_some_and(|p| !p.stale);
                fresh && (mode == Factorisation::Reuse || after_events(cp))
            })
            .collect();
        assert!(
            iterated.len() >= 3,
            "{mode:?}: {} checkpoints",
            iterated.len()
        );
        let picked = [0, iterated.len() / 2, iterated.len() - 1].map(|k| iterated[k].clone());
        assert_resumes_as(
            &model,
            &settings,
            solver,
            &full,
            picked,
            &format!("{mode:?}"),
        );
    }
}

/// Runs `model` with `stepper`, keeping a checkpoint of every cycle.
fn run_saving_every_cycle(
    model: &demfat::Model,
    settings: &demfat::drive::run_loop::RunSettings,
    stepper: &mut demfat::drive::quasi_static::QuasiStaticStepper,
) -> (
    demfat::RunResult,
    Vec<demfat::drive::run_loop::Checkpoint<demfat::drive::quasi_static::QuasiStaticSaved>>,
) {
    use demfat::drive::run_loop::{run, Checkpoint, Checkpoints};
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut saved = Vec::new();
    let mut sink = |cp: &Checkpoint<_>| {
        saved.push(cp.clone());
        Ok(())
    };
    let checkpoints = Checkpoints {
        every: 1,
        interval: std::time::Duration::ZERO,
        sink: &mut sink,
    };
    let full = run(
        model,
        stepper,
        settings,
        &mut [],
        &stop,
        Some(checkpoints),
        None,
    )
    .unwrap();
    (full, saved)
}

/// Resumes `model` with a fresh `stepper()` from each of `checkpoints` and
/// checks its rows and ruptures against the uninterrupted run `full`.
fn assert_resumes_as(
    model: &demfat::Model,
    settings: &demfat::drive::run_loop::RunSettings,
    stepper: impl Fn() -> demfat::drive::quasi_static::QuasiStaticStepper,
    full: &demfat::RunResult,
    checkpoints: impl IntoIterator<
        Item = demfat::drive::run_loop::Checkpoint<demfat::drive::quasi_static::QuasiStaticSaved>,
    >,
    label: &str,
) {
    let stop = std::sync::atomic::AtomicBool::new(false);
    for cp in checkpoints {
        let at = cp.cycle;
        let resumed = demfat::drive::run_loop::run(
            model,
            &mut stepper(),
            settings,
            &mut [],
            &stop,
            None,
            Some(cp),
        )
        .unwrap();
        assert_eq!(resumed.history, full.history, "{label} resumed at {at}");
        assert_eq!(resumed.ruptures, full.ruptures, "{label} resumed at {at}");
    }
}

#[test]
fn crack_events_inside_cycles_follow_paris() {
    // The article's centre-cracked plate, a0 = 10 mm, d = 2 mm, to a =
    // 20 mm, with the crack rules run where a contact reaches D = 1 in the
    // rise (the damage held within cycles): within 10 % of the Paris law
    // integrated with Tada's K (measured 85 cycles against 78.3; 77 at
    // d = 1 mm and 80 at 0.5 mm, docs/model.md). A tip breaks at its Paris
    // time, not at the first cycle's end after it.
    use demfat::studies::fixtures::ARTICLE_PARIS;
    let (case, events) = cracked_plate_to(0.002, 0.020, demfat::case::WithinCycle::Events);
    let paris = demfat::theory::paris_cycles(
        ARTICLE_PARIS.c,
        ARTICLE_PARIS.m,
        case.loading.amplitude,
        case.geometry.width,
        0.010,
        0.020,
    );
    let n = events
        .history
        .iter()
        .find(|r| r.crack_length >= 0.020 - 1e-9)
        .map(|r| r.cycle)
        .unwrap();
    assert!(
        (n as f64 / paris - 1.0).abs() < 0.10,
        "{n} cycles against Paris {paris:.1}"
    );
    // Every rupture on the crack's row gap: 10 mm a side in d/2 steps.
    assert_eq!(events.ruptures.len(), 20);
}

/// The centre-cracked plate (a0 = 10 mm, diameter `d`) with the article's
/// Paris law (ΔK from the damage path), run to a = `until` with the
/// within-cycle scheme `mode`.
fn cracked_plate_to(
    d: f64,
    until: f64,
    mode: demfat::case::WithinCycle,
) -> (demfat::case::Case, demfat::RunResult) {
    use demfat::studies::fixtures::{centre_cracked_plate, simulate, ARTICLE_PARIS};
    let mut case = centre_cracked_plate(0.010, d);
    case.paris = Some(demfat::case::Paris {
        delta_k: Some(demfat::laws::paris::DeltaK::DamagePath),
        ..ARTICLE_PARIS
    });
    case.stop.crack_length = Some(until);
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 400;
    case.solver.substeps.mode = mode;
    let result = simulate(&case).unwrap();
    assert_eq!(result.stop, demfat::StopReason::CrackLength);
    (case, result)
}

#[test]
fn resolved_cycles_resolve_crack_events_at_their_load_step() {
    // The centre-cracked plate at d = 4 mm, a0 = 10 mm to a = 18 mm, with
    // the damage resolved within cycles. A contact at D = 1 is reset or
    // breaks where it got there, and a contact reset inside a rise stays at
    // D = 0 for the rest of it: 16 resets for the 8 ruptures (measured; 68
    // cycles, held 81).
    use demfat::case::WithinCycle;
    let (_, resolved) = cracked_plate_to(0.004, 0.018, WithinCycle::Resolved);
    let last = resolved.history.last().unwrap();
    let ruptures = resolved.ruptures.len() as u64;
    assert!(ruptures >= 4, "{ruptures} ruptures");
    assert!(
        last.resets <= 5 * ruptures,
        "{} resets for {ruptures} ruptures",
        last.resets
    );
    assert!(last.substeps > 0);
    let (_, held) = cracked_plate_to(0.004, 0.018, WithinCycle::Held);
    let ratio = resolved.cycles() as f64 / held.cycles() as f64;
    assert!(
        (0.8..1.2).contains(&ratio),
        "{} against {} cycles held",
        resolved.cycles(),
        held.cycles()
    );
}

#[test]
fn a_resumed_run_with_the_elastic_delta_k_repeats_its_ruptures() {
    // `paris.delta_k = "elastic"` keeps its own lattice and caches its
    // releases per crack; a run resumed from a checkpoint (with the cache
    // empty) gives the same rows and ruptures bit for bit.
    use demfat::case::Case;
    use demfat::case::WithinCycle;
    use demfat::laws::paris::DeltaK;
    use demfat::model::Model;
    let mut case = Case::from_toml(include_str!("../cases/centre_crack_a0_10mm.toml")).unwrap();
    case.paris.as_mut().unwrap().delta_k = Some(DeltaK::Elastic);
    case.solver.substeps.mode = WithinCycle::Events;
    case.stop.max_cycles = 35;
    let model = Model::from_case(&case).unwrap();
    let settings = demfat::runner::settings(&case, &model);
    let stepper = || demfat::runner::quasi_static_stepper(&case, &model).unwrap();
    let (full, saved) = run_saving_every_cycle(&model, &settings, &mut stepper());
    assert!(full.ruptures.len() >= 4, "{} ruptures", full.ruptures.len());
    // Checkpoints between ruptures, so that the resumed run meets tips of a
    // crack it has not solved.
    let cycles: Vec<u64> = full.ruptures.iter().map(|r| r.cycle + 1).collect();
    let between: Vec<_> = saved
        .into_iter()
        .filter(|cp| cycles.contains(&cp.cycle))
        .take(3)
        .collect();
    assert_eq!(between.len(), 3);
    assert_resumes_as(&model, &settings, stepper, &full, between, "elastic");
}
