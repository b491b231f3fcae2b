//! Runs a case end to end: model, solver, driver, and the output files.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde_json::json;

use crate::case::size::{machine_memory, SizeEstimate};
use crate::case::{Case, Factorisation, SolverKind};
use crate::drive::explicit::{
    self, integrator::Damping, ExplicitSaved, ExplicitSettings, ExplicitStepper,
};
use crate::drive::history::Limits;
use crate::drive::observer::Observer;
use crate::drive::quasi_static::{QuasiStaticSaved, QuasiStaticStepper};
use crate::drive::run_loop::{self, Checkpoint, Checkpoints, RunError, RunResult, RunSettings};
use crate::drive::within_cycle::WithinCycle;
use crate::io::outputs::{history_columns, EventsCsv, HistoryCsv, Progress, Snapshots};
use crate::io::vtk::VtkSeries;
use crate::laws::paris::DeltaK;
use crate::model::Model;
use crate::solver::quasi_static::{QuasiStatic, Reuse};

/// Why a case could not be run.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The case cannot be run as written (one line naming the key).
    #[error("{0}")]
    Input(String),
    /// The run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The output folder could not be written.
    #[error("cannot write to the output folder: {0}")]
    Output(#[from] std::io::Error),
}

/// The stiffness ratio at which the fatigue life is read when the case sets
/// no `stop.stiffness_ratio` (the article's criterion, E/E0 = 0.5).
pub const DEFAULT_LIFE_RATIO: f64 = 0.5;

/// What a run needs besides the case.
pub struct RunOptions<'a> {
    /// Folder for `history.csv` and `summary.json` (none: in memory only).
    pub out: Option<&'a Path>,
    /// Show a progress line on the terminal.
    pub progress: bool,
    /// Set to stop the run after the current step.
    pub interrupt: &'a AtomicBool,
    /// Continue from `out/checkpoint.json` (written every
    /// `output.checkpoint_every` cycles and at an interrupt).
    pub resume: bool,
    /// Worker threads (None: one per core for an explicit run; a
    /// quasi-static run then uses the caller's pool).
    pub threads: Option<usize>,
    /// Run even when the lattice's estimated memory exceeds this machine's
    /// ([`crate::case::size::SizeEstimate::guard`]).
    pub allow_large: bool,
}

/// What `checkpoint.json` holds: the case it belongs to and the run's state.
#[derive(serde::Serialize, serde::Deserialize)]
struct CheckpointFile {
    case: serde_json::Value,
    run: Saved,
}

/// The run state of a checkpoint, by solver kind.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
enum Saved {
    QuasiStatic(Box<Checkpoint<QuasiStaticSaved>>),
    Explicit(Box<Checkpoint<ExplicitSaved>>),
}

/// Writes each checkpoint of a run into `dir/checkpoint.json`.
fn checkpoint_sink<'a, T: 'a>(
    dir: &'a Path,
    case: &'a serde_json::Value,
    wrap: fn(&Checkpoint<T>) -> Saved,
) -> impl FnMut(&Checkpoint<T>) -> std::io::Result<()> + Send + 'a {
    move |cp| {
        write_checkpoint(
            &dir.join("checkpoint.json"),
            &CheckpointFile {
                case: case.clone(),
                run: wrap(cp),
            },
        )
    }
}

/// Writes `checkpoint.json` atomically (a partial file never replaces a
/// good one: written beside it, synced, renamed).
fn write_checkpoint(path: &Path, file: &CheckpointFile) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("json.tmp");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        serde_json::to_writer(&mut f, file)?;
        f.flush()?;
        f.get_ref().sync_all()?;
    }
    std::fs::rename(tmp, path)
}

/// `case` as it runs: `paris.delta_k` the one its scheme gives it
/// ([`Case::delta_k`]). The summary shows it, and a checkpoint is of the
/// case it names only where that matches.
fn as_run(case: &Case) -> Case {
    let mut ran = case.clone();
    if let Some(p) = ran.paris.as_mut() {
        p.delta_k = case.delta_k();
    }
    ran
}

/// The checkpoint in `dir`, if it is of the case whose [`as_run`] value is
/// `case`.
fn read_checkpoint(dir: &Path, case: &serde_json::Value) -> Result<Saved, Failure> {
    let path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Failure::Input(format!(
            "--resume: cannot read {}: {e} (nothing to resume)",
            path.display()
        ))
    })?;
    let file: CheckpointFile = serde_json::from_str(&text).map_err(|e| {
        Failure::Input(format!(
            "--resume: {} is not a checkpoint of this demfat ({e}); run without --resume to start again",
            path.display()
        ))
    })?;
    if file.case != *case {
        return Err(Failure::Input(format!(
            "--resume: {} belongs to a different case; run without --resume to start again",
            path.display()
        )));
    }
    Ok(file.run)
}

