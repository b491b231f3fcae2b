//! The stepper: how a mode advances the state to the next recorded cycle.
//! The run loop ([`crate::drive::run_loop`]) owns everything else (rows,
//! observers, stops, checkpoints, crack events, resume).

use std::sync::atomic::AtomicBool;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::drive::error::RunError;
use crate::fracture::growth::Rupture;
use crate::model::boundary::DofMap;
use crate::model::state::DamageState;
use crate::model::{Model, Peak};

/// What resolving the contacts at D = 1 of one state led to.
#[derive(Clone, Debug)]
pub struct Events {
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
    /// The tips reset because Paris had not had its cycles: contact, the
    /// time from which it has them, the cycles it needs.
    pub waits: Vec<(usize, f64, f64)>,
}

/// The crack rules, for a stepper that resolves events inside a cycle: the
/// run loop implements it over its crack growth and observers.
pub trait CycleEvents {
    /// A solve inside the step (its peak field at the damage reached):
    /// added to the energy paths.
    fn solved(&mut self, state: &DamageState, peak: &Peak);

    /// Resolves the contacts of `state` at D = 1 at time `at` (fractional
    /// cycles); None when there is none or no crack law. The tips' dD/dN
    /// come from `climbed`: each contact's Y at the step's start plus all
    /// it gained in the step, resets inside the step not subtracted.
    fn resolve(
        &mut self,
        state: &mut DamageState,
        at: f64,
        climbed: &[f64],
    ) -> Result<Option<Events>, RunError>;

    /// The contacts reset inside a resolved cycle kept their energy paths
    /// (they stay at D = 0 for the rest of its rise): restarted at its end.
    fn restart_paths(&mut self, contacts: &[usize]);

    /// Reports the fraction of a long step that is done.
    fn progress(&mut self, fraction: f64);
}

/// What the loop asks of one [`Stepper::advance`].
pub struct StepRequest<'a> {
    /// Completed cycles at the start of the step.
    pub cycle: u64,
    /// Cycles the step may take at most (to the next landmark or the end).
    pub remaining: u64,
    /// Set when the user interrupts the run.
    pub interrupt: &'a AtomicBool,
    /// The crack rules and the progress reports inside the step.
    pub events: &'a mut dyn CycleEvents,
}

/// How a step ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Advance {
    /// The state advanced by this many cycles (≥ 1) and its peak is solved.
    Cycles(u64),
    /// The stiffness matrix stayed singular: the lattice is a mechanism.
    Mechanism,
    /// The user interrupted the step before its end (the state is partly
    /// advanced and is not recorded).
    Interrupted,
    /// Ruptures inside the step cut the section.
    Separated,
}

/// What a stepper did after the crack rules changed the state.
#[derive(Clone, Debug)]
pub enum Resolved {
    /// Nothing to solve again: the next step starts from the changed state
    /// and the peak before the events.
    Kept,
    /// The changed state's peak, solved again.
    Solved(Box<Peak>),
    /// The changed lattice is a mechanism.
    Mechanism,
}

/// A way of advancing a damaged lattice in cycles: quasi-static (solves at
/// the peaks, with jumps) or explicit dynamics (time steps). Both return
/// the same [`Peak`], with the damage rates `dY/dN` of every contact.
pub trait Stepper {
    /// The stepper's part of a checkpoint.
    type Saved: Clone + Serialize + DeserializeOwned;

    /// Whether [`Self::advance`] may return [`Advance::Interrupted`]; then
    /// the loop keeps the checkpoint of the last row ready for it.
    const INTERRUPTIBLE: bool;

    /// The boundary conditions (control, stiffness ratio).
    fn dofs(&self) -> &DofMap;

    /// Solves so far, the undamaged reference included.
    fn solves(&self) -> u64;

    /// Solves within cycles (load steps after a cycle's first) so far.
    fn substeps(&self) -> u64 {
        0
    }

    /// Whether ground springs hold a mechanism now.
    fn grounded(&self) -> bool {
        false
    }

    /// The undamaged reference peak of `state` (the initial state, cycle 0).
    fn start(&mut self, model: &Model, state: &mut DamageState) -> Result<Peak, RunError>;

    /// Back to a saved state: `state` is the checkpoint's, `reference` the
    /// peak [`Self::start`] gave; returns the peak of `state` at `cycle`.
    fn resume(
        &mut self,
        model: &Model,
        state: &DamageState,
        reference: Peak,
        saved: Self::Saved,
        cycle: u64,
    ) -> Result<Peak, RunError>;

    /// Advances `state` (whose solved peak is `peak`) to the next recorded
    /// cycle and solves its peak into `peak`.
    fn advance(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        peak: &mut Peak,
        request: &mut StepRequest,
    ) -> Result<Advance, RunError>;

    /// After the crack rules changed `state` (`events`).
    fn after_events(
        &mut self,
        model: &Model,
        state: &DamageState,
        events: &Events,
    ) -> Result<Resolved, RunError>;

    /// The stepper's part of a checkpoint of the current state.
    fn save(&self, peak: &Peak) -> Self::Saved;

    /// The load of the cycles from now on (a block of a load history): the
    /// damage rates of `peak` (the state's, solved at the reference load)
    /// become those of `load`. A stepper that runs constant amplitude only
    /// refuses a load other than the reference.
    fn set_load(
        &mut self,
        model: &Model,
        state: &DamageState,
        peak: &mut Peak,
        load: crate::model::schedule::Load,
    ) -> Result<(), RunError>;
}
