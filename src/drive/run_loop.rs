//! The cycle driver: cycle-by-cycle integration of the damage and the
//! adaptive jump-in-cycle scheme (SPEC §3-4), with stop criteria and
//! observers.
//!
//! A history row with `cycle = N` is the state after N completed cycles
//! (N = 0: undamaged). Cycle by cycle, the damage is held at its
//! start-of-cycle value during the cycle: one solve per cycle. With jumps,
//! each step of ΔN cycles advances Y with the second-order Adams-Bashforth
//! formula (the rates of this state and of the previous one), solves there,
//! and is redone shorter when the controlling contact's rate moved by more
//! than the rate tolerance: one solve per accepted step. A jump of one cycle
//! is a plain cycle-by-cycle step, so both modes agree wherever the
//! controller cannot jump (at the start, around contact failures).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::drive::jump::{self, JumpParams};
use crate::fracture::fragments::connectivity;
use crate::fracture::growth::{Growth, Rupture};
use crate::model::state::DamageState;
use crate::model::{Model, Peak};
use crate::solver::quasi_static::{Preconditioner, QuasiStatic, SolveError};

/// Stiffness ratio below which the plate counts as cut through: only
/// fully damaged contacts with their residual stiffness still join the parts.
pub const SEPARATION_RATIO: f64 = 1e-3;

/// How to integrate and when to stop.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// Jump in cycles (false: cycle by cycle).
    pub jump: bool,
    /// Jump controller settings.
    pub jump_params: JumpParams,
    /// Cycles to run at most.
    pub max_cycles: u64,
    /// Stop once the stiffness ratio is at or below this.
    pub stiffness_stop: Option<f64>,
    /// Stop once the crack length reaches this, m.
    pub crack_stop: Option<f64>,
    /// Cycles the driver must land on (damage snapshots), increasing.
    pub landmarks: Vec<u64>,
}

/// Why a run ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `stop.max_cycles` reached.
    MaxCycles,
    /// The stiffness ratio reached `stop.stiffness_ratio`.
    StiffnessRatio,
    /// A tip's K_max reached the toughness `paris.toughness`.
    UnstableFracture,
    /// The stiffness matrix stayed singular even with the ground springs
    /// added at the first mechanism.
    Mechanism,
    /// The crack length reached `stop.crack_length`.
    CrackLength,
    /// The stiffness ratio fell below [`SEPARATION_RATIO`]: damage has cut
    /// the section and the plate no longer carries the load.
    Separated,
    /// The user interrupted the run (Ctrl-C); everything up to the last row is written.
    Interrupted,
}

/// One row of the history (SPEC §8).
#[derive(Copy, Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct HistoryRow {
    /// Completed cycles N.
    pub cycle: u64,
    /// Stiffness ratio (SPEC §7).
    pub stiffness_ratio: f64,
    /// Mean damage of intact contacts.
    pub damage_mean: f64,
    /// Largest damage of intact contacts.
    pub damage_max: f64,
    /// Crack length, m (0 without a crack).
    pub crack_length: f64,
    /// Broken contacts.
    pub broken: usize,
    /// Intact contacts at D = 1 (fully damaged, residual stiffness).
    pub failed: usize,
    /// Contacts reset from D = 1 to 0 so far (crack growth only).
    pub resets: u64,
    /// Solves so far, the undamaged reference included.
    pub solves: u64,
    /// Cycles of the step that led here (0 for the reference).
    pub jump: u64,
    /// Reaction force, N (imposed strain) or platen displacement, m (imposed stress).
    pub response: f64,
}

impl HistoryRow {
    /// The row of a solved state: `undamaged` is the reference response,
    /// `jump` the cycles of the step that led here.
    #[allow(clippy::too_many_arguments)]
    pub fn of(
        model: &Model,
        state: &DamageState,
        peak: &Peak,
        dofs: &crate::model::boundary::DofMap,
        undamaged: f64,
        cycle: u64,
        resets: u64,
        solves: u64,
        jump: u64,
    ) -> Self {
        let (damage_mean, damage_max) = state.damage_stats();
        Self {
            cycle,
            stiffness_ratio: dofs.stiffness_ratio(peak.response, undamaged),
            damage_mean,
            damage_max,
            crack_length: model.crack_length(state),
            broken: state.broken_count(),
            failed: state.failed_count(),
            resets,
            solves,
            jump,
            response: peak.response,
        }
    }
}

