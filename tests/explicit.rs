//! The explicit dynamic mode against the quasi-static one and against
//! the invariants of its time stepping (SPEC §6).

use std::process::Command;

use demfat::case::Case;
use demfat::drive::explicit::integrator::{Damping, Dynamics, LoadHistory};
use demfat::model::Model;
use demfat::solver::quasi_static::QuasiStatic;

mod common;
use common::{interrupt_once, run_cli_args};

fn bundled(name: &str) -> Case {
    Case::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

/// The text of the bundled case file `cases/NAME`.
fn bundled_text(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("cases")
            .join(name),
    )
    .unwrap()
}

/// The summary.json of the run written to `out`.
fn summary_of(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Runs the case `text` as `DIR/NAME.toml` on `threads` threads into
/// `DIR/NAME<threads>`, which it returns; the run must succeed.
fn run_text(dir: &std::path::Path, name: &str, text: &str, threads: &str) -> std::path::PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = dir.join(format!("{name}{threads}"));
    let run = run_cli_args(&path, &out, &["--threads", threads]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("demfat-ex-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn stable_step_of_the_article_plate() {
    // SPEC §6: at d = 2 mm and ρ = 2400 the lattice's ω_max is 4.54e6 rad/s.
    let case = bundled("uncracked_plate.toml");
    let model = Model::from_case(&case).unwrap();
    let w =
        demfat::drive::explicit::stable::max_frequency(&model.lattice, &model.law, 2400.0, 0.002);
    assert!((w / 4.54e6 - 1.0).abs() < 0.005, "ω_max = {w}");
    // ω_max scales with 1/d (kn ∝ t = d, m ∝ d³).
    let mut coarse = case.clone();
    coarse.geometry.diameter = 0.004;
    coarse.geometry.thickness = 0.004;
    let m4 = Model::from_case(&coarse).unwrap();
    let w4 = demfat::drive::explicit::stable::max_frequency(&m4.lattice, &m4.law, 2400.0, 0.004);
    assert!((w / w4 - 2.0).abs() < 0.02, "{w} / {w4}");
}

#[test]
fn a_time_step_above_the_limit_is_an_input_error() {
    let dir = temp_dir("dt");
    let text = bundled_text("explicit_small_plate.toml").replace(
        "damage_interval = 1 ",
        "time_step = 1e-5\ndamage_interval = 1 ",
    );
    let path = dir.join("c.toml");
    std::fs::write(&path, text).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["run", path.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .arg("--quiet")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("key 'solver.time_step' = 1e-5 s: above the stable limit 8.85")
            && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn energy_is_conserved_without_damping_and_damage() {
    // A small plate on its supports with a free platen, set vibrating by
    // the quasi-static velocity field, no dashpots: leapfrog keeps the total
    // energy (kinetic at full steps + spring energy) within 0.5 % over 1e5 steps.
    let mut case = bundled("uncracked_plate_stress.toml");
    case.geometry.width = 0.020;
    case.geometry.height = 0.030;
    case.geometry.diameter = 0.004;
    case.geometry.thickness = 0.004;
    let model = Model::from_case(&case).unwrap();
    let mut qs = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let state = model.initial_state();
    let peak = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
    let limit = demfat::drive::explicit::critical_step(&model, 2400.0);
    let still = LoadHistory {
        mean: 0.0,
        amplitude: 0.0,
        omega: 1.0,
        turning: None,
    };
    let none = Damping {
        normal: 0.0,
        tangential: 0.0,
    };
    let mut d = Dynamics::new(
        &model.lattice,
        qs.dofs(),
        &peak.u,
        2400.0,
        0.004,
        still,
        none,
        0.8 * limit,
    );
    // Scale the start velocity so that the motion is a few peak displacements a period.
    d.set_velocities(peak.u.iter().map(|x| x * 1e5).collect());
    let factors = state.stiffness_factors();
    let springs = |d: &Dynamics| -> f64 {
        (0..model.lattice.contacts.len())
            .map(|c| model.law.energy(0.0, d.field().dn[c], d.field().dt[c]))
            .sum()
    };
    // Total energy at full steps (kinetic from the mean of the two half-step
    // velocities) and leapfrog's discrete invariant (kinetic from their
    // product), which a linear system keeps to round-off.
    let (mut total, mut invariant) = (Vec::new(), Vec::new());
    for _ in 0..100_000 {
        let before = d.v().to_vec();
        d.step(&model.lattice, &model.law, &factors);
        let mean: Vec<f64> = before
            .iter()
            .zip(d.v())
            .map(|(a, b)| 0.5 * (a + b))
            .collect();
        let product: f64 = before
            .iter()
            .zip(d.v())
            .zip(d.mass_per_dof())
            .map(|((a, b), m)| 0.5 * m * a * b)
            .sum();
        let u = springs(&d);
        total.push(d.kinetic_energy(&mean) + u);
        invariant.push(product + u);
    }
    let window = |e: &[f64]| e.iter().sum::<f64>() / e.len() as f64;
    let (first, last) = (window(&total[..5000]), window(&total[95_000..]));
    assert!(first > 0.0);
    let drift = (last / first - 1.0).abs();
    assert!(drift < 0.005, "energy drift {drift}");
    let e0 = invariant[0];
    let worst = invariant
        .iter()
        .map(|e| (e / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "discrete invariant moved by {worst}");
}

#[test]
fn explicit_follows_the_quasi_static_stiffness_curve() {
    // SPEC §6 cross-check: d = 4 mm, 40 x 60 mm, imposed strain 2e-4, the
    // same case quasi-statically and explicitly: stiffness within 2 % for
    // cycles 1-6 (a boundary contact nears D = 1 in cycle 7, where the
    // explicit plate localises dynamically).
    let explicit = bundled("explicit_small_plate.toml");
    let mut quasi = explicit.clone();
    quasi.solver.kind = demfat::case::SolverKind::Quasistatic;
    let ex = demfat::studies::validate::simulate(&explicit);
    let qs = demfat::studies::validate::simulate(&quasi);
    assert_eq!(ex.history.len(), 7);
    assert_eq!(qs.history.len(), 7);
    for (a, b) in ex.history.iter().zip(&qs.history) {
        assert_eq!(a.cycle, b.cycle);
        let diff = (a.stiffness_ratio / b.stiffness_ratio - 1.0).abs();
        assert!(
            diff < 0.02,
            "cycle {}: {} vs {}",
            a.cycle,
            a.stiffness_ratio,
            b.stiffness_ratio
        );
    }
    // The damage really grew (the check is not of an elastic plate).
    assert!(qs.history[6].stiffness_ratio < 0.6);
}

#[test]
fn explicit_and_quasi_static_break_the_same_contacts_in_the_same_order() {
    // The cracked cross-check: cases/explicit_cracked_plate.toml (d =
    // 4 mm, a0 = 5 mm, strain 6e-5, Paris) explicitly and quasi-statically.
    // The stiffness agrees within 2 % until a contact nears D = 1 (cycle
    // 64; 0.5 % at cycle 60); the first four ruptures are the same contacts in the same order (both tips
    // together). The explicit mode breaks a little earlier (cycles 69 and 97
    // against 76 and 111): within a cycle its damage follows the rising
    // strain continuously, while the quasi-static mode holds D for the cycle.
    let explicit = bundled("explicit_cracked_plate.toml");
    let mut quasi = explicit.clone();
    quasi.solver.kind = demfat::case::SolverKind::Quasistatic;
    let ex = demfat::studies::validate::simulate(&explicit);
    let qs = demfat::studies::validate::simulate(&quasi);
    let order = |r: &demfat::drive::run_loop::RunResult| -> Vec<(u64, usize)> {
        r.ruptures
            .iter()
            .map(|e| (e.cycle, e.contact.idx()))
            .collect()
    };
    let (a, b) = (order(&ex), order(&qs));
    assert!(
        a.len() >= 4 && b.len() >= 4,
        "explicit {a:?}, quasi-static {b:?}"
    );
    // Same contacts, same order; ruptures of one cycle in contact order.
    let contacts = |v: &[(u64, usize)]| -> Vec<usize> {
        let mut v = v[..4].to_vec();
        v.sort();
        v.into_iter().map(|(_, c)| c).collect()
    };
    assert_eq!(
        contacts(&a),
        contacts(&b),
        "explicit {a:?}, quasi-static {b:?}"
    );
    // Both tips step together in both modes.
    assert_eq!((a[0].0, a[2].0), (a[1].0, a[3].0), "explicit {a:?}");
    assert_eq!((b[0].0, b[2].0), (b[1].0, b[3].0), "quasi-static {b:?}");
    // Stiffness before any contact nears D = 1 (as for the uncracked plate).
    for (x, y) in ex.history.iter().zip(&qs.history) {
        if x.damage_max >= 0.8 || y.damage_max >= 0.8 {
            assert!(x.cycle > 60, "near D = 1 already at cycle {}", x.cycle);
            break;
        }
        let diff = (x.stiffness_ratio / y.stiffness_ratio - 1.0).abs();
        assert!(
            diff < 0.02,
            "cycle {}: {} vs {}",
            x.cycle,
            x.stiffness_ratio,
            y.stiffness_ratio
        );
    }
}

#[test]
fn resolved_ruptures_follow_the_explicit_ones_within_two_cycles() {
    // SPEC §4a's cracked cross-check, both modes with the rules where a
    // contact reaches D = 1. The explicit run has dashpots of 0.3 N·s/m:
    // at the bundled 0.0295 the waves of the first ruptures damage the new
    // tips (their ruptures at cycle 97 against 99). Quasi-statically,
    // resolved at a sub-step tolerance of 0.005 (0.02 / 0.01 / 0.005 /
    // 0.0025 give cycles 73 / 71 / 69 / 69 and 106 / 102 / 100 / 100);
    // explicit 69 and 99; held 76 and 111.
    let mut explicit = bundled("explicit_cracked_plate.toml");
    explicit.solver.damping = Some(0.3);
    explicit.solver.substeps.mode = demfat::case::WithinCycle::Events;
    explicit.stop.max_cycles = 101;
    let quasi = resolved_twin(&explicit, 0.005);
    let [ex, qs] = [&explicit, &quasi].map(demfat::studies::validate::simulate);
    let order = |r: &demfat::drive::run_loop::RunResult| -> Vec<(u64, usize)> {
        let mut v: Vec<(u64, usize)> = r
            .ruptures
            .iter()
            .map(|e| (e.cycle, e.contact.idx()))
            .collect();
        v.sort();
        v
    };
    let (a, b) = (order(&ex), order(&qs));
    assert!(
        a.len() >= 4 && b.len() >= 4,
        "explicit {a:?}, quasi-static {b:?}"
    );
    for (x, y) in a[..4].iter().zip(&b[..4]) {
        assert_eq!(x.1, y.1, "explicit {a:?}, quasi-static {b:?}");
        assert!(x.0.abs_diff(y.0) <= 2, "explicit {a:?}, quasi-static {b:?}");
    }
}

/// The times at which an explicit cycle asked for the crack rules.
#[derive(Default)]
struct RuleTimes(Vec<f64>);

impl demfat::drive::stepper::CycleEvents for RuleTimes {
    fn solved(&mut self, _: &demfat::model::state::DamageState, _: &demfat::model::Peak) {}
    fn resolve(
        &mut self,
        _: &mut demfat::model::state::DamageState,
        at: f64,
        _: &[f64],
    ) -> Result<Option<demfat::drive::stepper::Events>, demfat::RunError> {
        self.0.push(at);
        Ok(None)
    }
    fn restart_paths(&mut self, _: &[usize]) {}
    fn progress(&mut self, _: f64) {}
}

/// The first cycle of `case` explicitly, from the undamaged state that
/// `prepare` may change (given the model and the reference peak), with the
/// crack rules recorded: the stepper, the state and the rules' times.
fn first_explicit_cycle(
    case: &Case,
    prepare: impl FnOnce(&Model, &demfat::model::Peak, &mut demfat::model::state::DamageState),
) -> (
    demfat::drive::explicit::ExplicitStepper,
    demfat::model::state::DamageState,
    RuleTimes,
) {
    use demfat::drive::stepper::{StepRequest, Stepper};
    let model = Model::from_case(case).unwrap();
    let mut stepper = demfat::runner::explicit_stepper(case, &model).unwrap();
    let mut state = demfat::model::state::DamageState::undamaged(model.lattice.contacts.len());
    let mut peak = stepper.start(&model, &mut state).unwrap();
    prepare(&model, &peak, &mut state);
    let mut rules = RuleTimes::default();
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let mut request = StepRequest {
        cycle: 0,
        remaining: 1,
        interrupt: &interrupt,
        events: &mut rules,
    };
    stepper
        .advance(&model, &mut state, &mut peak, &mut request)
        .unwrap();
    (stepper, state, rules)
}

#[test]
fn explicit_rules_run_where_a_contact_reaches_failure_inside_the_cycle() {
    // One contact of the small plate starts a hair below its Y at failure:
    // it reaches D = 1 early in the first rise. With the rules within the
    // cycle they are asked for at that time of the cycle (0 < at < 1, and
    // again at each evaluation while it stays at D = 1, as nothing resolves
    // it here); held, the stepper leaves them to the peak.
    let mut times = Vec::new();
    for within in [
        demfat::case::WithinCycle::Held,
        demfat::case::WithinCycle::Events,
    ] {
        let mut case = bundled("explicit_small_plate.toml");
        case.solver.substeps.mode = within;
        let mut c = 0;
        let (_, state, rules) = first_explicit_cycle(&case, |model, peak, state| {
            c = (0..peak.strains.plus.len())
                .max_by(|&a, &b| peak.strains.plus[a].total_cmp(&peak.strains.plus[b]))
                .unwrap();
            let law = model.l2r_of(c);
            state.set_y(law, c, law.y_at_failure() * (1.0 - 1e-9));
        });
        assert!(state.damage[c] >= 1.0);
        times.push(rules.0);
    }
    assert!(times[0].is_empty(), "held: {:?}", times[0]);
    let first = times[1].first().copied().unwrap_or(f64::NAN);
    assert!(first > 0.0 && first < 0.5, "events: first at {first}");
    assert!(times[1].windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn the_damage_schedule_follows_the_damage_of_every_step() {
    // cases/explicit_small_plate.toml over 3 cycles with the damage
    // evaluated on the strain-tolerance schedule (0.001) against every
    // step: the largest D within 0.1 % (measured -0.05 / -0.06 / -0.07 %),
    // the stiffness within 0.05 % (0.02 %); coarser, 0.01 misses the
    // largest D by 0.4-0.6 %, which the test would catch.
    let mut every = bundled("explicit_small_plate.toml");
    every.stop.max_cycles = 3;
    let mut scheduled = every.clone();
    scheduled.solver.strain_tolerance = Some(0.001);
    let [a, b] = [&every, &scheduled].map(demfat::studies::validate::simulate);
    for (x, y) in a.history.iter().zip(&b.history).skip(1) {
        let d = y.damage_max / x.damage_max - 1.0;
        let k = y.stiffness_ratio / x.stiffness_ratio - 1.0;
        assert!(d.abs() < 1e-3, "cycle {}: D_max {d:e}", x.cycle);
        assert!(k.abs() < 5e-4, "cycle {}: stiffness {k:e}", x.cycle);
    }
    assert_eq!(b.history.len(), 4);
    // The schedule evaluates a fraction of the steps.
    let (stepper, _, _) = first_explicit_cycle(&scheduled, |_, _, _| {});
    let (evaluations, steps) = stepper.damage_evaluations().unwrap();
    assert!(
        evaluations > 100 && evaluations * 10 < steps,
        "{evaluations} evaluations in {steps} steps"
    );
}

#[test]
fn ctrl_c_stops_an_explicit_run_within_the_cycle() {
    // At 5 Hz one cycle of the d = 4 mm plate is ~280 000 steps (seconds):
    // SIGINT once the row of cycle 0 is written, and the run stops inside
    // cycle 1 (exit 130, stop reason "interrupted") instead of finishing it:
    // no row for cycle 1.
    let dir = temp_dir("interrupt");
    let text = bundled_text("explicit_cracked_plate.toml")
        .replace("frequency = 500.0", "frequency = 5.0")
        .replace("max_cycles = 112", "max_cycles = 1");
    let case = dir.join("slow.toml");
    std::fs::write(&case, text).unwrap();
    let out = dir.join("out");
    interrupt_once(&case, &out, "history.csv", 2);
    let history = out.join("history.csv");
    assert_eq!(
        std::fs::read_to_string(&history).unwrap().lines().count(),
        2
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"stop_reason\": \"interrupted\""),
        "{summary}"
    );
    // The checkpoint of cycle 0 was written at the interrupt: resuming runs
    // cycle 1 and ends with the files of an uninterrupted run.
    let resumed = run_cli_args(&case, &out, &["--resume"]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let full = dir.join("full");
    let whole = run_cli_args(&case, &full, &[]);
    assert!(whole.status.success());
    assert_eq!(
        std::fs::read_to_string(&history).unwrap(),
        std::fs::read_to_string(full.join("history.csv")).unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_resumed_explicit_run_continues_bit_for_bit() {
    // Checkpoints every 10 cycles of the cracked plate; resuming from cycles
    // 60 and 70 (before and after the first ruptures at 69) gives the
    // history and ruptures of the uninterrupted run.
    let mut case = bundled("explicit_cracked_plate.toml");
    case.stop.max_cycles = 74;
    let (full, resumed) = checkpointed_run(&case, 10, |n| n == 60 || n == 70);
    assert!(full.ruptures.len() >= 2, "{:?}", full.ruptures);
    assert_eq!(resumed, 2);
}

#[test]
fn a_resumed_explicit_run_on_the_damage_schedule_continues_bit_for_bit() {
    // The schedule's state (the forces of the last evaluation, the load's
    // turns) goes into the checkpoint with the rest: resuming the small
    // plate at cycles 2 and 4 repeats the uninterrupted run.
    let mut case = bundled("explicit_small_plate.toml");
    case.solver.strain_tolerance = Some(0.003);
    case.stop.max_cycles = 5;
    let (_, resumed) = checkpointed_run(&case, 2, |n| n == 2 || n == 4);
    assert_eq!(resumed, 2);
}

#[test]
fn the_steps_damage_kernel_matches_the_full_pair_evaluation_bit_for_bit() {
    // Between peaks the damage is grown from ε̄⁺ alone (no stored pair
    // stresses); at the peaks from the full pair field. Both must give the
    // same Y, D and stiffness factors, bit for bit, also with broken
    // contacts (pairs that do not exist) and damaged ones.
    let case = bundled("explicit_cracked_plate.toml");
    let model = Model::from_case(&case).unwrap();
    let mut qs = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let mut state = model.initial_state();
    for c in 0..state.y.len() {
        state.set_y(&model.l2r, c, 1e-3 * ((c * 29 % 97) as f64 / 97.0));
    }
    let (_, mut d) = lightly_damped_motion(&model, &mut qs, &state);
    let (mut full_state, mut lean_state) = (state.clone(), state.clone());
    let mut full = demfat::drive::explicit::DamageTracker::new(&model, &state);
    let mut lean = full.clone();
    let factors = full.factors().to_vec();
    d.set_static_field(&model.lattice, &model.law, &factors);
    full.update(&model, &mut full_state, &d, false, true);
    lean.update(&model, &mut lean_state, &d, false, false);
    assert!(
        state.broken.iter().any(|b| *b),
        "the crack's contacts are broken"
    );
    let mut grew = 0;
    for _ in 0..200 {
        d.step(&model.lattice, &model.law, full.factors());
        full.update(&model, &mut full_state, &d, true, true);
        lean.update(&model, &mut lean_state, &d, true, false);
        for (what, a, b) in [
            ("Y", &full_state.y, &lean_state.y),
            ("D", &full_state.damage, &lean_state.damage),
            ("1 - D", &full.factors().to_vec(), &lean.factors().to_vec()),
        ] {
            if let Some(c) = (0..a.len()).find(|&c| a[c].to_bits() != b[c].to_bits()) {
                panic!("{what} of contact {c}: {} (full) vs {} (steps)", a[c], b[c]);
            }
        }
        grew += (full_state.y != state.y) as usize;
    }
    assert!(grew > 100, "the damage grew in only {grew} of 200 steps");
}

/// The cell data `name` of a `.vtp` file of the series, as f64.
fn vtp_cells(path: &std::path::Path, name: &str) -> Vec<f64> {
    use vtkio::model::{Attribute, DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).unwrap();
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        panic!("{}: not PolyData", path.display())
    };
    let Piece::Inline(piece) = &pieces[0] else {
        panic!("{}: piece not inline", path.display())
    };
    let attribute = piece
        .data
        .cell
        .iter()
        .find(|a| a.name() == name)
        .unwrap_or_else(|| panic!("{}: no cell data {name}", path.display()));
    let Attribute::DataArray(array) = attribute else {
        panic!("{name}: not a data array")
    };
    array.data.clone().cast_into::<f64>().unwrap()
}

#[test]
fn explicit_vtk_tips_follow_the_tip_rule() {
    // The explicit cracked plate with VTK every cycle: after cycle 0 (the
    // quasi-static reference) the tips come from the Y each contact gained
    // in the cycle that led to the row, by SPEC §5's rule. Recomputed here
    // from the files' own y, damage and broken fields, the flags agree; and
    // they are a few contacts at the crack ends, not every contact touching
    // the crack (which zero rates would flag).
    use demfat::fracture::growth::Growth;
    use demfat::lattice::ids::ContactId;
    use demfat::model::state::DamageState;
    let dir = temp_dir("vtk-tips");
    let text = bundled_text("explicit_cracked_plate.toml")
        .replace("max_cycles = 112", "max_cycles = 3")
        + "\n[output]\nvtk = true\n";
    let path = dir.join("tips.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let run = run_cli_args(&path, &out, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let case = Case::from_file(&path).unwrap();
    let model = Model::from_case(&case).unwrap();
    let file = |n: u64| out.join(format!("vtk/cycle_{n:06}.vtp"));
    for n in [2, 3] {
        let y = vtp_cells(&file(n), "y");
        let y_before = vtp_cells(&file(n - 1), "y");
        let state = DamageState {
            damage: vtp_cells(&file(n), "damage"),
            broken: vtp_cells(&file(n), "broken")
                .iter()
                .map(|b| *b > 0.5)
                .collect(),
            y: y.clone(),
        };
        let tip: Vec<bool> = vtp_cells(&file(n), "tip")
            .iter()
            .map(|t| *t > 0.5)
            .collect();
        let after: Vec<f64> = (0..y.len())
            .map(|c| {
                let gained = if state.broken[c] || state.damage[c] >= 1.0 {
                    0.0
                } else {
                    y[c] - y_before[c]
                };
                y[c] + gained
            })
            .collect();
        let rate_d = Growth::damage_rates(|c| model.l2r_of(c), &state.damage, &after, 1);
        let expected: Vec<bool> = (0..y.len())
            .map(|c| {
                !state.broken[c]
                    && Growth::is_tip(&model, &state, &rate_d, ContactId::from_usize(c))
            })
            .collect();
        assert_eq!(tip, expected, "cycle {n}");
        let touching = (0..y.len())
            .filter(|&c| {
                !state.broken[c]
                    && model
                        .lattice
                        .neighbours(ContactId::from_usize(c))
                        .any(|k| state.broken[k.idx()])
            })
            .count();
        let tips = tip.iter().filter(|t| **t).count();
        assert!(
            (1..=4).contains(&tips) && tips < touching,
            "cycle {n}: {tips} tips of {touching} contacts touching the crack"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn explicit_history_is_byte_identical_at_one_and_two_threads() {
    // SPEC §6: deterministic for a given thread count, and the passes have
    // no shared writes, so one and two threads give the same bits.
    let dir = temp_dir("threads");
    let text =
        bundled_text("explicit_small_plate.toml").replace("max_cycles = 6", "max_cycles = 2");
    // And with the damage schedule: its look at the forces decides which
    // steps evaluate, so the same bits there too.
    let scheduled = text.replace("damage_interval = 1 ", "strain_tolerance = 0.003 ");
    assert_ne!(scheduled, text);
    let (mut histories, mut schedules) = (Vec::new(), Vec::new());
    for (name, text, threads) in [
        ("small", &text, "1"),
        ("small", &text, "2"),
        ("scheduled", &scheduled, "1"),
        ("scheduled", &scheduled, "2"),
    ] {
        let out = run_text(&dir, name, text, threads);
        let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(
            summary.contains(&format!("\"threads\": {threads}")),
            "{summary}"
        );
        histories.push(std::fs::read(out.join("history.csv")).unwrap());
        // The schedule's evaluations and steps in summary.json (none with
        // damage every step).
        let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
        let counts = &summary["damage_schedule"];
        if name == "small" {
            assert!(counts.is_null(), "{counts}");
        } else {
            let (e, n) = (counts["evaluations"].as_u64(), counts["steps"].as_u64());
            let (e, n) = (e.unwrap(), n.unwrap());
            assert!(e > 100 && 10 * e < n, "{e} evaluations in {n} steps");
            schedules.push((e, n));
        }
    }
    assert_eq!(histories[0], histories[1]);
    assert_eq!(histories[2], histories[3]);
    assert_eq!(schedules[0], schedules[1]);
    assert_ne!(histories[0], histories[2]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `explicit` as a quasi-static case: the same, without its dashpots, and
/// with the explicit run's ΔK (the damage path) in every within-cycle
/// scheme.
fn quasi_static_twin(explicit: &Case) -> Case {
    let mut quasi = explicit.clone();
    quasi.solver.kind = demfat::case::SolverKind::Quasistatic;
    quasi.solver.damping = None;
    if let Some(p) = quasi.paris.as_mut() {
        p.delta_k = explicit.delta_k();
    }
    quasi
}

/// [`quasi_static_twin`] resolved within the cycle at sub-step `tolerance`.
fn resolved_twin(explicit: &Case, tolerance: f64) -> Case {
    let mut resolved = quasi_static_twin(explicit);
    resolved.solver.substeps.mode = demfat::case::WithinCycle::Resolved;
    resolved.solver.substeps.tolerance = tolerance;
    resolved
}

/// `explicit` run as it is, then quasi-statically, held and resolved at the
/// default tolerance.
fn against_explicit(explicit: &Case) -> [demfat::RunResult; 3] {
    let held = quasi_static_twin(explicit);
    let mut resolved = held.clone();
    resolved.solver.substeps.mode = demfat::case::WithinCycle::Resolved;
    [explicit, &held, &resolved].map(demfat::studies::validate::simulate)
}

/// For cycles 1 to `cycles` of `[explicit, held, resolved]`: held's largest
/// D below the explicit one by more than `held_lag`, resolved's within
/// `close` of it, and resolved's stiffness within `stiffness`.
fn assert_resolved_follows(
    [ex, held, resolved]: &[demfat::RunResult; 3],
    cycles: usize,
    held_lag: f64,
    close: f64,
    stiffness: f64,
) {
    for n in 1..=cycles {
        let (e, h, r) = (&ex.history[n], &held.history[n], &resolved.history[n]);
        let gap = |q: &demfat::HistoryRow| q.damage_max / e.damage_max - 1.0;
        assert!(
            gap(h) < -held_lag,
            "cycle {n}: held {} against {}",
            h.damage_max,
            e.damage_max
        );
        assert!(
            gap(r).abs() < close,
            "cycle {n}: resolved {} against {}",
            r.damage_max,
            e.damage_max
        );
        assert!((r.stiffness_ratio / e.stiffness_ratio - 1.0).abs() < stiffness);
        assert!(r.substeps > h.substeps, "cycle {n}: no load steps");
    }
}

#[test]
fn resolved_cycles_follow_the_explicit_damage() {
    // SPEC §4a: the d = 4 mm plate (strain 2e-4, ν = 1/3) over 2 cycles.
    // Held, the largest D lags the explicit one by ~10 %; resolved in load
    // steps (default tolerance), within 1 % (measured -0.25 % and -0.32 %),
    // and the stiffness within 0.2 %.
    let mut explicit = bundled("explicit_small_plate.toml");
    explicit.stop.max_cycles = 2;
    let runs = against_explicit(&explicit);
    assert_resolved_follows(&runs, 2, 0.05, 0.01, 0.002);
    assert_eq!(runs[1].history[2].substeps, 0);
}

#[test]
fn resolved_cycles_follow_the_explicit_damage_at_a_quarter_poisson() {
    // SPEC §4a with ν = 0.25 (no kt clamp), 3 cycles. The explicit run
    // needs dashpots of 0.3 N·s/m here: at the bundled 0.0295 the plate
    // rings and over-damages (D_max 0.62 after cycle 1, failed in cycle
    // 2; at ν = 1/3 the two dashpots agree to 4 digits). Held, the largest
    // D lags by 5 %; resolved at the default tolerance, within 0.5 %
    // (measured -0.08 % for cycles 1-3, -0.52 % at cycle 9), the stiffness
    // within 0.1 %.
    let mut explicit = bundled("explicit_small_plate.toml");
    explicit.material.poisson = 0.25;
    explicit.solver.damping = Some(0.3);
    explicit.stop.max_cycles = 3;
    assert_resolved_follows(&against_explicit(&explicit), 3, 0.04, 0.005, 0.001);
}

/// The small plate at 250 Hz (ten times fewer steps a cycle) for `cycles`
/// cycles, with the blocks `(cycles, scale of the amplitude)` if any.
fn fast_small_plate(cycles: u64, blocks: &[(u64, f64)]) -> Case {
    let mut case = bundled("explicit_small_plate.toml");
    case.loading.frequency = 250.0;
    case.stop.max_cycles = cycles;
    with_scaled_blocks(case, blocks)
}

/// `case` with the blocks `(cycles, scale of its amplitude)` (none: as it
/// is).
fn with_scaled_blocks(mut case: Case, blocks: &[(u64, f64)]) -> Case {
    use demfat::model::schedule::{Block, Schedule};
    if !blocks.is_empty() {
        let (ratio, reference) = (case.loading.ratio, case.loading.amplitude);
        case.loading.schedule = Some(Schedule {
            blocks: blocks
                .iter()
                .map(|&(cycles, scale)| Block {
                    cycles,
                    amplitude: scale * reference,
                    ratio,
                    weight: 1.0,
                    life: None,
                })
                .collect(),
            repeat: Some(1),
            reference,
        });
    }
    case
}

#[test]
fn explicit_blocks_follow_the_constant_amplitude_runs() {
    // Under imposed strain (the top row) and imposed stress (the platen's
    // force, 3 MPa = E × 1e-4: below the stress at which the plate fails
    // within the two cycles).
    use demfat::model::boundary::Control;
    use demfat::studies::fixtures::simulate;
    for (control, amplitude) in [(Control::Strain, 2e-4), (Control::Stress, 3e6)] {
        let small = |blocks: &[(u64, f64)], scale: f64| {
            let mut c = fast_small_plate(2, &[]);
            c.loading.control = control;
            c.loading.amplitude = amplitude;
            let mut c = with_scaled_blocks(c, blocks);
            c.loading.amplitude *= scale;
            c
        };
        // One block at the reference: the plain run bit for bit.
        let plain = simulate(&small(&[], 1.0)).unwrap();
        let one = simulate(&small(&[(100, 1.0)], 1.0)).unwrap();
        assert_eq!(plain.history.len(), one.history.len());
        for (a, b) in plain.history.iter().zip(&one.history) {
            let mut b = b.clone();
            b.block = None;
            assert_eq!(*a, b, "{control:?}");
        }
        // A block at 0.8 × the reference: the motion at 0.8 × the
        // reference displacements, the rows measured at the reference. The
        // plain run at 0.8 × the amplitude, to rounding.
        let quiet = simulate(&small(&[], 0.8)).unwrap();
        let scaled = simulate(&small(&[(100, 0.8)], 1.0)).unwrap();
        for (a, b) in quiet.history.iter().zip(&scaled.history).skip(1) {
            assert!(a.damage_max > 0.05, "{control:?}: {a:?}");
            assert!(
                (a.damage_max / b.damage_max - 1.0).abs() < 1e-9,
                "{control:?}: {a:?} against {b:?}"
            );
            assert!(
                (a.stiffness_ratio / b.stiffness_ratio - 1.0).abs() < 1e-9,
                "{control:?}: {} against {}, response {} against {}",
                a.stiffness_ratio,
                b.stiffness_ratio,
                a.response,
                b.response
            );
            assert!((a.response / (0.8 * b.response) - 1.0).abs() < 1e-9);
        }
    }
}

#[test]
fn explicit_blocks_change_load_smoothly_and_resume_bit_for_bit() {
    // One cycle at the reference, then 0.6 ×: the load factor is
    // continuous through the valley between them, and a run resumed from
    // each checkpoint gives the rows of the uninterrupted one.
    use demfat::drive::explicit::integrator::Turning;
    let omega = std::f64::consts::TAU;
    let load = LoadHistory {
        mean: 0.0,
        amplitude: 1.0,
        omega,
        turning: Some(Turning {
            cycle: 2,
            earlier: [1.0, -1.0],
            peak: 0.6,
        }),
    };
    // Valley of cycle 1 at 3/4 of a period, peak of cycle 2 at 5/4.
    assert!((load.factor(0.75 - 1e-9) + 1.0).abs() < 1e-12);
    assert!((load.factor(0.75 + 1e-9) + 1.0).abs() < 1e-12);
    assert!((load.factor(1.0) + 0.2).abs() < 1e-12);
    assert!((load.factor(1.25) - 0.6).abs() < 1e-12);
    assert!(load.rate(0.75 + 1e-9).abs() < 1e-6);

    let (full, saved) = checkpointed_run(&fast_small_plate(3, &[(1, 1.0), (10, 0.6)]), 1, |_| true);
    assert_eq!(full.history.len(), 4);
    // The second block damages less per cycle than the first.
    let gain = |k: usize| full.history[k].damage_max - full.history[k - 1].damage_max;
    assert!(gain(2) < 0.5 * gain(1), "{:?}", full.history);
    assert_eq!(saved, 2);
}

/// Runs `case` with a checkpoint every `every` cycles, resumes from those
/// whose cycle `pick` selects, and checks that every resumed run gives the
/// rows and ruptures of the uninterrupted one; returns that run and the
/// number of resumed runs.
fn checkpointed_run(
    case: &Case,
    every: u64,
    pick: impl Fn(u64) -> bool,
) -> (demfat::RunResult, usize) {
    use demfat::drive::explicit::ExplicitSaved;
    use demfat::drive::run_loop::{run, Checkpoint, Checkpoints};
    use std::sync::atomic::AtomicBool;
    type Saved = Checkpoint<ExplicitSaved>;
    let model = Model::from_case(case).unwrap();
    let settings = demfat::runner::settings(case, &model);
    let stop = AtomicBool::new(false);
    let go = |checkpoints: Option<Checkpoints<ExplicitSaved>>, resume: Option<Saved>| {
        let mut stepper = demfat::runner::explicit_stepper(case, &model).unwrap();
        run(
            &model,
            &mut stepper,
            &settings,
            &mut [],
            &stop,
            checkpoints,
            resume,
        )
        .unwrap()
    };
    let mut saved: Vec<Saved> = Vec::new();
    let mut sink = |cp: &Saved| {
        saved.push(cp.clone());
        Ok(())
    };
    let full = go(
        Some(Checkpoints {
            every,
            interval: std::time::Duration::ZERO,
            sink: &mut sink,
        }),
        None,
    );
    let picked: Vec<Saved> = saved.into_iter().filter(|cp| pick(cp.cycle)).collect();
    let count = picked.len();
    for cp in picked {
        let at = cp.cycle;
        let resumed = go(None, Some(cp));
        assert_eq!(resumed.history, full.history, "resumed at cycle {at}");
        assert_eq!(resumed.ruptures, full.ruptures, "resumed at cycle {at}");
    }
    (full, count)
}

#[test]
fn an_explicit_rest_repeats_the_last_peak_and_adds_no_load_damage() {
    // A cycle, two rests, a cycle: the rest rows repeat the first peak's
    // stiffness; the rests add only what the damped ring-down of the motion
    // gives; the run resumes bit for bit from each cycle, rests included.
    let (rested, _) = checkpointed_run(
        &fast_small_plate(4, &[(1, 1.0), (2, 0.0), (1, 1.0)]),
        1,
        |_| true,
    );
    let straight = demfat::studies::fixtures::simulate(&fast_small_plate(2, &[(2, 1.0)])).unwrap();
    let h = &rested.history;
    assert_eq!(h.len(), 5);
    assert_eq!(h[2].stiffness_ratio, h[1].stiffness_ratio);
    assert_eq!(h[3].response, h[1].response);
    let loaded_gain = straight.history[1].damage_mean;
    let rest_gain = h[3].damage_mean - h[1].damage_mean;
    // Measured: 2.8e-6 against 0.246, and 0.3048857 against 0.3048840
    // after the second loaded cycle.
    assert!(
        rest_gain < 1e-4 * loaded_gain,
        "{rest_gain} against {loaded_gain}"
    );
    let (after, without) = (h[4].damage_mean, straight.history[2].damage_mean);
    assert!(
        (after / without - 1.0).abs() < 1e-4,
        "{after} against {without}"
    );
}

#[test]
fn explicit_crack_growth_in_one_constant_block_is_the_constant_amplitude_run() {
    // The cracked plate to cycle 74 (ruptures from cycle 69): the peaks of
    // a block at the reference are the plain run's, and the Paris clock
    // counts cycles, so the rows and ruptures repeat bit for bit.
    use demfat::studies::fixtures::simulate;
    let mut plain = bundled("explicit_cracked_plate.toml");
    plain.stop.max_cycles = 74;
    let mut block = plain.clone();
    block.loading.schedule = Some(demfat::model::schedule::Schedule {
        blocks: vec![demfat::model::schedule::Block {
            cycles: 1000,
            amplitude: plain.loading.amplitude,
            ratio: plain.loading.ratio,
            weight: 1.0,
            life: None,
        }],
        repeat: Some(1),
        reference: plain.loading.amplitude,
    });
    let (a, b) = (simulate(&plain).unwrap(), simulate(&block).unwrap());
    assert!(a.ruptures.len() >= 2, "{:?}", a.ruptures);
    assert_eq!(a.ruptures, b.ruptures);
    for (x, y) in a.history.iter().zip(&b.history) {
        let mut y = y.clone();
        y.block = None;
        assert_eq!(*x, y);
    }
}

#[test]
fn the_schedule_watches_the_contacts_in_the_steps_own_pass() {
    // `step_watching` with the schedule's test answers what `is_due` says
    // of the field the step computed, at every step; over 400 steps of the
    // cracked plate's first rise both answers occur.
    use demfat::drive::explicit::schedule::DamageSchedule;
    let case = bundled("explicit_cracked_plate.toml");
    let model = Model::from_case(&case).unwrap();
    let mut qs = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let state = model.initial_state();
    let (peak, mut d) = lightly_damped_motion(&model, &mut qs, &state);
    let factors = model.stiffness_factors(&state);
    let mut schedule = DamageSchedule::new(&model, &peak.field, 0.003);
    assert!(schedule.watch(&model).is_none(), "due before the first");
    d.step(&model.lattice, &model.law, &factors);
    schedule.evaluated(d.field());
    // The same steps by the general step with the schedule's closure, and
    // on the grid with its rows' test.
    assert!(d.steps_on_grid());
    let mut general = d.clone().with_general_step();
    let (mut due, mut quiet) = (0, 0);
    for _ in 0..400 {
        let moved = schedule.watch(&model).unwrap();
        let by_each = general.step_watching(&model.lattice, &model.law, &factors, moved);
        let watch = schedule.watching(&model).unwrap();
        let watched = d.step_watching_schedule(&model.lattice, &model.law, &factors, &watch);
        assert_eq!(watched, by_each);
        assert_eq!(watched, schedule.is_due(&model, d.field()));
        if watched {
            schedule.evaluated(d.field());
            due += 1;
        } else {
            quiet += 1;
        }
    }
    assert!(due > 0 && quiet > 0, "{due} due, {quiet} not");
}

/// The peak of `state` solved by `qs` and the motion started from it at
/// 500 Hz with dashpots of 0.01 N·s/m, at 0.8 of the critical step.
fn lightly_damped_motion(
    model: &Model,
    qs: &mut QuasiStatic,
    state: &demfat::model::state::DamageState,
) -> (demfat::model::Peak, Dynamics) {
    let peak = demfat::drive::quasi_static::solve_peak(model, qs, state).unwrap();
    let load = LoadHistory {
        mean: 0.0,
        amplitude: 1.0,
        omega: std::f64::consts::TAU * 500.0,
        turning: None,
    };
    let damping = Damping {
        normal: 0.01,
        tangential: 0.01,
    };
    let dt = 0.8 * demfat::drive::explicit::critical_step(model, 2400.0);
    let d = Dynamics::new(
        &model.lattice,
        qs.dofs(),
        &peak.u,
        2400.0,
        model.thickness,
        load,
        damping,
        dt,
    );
    (peak, d)
}

#[test]
fn resolved_at_a_fine_tolerance_follows_the_explicit_damage_to_failure() {
    // SPEC §4a, the small plate over 7 cycles. Resolved at a sub-step
    // tolerance of 0.00125, the largest D is within 2 % of the explicit
    // one in cycles 1-6 (measured -0.01 % to -1.4 %, the last cycle before
    // failure the farthest), the stiffness within 0.5 % there, and both
    // modes see their first failed contacts in cycle 7.
    let mut explicit = bundled("explicit_small_plate.toml");
    explicit.stop.max_cycles = 7;
    let resolved = resolved_twin(&explicit, 0.00125);
    let [ex, re] = [&explicit, &resolved].map(demfat::studies::validate::simulate);
    for n in 1..=6 {
        let (e, r) = (&ex.history[n], &re.history[n]);
        let gap = r.damage_max / e.damage_max - 1.0;
        assert!(
            gap.abs() < 0.02,
            "cycle {n}: {} against {}",
            r.damage_max,
            e.damage_max
        );
        let stiffness = r.stiffness_ratio / e.stiffness_ratio - 1.0;
        assert!(
            stiffness.abs() < 0.005,
            "cycle {n}: stiffness {stiffness:+e}"
        );
        assert_eq!((e.failed, r.failed), (0, 0), "cycle {n}: failed early");
    }
    assert!(ex.history[7].failed > 0 && re.history[7].failed > 0);
}

#[test]
fn the_schedule_evaluates_every_step_where_the_load_moves_the_forces_in_most_steps() {
    // The cracked plate at 500 Hz has ~2 800 steps a cycle: at the default
    // tolerance the load alone makes most steps due, so from cycle 2 on the
    // schedule evaluates every step.
    let dir = temp_dir("dense");
    let text =
        bundled_text("explicit_cracked_plate.toml").replace("max_cycles = 112", "max_cycles = 3");
    let default = text.replace("damage_interval = 1 ", "# no damage key ");
    assert_ne!(default, text);
    let out = run_text(&dir, "dense", &default, "1");
    let summary = summary_of(&out);
    let counts = &summary["damage_schedule"];
    let (e, n) = (
        counts["evaluations"].as_u64().unwrap(),
        counts["steps"].as_u64().unwrap(),
    );
    // Cycles 2 and 3 (2 800 steps each) at every step; cycle 1 (a quarter
    // period, ~700 steps) on the schedule, which skips a few of its steps.
    // Watching throughout would skip about a tenth of them all.
    assert!(
        n > 6_000 && e + 100 > n && e < n,
        "{e} evaluations in {n} steps"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A notched beam on two supports under a displacement-controlled head
/// (a polygon with a cut: missing discs and contacts on the grid).
const NOTCHED_BEAM: &str = r#"
[geometry]
shape = "polygon"
outline = [[0.0, 0.0], [0.080, 0.0], [0.080, 0.020], [0.0, 0.020]]
diameter = 0.002
thickness = 0.1
[[geometry.cut]]
from = [0.0405, 0.0]
to = [0.0405, 0.006]
[[support]]
region = [[0.003, 0.0], [0.007, 0.0025]]
fix = "xy"
[[support]]
region = [[0.073, 0.0], [0.077, 0.0025]]
fix = "y"
[[load]]
region = [[0.037, 0.015], [0.043, 0.020]]
direction = [0.0, -1.0]
"#;

/// A disc between two strips (a round outline).
const DISC: &str = r#"
[geometry]
shape = "disc"
radius = 0.02
diameter = 0.002
thickness = 0.05
[[support]]
region = [[0.016, 0.0], [0.024, 0.0025]]
fix = "xy"
[[load]]
region = [[0.016, 0.0375], [0.024, 0.040]]
direction = [0.0, -1.0]
"#;

/// The specimen `geometry` (with its supports and head) of concrete in the
/// explicit mode, its head under `control` of `amplitude` (m or N) at
/// 500 Hz.
fn explicit_specimen(geometry: &str, control: &str, amplitude: f64) -> Case {
    let rest = format!(
        r#"
[material]
young = 30e9
poisson = 0.2
density = 2400.0
[damage]
alpha = -2.25
beta = 4.0
c = 5e16
[loading]
control = "{control}"
amplitude = {amplitude:e}
ratio = 0.1
frequency = 500.0
[solver]
kind = "explicit"
damping = 0.0295
[stop]
max_cycles = 1
"#
    );
    Case::from_toml(&format!("{geometry}{rest}")).unwrap()
}

#[test]
fn the_grid_step_is_the_general_step_bit_for_bit_for_any_split() {
    // On the cracked plate (broken contacts), the plate under imposed
    // stress (its platen), a notched beam with its head under imposed
    // displacement and force, and a disc, with damaged and broken
    // contacts: the grid step and the general one
    // give the same displacements, velocities, contact field and watch
    // answers, bit for bit, in 1, 2 and 3 work items, also across a
    // reading of the state and a save and restore in the middle.
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let cases = [
        bundled("explicit_cracked_plate.toml"),
        bundled("uncracked_plate_stress.toml"),
        explicit_specimen(NOTCHED_BEAM, "displacement", 2e-6),
        explicit_specimen(NOTCHED_BEAM, "force", 300.0),
        explicit_specimen(DISC, "displacement", 1e-6),
    ];
    for case in &cases {
        let model = Model::from_case(case).unwrap();
        let mut qs = QuasiStatic::new(&model.lattice, model.dofs(case)).unwrap();
        let mut state = model.initial_state();
        for c in (0..state.y.len()).step_by(7) {
            state.set_y(&model.l2r, c, 1e-3 * ((c * 29 % 97) as f64 / 97.0));
        }
        for c in (3..state.y.len()).step_by(101) {
            state.broken[c] = true;
        }
        let factors = model.stiffness_factors(&state);
        let (peak, start) = lightly_damped_motion(&model, &mut qs, &state);
        assert!(start.steps_on_grid(), "{}", model.lattice.particles.len());
        let reference = peak.field.clone();
        // From rest at the mean load: false, until the first contacts have
        // opened by a twentieth of the peak's largest.
        let threshold = 0.05 * reference.dn.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let watch = |_: usize, dn: f64, _: f64| dn.abs() > threshold;
        let run = |d: &mut Dynamics, steps: usize| -> Vec<bool> {
            (0..steps)
                .map(|_| d.step_watching(&model.lattice, &model.law, &factors, watch))
                .collect()
        };
        let general = {
            let mut d = start.clone().with_general_step();
            assert!(!d.steps_on_grid());
            let mut seen = run(&mut d, 150);
            seen.extend(run(&mut d, 150));
            (
                seen,
                bits(d.u()),
                bits(d.v()),
                bits(&d.field().normal),
                bits(&d.field().dt),
            )
        };
        assert!(
            general.0.contains(&true) && general.0.contains(&false),
            "{:?}",
            general.0
        );
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let grid = pool.install(|| {
                let mut d = start.clone();
                let mut seen = run(&mut d, 150);
                let _ = (d.u(), d.field());
                let saved = d.save();
                seen.extend(run(&mut d, 20));
                d.restore(saved);
                seen.truncate(150);
                seen.extend(run(&mut d, 150));
                (
                    seen,
                    bits(d.u()),
                    bits(d.v()),
                    bits(&d.field().normal),
                    bits(&d.field().dt),
                )
            });
            assert!(grid == general, "{threads} threads");
        }
    }
}
