//! The quasi-static stepper (SPEC §3-4): the lattice is solved at the load
//! peaks with the sparse Cholesky solver, the damage of a cycle is
//! integrated exactly in Y, and the adaptive jump controller
//! ([`crate::drive::jump`]) skips cycles where nothing changes fast.
//!
//! Cycle by cycle, the damage is held at its start-of-cycle value during
//! the cycle: one solve per cycle. With jumps, each step of ΔN cycles
//! advances Y with the variable-step second-order Adams-Bashforth formula
//! (the rates of this state and of the previous step), solves there, and is
//! redone with half the cycles when the controlling contact's rate moved by
//! more than the rate tolerance: one solve per accepted step. A jump of one
//! cycle is a plain cycle-by-cycle step, so both agree wherever the
//! controller cannot jump (at the start, around contact failures).

use serde::{Deserialize, Serialize};

use crate::drive::error::RunError;
use crate::drive::jump::{self, JumpParams};
use crate::drive::stepper::{Advance, Events, Resolved, StepRequest, Stepper};
use crate::drive::within_cycle::{
    within_factors, Frozen, LastSolve, Rise, Substeps, WithinCycle, ACTIVE,
};
use crate::laws::contact::ContactField;
use crate::model::boundary::DofMap;
use crate::model::schedule::Load;
use crate::model::state::DamageState;
use crate::model::{Model, Peak};
use crate::solver::quasi_static::{Preconditioner, QuasiStatic, SolveError};

/// Ground spring per free DOF, as a fraction of kn, that the solver gets
/// once damage leaves a mechanism (a cluster hinged on one contact). A
/// connected lattice of n particles moves by about `n · 1e-9` relative under
/// it; a hinged cluster carries no load and stays put.
pub const GROUND_SPRING: f64 = 1e-9;

/// Solves the peak of `state` once and evaluates everything the damage
/// law and the outputs need (contact field, pairs, equivalent strains,
/// rates).
pub fn solve_peak(
    model: &Model,
    solver: &mut QuasiStatic,
    state: &DamageState,
) -> Result<Peak, SolveError> {
    solve_peak_with(model, solver, state, &model.stiffness_factors(state))
}

/// [`solve_peak`] with the contacts' stiffness factors given (inside a
/// resolved cycle: the contacts whose damage has barely moved keep their
/// start-of-cycle factor, see [`within_factors`]).
fn solve_peak_with(
    model: &Model,
    solver: &mut QuasiStatic,
    state: &DamageState,
    factors: &[f64],
) -> Result<Peak, SolveError> {
    let u = solver.solve(&model.lattice, &model.law, factors)?;
    let field = ContactField::evaluate(&model.lattice, &model.law, factors, &u);
    let response = solver.dofs().response(&model.lattice, &u, &field);
    Ok(model.peak(state, u, field, response))
}

/// Rates at the start of the last accepted step and its length, for the
/// two-step scheme.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct PreviousStep {
    rates: Vec<f64>,
    cycles: u64,
}

/// The quasi-static stepper's part of a checkpoint.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct QuasiStaticSaved {
    /// Rates and length of the previous step (two-step scheme).
    previous: Option<PreviousStep>,
    /// Particles anchored to ground as fragments.
    anchored: Option<Vec<bool>>,
    /// Ground springs (N/m), 0 if none.
    ground: f64,
    /// Solves so far.
    pub solves: u64,
    /// Numeric factorisations so far.
    pub factorisations: u64,
    /// Conjugate-gradient iterations so far.
    pub iterations: u64,
    /// With factorisation reuse: the factorisation before the current
    /// state's solve, so that the resumed run repeats that solve.
    pub preconditioner: Option<Preconditioner>,
    /// Solves within cycles (load steps after the first) so far.
    #[serde(default)]
    pub substeps: u64,
    /// The load of a load history's block the rates are for (None: the
    /// reference load).
    #[serde(default)]
    load: Option<Load>,
}

/// Advances the lattice by solves at the load peaks.
pub struct QuasiStaticStepper {
    /// The solver (its counters and timings are the run's).
    pub solver: QuasiStatic,
    /// Jump controller (None: cycle by cycle).
    jump: Option<JumpParams>,
    /// Sub-cycle resolution of the cycles that are not jumped.
    substeps: Substeps,
    /// Solves within cycles so far.
    substep_solves: u64,
    previous: Option<PreviousStep>,
    anchored: Option<Vec<bool>>,
    /// The block load the rates are for (None: the reference load).
    load: Option<Load>,
}

