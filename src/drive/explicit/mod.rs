//! The explicit dynamic mode (SPEC §6, the article's own method): the same
//! lattice, contact law, pair stresses, damage law and crack rules as the
//! quasi-static mode, advanced in time by [`integrator`] instead of solved
//! at the peaks. Damage grows on every rise of each contact's equivalent
//! strain (the exact Y increment of the rise), evaluated every
//! `damage_interval` steps and at every load peak. The history row of
//! cycle N is read at the N-th peak, a quarter period into the cycle
//! (SPEC §7); the crack rules run there, on the same per-cycle states as in
//! the quasi-static mode, and with [`ExplicitSettings::rules_within`] also
//! at the damage evaluation where a contact reaches D = 1. With a strain
//! tolerance (a case's default) the damage is evaluated on the schedule of
//! [`schedule`] instead of every `damage_interval` steps.

mod grid;
pub mod integrator;
pub mod schedule;
pub mod stable;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::drive::error::RunError;
use crate::drive::quasi_static::solve_peak;
use crate::drive::stepper::{Advance, Events, Resolved, StepRequest, Stepper};
use crate::laws::damage::Anchor;
use crate::laws::pairs::{peak_equivalent_strains_into, ContactStrains, PairField};
use crate::model::boundary::{head_reaction, Control, DofMap, Head};
use crate::model::schedule::Load;
use crate::model::state::{DamageState, RESIDUAL_STIFFNESS};
use crate::model::{Model, Peak};
use crate::solver::quasi_static::QuasiStatic;
use integrator::{Damping, Dynamics, LoadHistory, MotionState, Turning};
use schedule::DamageSchedule;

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
    /// Instead of the interval: the damage schedule of [`schedule`] with
    /// this tolerance.
    pub strain_tolerance: Option<f64>,
    /// The crack rules run at the damage evaluation where a contact
    /// reaches D = 1 (false: at the peaks only).
    pub rules_within: bool,
}

/// The critical step `2/ω_max` of the undamaged lattice, s.
pub fn critical_step(model: &Model, density: f64) -> f64 {
    2.0 / stable::max_frequency(&model.lattice, &model.law, density, model.thickness)
}

/// What the explicit run keeps between steps for the damage law.
#[derive(Clone, Debug, Serialize, Deserialize)]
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
    /// With a strain tolerance: when the damage is evaluated.
    #[serde(default)]
    schedule: Option<DamageSchedule>,
}

