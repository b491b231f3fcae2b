//! Cracks: crack tips, energy paths and the Paris rupture rule
//! ([`growth`]), and the parts that damage cuts loose ([`fragments`]).

pub mod fragments;
pub mod growth;