impl QuasiStaticStepper {
    /// With `solver`, jumping with `jump` (None: cycle by cycle).
    pub fn new(solver: QuasiStatic, jump: Option<JumpParams>) -> Self {
        Self {
            solver,
            jump,
            substeps: Substeps::default(),
            substep_solves: 0,
            previous: None,
            anchored: None,
            load: None,
        }
    }

    /// Resolves the cycles that are not jumped with `substeps`.
    pub fn with_substeps(mut self, substeps: Substeps) -> Self {
        self.substeps = substeps;
        self
    }

    /// One cycle from `state` (solved at `peak`): held, or in load steps
    /// when its predicted ΔD exceeds the tolerance
    /// ([`crate::drive::within_cycle`]). Returns the new state and its peak.
    fn one_cycle(
        &mut self,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
        request: &mut StepRequest,
    ) -> Result<Option<(DamageState, Peak)>, RunError> {
        let intact =
            |c: usize| !state.broken[c] && state.damage[c] < 1.0 && model.specimen.damages(c);
        // The largest ΔD of the held cycle of the contacts that it leaves
        // below D = 1, which sets the load steps, and whether it takes a
        // contact to D = 1, which then ends a segment of the rise (not
        // computed when held: one solve whatever it is).
        let (steps, fails) = match self.substeps.mode {
            WithinCycle::Held => (1, false),
            WithinCycle::Events | WithinCycle::Resolved => {
                let (mut largest, mut fails) = (0.0f64, false);
                for c in (0..state.y.len()).filter(|&c| intact(c)) {
                    let law = model.l2r_of(c);
                    let y = state.y[c] + peak.rates[c];
                    if y >= law.y_at_failure() {
                        fails = true;
                    } else {
                        largest = largest.max(law.damage(y) - state.damage[c]);
                    }
                }
                (self.substeps.count(largest), fails)
            }
        };
        // With a crack law, a cycle of the events mode always goes through
        // the rise (after a compressive half, solved again at its damage).
        let cut = fails || (self.substeps.mode == WithinCycle::Events && model.paris.is_some());
        let mut next = state.clone();
        let start = model.stiffness_factors(state);
        if steps == 1 && !cut {
            // The damage held at its start-of-cycle value.
            for c in 0..next.y.len() {
                next.set_y(model.l2r_of(c), c, state.y[c] + peak.rates[c]);
            }
            let end = self.evaluate(model, &next)?;
            return Ok(Some((next, end)));
        }
        // The cycle's load: the reference strains times `scale`, its ratio,
        // and its weight (a half cycle of a counted history adds half).
        let (scale, r, weight) = self.load.map_or((1.0, model.ratio.value(), 1.0), |l| {
            (l.scale, l.ratio.value(), l.weight)
        });
        // The compressive half (R < 0) at the start-of-cycle damage.
        if r < 0.0 {
            for c in (0..next.y.len()).filter(|&c| intact(c)) {
                let y = next.y[c]
                    + weight
                        * model.damage_factor(c)
                        * model
                            .l2r_of(c)
                            .rise(0.0, -r * scale * peak.strains.minus[c]);
                next.set_y(model.l2r_of(c), c, y);
            }
        }
        // The rise from λ = max(R, 0) to 1 in load steps of `x = λ^(β+1)`,
        // each solved with the damage reached so far: the first `1/steps`
        // of the rise, each next one scaled by the tolerance over the
        // largest ΔD the last one gave, and each cut where a contact
        // reaches D = 1 (`crate::drive::within_cycle`). A cycle of one
        // step is the held cycle cut at its failures.
        let p = model.l2r.beta + 1.0;
        let lo = r.max(0.0);
        let x_lo = lo.powf(p);
        let rise = Rise {
            model,
            scale,
            weight,
            p,
            group: self.substeps.tolerance * (1.0 - x_lo),
        };
        let mut base: Vec<f64> = (0..next.y.len())
            .map(|c| rise.power(c, lo, &peak.strains.plus))
            .collect();
        // Y at the start plus all gained in the cycle, resets not subtracted
        // (the tips' dD/dN).
        let mut climbed = next.y.clone();
        let mut plus = peak.strains.plus.clone();
        let mut frozen = Frozen::new(next.y.len());
        let (mut x, mut h) = (x_lo, (1.0 - x_lo) / steps as f64);
        let shortest = (1.0 - x_lo) / self.substeps.max_steps as f64;
        let close = 0.005 * self.substeps.tolerance;
        let mut taken = 0u64;
        let mut last = LastSolve::of(&start, peak);
        loop {
            // Each step's strains at the damage reached so far (the first
            // step's are the cycle's start unless the compressive half
            // moved it).
            if taken > 0 || r < 0.0 {
                let solved = self.evaluate_within(model, &next, &start, &mut last)?;
                request.events.solved(&next, &solved);
                plus.clone_from(&solved.strains.plus);
            }
            let at_peak = x >= 1.0;
            taken += 1;
            let (first, points) = rise.first_failure(&next, &base, &plus, &frozen);
            let target = if taken >= self.substeps.max_steps || x + h >= 1.0 - 1e-12 {
                1.0
            } else {
                x + h
            };
            let end = first.min(target).max(x);
            let trial = rise.trial(&next, &base, &plus, &frozen.reset, (end, &points));
            let failed = |c: usize| !trial.state.broken[c] && trial.state.damage[c] >= 1.0;
            let largest = (0..next.y.len())
                .filter(|&c| !frozen.reset[c] && !failed(c))
                .map(|c| trial.state.damage[c] - next.damage[c])
                .fold(0.0f64, f64::max);
            let any_failed = (0..next.y.len()).any(failed);
            // At the peak the damage of the last step raised the strains
            // again: solved again until that rise adds less than 1/200 of
            // the tolerance (a cycle of one step keeps its held damage).
            if at_peak && !any_failed && (steps == 1 || largest.is_nan() || largest <= close) {
                break;
            }
            next = trial.state;
            base = trial.base;
            climbed
                .iter_mut()
                .zip(&trial.gained)
                .for_each(|(y, g)| *y += g);
            for c in (0..next.y.len()).filter(|&c| frozen.reset[c]) {
                frozen.climb[c] += trial.gained[c];
            }
            x = end;
            if steps > 1 {
                h = self.substeps.next_step(h, largest).max(shortest);
            }
            if any_failed {
                if model.paris.is_some() {
                    // The energy paths close on the state at failure.
                    let at_failure = self.evaluate_within(model, &next, &start, &mut last)?;
                    request.events.solved(&next, &at_failure);
                }
                // The contacts at D = 1 are reset or break here; the rest of
                // the rise goes on on the changed lattice.
                if !self.inside_events(
                    model,
                    &mut next,
                    (x, x_lo),
                    request,
                    &mut frozen,
                    &climbed,
                )? {
                    return Ok(None);
                }
            }
            if taken >= 2 * self.substeps.max_steps {
                break;
            }
        }
        let kept: Vec<usize> = (0..next.y.len()).filter(|&c| frozen.reset[c]).collect();
        request.events.restart_paths(&kept);
        let end = self.evaluate(model, &next)?;
        Ok(Some((next, end)))
    }