impl DamageTracker {
    /// For `state`, with no strain history yet (the first
    /// [`Self::update`] with `grow = false` sets it).
    pub fn new(model: &Model, state: &DamageState) -> Self {
        Self {
            pairs: PairField::default(),
            strains: ContactStrains::default(),
            previous: vec![0.0; state.y.len()],
            factors: model.stiffness_factors(state),
            anchors: vec![Anchor::default(); state.y.len()],
            pair_plus: Vec::new(),
            schedule: None,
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
        if let Some(s) = self.schedule.as_mut().filter(|_| grow) {
            s.evaluated(dynamics.field());
        }
        if full {
            self.pairs
                .evaluate_into(model.pair_inputs(state, dynamics.field()));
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
            peak_equivalent_strains_into(
                model.pair_inputs(state, dynamics.field()),
                &mut pair_plus,
            );
            let e = &pair_plus;
            grow_damage(
                model,
                state,
                &mut self.previous,
                &mut self.factors,
                &mut self.anchors,
                grow,
                |c| model.pair_geometry.mean_of_existing(c, e),
            );
            self.pair_plus = pair_plus;
        }
    }

    /// The peak of the history row: the motion's field, these pairs, and
    /// the damage rates `dY/dN` of the cycle that led here.
    fn peak(&self, dynamics: &Dynamics, response: f64, rates: Vec<f64>) -> Peak {
        Peak {
            u: dynamics.u().to_vec(),
            field: dynamics.field().clone(),
            pairs: self.pairs.clone(),
            strains: self.strains.clone(),
            response,
            rates,
        }
    }

    /// After ruptures and resets: the new factors at once.
    fn refresh_factors(&mut self, model: &Model, state: &DamageState) {
        self.factors = model.stiffness_factors(state);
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
    let near = model.l2r.near_anchor();
    // The aggregates' own law and its series, where they have one.
    let phase = model.phase_law.as_ref().map(|p| (p, p.l2r.near_anchor()));
    let size = crate::parallel::share(previous.len(), 512);
    let DamageState {
        y, damage, broken, ..
    } = state;
    let broken: &[bool] = broken;
    y.par_chunks_mut(size)
        .zip(damage.par_chunks_mut(size))
        .zip(previous.par_chunks_mut(size))
        .zip(factors.par_chunks_mut(size))
        .zip(anchors.par_chunks_mut(size))
        .enumerate()
        .for_each(|(k, ((((y, d), prev), factor), anchor))| {
            // The work item's slices at one length: no bounds checks.
            let (lo, n) = (k * size, y.len());
            let (d, prev, factor, anchor) = (
                &mut d[..n],
                &mut prev[..n],
                &mut factor[..n],
                &mut anchor[..n],
            );
            let broken = &broken[lo..lo + n];
            for l in 0..n {
                let c = lo + l;
                let (l2r, near) = match &phase {
                    Some((p, series)) if p.contacts[c] => (&p.l2r, series),
                    _ => (&model.l2r, &near),
                };
                let e = l2r.strain_power(plus(c));
                if grow && !broken[l] && d[l] < 1.0 && e > prev[l] && model.specimen.damages(c) {
                    y[l] += match &model.factors.damage_c {
                        None => l2r.rise_of_powers(prev[l], e),
                        Some(f) => f[c] * l2r.rise_of_powers(prev[l], e),
                    };
                    d[l] = anchor[l].damage_at(near, l2r, y[l]);
                }
                prev[l] = e;
                let intact = if broken[l] {
                    0.0
                } else {
                    (1.0 - d[l]).max(RESIDUAL_STIFFNESS)
                };
                factor[l] = match &model.factors.young {
                    None => intact,
                    Some(f) => f[c] * intact,
                };
            }
        });
}

/// The response of the motion's present state: the head's reaction under
/// imposed displacement, else the platen's displacement.
fn response_of(control: Control, head: &Head, model: &Model, dynamics: &Dynamics) -> f64 {
    if control.prescribes_displacement() {
        head_reaction(&model.lattice, dynamics.field(), head)
    } else {
        head.sign * dynamics.platen_displacement().unwrap_or(f64::NAN)
    }
}

/// The explicit stepper's part of a checkpoint: the motion, the damage
/// law's strain history, and the last peak's response and rates.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExplicitSaved {
    /// Displacements, velocities, contact field, time, steps, platen.
    pub motion: MotionState,
    /// Strain history and stiffness factors of the damage law.
    pub tracker: DamageTracker,
    /// The peak's response (reaction or platen displacement).
    pub response: f64,
    /// The peak's damage rates `dY/dN` (the Y each contact gained in the
    /// cycle that led to it).
    pub rates: Vec<f64>,
    /// Under a load history: the load of the cycle that led to the peak.
    #[serde(default)]
    pub load: Option<Load>,
    /// After a rest cycle: the last loaded peak, which the rows repeat.
    #[serde(default)]
    pub held: Option<Peak>,
}

/// The turning points around the peak of `cycle`, whose load is `now`,
/// after a cycle at `earlier` (None: the first cycle, which starts at its
/// own mean).
fn turning(cycle: u64, earlier: Option<Load>, now: Load) -> Turning {
    let peak_valley = |l: Load| [l.scale, l.scale * l.ratio.value()];
    Turning {
        cycle,
        earlier: peak_valley(earlier.unwrap_or(now)),
        peak: now.scale,
    }
}

/// Advances the lattice in time steps, one cycle (peak to peak) at a time.
pub struct ExplicitStepper {
    settings: ExplicitSettings,
    /// Gives the undamaged reference (one solve) and the start of the motion.
    pub solver: QuasiStatic,
    load: LoadHistory,
    dynamics: Option<Dynamics>,
    tracker: Option<DamageTracker>,
    /// Under a load history: the load of the last cycle run and of the
    /// next one (`set_load`).
    loads: Option<(Option<Load>, Load)>,
}

impl ExplicitStepper {
    /// With `settings`, the reference solved by `solver`.
    pub fn new(solver: QuasiStatic, settings: ExplicitSettings, ratio: f64) -> Self {
        Self {
            settings,
            solver,
            load: LoadHistory {
                mean: 0.5 * (1.0 + ratio),
                amplitude: 0.5 * (1.0 - ratio),
                omega: std::f64::consts::TAU * settings.frequency,
                turning: None,
            },
            dynamics: None,
            tracker: None,
            loads: None,
        }
    }