/// A checkpoint of the other solver kind (the case check makes this all but
/// impossible: the kind is part of the case).
fn mode_mismatch() -> Failure {
    Failure::Input(
        "--resume: the checkpoint is of the other solver kind; run without --resume to start again"
            .into(),
    )
}

/// The run-loop settings of a case: its stops and the snapshot cycles.
pub fn settings(case: &Case, model: &Model) -> RunSettings {
    RunSettings {
        limits: limits(case),
        landmarks: {
            // Jumps land on the snapshots and on the stiffness reference.
            let mut l = case.output.snapshots.clone();
            if case.stop.reference_cycle > 0 {
                l.push(case.stop.reference_cycle);
                l.sort_unstable();
                l.dedup();
            }
            l
        },
        schedule: case.loading.schedule.clone(),
        elastic_release: (case.delta_k() == Some(DeltaK::Elastic)).then(|| model.dofs(case)),
    }
}

/// The stop criteria of a case.
pub fn limits(case: &Case) -> Limits {
    Limits {
        max_cycles: case.stop.max_cycles,
        stiffness_stop: case.stop.stiffness_ratio,
        crack_stop: case.stop.crack_length,
        reference_cycle: case.stop.reference_cycle,
        end_of_loading: case.loading.schedule.as_ref().and_then(|s| s.total()),
    }
}

/// The quasi-static stepper of a case, with its factorisation mode.
pub fn quasi_static_stepper(case: &Case, model: &Model) -> Result<QuasiStaticStepper, Failure> {
    let mut solver = QuasiStatic::new(&model.lattice, model.dofs(case)).map_err(RunError::from)?;
    match case.solver.factorisation {
        Factorisation::EverySolve => {}
        Factorisation::Reuse => solver.set_reuse(Some(Reuse::default())),
        Factorisation::Update => solver.set_reuse(Some(Reuse::updates())),
    }
    Ok(QuasiStaticStepper::new(solver, case.solver.jump).with_substeps(case.solver.substeps))
}

/// The explicit stepper of a case.
pub fn explicit_stepper(case: &Case, model: &Model) -> Result<ExplicitStepper, Failure> {
    let solver = QuasiStatic::new(&model.lattice, model.dofs(case)).map_err(RunError::from)?;
    let stepper =
        ExplicitStepper::new(solver, explicit_settings(case, model)?, model.ratio.value());
    Ok(match &case.loading.schedule {
        Some(schedule) => stepper.with_history(schedule.load_of(1)),
        None => stepper,
    })
}

/// Default dashpot coefficient as a fraction of the critical damping
/// `2 sqrt(kn m/2)` of one contact between two free discs.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.05;

/// The explicit settings of a case: the time step (checked against the
/// stable limit, 0.8 of it by default), damping and density.
pub fn explicit_settings(case: &Case, model: &Model) -> Result<ExplicitSettings, Failure> {
    // A Young's-modulus field stiffens some contacts: the stable step of
    // the homogeneous lattice over the square root of the largest factor
    // (K ≤ f_max K0, so ω_max ≤ sqrt(f_max) ω_max,0).
    let stiffest = model
        .factors
        .young
        .as_ref()
        .map_or(1.0, |f| f.iter().copied().fold(1.0, f64::max));
    let limit = explicit::critical_step(model, case.density) / stiffest.sqrt();
    let dt = match case.solver.time_step {
        Some(dt) if dt > limit => {
            return Err(Failure::Input(format!(
                "key 'solver.time_step' = {dt:e} s: above the stable limit {limit:.4e} s of this lattice (2/ω_max, density {} kg/m³)",
                case.density
            )))
        }
        Some(dt) => dt,
        None => explicit::DEFAULT_SAFETY * limit,
    };
    let c = case.solver.damping.unwrap_or_else(|| {
        let (m, _) =
            explicit::integrator::disc_mass(case.density, model.lattice.radius(), model.thickness);
        DEFAULT_DAMPING_RATIO * 2.0 * (model.law.springs.kn * 0.5 * m).sqrt()
    });
    Ok(ExplicitSettings {
        dt,
        damping: Damping {
            normal: c,
            tangential: c,
        },
        density: case.density,
        frequency: case.loading.frequency,
        damage_interval: case.solver.damage_interval,
        strain_tolerance: case.solver.strain_tolerance,
        rules_within: case.solver.substeps.mode != WithinCycle::Held,
    })
}

