//! Why a run failed.

use crate::solver::quasi_static::SolveError;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// An observer could not write.
    #[error("writing output failed: {0}")]
    Io(#[from] std::io::Error),
    /// The explicit motion blew up.
    #[error("the explicit motion diverged at cycle {cycle} (time step {dt:.3e} s too large?)")]
    Diverged {
        /// The cycle being integrated.
        cycle: u64,
        /// The time step, s.
        dt: f64,
    },
    /// The explicit mode runs whole cycles of a stepper built for a load
    /// history only.
    #[error("the explicit mode runs whole cycles of [[loading.block]] histories only: use solver.kind = \"quasistatic\" for a counted loading.history file")]
    WholeCyclesOnly,
    /// The worker threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
    /// The checkpoint to resume from does not fit this run.
    #[error("the checkpoint is of format version {found}, this demfat writes {expected}: run without --resume to start again")]
    CheckpointVersion {
        /// The checkpoint's version.
        found: u32,
        /// [`crate::drive::run_loop::CHECKPOINT_VERSION`].
        expected: u32,
    },
}