    /// The crack rules at the point `x` of a cycle's rise from `x_lo`, when
    /// a contact of `state` reached D = 1: fragments are anchored, the
    /// contacts reset are frozen in `frozen` (with their wakes); false when
    /// the ruptures cut the section.
    fn inside_events(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        (x, x_lo): (f64, f64),
        request: &mut StepRequest,
        frozen: &mut Frozen,
        climbed: &[f64],
    ) -> Result<bool, RunError> {
        // The time in cycles of the point `x` of a rise from `x_lo`, and back.
        let cycle = request.cycle as f64;
        let at = cycle + (x - x_lo) / (1.0 - x_lo);
        let to_x = |t: f64| x_lo + (t - cycle) * (1.0 - x_lo);
        let failed: Vec<usize> = (0..state.y.len())
            .filter(|&c| !state.broken[c] && state.damage[c] >= 1.0)
            .collect();
        if failed.is_empty() {
            return Ok(true);
        }
        let Some(events) = request.events.resolve(state, at, climbed)? else {
            return Ok(true);
        };
        // The contacts reset here stay at D = 0 for the rest of the rise; a
        // tip that waits for its Paris cycles may break where its sawtooth
        // next reaches D = 1 after it has them (at constant amplitude: a
        // load history's Paris clock is not in cycles).
        for &c in &failed {
            if !state.broken[c] {
                frozen.freeze(c);
            }
        }
        if self.load.is_none() {
            for &(c, wake, cycles) in &events.waits {
                frozen.wait(c, to_x(wake), cycles);
            }
            for r in &events.ruptures {
                for n in model.lattice.neighbours(r.contact).map(|n| n.idx()) {
                    if frozen.reset[n] && frozen.paris[n].is_finite() {
                        let cycles = frozen.paris[n];
                        frozen.wait(n, to_x(at + cycles), cycles);
                    }
                }
            }
        }
        if events.separated {
            return Ok(false);
        }
        if let Some(fragment) = &events.fragment {
            self.solver.anchor(fragment, model.law.springs.kn);
            self.anchored = Some(fragment.clone());
        }
        if events.changed {
            self.previous = None;
        }
        Ok(true)
    }

