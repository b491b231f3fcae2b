//! demfat: a discrete element simulator of fatigue damage and fatigue crack
//! growth in quasi-brittle materials.
//!
//! A hexagonal lattice of discs joined by normal and tangential springs
//! ([`lattice`], [`contact`]), a local L2R fatigue damage law on every contact
//! ([`damage`]) driven by the equivalent strain of contact pairs ([`pairs`]),
//! solved quasi-statically at the load peaks with a sparse Cholesky
//! factorisation ([`solver::quasi_static`]) and integrated cycle by cycle or
//! with adaptive jumps ([`cycle`], [`jump`]). Cracks ([`crack`]) grow where
//! the damage-rate field puts their tips, by the energy released along a
//! contact's damage path and the Paris law ([`growth`]); parts cut loose
//! leave as fragments ([`fragments`]). [`kcal`] calibrates K statically,
//! [`theory`] holds the closed-form references and [`validate`] the suite.
//!
//! Units are SI everywhere (m, Pa, N, s); tension is positive.

pub mod boundary;
pub mod case;
pub mod contact;
pub mod crack;
pub mod cycle;
pub mod damage;
pub mod explicit;
pub mod fragments;
pub mod growth;
pub mod ids;
pub mod jump;
pub mod kcal;
pub mod lattice;
pub mod material;
pub mod model;
pub mod output;
pub mod pairs;
pub mod plot;
pub mod runner;
pub mod solver;
pub mod state;
pub mod sweep;
pub mod tensor;
pub mod theory;
pub mod validate;
pub mod vtk;
