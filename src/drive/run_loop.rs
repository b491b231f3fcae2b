//! The run loop: one loop for every mode. A [`Stepper`] advances the state
//! to the next recorded cycle and solves its peak; the loop records the
//! history row, feeds the observers, checks the stops, writes checkpoints,
//! runs the crack rules (SPEC §5) on each new state, and resumes from a
//! checkpoint bit for bit.
//!
//! A history row with `cycle = N` is the state after N completed cycles
//! (N = 0: undamaged).

use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

pub use crate::drive::error::RunError;
use crate::drive::history::{HistoryRow, Limits, RowCounters, StopReason};
use crate::drive::observer::{save_all, Observer, ObserverState};
use crate::drive::stepper::{Advance, CycleEvents, Events, Resolved, StepRequest, Stepper};
use crate::fracture::fragments::connectivity;
use crate::fracture::growth::{Growth, GrowthCheckpoint, Rupture};
use crate::fracture::release::ElasticRelease;
use crate::lattice::ids::ParticleId;
use crate::model::boundary::DofMap;
use crate::model::schedule::Schedule;
use crate::model::state::DamageState;
use crate::model::Model;

/// What the loop needs besides the stepper: when to stop and which cycles
/// it must land on.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// When to stop.
    pub limits: Limits,
    /// Cycles a step must land on (damage snapshots, maps), increasing.
    pub landmarks: Vec<u64>,
    /// A load history in blocks: steps land on its boundaries, and each
    /// block's load sets the damage rates (None: constant amplitude).
    pub schedule: Option<Schedule>,
    /// With `paris.delta_k = "elastic"`: the case's boundary conditions,
    /// for the lattice whose elastic release gives ΔK.
    pub elastic_release: Option<DofMap>,
}

/// Format version of [`Checkpoint`]; a checkpoint of another version is
/// refused on resume.
pub const CHECKPOINT_VERSION: u32 = 2;

/// The state of a run at the top of a cycle, before its history row is
/// recorded: what a resumed run needs to continue bit for bit. The current
/// peak is not stored: the stepper solves (or rebuilds) it again and gets
/// the same bits.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint<S> {
    /// [`CHECKPOINT_VERSION`] when written.
    pub version: u32,
    /// Completed cycles.
    pub cycle: u64,
    /// Cycles of the step that led here.
    pub step: u64,
    /// Damage state.
    pub state: DamageState,
    /// Crack growth.
    pub growth: Option<GrowthCheckpoint>,
    /// Whether a tip reached the toughness.
    pub unstable: bool,
    /// Resets so far.
    pub resets: u64,
    /// Particles that left as fragments.
    pub fragment_particles: usize,
    /// First cycle with ground springs.
    pub grounded_at: Option<u64>,
    /// History rows before this one.
    pub history: Vec<HistoryRow>,
    /// Ruptures so far.
    pub ruptures: Vec<Rupture>,
    /// Observers' states, in the order they were given.
    pub observers: Vec<ObserverState>,
    /// The stepper's part.
    pub stepper: S,
    /// Solves of the elastic lattice so far (`paris.delta_k = "elastic"`).
    #[serde(default)]
    pub release_solves: u64,
}

/// Where and how often the loop writes checkpoints.
pub struct Checkpoints<'a, S> {
    /// At most every this many cycles (and at an interrupt).
    pub every: u64,
    /// And at most every this much wall time (zero: no limit; an interrupt
    /// always writes one).
    pub interval: std::time::Duration,
    /// Writes one (atomically).
    #[allow(clippy::type_complexity)]
    pub sink: &'a mut (dyn FnMut(&Checkpoint<S>) -> std::io::Result<()> + Send),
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
    /// springs of [`crate::drive::quasi_static::GROUND_SPRING`] (None: never).
    pub grounded_at: Option<u64>,
    /// Solves of the elastic lattice that gives ΔK (`paris.delta_k =
    /// "elastic"`; each a factorisation).
    pub release_solves: u64,
    /// The time of those solves.
    pub release_time: Duration,
}

impl RunResult {
    /// Completed cycles.
    pub fn cycles(&self) -> u64 {
        self.history.last().map_or(0, |r| r.cycle)
    }

