//! The case file as written: strict serde types (unknown keys rejected).
//! Validation into domain types is in [`super`].

use serde::{Deserialize, Serialize};

pub use crate::drive::within_cycle::WithinCycle;
use crate::model::boundary::Control;

/// `[geometry]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub width: f64,
    pub height: f64,
    pub diameter: f64,
    pub thickness: Option<f64>,
    pub crack: Option<Crack>,
}

/// `[geometry.crack]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Crack {
    pub half_length: f64,
}

/// `[material]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub young: f64,
    pub poisson: f64,
    pub density: Option<f64>,
}

/// `[damage]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Damage {
    pub alpha: f64,
    pub beta: f64,
    pub c: f64,
}

/// `[paris]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Paris {
    pub c: f64,
    pub m: f64,
    pub threshold: Option<f64>,
    pub toughness: Option<f64>,
}

/// `[loading]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    pub control: Control,
    pub amplitude: f64,
    pub ratio: Option<f64>,
    pub frequency: f64,
}

/// `solver.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverKind {
    Quasistatic,
    Explicit,
}

/// `solver.factorisation`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Factorisation {
    EverySolve,
    Reuse,
    Update,
}

/// `[solver]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    pub kind: SolverKind,
    pub jump: Option<bool>,
    pub damage_tolerance: Option<f64>,
    pub rate_tolerance: Option<f64>,
    pub time_step: Option<f64>,
    pub damping: Option<f64>,
    pub damage_interval: Option<i64>,
    pub factorisation: Option<Factorisation>,
    pub within_cycle: Option<WithinCycle>,
    pub substep_tolerance: Option<f64>,
}

/// `[stop]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    pub max_cycles: i64,
    pub stiffness_ratio: Option<f64>,
    pub crack_length: Option<f64>,
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    pub every: Option<i64>,
    pub vtk: Option<bool>,
    pub plots: Option<bool>,
    pub snapshots: Option<Vec<i64>>,
    pub checkpoint_every: Option<i64>,
}

/// The whole file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    pub geometry: Geometry,
    pub material: Material,
    pub damage: Damage,
    pub paris: Option<Paris>,
    pub loading: Loading,
    pub solver: Solver,
    pub stop: Stop,
    pub output: Option<Output>,
}
