//! Case files (SPEC §8): strict TOML parsed in two steps, serde types
//! ([`raw`]) then validated domain types ([`Case`]). Every error names the
//! key, the value and the rule it broke, on one line.
//!
//! ```
//! let text = std::fs::read_to_string("cases/uncracked_plate.toml").unwrap();
//! let case = demfat::case::Case::from_toml(&text).unwrap();
//! assert_eq!(case.geometry.diameter, 0.002);
//! ```

mod build;
mod loading;
mod mesostructure;
mod messages;
pub mod on_lattice;
pub mod raw;
pub mod size;
pub mod specimen;

use serde::Serialize;

use crate::drive::jump::JumpParams;
use crate::drive::within_cycle::Substeps;
use crate::lattice::PlateSpec;
use crate::laws::damage::{L2r, LoadRatio};
use crate::laws::material::Elastic;
use crate::model::boundary::Control;

pub use crate::laws::paris::Paris;
pub use raw::{Factorisation, SolverKind, WithinCycle};
pub use specimen::Specimen;

/// A case-file error: one line naming the key and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct CaseError(pub String);

/// Plate geometry, m (for a general specimen, its bounding box).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Geometry {
    /// Plate width (the outline's bounding box width), m.
    pub width: f64,
    /// Plate height (the outline's bounding box height), m.
    pub height: f64,
    /// Disc diameter d, m.
    pub diameter: f64,
    /// Thickness t, m (default d).
    pub thickness: f64,
    /// Half-length of the centre crack, m (none: uncracked).
    pub crack_half_length: Option<f64>,
}

impl Geometry {
    /// The plate for the lattice generator.
    pub fn plate(&self) -> PlateSpec {
        PlateSpec {
            width: self.width,
            height: self.height,
            diameter: self.diameter,
        }
    }
}

/// Cyclic loading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Loading {
    /// Imposed strain or imposed stress.
    pub control: Control,
    /// Peak value of the load: strain (-) or stress (Pa).
    pub amplitude: f64,
    /// Load ratio R = min/peak (default -1).
    pub ratio: LoadRatio,
    /// Frequency, Hz.
    pub frequency: f64,
    /// A load history in blocks (None: constant amplitude).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub schedule: Option<crate::model::schedule::Schedule>,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Solver {
    /// Quasi-static or explicit dynamic.
    pub kind: SolverKind,
    /// Quasi-static: the jump controller's settings (None: cycle by cycle).
    pub jump: Option<JumpParams>,
    /// Quasi-static: the sub-cycle resolution of the cycles not jumped.
    pub substeps: Substeps,
    /// Explicit time step, s.
    pub time_step: Option<f64>,
    /// Explicit dashpot coefficient, N·s/m.
    pub damping: Option<f64>,
    /// Explicit: damage evaluated every this many steps (default 1).
    pub damage_interval: u64,
    /// Explicit: the damage schedule's tolerance
    /// ([`crate::drive::explicit::schedule`]; None: every `damage_interval`
    /// steps). An explicit case with neither key gets
    /// [`crate::drive::explicit::schedule::DEFAULT_TOLERANCE`].
    pub strain_tolerance: Option<f64>,
    /// Quasi-static: factorisation updates (the default), a refactorisation
    /// at every solve, or reuse of older factors.
    pub factorisation: Factorisation,
}

/// Stop criteria.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stop {
    /// Cycles to run at most.
    pub max_cycles: u64,
    /// Stop once the stiffness ratio is at or below this.
    pub stiffness_ratio: Option<f64>,
    /// Stop once the crack length reaches this, m.
    pub crack_length: Option<f64>,
    /// The stiffness ratio of the stop criterion is taken relative to the
    /// stiffness after this cycle (0: the undamaged one).
    pub reference_cycle: u64,
}