    /// The cycle at which the stiffness ratio (relative to that after
    /// cycle `reference`, 0: the undamaged one) first reaches `ratio`,
    /// interpolated linearly between the two solved states around it.
    pub fn cycles_to_stiffness(&self, ratio: f64, reference: u64) -> Option<f64> {
        crate::drive::history::cycles_to_stiffness(&self.history, ratio, reference)
    }
}

/// Runs the cycles of `model` with `stepper` from the undamaged state, or
/// from `resume` (the observers are restored to its states), writing
/// checkpoints when asked.
pub fn run<S: Stepper>(
    model: &Model,
    stepper: &mut S,
    settings: &RunSettings,
    observers: &mut [&mut dyn Observer],
    interrupt: &AtomicBool,
    mut checkpoints: Option<Checkpoints<S::Saved>>,
    resume: Option<Checkpoint<S::Saved>>,
) -> Result<RunResult, RunError> {
    let start = Instant::now();
    let mut state = model.initial_state();
    let mut peak = stepper.start(model, &mut state)?;
    let undamaged = peak.response;
    let mut growth = model.paris.map(|p| Growth::new(p, state.y.len()));
    let mut release = match (&growth, &settings.elastic_release) {
        (Some(_), Some(dofs)) => Some(ElasticRelease::new(model, dofs.clone())?),
        _ => None,
    };
    if let Some(g) = growth.as_mut() {
        g.accumulate(&state, &peak.field, &peak.pairs);
    }
    let mut history = Vec::new();
    let mut ruptures = Vec::new();
    let (mut cycle, mut step, mut resets) = (0u64, 0u64, 0u64);
    let (mut unstable, mut fragment_particles, mut grounded_at) = (false, 0usize, None);
    let mut last_checkpoint = 0u64;
    let mut written = Instant::now();
    if let Some(cp) = resume {
        if cp.version != CHECKPOINT_VERSION {
            return Err(RunError::CheckpointVersion {
                found: cp.version,
                expected: CHECKPOINT_VERSION,
            });
        }
        state = cp.state;
        peak = stepper.resume(model, &state, peak, cp.stepper, cp.cycle)?;
        growth = match (model.paris, cp.growth) {
            (Some(p), Some(g)) => Some(Growth::restore(p, g, &peak.field, &peak.pairs)),
            _ => None,
        };
        (cycle, step, resets) = (cp.cycle, cp.step, cp.resets);
        if let Some(r) = release.as_mut() {
            r.count_from(cp.release_solves);
        }
        (unstable, fragment_particles, grounded_at) =
            (cp.unstable, cp.fragment_particles, cp.grounded_at);
        history = cp.history;
        ruptures = cp.ruptures;
        last_checkpoint = cycle;
        for (o, saved) in observers.iter_mut().zip(&cp.observers) {
            o.restore(saved)?;
        }
    }
    // With an interruptible stepper: the checkpoint of the last row, for an
    // interrupt inside the next step.
    let mut at_row: Option<Checkpoint<S::Saved>> = None;
    let stop = loop {
        let saved = if checkpoints.is_some() {
            save_all(observers)?
        } else {
            Vec::new()
        };
        let snapshot = |history: Vec<HistoryRow>, observers: Vec<ObserverState>| Checkpoint {
            version: CHECKPOINT_VERSION,
            cycle,
            step,
            state: state.clone(),
            growth: growth.as_ref().map(Growth::checkpoint),
            unstable,
            resets,
            fragment_particles,
            grounded_at,
            history,
            ruptures: ruptures.clone(),
            observers,
            stepper: stepper.save(&peak),
            release_solves: release.as_ref().map_or(0, ElasticRelease::solves),
        };
        if checkpoints.is_some() && S::INTERRUPTIBLE {
            at_row = Some(snapshot(history.clone(), saved.clone()));
        }
        let counters = RowCounters {
            cycle,
            resets,
            solves: stepper.solves(),
            jump: step,
            substeps: stepper.substeps(),
            block: settings
                .schedule
                .as_ref()
                .map(|s| s.block_of(cycle.max(1)) + 1),
        };
        let row = HistoryRow::of(model, &state, &peak, stepper.dofs(), undamaged, counters);
        for o in observers.iter_mut() {
            o.record(&row, model, &state, &peak)?;
        }
        let stop = settings.limits.reached(&row, &history, unstable, interrupt);
        if let Some(cp) = checkpoints.as_mut() {
            let due = cycle >= last_checkpoint + cp.every
                && written.elapsed() >= cp.interval
                && stop.is_none();
            if due || stop == Some(StopReason::Interrupted) {
                match &at_row {
                    Some(c) => (cp.sink)(c)?,
                    None => (cp.sink)(&snapshot(history.clone(), saved))?,
                }
                last_checkpoint = cycle;
                written = Instant::now();
            }
        }
        history.push(row);
        if let Some(stop) = stop {
            break stop;
        }
        let mut next_landmark = settings
            .landmarks
            .iter()
            .copied()
            .find(|&n| n > cycle)
            .unwrap_or(u64::MAX);
        if let Some(schedule) = &settings.schedule {
            // The next cycle's load, and a step that ends at its block's end.
            stepper.set_load(model, &state, &mut peak, schedule.load_of(cycle + 1))?;
            if let Some(end) = schedule.next_boundary(cycle) {
                next_landmark = next_landmark.min(end);
            }
        }
        let remaining = settings.limits.max_cycles.min(next_landmark) - cycle;
        let before = state.damage.clone();
        let (advance, inside) = {
            let mut within = Within {
                model,
                growth: growth.as_mut(),
                release: release.as_mut(),
                observers: &mut *observers,
                before: &before,
                cycle: cycle + 1,
                schedule: settings.schedule.as_ref(),
                collected: Vec::new(),
            };
            let mut request = StepRequest {
                cycle,
                remaining,
                interrupt,
                events: &mut within,
            };
            let advance = stepper.advance(model, &mut state, &mut peak, &mut request)?;
            (advance, within.collected)
        };
        for events in inside {
            unstable |= events.unstable;
            resets += events.resets;
            ruptures.extend(events.ruptures.iter().cloned());
            if let Some(fragment) = &events.fragment {
                fragment_particles = fragment.iter().filter(|f| **f).count();
            }
        }
        let cycles = match advance {
            Advance::Cycles(n) => n,
            Advance::Mechanism => break StopReason::Mechanism,
            Advance::Separated => break StopReason::Separated,
            Advance::Interrupted => {
                if let (Some(cp), Some(c)) = (checkpoints.as_mut(), at_row.as_ref()) {
                    (cp.sink)(c)?;
                }
                break StopReason::Interrupted;
            }
        };
        // dD/dN of the step, for the crack-tip rule.
        let rate_d = Growth::damage_rates(|c| model.l2r_of(c), &before, &state.y, cycles);
        step = cycles;
        cycle += cycles;
        if grounded_at.is_none() && stepper.grounded() {
            grounded_at = Some(cycle);
        }
        let Some(g) = growth.as_mut() else { continue };
        g.accumulate(&state, &peak.field, &peak.pairs);
        if !state.has_failed_intact() {
            continue;
        }
        let events = resolve_events(
            model,
            (g, release.as_mut()),
            &mut state,
            (cycle, cycle as f64),
            settings.schedule.as_ref(),
            &rate_d,
            observers,
        )?;
        unstable |= events.unstable;
        resets += events.resets;
        ruptures.extend(events.ruptures.iter().cloned());
        if events.separated {
            break StopReason::Separated;
        }
        if let Some(fragment) = &events.fragment {
            fragment_particles = fragment.iter().filter(|f| **f).count();
        }
        if !events.changed {
            continue;
        }
        match stepper.after_events(model, &state, &events)? {
            Resolved::Kept => {}
            Resolved::Solved(p) => {
                peak = *p;
                g.accumulate(&state, &peak.field, &peak.pairs);
                if grounded_at.is_none() && stepper.grounded() {
                    grounded_at = Some(cycle);
                }
            }
            Resolved::Mechanism => break StopReason::Mechanism,
        }
    };
    for o in observers.iter_mut() {
        o.finish(model)?;
    }
    Ok(RunResult {
        history,
        stop,
        solves: stepper.solves(),
        wall: start.elapsed(),
        state,
        ruptures,
        fragment_particles,
        grounded_at,
        release_solves: release.as_ref().map_or(0, ElasticRelease::solves),
        release_time: release
            .as_ref()
            .map_or(Duration::ZERO, ElasticRelease::time),
    })
}

