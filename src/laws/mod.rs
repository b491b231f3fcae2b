//! The physical laws of the lattice, each a small struct with its
//! parameters and its equation in the doc comment: elastic constants and
//! spring stiffnesses ([`material`]), the contact law ([`contact`]), the
//! stresses and equivalent strains of contact pairs ([`pairs`]) and the L2R
//! fatigue damage law ([`damage`]) and the Paris law of crack growth
//! ([`paris`]).

pub mod contact;
pub mod damage;
pub mod material;
pub mod pairs;
pub mod paris;
