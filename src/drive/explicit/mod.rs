//! The explicit dynamic mode (SPEC §6, the article's own method): the same
//! lattice, contact law, pair stresses, damage law and crack rules as the
//! quasi-static mode, advanced in time by [`integrator`] instead of solved
//! at the peaks. Damage grows on every rise of each contact's equivalent
//! strain (the exact Y increment of the rise), evaluated every
//! `damage_interval` steps and at every load peak. The history row of
//! cycle N is read at the N-th peak, a quarter period into the cycle
//! (SPEC §7); the crack rules run there, on the same per-cycle states as in
//! the quasi-static mode.

pub mod integrator;
pub mod stable;

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use rayon::prelude::*;

use crate::drive::run_loop::{
    resolve_events, save_observers, Checkpoints, HistoryRow, Limits, Observer, RunError, RunResult,
    StopReason,
};
use crate::fracture::growth::{Growth, GrowthCheckpoint, Rupture};
use crate::lattice::ids::ContactId;
use crate::laws::damage::Anchor;
use crate::laws::pairs::{
    mean_over_pairs, peak_equivalent_strains_into, ContactStrains, PairField,
};
use crate::model::boundary::{top_reaction, Control};
use crate::model::state::{DamageState, RESIDUAL_STIFFNESS};
use crate::model::{Model, Peak};
use crate::solver::quasi_static::{QuasiStatic, SolveError};
use integrator::{Damping, Dynamics, LoadHistory, MotionState};

/// The explicit driver's state at a load peak, before that peak's history
/// row is recorded: what `demfat run --resume` needs to continue bit for
/// bit (the motion, the damage and its strain history, the crack growth,
/// the rows so far and the observers' states).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ExplicitCheckpoint {
    /// Completed cycles.
    pub cycle: u64,
    /// Damage state.
    pub state: DamageState,
    /// Displacements, velocities, contact field, time, steps, platen.
    pub motion: MotionState,
    /// Strain history and stiffness factors of the damage law.
    pub tracker: DamageTracker,
    /// Crack growth.
    pub growth: Option<GrowthCheckpoint>,
    /// The peak's response (reaction or platen displacement).
    pub response: f64,
    /// D of every contact at the peak (for dD/dN).
    pub damage_at_peak: Vec<f64>,
    /// Resets, fragment particles, unstable fracture so far.
    pub resets: u64,
    /// Particles that left as fragments.
    pub fragment_particles: usize,
    /// Whether a tip reached the toughness.
    pub unstable: bool,
    /// History rows before this one.
    pub history: Vec<HistoryRow>,
    /// Ruptures so far.
    pub ruptures: Vec<Rupture>,
    /// Observers' states, in the order they were given.
    pub observers: Vec<serde_json::Value>,
}

/// Steps between two looks at the interrupt flag inside a cycle.
const INTERRUPT_CHECK_STEPS: u64 = 1024;

/// Steps between two progress reports inside a cycle.
const PROGRESS_STEPS: u64 = 16_384;

/// Fraction of the critical step used when the case gives none.
pub const DEFAULT_SAFETY: f64 = 0.8;

/// Explicit settings of a run.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ExplicitSettings {
    /// Time step, s.
    pub dt: f64,
    /// Dashpots.
    pub damping: Damping,
    /// Density, kg/m³.
    pub density: f64,
    /// Loading frequency, Hz.
    pub frequency: f64,
    /// Damage evaluated every this many steps (and at every peak).
    pub damage_interval: u64,
    /// Worker threads (None: one per core).
    pub threads: Option<usize>,
}

/// The critical step `2/ω_max` of the undamaged lattice, s.
pub fn critical_step(model: &Model, density: f64) -> f64 {
    2.0 / stable::max_frequency(&model.lattice, &model.law, density, model.thickness)
}

/// What the explicit run keeps between steps for the damage law.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct DamageTracker {
    pairs: PairField,
    strains: ContactStrains,
    /// `ε̄^(β+1)` of each contact at the previous evaluation.
    previous: Vec<f64>,
    /// Stiffness factor `1 - D` the steps use (0 broken, ≥ RESIDUAL_STIFFNESS intact).
    factors: Vec<f64>,
    /// Each contact's last closed-form `(Y, D(Y))`, from which the steps
    /// get D without a `pow` ([`crate::laws::damage::NearAnchor`]); empty in
    /// checkpoints of earlier versions (then every contact starts afresh).
    #[serde(default)]
    anchors: Vec<Anchor>,
    /// Scratch: `ε̄⁺` of every pair at the last evaluation between peaks.
    #[serde(skip)]
    pair_plus: Vec<f64>,
}