    /// A solve inside a cycle that started at the stiffness factors
    /// `start`: [`Self::evaluate`] with [`within_factors`]. Where those
    /// are the `last` solve's, its displacements stand and only the pairs
    /// are evaluated again (their stresses see the damage reached).
    fn evaluate_within(
        &mut self,
        model: &Model,
        state: &DamageState,
        start: &[f64],
        last: &mut LastSolve,
    ) -> Result<Peak, SolveError> {
        let factors = within_factors(
            start,
            &model.stiffness_factors(state),
            self.substeps.tolerance * ACTIVE,
        );
        if factors == last.factors {
            let peak = model.peak(state, last.u.clone(), last.field.clone(), last.response);
            return Ok(self.at_block_load(model, state, peak));
        }
        let peak = self.evaluate_with(model, state, &factors)?;
        self.substep_solves += 1;
        *last = LastSolve::of(&factors, &peak);
        Ok(peak)
    }

    /// `peak`'s rates at the block load when a load history runs (the
    /// solves give them at the reference load).
    fn at_block_load(&self, model: &Model, state: &DamageState, mut peak: Peak) -> Peak {
        if self.load.is_some() {
            peak.rates = model.rates(state, &peak.strains, self.load);
        }
        peak
    }

    /// [`solve_peak`]; when damage has left a mechanism (the matrix is
    /// singular), the solver gets ground springs of [`GROUND_SPRING`]` · kn`
    /// on every particle from then on and the solve is repeated once.
    pub fn evaluate(&mut self, model: &Model, state: &DamageState) -> Result<Peak, SolveError> {
        self.evaluate_with(model, state, &model.stiffness_factors(state))
    }

    /// [`Self::evaluate`] with the stiffness factors given.
    fn evaluate_with(
        &mut self,
        model: &Model,
        state: &DamageState,
        factors: &[f64],
    ) -> Result<Peak, SolveError> {
        let peak = match solve_peak_with(model, &mut self.solver, state, factors) {
            Err(SolveError::Singular { .. }) if self.solver.ground_stiffness() == 0.0 => {
                self.solver
                    .ground_springs(GROUND_SPRING * model.law.springs.kn);
                solve_peak_with(model, &mut self.solver, state, factors)
            }
            peak => peak,
        }?;
        Ok(self.at_block_load(model, state, peak))
    }

