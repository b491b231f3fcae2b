//! Solvers of the lattice's equilibrium.
//!
//! - [`quasi_static`]: assembled stiffness and sparse Cholesky (faer), one
//!   solve per load peak; the core of the design.
//! - [`pcg`]: preconditioned conjugate gradients, with an older
//!   factorisation as the preconditioner (factorisation reuse).
//! - [`low_rank`]: the exact (Woodbury) correction of an older factorisation
//!   for a few changed contacts (factorisation updates after a cycle's
//!   ruptures and resets, and the reuse's preconditioner), built from
//!   [`projection`]: forward substitutions of sparse columns.
//! - [`ordering`]: nested dissection of the particle graph;
//!   [`substructure`]: the factorisation in two halves at once.

pub mod low_rank;
pub mod ordering;
pub mod pcg;
pub mod projection;
pub mod quasi_static;
pub mod substructure;