/// The crack rules inside a step: the loop's crack growth and observers.
struct Within<'a, 'o> {
    model: &'a Model,
    growth: Option<&'a mut Growth>,
    release: Option<&'a mut ElasticRelease>,
    observers: &'a mut [&'o mut dyn Observer],
    /// D of every contact at the start of the step (for the tips' rates).
    before: &'a [f64],
    /// The cycle the step ends (labels its ruptures).
    cycle: u64,
    /// The load history, if any (its Paris clock and loads).
    schedule: Option<&'a Schedule>,
    /// The events resolved, for the loop's counters.
    collected: Vec<Events>,
}

impl CycleEvents for Within<'_, '_> {
    fn solved(&mut self, state: &DamageState, peak: &crate::model::Peak) {
        if let Some(g) = self.growth.as_mut() {
            g.accumulate(state, &peak.field, &peak.pairs);
        }
    }

    fn resolve(
        &mut self,
        state: &mut DamageState,
        at: f64,
        climbed: &[f64],
    ) -> Result<Option<Events>, RunError> {
        let Some(g) = self.growth.as_mut() else {
            return Ok(None);
        };
        if !state.has_failed_intact() {
            return Ok(None);
        }
        let rate_d = Growth::damage_rates(|c| self.model.l2r_of(c), self.before, climbed, 1);
        // A contact reset inside the cycle stays at D = 0 for the rest of
        // its rise: its energy path is kept (it adds nothing at a fixed
        // stiffness) for a rupture later in the rise, and restarted at the
        // cycle's end.
        let kept: Vec<(usize, f64)> = (0..state.y.len())
            .filter(|&c| !state.broken[c] && state.damage[c] >= 1.0)
            .map(|c| (c, g.energy[c]))
            .collect();
        let events = resolve_events(
            self.model,
            (g, self.release.as_deref_mut()),
            state,
            (self.cycle, at),
            self.schedule,
            &rate_d,
            self.observers,
        )?;
        if let Some(g) = self.growth.as_mut() {
            for (c, e) in kept {
                if !state.broken[c] {
                    g.energy[c] = e;
                }
            }
        }
        self.collected.push(events.clone());
        Ok(Some(events))
    }