/// Output settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Output {
    /// Write a history row at most every this many cycles (default 1: every solved state).
    pub every: u64,
    /// Write VTK files.
    pub vtk: bool,
    /// Write plots.
    pub plots: bool,
    /// Cycles at which the damage field is written (`damage_NNNNNN.csv`);
    /// the jump controller lands on each. Increasing.
    pub snapshots: Vec<u64>,
    /// Write `checkpoint.json` at most every this many cycles (and on
    /// Ctrl-C), for `demfat run --resume`.
    pub checkpoint_every: u64,
    /// And at most every this many seconds of wall time (0: no limit), so
    /// that long steps do not spend the run writing checkpoints.
    pub checkpoint_seconds: f64,
}

/// A validated case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// Geometry.
    pub geometry: Geometry,
    /// Elastic constants.
    pub material: Elastic,
    /// Density, kg/m³ (default 2400).
    pub density: f64,
    /// L2R damage law.
    pub damage: L2r,
    /// Paris law (no crack growth without it).
    pub paris: Option<Paris>,
    /// Loading.
    pub loading: Loading,
    /// Solver.
    pub solver: Solver,
    /// Stop criteria.
    pub stop: Stop,
    /// Output.
    pub output: Output,
    /// The specimen: outline, cuts, supports, loading head, probes.
    #[serde(skip_serializing_if = "Specimen::is_default")]
    pub specimen: Specimen,
    /// Random fields of the contact parameters (None: homogeneous).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesostructure: Option<crate::mesostructure::Mesostructure>,
}

/// Default cycles between checkpoints.
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 100;

/// Default `output.checkpoint_seconds`.
pub const DEFAULT_CHECKPOINT_SECONDS: f64 = 5.0;

/// Default density, kg/m³ (the article gives none).
pub const DEFAULT_DENSITY: f64 = 2400.0;

impl Case {
    /// The outline the lattice fills: the specimen's, or the plate's
    /// `geometry.width` × `geometry.height` rectangle.
    pub fn outline(&self) -> crate::lattice::outline::Outline {
        self.specimen
            .outline
            .clone()
            .unwrap_or(crate::lattice::outline::Outline::Rectangle {
                width: self.geometry.width,
                height: self.geometry.height,
            })
    }

    /// Where the tips' ΔK comes from in a run of this case (None without a
    /// Paris law): `paris.delta_k`, or else the one that goes with its
    /// scheme, the elastic release for a quasi-static run resolved within
    /// the cycle (with it the crack growth converges in d to Paris), the
    /// damage path (SPEC §5) for the held and events schemes and in the
    /// explicit mode.
    pub fn delta_k(&self) -> Option<crate::laws::paris::DeltaK> {
        use crate::laws::paris::DeltaK;
        self.paris.map(|p| {
            p.delta_k.unwrap_or(
                if self.solver.kind == SolverKind::Quasistatic
                    && self.solver.substeps.mode == WithinCycle::Resolved
                {
                    DeltaK::Elastic
                } else {
                    DeltaK::DamagePath
                },
            )
        })
    }

