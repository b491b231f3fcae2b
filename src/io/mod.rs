//! What a run writes: the CSV outputs and the summary ([`outputs`]), the
//! ParaView series ([`vtk`]) and the figures ([`plot`]).

pub mod outputs;
pub mod plot;
pub mod vtk;