impl DamageTracker {
    /// For `state`, with no strain history yet (the first
    /// [`Self::update`] with `grow = false` sets it).
    pub fn new(state: &DamageState) -> Self {
        Self {
            pairs: PairField::default(),
            strains: ContactStrains::default(),
            previous: vec![0.0; state.y.len()],
            factors: state.stiffness_factors(),
            anchors: vec![Anchor::default(); state.y.len()],
            pair_plus: Vec::new(),
        }
    }

    /// The stiffness factors `1 - D` the next step uses.
    pub fn factors(&self) -> &[f64] {
        &self.factors
    }

    /// Evaluates the pair strains of the current field and adds the Y of
    /// every rise of ε̄ since the previous evaluation (`grow = false`: only
    /// records ε̄). With `full`, the pair strains and stresses and the
    /// contacts' equivalent strains are stored for the history row (at the
    /// peaks); otherwise only `ε̄⁺` is computed (the same values).
    pub fn update(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        dynamics: &Dynamics,
        grow: bool,
        full: bool,
    ) {
        let lattice = &model.lattice;
        self.anchors.resize(state.y.len(), Anchor::default());
        if full {
            self.pairs
                .evaluate_into(model.pair_inputs(state, &dynamics.field));
            self.strains.average_into(lattice, &self.pairs);
            let plus = &self.strains.plus;
            grow_damage(
                model,
                state,
                &mut self.previous,
                &mut self.factors,
                &mut self.anchors,
                grow,
                |c| plus[c],
            );
        } else {
            let mut pair_plus = std::mem::take(&mut self.pair_plus);
            peak_equivalent_strains_into(model.pair_inputs(state, &dynamics.field), &mut pair_plus);
            let e = &pair_plus;
            grow_damage(
                model,
                state,
                &mut self.previous,
                &mut self.factors,
                &mut self.anchors,
                grow,
                |c| {
                    mean_over_pairs(lattice, ContactId::from_usize(c), |p| {
                        (e[p] >= 0.0).then_some(e[p])
                    })
                },
            );
            self.pair_plus = pair_plus;
        }
    }

    /// The peak of the history row: the motion's field and these pairs
    /// (no damage rates: the explicit mode integrates them in time).
    fn peak(&self, dynamics: &Dynamics, response: f64) -> Peak {
        Peak {
            u: dynamics.u.clone(),
            field: dynamics.field.clone(),
            pairs: self.pairs.clone(),
            strains: self.strains.clone(),
            response,
            rates: vec![0.0; self.factors.len()],
        }
    }

    /// After ruptures and resets: the new factors at once.
    fn refresh_factors(&mut self, state: &DamageState) {
        self.factors = state.stiffness_factors();
    }
}

/// Adds the Y of the rise of `ε̄⁺ = plus(c)` of every contact since the
/// previous evaluation, whose `ε̄^(β+1)` is `previous` (`grow = false`: only
/// records it), and sets the stiffness factors `1 - D`. D comes from the
/// contact's anchor while the series of [`crate::laws::damage::NearAnchor`]
/// holds, else from the closed form, which becomes the new anchor.
#[allow(clippy::too_many_arguments)]
fn grow_damage(
    model: &Model,
    state: &mut DamageState,
    previous: &mut [f64],
    factors: &mut [f64],
    anchors: &mut [Anchor],
    grow: bool,
    plus: impl Fn(usize) -> f64 + Sync,
) {
    let l2r = &model.l2r;
    let near = l2r.near_anchor();
    state
        .y
        .par_iter_mut()
        .zip(state.damage.par_iter_mut())
        .zip(previous.par_iter_mut())
        .zip(factors.par_iter_mut())
        .zip(anchors.par_iter_mut())
        .zip(state.broken.par_iter())
        .enumerate()
        .with_min_len(1024)
        .for_each(|(c, (((((y, d), prev), factor), anchor), broken))| {
            let e = l2r.strain_power(plus(c));
            if grow && !*broken && *d < 1.0 && e > *prev {
                *y += l2r.rise_of_powers(*prev, e);
                *d = anchor.damage_at(&near, l2r, *y);
            }
            *prev = e;
            *factor = if *broken {
                0.0
            } else {
                (1.0 - *d).max(RESIDUAL_STIFFNESS)
            };
        });
}

