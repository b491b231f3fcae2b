//! The settings of factorisation reuse and updates, and the factorisation
//! in use as a checkpoint keeps it.

/// Reuse of an older factorisation: each solve first runs preconditioned
/// conjugate gradients with the last factor, and refactorises only when
/// that fails or has become slow.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Reuse {
    /// Relative residual `‖f - K u‖ / ‖f‖` a solve must reach.
    pub tolerance: f64,
    /// A solve that needed more iterations than this marks the factor
    /// stale: the next solve refactorises.
    pub refactor_after: usize,
    /// Iterations after which a solve gives up and refactorises at once.
    pub max_iterations: usize,
    /// A contact whose stiffness factor moved from its value at the
    /// factorisation by more than this fraction of its present value enters
    /// the exact low-rank correction of the factor (`crate::solver::low_rank::LowRank`); the
    /// smaller changes of the others are left to the iterations. Infinite:
    /// no correction.
    pub track: f64,
    /// Most columns of the correction (two a contact); fewer where they
    /// would cost more than half a factorisation
    /// ([`crate::solver::quasi_static::QuasiStatic::update_budget`]). A solve that needs more
    /// refactorises.
    pub max_columns: usize,
}

impl Reuse {
    /// Factorisation updates: a solve whose K differs from the factorised
    /// one in few contacts (the contacts a cycle's events ruptured or
    /// reset) is done with the exact low-rank correction of the factor;
    /// any other refactorises. The conjugate gradients only confirm the
    /// corrected solve (no iteration, or one where rounding left the
    /// residual above the tolerance).
    pub fn updates() -> Self {
        Self {
            track: 0.0,
            refactor_after: 2,
            max_iterations: 10,
            ..Self::default()
        }
    }
}

impl Default for Reuse {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            refactor_after: 10,
            max_iterations: 40,
            track: 0.05,
            max_columns: 2048,
        }
    }
}

/// The factorisation in use, for checkpoints: the stiffness factors it was
/// built from, whether it is due for renewal, and the ground springs it
/// included (anchors always match: anchoring renews the factor).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Preconditioner {
    /// Stiffness factor of each contact at the factorisation.
    pub factors: Vec<f64>,
    /// The next solve refactorises.
    pub stale: bool,
    /// Ground springs at the factorisation, N/m.
    pub ground: f64,
    /// The contacts of the low-rank correction, in the groups they were
    /// added in (one group a solve: the groups decide the rounding).
    #[serde(default)]
    pub tracked: Vec<Vec<u32>>,
}