    /// Runs a load history whose first cycle has `first`: the motion starts
    /// at that cycle's mean load.
    pub fn with_history(mut self, first: Load) -> Self {
        self.loads = Some((None, first));
        self.load.turning = Some(turning(1, None, first));
        self
    }

    /// With a strain tolerance: the damage evaluations so far, and the steps.
    pub fn damage_evaluations(&self) -> Option<(u64, u64)> {
        let s = self.tracker.as_ref()?.schedule.as_ref()?;
        Some((s.evaluations(), self.dynamics.as_ref()?.steps))
    }

    fn parts(&mut self) -> (&mut Dynamics, &mut DamageTracker) {
        match (self.dynamics.as_mut(), self.tracker.as_mut()) {
            (Some(d), Some(t)) => (d, t),
            _ => unreachable!("the run loop starts a stepper before it advances it"),
        }
    }
}

impl Stepper for ExplicitStepper {
    type Saved = ExplicitSaved;
    const INTERRUPTIBLE: bool = true;

    fn dofs(&self) -> &DofMap {
        self.solver.dofs()
    }

    fn solves(&self) -> u64 {
        self.solver.solves
    }

    fn start(&mut self, model: &Model, state: &mut DamageState) -> Result<Peak, RunError> {
        let reference = solve_peak(model, &mut self.solver, state)?;
        let mut dynamics = Dynamics::new(
            &model.lattice,
            self.solver.dofs(),
            &reference.u,
            self.settings.density,
            model.thickness,
            self.load,
            self.settings.damping,
            self.settings.dt,
        );
        let mut tracker = DamageTracker::new(model, state);
        if let Some(tolerance) = self.settings.strain_tolerance {
            tracker.schedule = Some(DamageSchedule::new(model, &reference.field, tolerance));
        }
        // ε̄ at t = 0 (the mean load for R > -1): the start of the first rise.
        dynamics.set_static_field(&model.lattice, &model.law, &tracker.factors);
        tracker.update(model, state, &dynamics, false, true);
        self.dynamics = Some(dynamics);
        self.tracker = Some(tracker);
        Ok(reference)
    }

    fn resume(
        &mut self,
        _model: &Model,
        _state: &DamageState,
        reference: Peak,
        saved: ExplicitSaved,
        cycle: u64,
    ) -> Result<Peak, RunError> {
        if let (Some((earlier, _)), Some(l)) = (self.loads.as_mut(), saved.load) {
            *earlier = Some(l);
        }
        let scale = saved.load.map(|l| l.scale);
        let (dynamics, tracker) = self.parts();
        dynamics.restore(saved.motion);
        *tracker = saved.tracker;
        Ok(if let Some(held) = saved.held {
            held
        } else if cycle > 0 {
            let mut peak = tracker.peak(dynamics, saved.response, saved.rates);
            if let Some(s) = scale {
                // As `advance` left it: measured at the reference load.
                peak.rescale(1.0 / s);
                peak.response = saved.response;
            }
            peak
        } else {
            reference
        })
    }

