//! demfat: a discrete element simulator of fatigue damage and fatigue crack
//! growth in quasi-brittle materials.
//!
//! The crate is layered; each layer uses only the ones above it in this list:
//! - [`theory`]: the closed-form references, from the parameters alone;
//! - [`lattice`]: the hexagonal lattice of discs, typed indices, tensors;
//! - [`laws`]: elastic constants, the contact law, pair stresses and
//!   equivalent strains, the L2R damage law;
//! - [`case`]: case files, parsed strictly and validated;
//! - [`model`]: a case's static model, boundary conditions, damage state;
//! - [`solver`]: the sparse Cholesky solver of the quasi-static lattice;
//! - [`fracture`]: crack tips, energy paths, Paris ruptures, fragments;
//! - [`drive`]: the run loop and its steppers (quasi-static with jumps,
//!   explicit dynamics);
//! - [`io`]: the outputs (CSV, summary, VTK, figures);
//! - [`runner`]: a case run end to end into an output folder;
//! - [`studies`]: validation suite, sweeps, K-calibration.
//!
//! Units are SI everywhere (m, Pa, N, s); tension is positive.

pub mod case;
pub mod drive;
pub mod fracture;
pub mod io;
pub mod lattice;
pub mod laws;
pub mod model;
pub mod runner;
pub mod solver;
pub mod studies;
pub mod theory;
