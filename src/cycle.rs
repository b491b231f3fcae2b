//! The cycle driver: cycle-by-cycle integration of the damage and the
//! adaptive jump-in-cycle scheme (SPEC §3-4), with stop criteria and
//! observers.
//!
//! A history row with `cycle = N` is the state after N completed cycles
//! (N = 0: undamaged). Cycle by cycle, the damage is held at its
//! start-of-cycle value during the cycle: one solve per cycle. With jumps,
//! each step of ΔN cycles predicts `Y + ΔN y0`, solves there, and corrects
//! with the mean of the two rates (Heun); the step is halved when the
//! controlling contact's rate moved by more than the rate tolerance. A jump
//! of one cycle is a plain cycle-by-cycle step, so both modes agree wherever
//! the controller cannot jump (at the start, around contact failures).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::jump::{self, JumpParams};
use crate::model::{Model, Peak};
use crate::solver::quasi_static::{QuasiStatic, SolveError};
use crate::state::DamageState;

/// Stiffness ratio below which the plate counts as cut through: only
/// fully damaged contacts with their residual stiffness still join the parts.
pub const SEPARATION_RATIO: f64 = 1e-3;

/// How to integrate and when to stop.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// Jump in cycles (false: cycle by cycle).
    pub jump: bool,
    /// Jump controller settings.
    pub jump_params: JumpParams,
    /// Cycles to run at most.
    pub max_cycles: u64,
    /// Stop once the stiffness ratio is at or below this.
    pub stiffness_stop: Option<f64>,
}

/// Why a run ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `stop.max_cycles` reached.
    MaxCycles,
    /// The stiffness ratio reached `stop.stiffness_ratio`.
    StiffnessRatio,
    /// The stiffness ratio fell below [`SEPARATION_RATIO`]: damage has cut
    /// the section and the plate no longer carries the load.
    Separated,
    /// The user interrupted the run (Ctrl-C); everything up to the last row is written.
    Interrupted,
}

/// One row of the history (SPEC §8).
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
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
    /// Solves so far, the undamaged reference included.
    pub solves: u64,
    /// Cycles of the step that led here (0 for the reference).
    pub jump: u64,
    /// Reaction force, N (imposed strain) or platen displacement, m (imposed stress).
    pub response: f64,
}

/// Receives every solved state of a run.
pub trait Observer {
    /// Called once per history row, in order.
    fn record(
        &mut self,
        row: &HistoryRow,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
    ) -> std::io::Result<()>;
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
    let start = Instant::now();
    let l2r = &model.l2r;
    let mut state = model.initial_state();
    let mut peak = model.evaluate(solver, &state)?;
    let undamaged = peak.response;
    let mut history = Vec::new();
    let mut cycle = 0u64;
    let mut step = 0u64;
    let stop = loop {
        let (damage_mean, damage_max) = state.damage_stats();
        let row = HistoryRow {
            cycle,
            stiffness_ratio: solver.dofs().stiffness_ratio(peak.response, undamaged),
            damage_mean,
            damage_max,
            crack_length: 0.0,
            broken: state.broken_count(),
            failed: state.failed_count(),
            solves: solver.solves,
            jump: step,
            response: peak.response,
        };
        for o in observers.iter_mut() {
            o.record(&row, model, &state, &peak)?;
        }
        history.push(row);
        if settings
            .stiffness_stop
            .is_some_and(|s| row.stiffness_ratio <= s)
        {
            break StopReason::StiffnessRatio;
        }
        if row.stiffness_ratio < SEPARATION_RATIO {
            break StopReason::Separated;
        }
        if cycle >= settings.max_cycles {
            break StopReason::MaxCycles;
        }
        if interrupt.load(Ordering::Relaxed) {
            break StopReason::Interrupted;
        }
        let remaining = settings.max_cycles - cycle;
        let choice = settings
            .jump
            .then(|| jump::choose(l2r, &state, &peak.rates, &settings.jump_params, remaining))
            .filter(|j| j.cycles > 1);
        if let Some(choice) = choice {
            let (next, cycles) =
                heun_step(model, solver, &state, &peak, choice, &settings.jump_params)?;
            state = next;
            step = cycles;
        } else {
            // One cycle with the damage held at its start-of-cycle value.
            let rates = &peak.rates;
            for c in 0..state.y.len() {
                state.set_y(l2r, c, state.y[c] + rates[c]);
            }
            step = 1;
        }
        cycle += step;
        peak = model.evaluate(solver, &state)?;
    };
    Ok(RunResult {
        history,
        stop,
        solves: solver.solves,
        wall: start.elapsed(),
        state,
    })
}

/// One jump of `choice.cycles` (or fewer) cycles with Heun's predictor-corrector.
/// Returns the corrected state and the cycles jumped.
fn heun_step(
    model: &Model,
    solver: &mut QuasiStatic,
    state: &DamageState,
    peak: &Peak,
    choice: jump::Jump,
    params: &JumpParams,
) -> Result<(DamageState, u64), SolveError> {
    let l2r = &model.l2r;
    let y0 = &peak.rates;
    let mut cycles = choice.cycles;
    loop {
        let mut predicted = state.clone();
        for c in 0..y0.len() {
            predicted.set_y(l2r, c, state.y[c] + cycles as f64 * y0[c]);
        }
        let end = model.evaluate(solver, &predicted)?;
        if cycles > 1 {
            if let Some(c) = choice.controlling {
                let (a, b) = (y0[c.idx()], end.rates[c.idx()]);
                if (b - a).abs() > params.rate_tolerance * a {
                    cycles = (cycles / 2).max(1);
                    continue;
                }
            }
        }
        let mut corrected = state.clone();
        for c in 0..y0.len() {
            corrected.set_y(
                l2r,
                c,
                state.y[c] + 0.5 * cycles as f64 * (y0[c] + end.rates[c]),
            );
        }
        return Ok((corrected, cycles));
    }
}