    /// Reads and validates a case file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, CaseError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CaseError(format!("cannot read the case file: {e}")))?;
        Self::from_toml_in(&text, path.parent())
    }

    /// Parses and validates the text of a case file (a `loading.history`
    /// file relative to the current folder).
    pub fn from_toml(text: &str) -> Result<Self, CaseError> {
        Self::from_toml_in(text, None)
    }

    /// Parses and validates the text of a case file whose relative paths
    /// (`loading.history`) start in `folder`.
    pub fn from_toml_in(text: &str, folder: Option<&std::path::Path>) -> Result<Self, CaseError> {
        let de = toml::Deserializer::parse(text).map_err(|e| messages::syntax_error(text, &e))?;
        let file: raw::CaseFile =
            serde_path_to_error::deserialize(de).map_err(|e| messages::typed_error(text, &e))?;
        Self::validate_in(file, folder)
    }

    /// Validates the raw file (a `loading.history` relative to the current
    /// folder).
    pub fn validate(f: raw::CaseFile) -> Result<Self, CaseError> {
        Self::validate_in(f, None)
    }

    /// Validates the raw file, relative paths starting in `folder`.
    pub fn validate_in(
        f: raw::CaseFile,
        folder: Option<&std::path::Path>,
    ) -> Result<Self, CaseError> {
        let g = &f.geometry;
        let (outline, width, height) = specimen::outline(g)?;
        positive("geometry.diameter", g.diameter)?;
        let thickness = match g.thickness {
            Some(t) => positive("geometry.thickness", t)?,
            None => g.diameter,
        };
        let plate = PlateSpec {
            width,
            height,
            diameter: g.diameter,
        };
        if plate.full_row_len() < 2 || plate.row_count() < 2 {
            return Err(CaseError(format!(
                "key 'geometry.diameter' = {}: must leave at least 2 rows of 2 discs in the {} x {} m {}",
                g.diameter,
                width,
                height,
                if matches!(outline, crate::lattice::outline::Outline::Rectangle { .. }) {
                    "plate"
                } else {
                    "bounding box of the outline"
                }
            )));
        }
        let crack_half_length = match &g.crack {
            Some(c) => {
                positive("geometry.crack.half_length", c.half_length)?;
                if 2.0 * c.half_length >= width {
                    return Err(CaseError(format!(
                        "key 'geometry.crack.half_length' = {}: the crack (2 x half_length) must be shorter than geometry.width = {}",
                        c.half_length, width
                    )));
                }
                Some(c.half_length)
            }
            None => None,
        };

        let m = &f.material;
        positive("material.young", m.young)?;
        finite("material.poisson", m.poisson)?;
        if !(m.poisson > -1.0 && m.poisson <= 1.0 / 3.0 + 1e-12) {
            return Err(CaseError(format!(
                "key 'material.poisson' = {}: must lie in (-1, 1/3] (above 1/3 the lattice would need kt < 0)",
                m.poisson
            )));
        }
        let density = match m.density {
            Some(rho) => positive("material.density", rho)?,
            None => DEFAULT_DENSITY,
        };

        let d = &f.damage;
        finite("damage.alpha", d.alpha)?;
        if d.alpha >= 1.0 {
            return Err(CaseError(format!(
                "key 'damage.alpha' = {}: must be < 1 (the L2R law is integrated in Y = D^(1-alpha)/(1-alpha))",
                d.alpha
            )));
        }
        finite("damage.beta", d.beta)?;
        if d.beta <= -1.0 {
            return Err(CaseError(format!(
                "key 'damage.beta' = {}: must be > -1",
                d.beta
            )));
        }
        positive("damage.c", d.c)?;

        let paris = match &f.paris {
            Some(p) => Some(Paris {
                c: positive("paris.c", p.c)?,
                m: positive("paris.m", p.m)?,
                threshold: p
                    .threshold
                    .map(|v| positive("paris.threshold", v))
                    .transpose()?,
                toughness: p
                    .toughness
                    .map(|v| positive("paris.toughness", v))
                    .transpose()?,
                delta_k: p.delta_k,
            }),
            None => None,
        };

        let l = &f.loading;
        positive("loading.amplitude", l.amplitude)?;
        let r = l.ratio.unwrap_or(-1.0);
        finite("loading.ratio", r)?;
        let ratio = LoadRatio::new(r).ok_or_else(|| {
            CaseError(format!(
                "key 'loading.ratio' = {r}: must be < 1 (R = 1 is no cycle; compression-compression cycles are not supported)"
            ))
        })?;
        positive("loading.frequency", l.frequency)?;
        let schedule = match &l.history {
            Some(name) => Some(loading::history_schedule(l, name, folder)?),
            None => loading::schedule(l, ratio)?,
        };

        let s = &f.solver;
        let jump = solver_keys(s)?;
        let mut jump_params = JumpParams::default();
        if let Some(t) = s.damage_tolerance {
            jump_params.damage_tolerance = in_open_unit("solver.damage_tolerance", t)?;
        }
        if let Some(t) = s.rate_tolerance {
            jump_params.rate_tolerance = positive("solver.rate_tolerance", t)?;
        }
        let mut substeps = Substeps {
            tolerance: jump_params.damage_tolerance,
            ..Substeps::default()
        };
        if let Some(mode) = s.within_cycle {
            substeps.mode = mode;
        }
        if let Some(t) = s.substep_tolerance {
            substeps.tolerance = in_open_unit("solver.substep_tolerance", t)?;
        }
        let time_step = s
            .time_step
            .map(|v| positive("solver.time_step", v))
            .transpose()?;
        let damping = match s.damping {
            Some(c) => {
                finite("solver.damping", c)?;
                if c < 0.0 {
                    return Err(CaseError(format!(
                        "key 'solver.damping' = {c}: must be >= 0"
                    )));
                }
                Some(c)
            }
            None => None,
        };

        let damage_interval = s.damage_interval.unwrap_or(1);
        if damage_interval < 1 {
            return Err(CaseError(format!(
                "key 'solver.damage_interval' = {damage_interval}: must be >= 1 (steps)"
            )));
        }
        let strain_tolerance = s
            .strain_tolerance
            .map(|t| in_open_unit("solver.strain_tolerance", t))
            .transpose()?
            .or_else(|| {
                // An explicit run with neither key: the schedule's default.
                (s.kind == SolverKind::Explicit && s.damage_interval.is_none())
                    .then_some(crate::drive::explicit::schedule::DEFAULT_TOLERANCE)
            });
        if strain_tolerance.is_some() && s.damage_interval.is_some() {
            return Err(CaseError(
                "keys 'solver.strain_tolerance' and 'solver.damage_interval' exclude each other: keep one".into(),
            ));
        }

        let st = &f.stop;
        if st.max_cycles < 1 {
            return Err(CaseError(format!(
                "key 'stop.max_cycles' = {}: must be >= 1",
                st.max_cycles
            )));
        }
        let stiffness_ratio = st
            .stiffness_ratio
            .map(|v| in_open_unit("stop.stiffness_ratio", v))
            .transpose()?;
        let crack_length = st
            .crack_length
            .map(|v| positive("stop.crack_length", v))
            .transpose()?;
        let reference_cycle = st.reference_cycle.unwrap_or(0);
        if reference_cycle < 0 || reference_cycle >= st.max_cycles {
            return Err(CaseError(format!(
                "key 'stop.reference_cycle' = {reference_cycle}: must be >= 0 and below stop.max_cycles = {}",
                st.max_cycles
            )));
        }
        let specimen = specimen::specimen(&f, outline, l.control)?;

        let o = f.output.clone().unwrap_or_default();
        let checkpoint_every = o
            .checkpoint_every
            .unwrap_or(DEFAULT_CHECKPOINT_EVERY as i64);
        if checkpoint_every < 1 {
            return Err(CaseError(format!(
                "key 'output.checkpoint_every' = {checkpoint_every}: must be >= 1 (cycles)"
            )));
        }
        let checkpoint_seconds = o.checkpoint_seconds.unwrap_or(DEFAULT_CHECKPOINT_SECONDS);
        if !(checkpoint_seconds >= 0.0 && checkpoint_seconds.is_finite()) {
            return Err(CaseError(format!(
                "key 'output.checkpoint_seconds' = {checkpoint_seconds}: must be >= 0 (seconds of wall time; 0: no limit)"
            )));
        }
        let every = o.every.unwrap_or(1);
        if every < 1 {
            return Err(CaseError(format!(
                "key 'output.every' = {every}: must be >= 1"
            )));
        }

        let snapshots = o.snapshots.clone().unwrap_or_default();
        for (k, &n) in snapshots.iter().enumerate() {
            if n < 0 || (k > 0 && n <= snapshots[k - 1]) {
                return Err(CaseError(format!(
                    "key 'output.snapshots' = {snapshots:?}: must be increasing cycle numbers >= 0"
                )));
            }
        }
        let snapshots = snapshots.into_iter().map(|n| n as u64).collect();
        if schedule.is_some() {
            let explicit = s.kind == SolverKind::Explicit;
            let unsupported = if explicit && l.history.is_some() {
                Some((
                    "the explicit mode for a counted file (its half cycles)",
                    "solver.kind = \"explicit\"",
                ))
            } else {
                None
            };
            if let Some((what, key)) = unsupported {
                return Err(CaseError(format!(
                    "a load history (loading.block or loading.history) runs without {what} so far: drop the history or {key}"
                )));
            }
        }
        Ok(Case {
            geometry: Geometry {
                width,
                height,
                diameter: g.diameter,
                thickness,
                crack_half_length,
            },
            material: Elastic {
                young: m.young,
                poisson: m.poisson,
            },
            density,
            damage: L2r {
                alpha: d.alpha,
                beta: d.beta,
                c: d.c,
            },
            paris,
            loading: Loading {
                control: l.control,
                amplitude: l.amplitude,
                ratio,
                frequency: l.frequency,
                schedule,
            },
            solver: Solver {
                kind: s.kind,
                jump: jump.then_some(jump_params),
                substeps,
                time_step,
                damping,
                damage_interval: damage_interval as u64,
                strain_tolerance,
                factorisation: s.factorisation.unwrap_or(Factorisation::Update),
            },
            stop: Stop {
                max_cycles: st.max_cycles as u64,
                stiffness_ratio,
                crack_length,
                reference_cycle: reference_cycle as u64,
            },
            output: Output {
                every: every as u64,
                vtk: o.vtk.unwrap_or(false),
                plots: o.plots.unwrap_or(false),
                snapshots,
                checkpoint_every: checkpoint_every as u64,
                checkpoint_seconds,
            },
            specimen,
            mesostructure: mesostructure::mesostructure(
                f.mesostructure.as_ref(),
                &mesostructure::Matrix {
                    young: m.young,
                    damage_c: d.c,
                    paris_c: paris.map(|p| p.c),
                    diameter: g.diameter,
                    side: width.min(height),
                },
            )?,
        })
    }
}

