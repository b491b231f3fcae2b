//! demfat: a discrete element simulator of fatigue damage and fatigue crack
//! growth in quasi-brittle materials.
//!
//! The crate is layered; each layer uses only the ones above it in this list:
//! - [`lattice`]: the hexagonal lattice of discs, typed indices, tensors;
//! - [`laws`]: elastic constants, the contact law, pair stresses and
//!   equivalent strains, the L2R damage law, the Paris law;
//! - [`theory`]: the closed-form references, computed from the laws'
//!   parameters alone (no law's method is called);
//! - [`model`]: a static model, its boundary conditions, the damage state;
//! - [`solver`]: the sparse Cholesky solver of the quasi-static lattice;
//! - [`fracture`]: crack tips, energy paths, Paris ruptures, fragments;
//! - [`drive`]: the run loop and its steppers (quasi-static with jumps,
//!   explicit dynamics);
//! - [`case`]: case files, parsed strictly, validated, and built into a model;
//! - [`io`]: the outputs (CSV, summary, VTK, figures);
//! - [`runner`]: a case run end to end into an output folder;
//! - [`studies`]: validation suite, sweeps, K-calibration, the article's
//!   specimens.
//!
//! Units are SI everywhere (m, Pa, N, s); tension is positive.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! let case = demfat::Case::from_file("cases/uncracked_plate.toml".as_ref()).unwrap();
//! let stop = AtomicBool::new(false);
//! let options = demfat::RunOptions {
//!     out: None,
//!     progress: false,
//!     interrupt: &stop,
//!     resume: false,
//!     threads: None,
//!     allow_large: false,
//! };
//! let (_model, result) = demfat::run_case(&case, &options).unwrap();
//! println!("life: {:?} cycles", result.cycles_to_stiffness(0.5, 0));
//! ```

pub mod case;
pub mod drive;
pub mod fracture;
pub mod io;
pub mod lattice;
pub mod laws;
pub mod mesostructure;
pub mod model;
pub mod parallel;
pub mod runner;
pub mod simd;
pub mod solver;
pub mod spectrum;
pub mod studies;
pub mod theory;

pub use case::{Case, CaseError};
pub use drive::history::{HistoryRow, StopReason};
pub use drive::run_loop::{RunError, RunResult};
pub use fracture::growth::Rupture;
pub use model::Model;
pub use runner::{run_case, Failure, RunOptions};