    /// One jump of `choice.cycles` (or fewer) cycles with the variable-step
    /// Adams-Bashforth scheme of second order: with `r = ΔN / ΔN_prev`,
    /// `Y += ΔN ((1 + r/2) y_n - (r/2) y_(n-1))` (forward Euler on the first
    /// jump), each contact's increment kept ≥ 0. The solve at the end state
    /// gives the next rates; when the controlling contact's rate moved by
    /// more than the rate tolerance, the jump is redone with half the
    /// cycles. Returns the new state, its solved peak and the cycles jumped.
    fn two_step(
        &mut self,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
        choice: jump::Jump,
        params: &JumpParams,
    ) -> Result<(DamageState, Peak, u64), SolveError> {
        let y0 = &peak.rates;
        let mut cycles = choice.cycles;
        loop {
            let h = cycles as f64;
            let mut next = state.clone();
            for c in 0..y0.len() {
                let slope = match &self.previous {
                    Some(p) => {
                        let r = h / p.cycles as f64;
                        (1.0 + 0.5 * r) * y0[c] - 0.5 * r * p.rates[c]
                    }
                    None => y0[c],
                };
                next.set_y(model.l2r_of(c), c, state.y[c] + (h * slope).max(0.0));
            }
            let end = self.evaluate(model, &next)?;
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
}

impl Stepper for QuasiStaticStepper {
    type Saved = QuasiStaticSaved;
    const INTERRUPTIBLE: bool = false;

    fn dofs(&self) -> &DofMap {
        self.solver.dofs()
    }

    fn solves(&self) -> u64 {
        self.solver.solves
    }

    fn substeps(&self) -> u64 {
        self.substep_solves
    }

    fn grounded(&self) -> bool {
        self.solver.ground_stiffness() > 0.0
    }

    fn start(&mut self, model: &Model, state: &mut DamageState) -> Result<Peak, RunError> {
        Ok(self.evaluate(model, state)?)
    }

    fn resume(
        &mut self,
        model: &Model,
        state: &DamageState,
        _reference: Peak,
        saved: QuasiStaticSaved,
        _cycle: u64,
    ) -> Result<Peak, RunError> {
        if let Some(mask) = &saved.anchored {
            self.solver.anchor(mask, model.law.springs.kn);
        }
        if saved.ground > 0.0 {
            self.solver.ground_springs(saved.ground);
        }
        self.solver.resume_preconditioner(
            &model.lattice,
            &model.law,
            saved.preconditioner.as_ref(),
        )?;
        let peak = self.evaluate(model, state)?;
        self.solver.solves = saved.solves;
        self.solver.factorisations = saved.factorisations;
        self.solver.iterations = saved.iterations;
        self.substep_solves = saved.substeps;
        self.previous = saved.previous;
        self.anchored = saved.anchored;
        self.load = saved.load;
        Ok(self.at_block_load(model, state, peak))
    }

    fn advance(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        peak: &mut Peak,
        request: &mut StepRequest,
    ) -> Result<Advance, RunError> {
        // A rest (a block at amplitude 0) changes nothing: the whole block
        // is one step, without a solve.
        if self.load.is_some_and(|l| l.scale == 0.0) {
            return Ok(Advance::Cycles(request.remaining));
        }
        let choice = self
            .jump
            .map(|p| {
                (
                    jump::choose(
                        |c| model.l2r_of(c),
                        state,
                        &peak.rates,
                        &p,
                        request.remaining,
                    ),
                    p,
                )
            })
            .filter(|(j, _)| j.cycles > 1);
        let stepped = match choice {
            Some((choice, params)) => self
                .two_step(model, state, peak, choice, &params)
                .map(Some)
                .map_err(RunError::from),
            None => self
                .one_cycle(model, state, peak, request)
                .map(|c| c.map(|(next, end)| (next, end, 1))),
        };
        let (next, next_peak, cycles) = match stepped {
            Ok(Some(s)) => s,
            Ok(None) => return Ok(Advance::Separated),
            Err(RunError::Solve(SolveError::Singular { .. })) => return Ok(Advance::Mechanism),
            Err(e) => return Err(e),
        };
        self.previous = Some(PreviousStep {
            rates: std::mem::take(&mut peak.rates),
            cycles,
        });
        *state = next;
        *peak = next_peak;
        Ok(Advance::Cycles(cycles))
    }

    fn after_events(
        &mut self,
        model: &Model,
        state: &DamageState,
        events: &Events,
    ) -> Result<Resolved, RunError> {
        if let Some(fragment) = &events.fragment {
            self.solver.anchor(fragment, model.law.springs.kn);
            self.anchored = Some(fragment.clone());
        }
        // A rupture or reset is an event: a fresh solve, and the two-step
        // scheme restarts.
        self.previous = None;
        match self.evaluate(model, state) {
            Ok(p) => Ok(Resolved::Solved(Box::new(p))),
            Err(SolveError::Singular { .. }) => Ok(Resolved::Mechanism),
            Err(e) => Err(e.into()),
        }
    }

    fn save(&self, _peak: &Peak) -> QuasiStaticSaved {
        QuasiStaticSaved {
            previous: self.previous.clone(),
            anchored: self.anchored.clone(),
            ground: self.solver.ground_stiffness(),
            solves: self.solver.solves,
            factorisations: self.solver.factorisations,
            iterations: self.solver.iterations,
            preconditioner: self.solver.preconditioner_before_last_solve().cloned(),
            substeps: self.substep_solves,
            load: self.load,
        }
    }

    fn set_load(
        &mut self,
        model: &Model,
        state: &DamageState,
        peak: &mut Peak,
        load: Load,
    ) -> Result<(), RunError> {
        if self.load == Some(load) {
            return Ok(());
        }
        // A new block: its rates, and the two-step scheme restarts (the
        // previous step's rates were for another load).
        self.load = Some(load);
        peak.rates = model.rates(state, &peak.strains, self.load);
        self.previous = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_steps_keep_the_start_factor_of_contacts_that_barely_moved() {
        // Start factors 1, 0.9, 0.5, 0.8; now D = 0.004 (moved 0.004 < 0.005),
        // 0.2 (moved 0.1), 0.5 (unchanged), broken (moved 0.8).
        let start = [1.0, 0.9, 0.5, 0.8];
        let mut state = DamageState::undamaged(4);
        state.damage = vec![0.004, 0.2, 0.5, 0.2];
        state.broken[3] = true;
        let f = within_factors(&start, &state.stiffness_factors(), 0.005);
        assert_eq!(f, vec![1.0, 0.8, 0.5, 0.0]);
    }
}