/// Checks that `[solver]` holds only keys of its `kind` and returns
/// `solver.jump` (required for the quasi-static kind, false for the
/// explicit one).
fn solver_keys(s: &raw::Solver) -> Result<bool, CaseError> {
    let (kind, foreign): (&str, &[(&str, bool)]) = match s.kind {
        SolverKind::Quasistatic => (
            "quasistatic",
            &[
                ("time_step", s.time_step.is_some()),
                ("damping", s.damping.is_some()),
                ("damage_interval", s.damage_interval.is_some()),
                ("strain_tolerance", s.strain_tolerance.is_some()),
            ],
        ),
        SolverKind::Explicit => (
            "explicit",
            &[
                ("jump", s.jump.is_some()),
                ("damage_tolerance", s.damage_tolerance.is_some()),
                ("rate_tolerance", s.rate_tolerance.is_some()),
                ("factorisation", s.factorisation.is_some()),
                ("substep_tolerance", s.substep_tolerance.is_some()),
            ],
        ),
    };
    if let Some((key, _)) = foreign.iter().find(|(_, present)| *present) {
        return Err(CaseError(format!(
            "key 'solver.{key}' does not apply to solver.kind = \"{kind}\": remove it"
        )));
    }
    match (s.kind, s.jump) {
        (SolverKind::Quasistatic, Some(jump)) => Ok(jump),
        (SolverKind::Quasistatic, None) => Err(CaseError(
            "missing key 'solver.jump': true for adaptive jumps, false for cycle by cycle".into(),
        )),
        (SolverKind::Explicit, _) => Ok(false),
    }
}

/// A number as a case file would write it: scientific notation when very
/// large or small.
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

pub(crate) fn finite(key: &str, v: f64) -> Result<f64, CaseError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CaseError(format!(
            "key '{key}' = {}: must be a finite number",
            num(v)
        )))
    }
}

pub(crate) fn positive(key: &str, v: f64) -> Result<f64, CaseError> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CaseError(format!("key '{key}' = {}: must be > 0", num(v))))
    }
}

fn in_open_unit(key: &str, v: f64) -> Result<f64, CaseError> {
    finite(key, v)?;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(CaseError(format!(
            "key '{key}' = {}: must lie in (0, 1)",
            num(v)
        )))
    }
}