/// Cycles of the damage maps of `[output] plots`: the snapshot cycles, or
/// without them a quarter, half and three quarters of `stop.max_cycles`
/// (the final state gets one too).
pub fn map_cycles(case: &Case) -> Vec<u64> {
    if !case.output.snapshots.is_empty() {
        return case.output.snapshots.clone();
    }
    let n = case.stop.max_cycles;
    let mut v: Vec<u64> = [n / 4, n / 2, 3 * n / 4]
        .into_iter()
        .filter(|c| *c > 0)
        .collect();
    v.dedup();
    v
}

/// The Miner sum of a load history whose every loaded block gives its
/// constant-amplitude life (`[[loading.block]] life`): `Σ n_i / N_i` with
/// n_i the cycles at each load up to the run's life (its last cycle when it
/// did not fail), and the loads; None otherwise.
fn miner_summary(case: &Case, result: &RunResult, life_ratio: f64) -> Option<serde_json::Value> {
    let schedule = case.loading.schedule.as_ref()?;
    let end = result
        .cycles_to_stiffness(life_ratio, case.stop.reference_cycle)
        .unwrap_or(result.cycles() as f64);
    let loads = schedule.cycles_at_loads(end);
    let sum = loads
        .iter()
        .map(|l| l.life.map(|n| l.cycles / n))
        .sum::<Option<f64>>()?;
    Some(json!({ "sum": sum, "until_cycle": end, "loads": loads }))
}

/// Runs `case`.
pub fn run_case(case: &Case, opts: &RunOptions) -> Result<(Model, RunResult), Failure> {
    // A quasi-static run without a thread count uses the caller's pool; an
    // explicit one gets its own, so that its steps start their parallel
    // passes from a worker (no hand-over at each of ~1e5 steps a cycle).
    if opts.threads.is_none() && case.solver.kind == SolverKind::Quasistatic {
        return run_in_pool(case, opts);
    }
    crate::drive::in_pool(opts.threads, || run_in_pool(case, opts))?
}

fn run_in_pool(case: &Case, opts: &RunOptions) -> Result<(Model, RunResult), Failure> {
    if !opts.allow_large {
        SizeEstimate::of(case)
            .guard(machine_memory())
            .map_err(Failure::Input)?;
    }
    let model = Model::from_case(case).map_err(|e| Failure::Input(e.to_string()))?;
    // The case as checkpoints name it.
    let case_value =
        serde_json::to_value(as_run(case)).map_err(|e| Failure::Input(e.to_string()))?;
    let resume = match (opts.resume, opts.out) {
        (true, Some(dir)) => Some(read_checkpoint(dir, &case_value)?),
        _ => None,
    };
    let resuming = resume.is_some();
    let mut history = match opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)?;
            Some(HistoryCsv::create(
                &dir.join("history.csv"),
                case,
                case.output.every,
                resuming,
            )?)
        }
        None => None,
    };
    let map_cycles = map_cycles(case);
    let mut snapshots = opts.out.map(|dir| {
        Snapshots::new(
            dir,
            case.output.snapshots.clone(),
            if case.output.plots {
                map_cycles.clone()
            } else {
                Vec::new()
            },
        )
    });
    let mut vtk = match opts.out {
        Some(dir) if case.output.vtk => Some(VtkSeries::new(dir, case.output.every)?),
        _ => None,
    };
    let mut events = match opts.out {
        Some(dir) => Some(EventsCsv::create(&dir.join("events.csv"), resuming)?),
        None => None,
    };
    let mut progress = opts.progress.then(|| Progress::new(case.stop.max_cycles));
    let mut observers: Vec<&mut dyn Observer> = Vec::new();
    if let Some(h) = history.as_mut() {
        observers.push(h);
    }
    if let Some(e) = events.as_mut() {
        observers.push(e);
    }
    if let Some(s) = snapshots.as_mut() {
        observers.push(s);
    }
    if let Some(v) = vtk.as_mut() {
        observers.push(v);
    }
    if let Some(p) = progress.as_mut() {
        observers.push(p);
    }
    let mut run_settings = settings(case, &model);
    if case.output.plots {
        run_settings.landmarks.extend(&map_cycles);
        run_settings.landmarks.sort_unstable();
        run_settings.landmarks.dedup();
    }
    let every = case.output.checkpoint_every;
    let interval = std::time::Duration::from_secs_f64(case.output.checkpoint_seconds);
    let (result, solver, schedule) = match case.solver.kind {
        SolverKind::Quasistatic => {
            let resume = match resume {
                Some(Saved::QuasiStatic(cp)) => Some(*cp),
                Some(Saved::Explicit(_)) => return Err(mode_mismatch()),
                None => None,
            };
            let mut stepper = quasi_static_stepper(case, &model)?;
            let mut sink = opts.out.map(|dir| {
                checkpoint_sink(dir, &case_value, |cp: &Checkpoint<QuasiStaticSaved>| {
                    Saved::QuasiStatic(Box::new(cp.clone()))
                })
            });
            let checkpoints = sink.as_mut().map(|sink| Checkpoints {
                every,
                interval,
                sink,
            });
            let result = run_loop::run(
                &model,
                &mut stepper,
                &run_settings,
                &mut observers,
                opts.interrupt,
                checkpoints,
                resume,
            )?;
            (result, stepper.solver, None)
        }
        SolverKind::Explicit => {
            let resume = match resume {
                Some(Saved::Explicit(cp)) => Some(*cp),
                Some(Saved::QuasiStatic(_)) => return Err(mode_mismatch()),
                None => None,
            };
            let mut stepper = explicit_stepper(case, &model)?;
            let mut sink = opts.out.map(|dir| {
                checkpoint_sink(dir, &case_value, |cp: &Checkpoint<ExplicitSaved>| {
                    Saved::Explicit(Box::new(cp.clone()))
                })
            });
            let checkpoints = sink.as_mut().map(|sink| Checkpoints {
                every,
                interval,
                sink,
            });
            let result = run_loop::run(
                &model,
                &mut stepper,
                &run_settings,
                &mut observers,
                opts.interrupt,
                checkpoints,
                resume,
            )?;
            let schedule = stepper.damage_evaluations();
            (result, stepper.solver, schedule)
        }
    };
    drop(observers);
    if let (Some(dir), true) = (opts.out, case.output.plots) {
        crate::io::plot::run_plots(dir, case, &result.history, &result.ruptures)?;
        let last = result.cycles();
        if !map_cycles.contains(&last) {
            crate::io::plot::map::write_damage_map(
                &dir.join(format!("damage_map_{last:06}.png")),
                &model,
                &result.state,
                last,
            )?;
        }
    }
    if let Some(dir) = opts.out {
        let path = dir.join("summary.json");
        write_summary(&path, case, &model, &solver, &result, schedule)?;
    }
    Ok((model, result))
}

