//! Why a solve failed, and where its time went.

use std::time::Duration;

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The stiffness matrix is not positive definite: part of the lattice
    /// lost every stiff path to the supports.
    #[error("the stiffness matrix is singular (pivot {pivot} of {size}): part of the lattice has no stiff path to the supports")]
    Singular {
        /// Failing pivot.
        pivot: usize,
        /// Size of the system.
        size: usize,
    },
    /// The symbolic analysis or its workspace failed (out of memory, or an
    /// index past the index type's range).
    #[error("the sparse Cholesky analysis failed: {0}")]
    Analysis(#[from] faer::sparse::FaerError),
}

/// Wall time spent in each phase, for benchmarks.
#[derive(Copy, Clone, Debug, Default)]
pub struct SolveTimings {
    /// Assembly of K and the right-hand side.
    pub assembly: Duration,
    /// Numeric factorisation.
    pub factorisation: Duration,
    /// Triangular solves.
    pub solve: Duration,
    /// Conjugate-gradient iterations with an older factorisation.
    pub iterations: Duration,
}