/// Runs the cycles of `model` explicitly from the undamaged state.
/// `solver` gives the undamaged quasi-static peak: the reference response
/// and the start of the motion.
///
/// The loop runs inside its own thread pool, so that the parallel passes of
/// every step are started from a worker (no hand-over to the pool and back
/// at each of the hundreds of thousands of steps).
///
/// With `checkpoints`, the state at a peak is written every so many cycles
/// and, at an interrupt (also one inside a cycle), the last peak's;
/// `resume` continues from such a state.
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &Model,
    solver: &mut QuasiStatic,
    settings: &ExplicitSettings,
    stops: &Limits,
    observers: &mut [&mut dyn Observer],
    interrupt: &AtomicBool,
    checkpoints: Option<Checkpoints<ExplicitCheckpoint>>,
    resume: Option<ExplicitCheckpoint>,
) -> Result<RunResult, RunError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = settings.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool
        .build()
        .map_err(|e| RunError::Solve(SolveError::Analysis(format!("thread pool: {e}"))))?;
    pool.install(|| {
        run_in_pool(
            model,
            solver,
            settings,
            stops,
            observers,
            interrupt,
            checkpoints,
            resume,
        )
    })
}

#[allow(clippy::too_many_arguments)]
fn run_in_pool(
    model: &Model,
    solver: &mut QuasiStatic,
    settings: &ExplicitSettings,
    stops: &Limits,
    observers: &mut [&mut dyn Observer],
    interrupt: &AtomicBool,
    mut checkpoints: Option<Checkpoints<ExplicitCheckpoint>>,
    resume: Option<ExplicitCheckpoint>,
) -> Result<RunResult, RunError> {
    let start = Instant::now();
    let mut state = model.initial_state();
    let reference = model.evaluate(solver, &state)?;
    let undamaged = reference.response;
    let control = solver.dofs().control;
    let ratio = model.ratio.value();
    let load = LoadHistory {
        mean: 0.5 * (1.0 + ratio),
        amplitude: 0.5 * (1.0 - ratio),
        omega: std::f64::consts::TAU * settings.frequency,
    };
    let mut dynamics = Dynamics::new(
        &model.lattice,
        solver.dofs(),
        &reference.u,
        settings.density,
        model.thickness,
        load,
        settings.damping,
        settings.dt,
    );
    let nc = model.lattice.contacts.len();
    let mut tracker = DamageTracker::new(&state);
    // ε̄ at t = 0 (the mean load for R > -1): the start of the first rise.
    dynamics.field.evaluate_into(
        &model.lattice,
        &model.law,
        &tracker.factors,
        &dynamics.u,
        None,
    );
    tracker.update(model, &mut state, &dynamics, false, true);
    let mut growth = model.paris.map(|p| Growth::new(p, nc));
    if let Some(g) = growth.as_mut() {
        g.accumulate(&state, &reference.field, &reference.pairs);
    }
    let mut history = Vec::new();
    let mut ruptures = Vec::new();
    let (mut resets, mut fragment_particles, mut unstable) = (0u64, 0usize, false);
    let mut damage_at_peak = state.damage.clone();
    let mut peak = reference;
    let mut cycle = 0u64;
    let mut last_checkpoint = 0u64;
    if let Some(cp) = resume {
        cycle = cp.cycle;
        state = cp.state;
        dynamics.restore(cp.motion);
        tracker = cp.tracker;
        if cycle > 0 {
            peak = tracker.peak(&dynamics, cp.response);
        }
        growth = match (model.paris, cp.growth) {
            (Some(p), Some(g)) => Some(Growth::restore(p, g, &peak.field, &peak.pairs)),
            _ => None,
        };
        damage_at_peak = cp.damage_at_peak;
        (resets, fragment_particles, unstable) = (cp.resets, cp.fragment_particles, cp.unstable);
        history = cp.history;
        ruptures = cp.ruptures;
        last_checkpoint = cycle;
        for (o, saved) in observers.iter_mut().zip(&cp.observers) {
            o.restore(saved)?;
        }
    }
    // The state at the last peak, kept for an interrupt inside a cycle.
    let mut at_peak: Option<ExplicitCheckpoint> = None;
    let stop = 'cycles: loop {
        if checkpoints.is_some() {
            at_peak = Some(ExplicitCheckpoint {
                cycle,
                state: state.clone(),
                motion: dynamics.save(),
                tracker: tracker.clone(),
                growth: growth.as_ref().map(Growth::checkpoint),
                response: peak.response,
                damage_at_peak: damage_at_peak.clone(),
                resets,
                fragment_particles,
                unstable,
                history: history.clone(),
                ruptures: ruptures.clone(),
                observers: save_observers(observers)?,
            });
        }
        let row = HistoryRow::of(
            model,
            &state,
            &peak,
            solver.dofs(),
            undamaged,
            cycle,
            resets,
            solver.solves,
            u64::from(cycle > 0),
        );
        for o in observers.iter_mut() {
            o.record(&row, model, &state, &peak)?;
        }
        history.push(row);
        let stop = stops.reached(&row, unstable, interrupt);
        if let (Some(cp), Some(saved)) = (checkpoints.as_mut(), at_peak.as_ref()) {
            let due = cycle >= last_checkpoint + cp.every && stop.is_none();
            if due || stop == Some(StopReason::Interrupted) {
                (cp.sink)(saved)?;
                last_checkpoint = cycle;
            }
        }
        if let Some(stop) = stop {
            break stop;
        }
        // Step to the next peak; the field of a step is that of its start.
        cycle += 1;
        let peak_step = (load.peak_time(cycle) / settings.dt).round() as u64 + 1;
        let first_step = dynamics.steps;
        while dynamics.steps < peak_step {
            if dynamics.steps.is_multiple_of(PROGRESS_STEPS) {
                let done = (dynamics.steps - first_step) as f64 / (peak_step - first_step) as f64;
                for o in observers.iter_mut() {
                    o.within_cycle(cycle, done);
                }
            }
            // A cycle is ~1e5 steps: answer Ctrl-C within the cycle (the
            // rows written so far stay).
            if dynamics.steps.is_multiple_of(INTERRUPT_CHECK_STEPS)
                && interrupt.load(std::sync::atomic::Ordering::Relaxed)
            {
                if let (Some(cp), Some(saved)) = (checkpoints.as_mut(), at_peak.as_ref()) {
                    (cp.sink)(saved)?;
                }
                break 'cycles StopReason::Interrupted;
            }
            dynamics.step(&model.lattice, &model.law, &tracker.factors);
            let at_peak = dynamics.steps == peak_step;
            if at_peak || dynamics.steps.is_multiple_of(settings.damage_interval) {
                tracker.update(model, &mut state, &dynamics, true, at_peak);
            }
        }
        let response = match control {
            Control::Strain => top_reaction(&model.lattice, &dynamics.field),
            Control::Stress => dynamics.platen_displacement().unwrap_or(f64::NAN),
        };
        if !response.is_finite() {
            return Err(RunError::Solve(SolveError::Analysis(format!(
                "the explicit motion diverged at cycle {cycle} (time step {:.3e} s too large?)",
                settings.dt
            ))));
        }
        peak = tracker.peak(&dynamics, response);
        let rate_d = Growth::damage_rates(&model.l2r, &damage_at_peak, &state.y, 1);
        damage_at_peak.clone_from(&state.damage);
        let Some(g) = growth.as_mut() else { continue };
        g.accumulate(&state, &peak.field, &peak.pairs);
        if !state.has_failed_intact() {
            continue;
        }
        let events = resolve_events(model, g, &mut state, cycle, &rate_d, control, observers)?;
        unstable = events.unstable;
        resets += events.resets;
        ruptures.extend(events.ruptures);
        if events.separated {
            break StopReason::Separated;
        }
        if let Some(fragment) = &events.fragment {
            fragment_particles = fragment.iter().filter(|f| **f).count();
        }
        if events.changed {
            tracker.refresh_factors(&state);
            damage_at_peak.clone_from(&state.damage);
        }
    };
    Ok(RunResult {
        history,
        stop,
        solves: solver.solves,
        wall: start.elapsed(),
        state,
        ruptures,
        fragment_particles,
        grounded_at: None,
    })
}