/// Writes `summary.json` of a run; `schedule`: an explicit run's damage
/// evaluations and steps on the damage schedule.
fn write_summary(
    path: &Path,
    case: &Case,
    model: &Model,
    solver: &QuasiStatic,
    result: &RunResult,
    schedule: Option<(u64, u64)>,
) -> std::io::Result<()> {
    let life_ratio = case.stop.stiffness_ratio.unwrap_or(DEFAULT_LIFE_RATIO);
    let columns: serde_json::Map<String, serde_json::Value> = history_columns(case)
        .into_iter()
        .map(|(n, u)| (n, json!(u)))
        .collect();
    let t = solver.timings;
    let summary = json!({
        "units": "SI (m, Pa, N, s)",
        "case": as_run(case),
        "lattice": {
            "rows": model.lattice.rows(),
            "particles": model.lattice.particles.len(),
            "contacts": model.lattice.contacts.len(),
            "pairs": model.lattice.pairs.len(),
            "free_dofs": solver.size(),
            "stiffness_nnz": solver.nnz(),
            "factor_nnz": solver.factor_nnz(),
        },
        "stop_reason": result.stop,
        "cycles": result.cycles(),
        "solves": result.solves,
        "life": {
            "stiffness_ratio": life_ratio,
            "cycles": result.cycles_to_stiffness(life_ratio, case.stop.reference_cycle),
        },
        "miner": miner_summary(case, result, life_ratio),
        "final_stiffness_ratio": result.history.last().map(|r| r.stiffness_ratio),
        "final_crack_length": result.history.last().map(|r| r.crack_length),
        "ruptures": result.ruptures.len(),
        "fragment_particles": result.fragment_particles,
        "mechanism_grounded_at_cycle": result.grounded_at,
        "threads": rayon::current_num_threads(),
        "wall_time_s": result.wall.as_secs_f64(),
        "time_in_assembly_s": t.assembly.as_secs_f64(),
        "time_in_factorisation_s": t.factorisation.as_secs_f64(),
        "time_in_solve_s": t.solve.as_secs_f64(),
        "factorisations": solver.factorisations,
        "cg_iterations": solver.iterations,
        "elastic_release_solves": result.release_solves,
        "time_in_elastic_release_s": result.release_time.as_secs_f64(),
        "time_in_cg_iterations_s": t.iterations.as_secs_f64(),
        "damage_schedule": schedule.map(|(evaluations, steps)| json!({
            "evaluations": evaluations,
            "steps": steps,
        })),
        "history_columns": columns,
    });
    crate::io::write_atomic(path, &(serde_json::to_string_pretty(&summary)? + "\n"))
}