    fn advance(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        peak: &mut Peak,
        request: &mut StepRequest,
    ) -> Result<Advance, RunError> {
        let (load, settings, loads) = (self.load, self.settings, self.loads);
        let (control, head) = (self.solver.dofs().control, self.solver.dofs().head.clone());
        let (dynamics, tracker) = self.parts();
        // Step to the next peak; the field of a step is that of its start.
        let cycle = request.cycle + 1;
        if let Some((earlier, now)) = loads {
            dynamics.set_turning(turning(cycle, earlier, now));
        }
        let peak_step = (load.peak_time(cycle) / settings.dt).round() as u64 + 1;
        let first_step = dynamics.steps;
        if let Some(s) = tracker.schedule.as_mut() {
            s.begin_cycle(first_step);
        }
        let y_start = state.y.clone();
        // The Y each contact lost to resets inside the cycle (its climb is
        // its Y plus that), and the contacts reset.
        let mut lost = vec![0.0; state.y.len()];
        let mut reset = Vec::new();
        while dynamics.steps < peak_step {
            if dynamics.steps.is_multiple_of(PROGRESS_STEPS) {
                let done = (dynamics.steps - first_step) as f64 / (peak_step - first_step) as f64;
                request.events.progress(done);
            }
            // A cycle is ~1e5 steps: answer Ctrl-C within the cycle.
            if dynamics.steps.is_multiple_of(INTERRUPT_CHECK_STEPS)
                && request.interrupt.load(std::sync::atomic::Ordering::Relaxed)
            {
                return Ok(Advance::Interrupted);
            }
            let turned = tracker
                .schedule
                .as_mut()
                .is_some_and(|s| s.turns.tick(dynamics.load_factor()));
            // The schedule watches the contacts in the step's own pass.
            let due = {
                let (lattice, law, factors) = (&model.lattice, &model.law, &tracker.factors);
                match tracker.schedule.as_ref().map(|s| s.watching(model)) {
                    None => {
                        dynamics.step(lattice, law, factors);
                        dynamics.steps.is_multiple_of(settings.damage_interval)
                    }
                    Some(None) => {
                        dynamics.step(lattice, law, factors);
                        true
                    }
                    Some(Some(watch)) => {
                        dynamics.step_watching_schedule(lattice, law, factors, &watch) || turned
                    }
                }
            };
            let at_peak = dynamics.steps == peak_step;
            if at_peak || due {
                tracker.update(model, state, dynamics, true, at_peak);
                if settings.rules_within && !at_peak && state.has_failed_intact() {
                    // The energy paths close on this state; the rules run
                    // at this time of the cycle.
                    tracker.update(model, state, dynamics, false, true);
                    let response = response_of(control, &head, model, dynamics);
                    request
                        .events
                        .solved(state, &tracker.peak(dynamics, response, Vec::new()));
                    let at = request.cycle as f64
                        + (dynamics.steps - first_step) as f64 / (peak_step - first_step) as f64;
                    let failed: Vec<(usize, f64)> = (0..state.y.len())
                        .filter(|&c| !state.broken[c] && state.damage[c] >= 1.0)
                        .map(|c| (c, state.y[c]))
                        .collect();
                    let climbed: Vec<f64> = state.y.iter().zip(&lost).map(|(y, l)| y + l).collect();
                    if let Some(events) = request.events.resolve(state, at, &climbed)? {
                        for &(c, y) in failed.iter().filter(|&&(c, _)| !state.broken[c]) {
                            lost[c] += y;
                            reset.push(c);
                        }
                        if events.separated {
                            return Ok(Advance::Separated);
                        }
                        tracker.refresh_factors(model, state);
                    }
                }
            }
        }
        request.events.restart_paths(&reset);
        let response = response_of(control, &head, model, dynamics);
        if !response.is_finite() {
            return Err(RunError::Diverged {
                cycle,
                dt: settings.dt,
            });
        }
        let rates = (0..y_start.len())
            .map(|c| {
                if state.broken[c] || state.damage[c] >= 1.0 {
                    0.0
                } else {
                    state.y[c] - y_start[c]
                }
            })
            .collect();
        let mut next = tracker.peak(dynamics, response, rates);
        match self.loads.as_mut() {
            None => *peak = next,
            Some((earlier, now)) => {
                // Rows are measured at the reference load; a rest keeps the
                // last loaded peak (with the rest's own rates).
                *earlier = Some(*now);
                if now.scale > 0.0 {
                    next.rescale(1.0 / now.scale);
                    *peak = next;
                } else {
                    peak.rates = next.rates;
                }
            }
        }
        Ok(Advance::Cycles(1))
    }

    fn after_events(
        &mut self,
        model: &Model,
        state: &DamageState,
        _events: &Events,
    ) -> Result<Resolved, RunError> {
        let (_, tracker) = self.parts();
        tracker.refresh_factors(model, state);
        Ok(Resolved::Kept)
    }

    fn set_load(
        &mut self,
        _model: &Model,
        _state: &DamageState,
        _peak: &mut Peak,
        load: Load,
    ) -> Result<(), RunError> {
        // Whole cycles only: the case refuses the half cycles of a counted
        // history file in this mode.
        if load.weight != 1.0 {
            return Err(RunError::WholeCyclesOnly);
        }
        let Some((_, next)) = self.loads.as_mut() else {
            return Err(RunError::WholeCyclesOnly);
        };
        *next = load;
        Ok(())
    }

    fn save(&self, peak: &Peak) -> ExplicitSaved {
        let (Some(dynamics), Some(tracker)) = (self.dynamics.as_ref(), self.tracker.as_ref())
        else {
            unreachable!("the run loop starts a stepper before it saves it")
        };
        ExplicitSaved {
            motion: dynamics.save(),
            tracker: tracker.clone(),
            response: peak.response,
            rates: peak.rates.clone(),
            load: self.loads.and_then(|(earlier, _)| earlier),
            held: self
                .loads
                .and_then(|(earlier, _)| earlier)
                .filter(|l| l.scale == 0.0)
                .map(|_| peak.clone()),
        }
    }
}
