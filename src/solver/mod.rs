//! Solvers of the lattice's equilibrium.
//!
//! - [`quasi_static`]: assembled stiffness and sparse Cholesky (faer), one
//!   solve per load peak; the core of the design.

pub mod quasi_static;