    fn restart_paths(&mut self, contacts: &[usize]) {
        if let Some(g) = self.growth.as_mut() {
            contacts.iter().for_each(|&c| g.restart_path(c));
        }
    }

    fn progress(&mut self, fraction: f64) {
        for o in self.observers.iter_mut() {
            o.within_cycle(self.cycle, fraction);
        }
    }
}

/// Resolves the contacts at D = 1 of `state` with the crack rules (SPEC §5)
/// at `(cycle, at)` (the ruptures' cycle, the time in cycles for N_c;
/// under a load `schedule`, N_c on its Paris clock and ΔK at the load of
/// `cycle`), reports the ruptures to the observers and, after ruptures,
/// removes the fragments. With `release`, the tips' ΔK comes from their
/// elastic release.
fn resolve_events(
    model: &Model,
    (growth, release): (&mut Growth, Option<&mut ElasticRelease>),
    state: &mut DamageState,
    (cycle, at): (u64, f64),
    schedule: Option<&Schedule>,
    rate_d: &[f64],
    observers: &mut [&mut dyn Observer],
) -> Result<Events, RunError> {
    let (at, load) = match (schedule, model.paris) {
        (Some(s), Some(p)) => (
            s.paris_clock(at, p.m, model.ratio),
            Some(s.load_of(cycle.max(1))),
        ),
        _ => (at, None),
    };
    let tips = match release {
        Some(release) => release.tips(model, state, rate_d)?,
        None => Growth::tips_by_rate(model, state, rate_d),
    };
    let resolution = growth.resolve(model, state, cycle, at, load, &tips);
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
        waits: resolution.waits.clone(),
    };
    if !resolution.ruptures.is_empty() {
        let conn = connectivity(&model.lattice, state, &model.specimen.boundary);
        if !conn.loaded {
            out.separated = true;
        } else {
            for (p, _) in conn.fragment.iter().enumerate().filter(|(_, f)| **f) {
                for c in model.lattice.contacts_of(ParticleId::from_usize(p)) {
                    state.broken[c.idx()] = true;
                }
            }
            out.fragment = Some(conn.fragment);
        }
    }
    out.ruptures = resolution.ruptures;
    Ok(out)
}
