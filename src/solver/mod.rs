//! Solvers of the lattice's equilibrium.
//!
//! - [`quasi_static`]: assembled stiffness and sparse Cholesky (faer), one
//!   solve per load peak; the core of the design.

//! - [`pcg`]: preconditioned conjugate gradients, with an older
//!   factorisation as the preconditioner (factorisation reuse).

pub mod ordering;
pub mod pcg;
pub mod quasi_static;
pub mod substructure;