/// The limits a run stops at (both drivers).
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Cycles to run at most.
    pub max_cycles: u64,
    /// Stop once the stiffness ratio is at or below this.
    pub stiffness_stop: Option<f64>,
    /// Stop once the crack length reaches this, m.
    pub crack_stop: Option<f64>,
}

impl Limits {
    /// Why the run stops at `row`, if it does.
    pub fn reached(
        &self,
        row: &HistoryRow,
        unstable: bool,
        interrupt: &AtomicBool,
    ) -> Option<StopReason> {
        if unstable {
            Some(StopReason::UnstableFracture)
        } else if self
            .stiffness_stop
            .is_some_and(|s| row.stiffness_ratio <= s)
        {
            Some(StopReason::StiffnessRatio)
        } else if self.crack_stop.is_some_and(|a| row.crack_length >= a) {
            Some(StopReason::CrackLength)
        } else if row.stiffness_ratio < SEPARATION_RATIO {
            Some(StopReason::Separated)
        } else if row.cycle >= self.max_cycles {
            Some(StopReason::MaxCycles)
        } else if interrupt.load(Ordering::Relaxed) {
            Some(StopReason::Interrupted)
        } else {
            None
        }
    }
}

/// Receives every solved state of a run.
pub trait Observer: Send {
    /// Called once per history row, in order.
    fn record(
        &mut self,
        row: &HistoryRow,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
    ) -> std::io::Result<()>;

    /// Called once per contact rupture, before the row of its cycle.
    fn rupture(&mut self, _rupture: &Rupture) -> std::io::Result<()> {
        Ok(())
    }

    /// Called now and then while a long cycle is integrated (explicit mode):
    /// `fraction` of cycle `cycle` is done.
    fn within_cycle(&mut self, _cycle: u64, _fraction: f64) {}

    /// The observer's state for a checkpoint, taken before a row is
    /// recorded (so that a resumed run records that row again).
    fn save(&mut self) -> std::io::Result<serde_json::Value> {
        Ok(serde_json::Value::Null)
    }

    /// Back to a state of [`Self::save`].
    fn restore(&mut self, _saved: &serde_json::Value) -> std::io::Result<()> {
        Ok(())
    }
}

/// The driver's state at the top of a cycle, before its history row is
/// recorded: what `demfat run --resume` needs to continue bit for bit. The
/// current peak is not stored: the resumed run solves the state again,
/// with the same anchors and ground springs, and gets the same bits.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct DriverCheckpoint {
    /// Completed cycles.
    pub cycle: u64,
    /// Cycles of the step that led here.
    pub step: u64,
    /// Damage state.
    pub state: DamageState,
    /// Rates and length of the previous step (two-step scheme).
    pub previous: Option<(Vec<f64>, u64)>,
    /// Crack growth.
    pub growth: Option<crate::fracture::growth::GrowthCheckpoint>,
    /// Whether a tip reached the toughness.
    pub unstable: bool,
    /// Resets so far.
    pub resets: u64,
    /// Fragment particles so far, and the anchored mask.
    pub fragment_particles: usize,
    /// Particles anchored to ground as fragments.
    pub anchored: Option<Vec<bool>>,
    /// Ground springs (N/m), 0 if none.
    pub ground: f64,
    /// First cycle with ground springs.
    pub grounded_at: Option<u64>,
    /// Solves so far.
    pub solves: u64,
    /// Numeric factorisations and conjugate-gradient iterations so far.
    #[serde(default)]
    pub factorisations: u64,
    #[serde(default)]
    pub iterations: u64,
    /// With factorisation reuse: the factorisation before the current
    /// state's solve, so that the resumed run repeats that solve.
    #[serde(default)]
    pub preconditioner: Option<Preconditioner>,
    /// History rows before this one.
    pub history: Vec<HistoryRow>,
    /// Ruptures so far.
    pub ruptures: Vec<Rupture>,
    /// Observers' states, in the order they were given.
    pub observers: Vec<serde_json::Value>,
}

/// Where and how often a driver writes checkpoints (`T`: the quasi-static
/// [`DriverCheckpoint`] or the explicit one).
pub struct Checkpoints<'a, T = DriverCheckpoint> {
    /// At most every this many cycles (and at an interrupt).
    pub every: u64,
    /// Writes one (atomically).
    pub sink: &'a mut (dyn FnMut(&T) -> std::io::Result<()> + Send),
}

