//! The case file as written: strict serde types (unknown keys rejected).
//! Validation into domain types is in [`super`].

use serde::{Deserialize, Serialize};

pub use crate::drive::within_cycle::WithinCycle;
pub use crate::laws::paris::DeltaK;
use crate::model::boundary::Control;

/// `geometry.shape`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Rectangle,
    Polygon,
    Disc,
}

/// `[geometry]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub shape: Option<Shape>,
    pub width: Option<f64>,
    pub height: Option<f64>,
    pub outline: Option<Vec<[f64; 2]>>,
    pub holes: Option<Vec<Vec<[f64; 2]>>>,
    pub radius: Option<f64>,
    pub diameter: f64,
    pub thickness: Option<f64>,
    pub crack: Option<Crack>,
    pub cut: Option<Vec<Cut>>,
}

/// `[[geometry.cut]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Cut {
    pub from: [f64; 2],
    pub to: [f64; 2],
}

/// `support.fix`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Fix {
    X,
    Y,
    Xy,
}

/// `[[support]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    pub region: [[f64; 2]; 2],
    pub fix: Fix,
}

/// `[[load]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Load {
    pub region: [[f64; 2]; 2],
    pub direction: [f64; 2],
}

/// `[[elastic_region]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticRegion {
    pub region: [[f64; 2]; 2],
}

/// `probe.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ProbeKind {
    Displacement,
    Opening,
    Stress,
}

pub use crate::model::specimen::Component;

/// `[[probe]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    pub name: String,
    pub kind: ProbeKind,
    pub at: Option<[f64; 2]>,
    pub direction: Option<[f64; 2]>,
    pub a: Option<[f64; 2]>,
    pub b: Option<[f64; 2]>,
    pub radius: Option<f64>,
    pub component: Option<Component>,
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
    pub delta_k: Option<DeltaK>,
}

/// `[loading]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    pub control: Control,
    pub amplitude: f64,
    pub ratio: Option<f64>,
    pub frequency: f64,
    pub block: Option<Vec<Block>>,
    pub repeat: Option<Repeat>,
    pub history: Option<String>,
}

/// `[[loading.block]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    pub cycles: i64,
    pub amplitude: f64,
    pub ratio: Option<f64>,
    pub life: Option<f64>,
}

/// `loading.repeat`: a count or `"forever"`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Repeat {
    Times(i64),
    Word(String),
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
    pub strain_tolerance: Option<f64>,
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
    pub reference_cycle: Option<i64>,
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
    pub checkpoint_seconds: Option<f64>,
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
    pub support: Option<Vec<Support>>,
    pub load: Option<Vec<Load>>,
    pub probe: Option<Vec<Probe>>,
    pub elastic_region: Option<Vec<ElasticRegion>>,
    pub mesostructure: Option<Mesostructure>,
}

/// `[mesostructure]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Mesostructure {
    pub seed: Option<i64>,
    pub field: Option<Vec<Field>>,
    pub aggregates: Option<Aggregates>,
    pub itz: Option<Itz>,
}

/// `[mesostructure.aggregates]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Aggregates {
    pub fraction: f64,
    pub min_size: f64,
    pub max_size: f64,
    pub grading: Option<String>,
    pub material: Option<AggregateMaterial>,
    pub damage: Option<AggregateDamage>,
    pub paris: Option<AggregateC>,
}

/// `[mesostructure.aggregates.material]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AggregateMaterial {
    pub young: f64,
}

/// `[mesostructure.aggregates.damage]`: the phase's L2R parameters (each
/// the matrix's when left out).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AggregateDamage {
    pub c: Option<f64>,
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
}

/// `[mesostructure.aggregates.paris]`: the phase's Paris c.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AggregateC {
    pub c: f64,
}

/// `[mesostructure.itz]`: factors of the contacts joining the phases.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Itz {
    pub young: Option<f64>,
    pub damage_c: Option<f64>,
    pub paris_c: Option<f64>,
}

/// `[[mesostructure.field]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Field {
    pub parameter: String,
    pub distribution: String,
    pub cov: f64,
    pub correlation_length: Option<f64>,
}
