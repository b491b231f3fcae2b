//! The quasi-static solver of the lattice's equilibrium: the assembled
//! stiffness and its sparse Cholesky factorisation (faer), one solve per
//! load peak; the core of the design.
//!
//! - [`quasi_static`]: the solver (assembly, anchors, ground springs, solves).
//! - `pattern`: the fixed sparsity pattern, the value slots of each
//!   contact and the ordering; `ordering`: nested dissection of the
//!   particle graph.
//! - `factor`: the factorisation in use, whole or in two halves at once
//!   (`substructure`).
//! - `updates`, `reuse`: factorisation updates and reuse: the exact
//!   (Woodbury) correction of an older factor for a few changed contacts
//!   (`low_rank`, built from `projection`: forward substitutions of
//!   sparse columns), and conjugate gradients (`pcg`) preconditioned by it.
//! - [`error`]: why a solve failed, and its timings.

pub mod error;
pub(crate) mod factor;
pub(crate) mod low_rank;
pub(crate) mod ordering;
pub(crate) mod pattern;
pub(crate) mod pcg;
pub(crate) mod projection;
pub mod quasi_static;
pub mod reuse;
pub(crate) mod substructure;
pub(crate) mod updates;
