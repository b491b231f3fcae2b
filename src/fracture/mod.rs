//! Cracks: crack tips, energy paths and the Paris rupture rule
//! ([`growth`]), the elastic release that gives ΔK in place of the energy
//! path when asked ([`release`]), and the parts that damage cuts loose
//! ([`fragments`]).

pub mod fragments;
pub mod growth;
pub mod release;