/// What a run produced.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Every solved state.
    pub history: Vec<HistoryRow>,
    /// Why it ended.
    pub stop: StopReason,
    /// Solves done.
    pub solves: u64,
    /// Wall time of the run.
    pub wall: Duration,
    /// Final damage state.
    pub state: DamageState,
    /// Contact ruptures, in order.
    pub ruptures: Vec<Rupture>,
    /// Particles that left the lattice as fragments.
    pub fragment_particles: usize,
    /// The first cycle whose solve met a mechanism and added the ground
    /// springs of [`crate::model::GROUND_SPRING`] (None: never).
    pub grounded_at: Option<u64>,
}

impl RunResult {
    /// Completed cycles.
    pub fn cycles(&self) -> u64 {
        self.history.last().map_or(0, |r| r.cycle)
    }

    /// The cycle at which the stiffness ratio first reaches `ratio`,
    /// interpolated linearly between the two solved states around it.
    pub fn cycles_to_stiffness(&self, ratio: f64) -> Option<f64> {
        cycles_to_stiffness(&self.history, ratio)
    }
}

/// The cycle at which the stiffness ratio of `history` first reaches `ratio`,
/// interpolated linearly between the two rows around it.
pub fn cycles_to_stiffness(history: &[HistoryRow], ratio: f64) -> Option<f64> {
    let k = history.iter().position(|r| r.stiffness_ratio <= ratio)?;
    if k == 0 {
        return Some(0.0);
    }
    let (a, b) = (&history[k - 1], &history[k]);
    let f = (a.stiffness_ratio - ratio) / (a.stiffness_ratio - b.stiffness_ratio);
    Some(a.cycle as f64 + f * (b.cycle - a.cycle) as f64)
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An observer could not write.
    #[error("writing output failed: {0}")]
    Io(#[from] std::io::Error),
}

/// Runs the cycles of `model` from the undamaged state.
pub fn run(
    model: &Model,
    solver: &mut QuasiStatic,
    settings: &RunSettings,
    observers: &mut [&mut dyn Observer],
    interrupt: &AtomicBool,
) -> Result<RunResult, RunError> {
    run_from(model, solver, settings, observers, interrupt, None, None)
}

/// [`run`], writing checkpoints, and starting from `resume` when given
/// (the observers are restored to its states).
#[allow(clippy::too_many_arguments)]
pub fn run_from(
    model: &Model,
    solver: &mut QuasiStatic,
    settings: &RunSettings,
    observers: &mut [&mut dyn Observer],
    interrupt: &AtomicBool,
    mut checkpoints: Option<Checkpoints>,
    resume: Option<DriverCheckpoint>,
) -> Result<RunResult, RunError> {
    let start = Instant::now();
    let l2r = &model.l2r;
    let mut state = model.initial_state();
    let mut peak = model.evaluate(solver, &state)?;
    let undamaged = peak.response;
    let mut history = Vec::new();
    let mut ruptures = Vec::new();
    let mut cycle = 0u64;
    let mut step = 0u64;
    let mut previous: Option<PreviousStep> = None;
    let mut growth = model.paris.map(|p| Growth::new(p, state.y.len()));
    if let Some(g) = growth.as_mut() {
        g.accumulate(&state, &peak.field, &peak.pairs);
    }
    let mut unstable = false;
    let mut resets = 0u64;
    let mut fragment_particles = 0;
    let mut grounded_at = None;
    let mut anchored: Option<Vec<bool>> = None;
    let mut last_checkpoint = 0u64;
    if let Some(cp) = resume {
        if let Some(mask) = &cp.anchored {
            solver.anchor(mask, model.law.springs.kn);
        }
        if cp.ground > 0.0 {
            solver.ground_springs(cp.ground);
        }
        state = cp.state;
        solver.resume_preconditioner(&model.lattice, &model.law, cp.preconditioner.as_ref())?;
        peak = model.evaluate(solver, &state)?;
        solver.solves = cp.solves;
        solver.factorisations = cp.factorisations;
        solver.iterations = cp.iterations;
        growth = match (model.paris, cp.growth) {
            (Some(p), Some(g)) => Some(Growth::restore(p, g, &peak.field, &peak.pairs)),
            _ => None,
        };
        cycle = cp.cycle;
        step = cp.step;
        previous = cp
            .previous
            .map(|(rates, cycles)| PreviousStep { rates, cycles });
        unstable = cp.unstable;
        resets = cp.resets;
        fragment_particles = cp.fragment_particles;
        anchored = cp.anchored;
        grounded_at = cp.grounded_at;
        history = cp.history;
        ruptures = cp.ruptures;
        last_checkpoint = cycle;
        for (o, saved) in observers.iter_mut().zip(&cp.observers) {
            o.restore(saved)?;
        }
    }
    let stop = loop {
        let saved: Vec<serde_json::Value> = if checkpoints.is_some() {
            save_observers(observers)?
        } else {
            Vec::new()
        };
        let history_before = history.len();
        let row = HistoryRow::of(
            model,
            &state,
            &peak,
            solver.dofs(),
            undamaged,
            cycle,
            resets,
            solver.solves,
            step,
        );
        for o in observers.iter_mut() {
            o.record(&row, model, &state, &peak)?;
        }
        history.push(row);
        let stop = Limits {
            max_cycles: settings.max_cycles,
            stiffness_stop: settings.stiffness_stop,
            crack_stop: settings.crack_stop,
        }
        .reached(&row, unstable, interrupt);
        if let Some(cp) = checkpoints.as_mut() {
            let due = cycle >= last_checkpoint + cp.every && stop.is_none();
            if due || stop == Some(StopReason::Interrupted) {
                (cp.sink)(&DriverCheckpoint {
                    cycle,
                    step,
                    state: state.clone(),
                    previous: previous.as_ref().map(|p| (p.rates.clone(), p.cycles)),
                    growth: growth.as_ref().map(Growth::checkpoint),
                    unstable,
                    resets,
                    fragment_particles,
                    anchored: anchored.clone(),
                    ground: solver.ground_stiffness(),
                    grounded_at,
                    solves: solver.solves,
                    factorisations: solver.factorisations,
                    iterations: solver.iterations,
                    preconditioner: solver.preconditioner_before_last_solve().cloned(),
                    history: history[..history_before].to_vec(),
                    ruptures: ruptures.clone(),
                    observers: saved,
                })?;
                last_checkpoint = cycle;
            }
        }
        if let Some(stop) = stop {
            break stop;
        }
        let next_landmark = settings
            .landmarks
            .iter()
            .copied()
            .find(|&n| n > cycle)
            .unwrap_or(u64::MAX);
        let remaining = settings.max_cycles.min(next_landmark) - cycle;
        let choice = settings
            .jump
            .then(|| jump::choose(l2r, &state, &peak.rates, &settings.jump_params, remaining))
            .filter(|j| j.cycles > 1);
        let stepped = match choice {
            Some(choice) => two_step(
                model,
                solver,
                &state,
                &peak,
                previous.as_ref(),
                choice,
                &settings.jump_params,
            ),
            None => {
                // One cycle with the damage held at its start-of-cycle value.
                let mut next = state.clone();
                for c in 0..next.y.len() {
                    next.set_y(l2r, c, state.y[c] + peak.rates[c]);
                }
                model.evaluate(solver, &next).map(|p| (next, p, 1))
            }
        };
        let (next, next_peak, cycles) = match stepped {
            Ok(s) => s,
            Err(SolveError::Singular { .. }) => break StopReason::Mechanism,
            Err(e) => return Err(e.into()),
        };
        // dD/dN of the step, for the crack-tip rule.
        let rate_d = Growth::damage_rates(l2r, &state.damage, &next.y, cycles);
        previous = Some(PreviousStep {
            rates: std::mem::take(&mut peak.rates),
            cycles,
        });
        state = next;
        peak = next_peak;
        step = cycles;
        cycle += step;
        if grounded_at.is_none() && solver.ground_stiffness() > 0.0 {
            grounded_at = Some(cycle);
        }
        let Some(g) = growth.as_mut() else { continue };
        g.accumulate(&state, &peak.field, &peak.pairs);
        if !state.has_failed_intact() {
            continue;
        }
        let control = solver.dofs().control;
        let events = resolve_events(model, g, &mut state, cycle, &rate_d, control, observers)?;
        unstable = events.unstable;
        resets += events.resets;
        ruptures.extend(events.ruptures);
        if events.separated {
            break StopReason::Separated;
        }
        if let Some(fragment) = &events.fragment {
            fragment_particles = fragment.iter().filter(|f| **f).count();
            solver.anchor(fragment, model.law.springs.kn);
            anchored = Some(fragment.clone());
        }
        if events.changed {
            // A rupture or reset is an event: a fresh solve, and the two-step
            // scheme restarts.
            peak = match model.evaluate(solver, &state) {
                Ok(p) => p,
                Err(SolveError::Singular { .. }) => break StopReason::Mechanism,
                Err(e) => return Err(e.into()),
            };
            g.accumulate(&state, &peak.field, &peak.pairs);
            previous = None;
            if grounded_at.is_none() && solver.ground_stiffness() > 0.0 {
                grounded_at = Some(cycle);
            }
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
        grounded_at,
    })
}

/// Every observer's [`Observer::save`], in order, for a checkpoint (both
/// drivers).
pub(crate) fn save_observers(
    observers: &mut [&mut dyn Observer],
) -> std::io::Result<Vec<serde_json::Value>> {
    observers.iter_mut().map(|o| o.save()).collect()
}

/// What resolving the contacts at D = 1 of one state led to.
pub(crate) struct Events {
    /// The damage state changed (ruptures or resets).
    pub changed: bool,
    /// A tip reached the toughness.
    pub unstable: bool,
    /// Contacts reset.
    pub resets: u64,
    /// The ruptures, already passed to the observers.
    pub ruptures: Vec<Rupture>,
    /// The ruptures cut the section.
    pub separated: bool,
    /// After ruptures: the particles that left as fragments (their
    /// contacts are now broken).
    pub fragment: Option<Vec<bool>>,
}

/// Resolves the contacts at D = 1 of `state` at `cycle` with the crack rules
/// (SPEC §5), reports the ruptures to the observers and, after ruptures,
/// removes the fragments. Shared by the quasi-static and explicit drivers.
pub(crate) fn resolve_events(
    model: &Model,
    growth: &mut Growth,
    state: &mut DamageState,
    cycle: u64,
    rate_d: &[f64],
    control: crate::model::boundary::Control,
    observers: &mut [&mut dyn Observer],
) -> std::io::Result<Events> {
    let resolution = growth.resolve(model, state, cycle, rate_d);
    for r in &resolution.ruptures {
        for o in observers.iter_mut() {
            o.rupture(r)?;
        }
    }
    let mut out = Events {
        changed: resolution.changed(),
        unstable: resolution.unstable,
        resets: resolution.resets as u64,
        separated: false,
        fragment: None,
        ruptures: Vec::new(),
    };
    if !resolution.ruptures.is_empty() {
        let conn = connectivity(&model.lattice, state, control);
        if !conn.loaded {
            out.separated = true;
        } else {
            for (p, _) in conn.fragment.iter().enumerate().filter(|(_, f)| **f) {
                for c in model
                    .lattice
                    .contacts_of(crate::lattice::ids::ParticleId::from_usize(p))
                {
                    state.broken[c.idx()] = true;
                }
            }
            out.fragment = Some(conn.fragment);
        }
    }
    out.ruptures = resolution.ruptures;
    Ok(out)
}

/// Rates at the start of the last accepted step and its length, for the
/// two-step scheme.
struct PreviousStep {
    rates: Vec<f64>,
    cycles: u64,
}

/// One jump of `choice.cycles` (or fewer) cycles with the variable-step
/// Adams-Bashforth scheme of second order: with `r = ΔN / ΔN_prev`,
/// `Y += ΔN ((1 + r/2) y_n - (r/2) y_(n-1))` (forward Euler on the first
/// jump), each contact's increment kept ≥ 0. The solve at the end state gives
/// the next rates; when the controlling contact's rate moved by more than the
/// rate tolerance, the jump is redone with half the cycles. Returns the new
/// state, its solved peak and the cycles jumped.
fn two_step(
    model: &Model,
    solver: &mut QuasiStatic,
    state: &DamageState,
    peak: &Peak,
    previous: Option<&PreviousStep>,
    choice: jump::Jump,
    params: &JumpParams,
) -> Result<(DamageState, Peak, u64), SolveError> {
    let l2r = &model.l2r;
    let y0 = &peak.rates;
    let mut cycles = choice.cycles;
    loop {
        let h = cycles as f64;
        let mut next = state.clone();
        for c in 0..y0.len() {
            let slope = match previous {
                Some(p) => {
                    let r = h / p.cycles as f64;
                    (1.0 + 0.5 * r) * y0[c] - 0.5 * r * p.rates[c]
                }
                None => y0[c],
            };
            next.set_y(l2r, c, state.y[c] + (h * slope).max(0.0));
        }
        let end = model.evaluate(solver, &next)?;
        if cycles > 1 {
            if let Some(c) = choice.controlling {
                let (a, b) = (y0[c.idx()], end.rates[c.idx()]);
                if (b - a).abs() > params.rate_tolerance * a {
                    cycles = (cycles / 2).max(1);
                    continue;
                }
            }
        }
        return Ok((next, end, cycles));
    }
}
