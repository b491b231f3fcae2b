//! The validation suite: every reference of SPEC.md that the quasi-static
//! core covers, measured against closed-form or integrated theory.
//!
//! Each [`Check`] states its tolerance and fails when it is missed. Rows
//! marked `info` report a value without gating on it, with the reason.
//! Reference numbers and tolerances live in `validation/references.toml`.
//!
//! The life of the free-edged plate depends on d to first order (the zig-zag
//! free edges of the ν = 1/3 lattice carry a self-equilibrated load that
//! strains the interior a little more); the single-d lives are reported as
//! `info`, and the gate is the Richardson extrapolation d → 0 from the two
//! finest lattices, with the observed order checked in `--full`.

mod crack;
pub mod histories;
pub mod mesostructure;
pub mod report;
pub mod specimens;
mod sub_cycle;
mod uncracked;

pub use crack::{crack_growth, fig18_stiffness, kcal, load_spread};
pub use sub_cycle::{convergence_in_d, own_paris, resolved_own_paris, Scheme};
pub use uncracked::{
    curve_difference, jump_against_cycles, lattice_counts, ratio_life, strain_life, stress_life,
};

use serde::Deserialize;

use crate::case::Case;
use crate::drive::run_loop::RunResult;

/// Reference numbers and tolerances, `validation/references.toml`.
#[derive(Debug, Clone, Deserialize)]
pub struct References {
    /// Uncracked plate, imposed strain.
    pub strain_plate: LifeRef,
    /// Uncracked plate, imposed stress.
    pub stress_plate: LifeRef,
    /// Uncracked plate, imposed strain, R = 0.5.
    pub ratio_plate: Tolerance,
    /// Jump against cycle by cycle.
    pub jump: JumpRef,
    /// Convergence order window.
    pub convergence: ConvergenceRef,
    /// K-calibration.
    pub kcal: KcalRef,
    /// Crack growth.
    pub crack_growth: CrackGrowthRef,
}

/// Crack-growth references (SPEC §5).
#[derive(Debug, Clone, Deserialize)]
#[allow(missing_docs)]
pub struct CrackGrowthRef {
    pub paris_a0_10mm_to_20mm: f64,
    pub paris_a0_10mm_to_30mm: f64,
    pub paris_a0_5mm_to_20mm: f64,
    pub paris_a0_5mm_to_30mm: f64,
    pub max_row_offset: f64,
    pub max_tip_offset: f64,
    pub independent_a0_10mm_cycles_to_20_5mm: f64,
    pub independent_a0_10mm_stiffness_100: f64,
    pub independent_a0_10mm_stiffness_200: f64,
    pub independent_a0_5mm_first_rupture: f64,
    pub independent_a0_5mm_cycles_to_20_5mm: f64,
    pub independent_a0_5mm_stiffness_200: f64,
    pub independent_d1_a0_10mm_cycles_to_20_2mm: f64,
    /// Relative band of the a0 = 10 mm cycles to 20 mm around Paris.
    pub paris_tolerance: f64,
}

/// K-calibration references.
#[derive(Debug, Clone, Deserialize)]
pub struct KcalRef {
    /// Crack half-lengths checked, m.
    pub crack_lengths: Vec<f64>,
    /// Relative tolerance at d = 2 mm.
    pub tolerance_d2: f64,
    /// Relative tolerance at d = 1 mm.
    pub tolerance_d1: f64,
    /// K/K_Tada of the independent implementation at d = 2 mm.
    pub independent_d2: Vec<f64>,
}

/// A life reference.
#[derive(Debug, Clone, Deserialize)]
pub struct LifeRef {
    /// Cycles to E/E0 = 0.5 stated by SPEC.md.
    pub cycles_to_half: f64,
    /// Relative tolerance.
    pub tolerance: f64,
}

/// A tolerance alone.
#[derive(Debug, Clone, Deserialize)]
pub struct Tolerance {
    /// Relative tolerance.
    pub tolerance: f64,
}

/// Jump-in-cycle references.
#[derive(Debug, Clone, Deserialize)]
pub struct JumpRef {
    /// Cycle-by-cycle solves over jumped solves, at least.
    pub min_solve_ratio: f64,
    /// Relative life difference, at most.
    pub life_tolerance: f64,
    /// Relative stiffness difference at every jumped row, at most.
    pub curve_tolerance: f64,
}

/// Observed order window.
#[derive(Debug, Clone, Deserialize)]
pub struct ConvergenceRef {
    /// Smallest accepted order.
    pub min_order: f64,
    /// Largest accepted order.
    pub max_order: f64,
}

/// The references shipped with the crate.
pub fn references() -> References {
    toml::from_str(include_str!("../../../validation/references.toml"))
        .expect("validation/references.toml is valid")
}

/// Whether a check gates the suite.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Gate {
    /// Fails the suite when its tolerance is missed.
    Pass(bool),
    /// Reported only.
    Info,
}

/// One measured quantity against its reference.
#[derive(Clone, Debug)]
pub struct Check {
    /// What was measured.
    pub name: String,
    /// Measured value.
    pub measured: f64,
    /// Theory or reference value.
    pub theory: f64,
    /// How the two are compared, in words (e.g. "±1 %", "≥ 10").
    pub rule: String,
    /// Outcome.
    pub gate: Gate,
    /// Why an `info` row does not gate, or how the value was obtained.
    pub note: String,
    /// True unless a gating check failed.
    pub passed: bool,
}

impl Check {
    fn new(
        name: impl Into<String>,
        measured: f64,
        theory: f64,
        rule: String,
        gate: Gate,
        note: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            measured,
            theory,
            rule,
            passed: gate != Gate::Pass(false),
            gate,
            note: note.into(),
        }
    }

    fn relative(
        name: impl Into<String>,
        measured: f64,
        theory: f64,
        tol: f64,
        note: impl Into<String>,
    ) -> Self {
        let ok = ((measured - theory) / theory).abs() <= tol;
        Self::new(
            name,
            measured,
            theory,
            format!("±{} %", tol * 100.0),
            Gate::Pass(ok),
            note,
        )
    }

    fn info(name: impl Into<String>, measured: f64, theory: f64, note: impl Into<String>) -> Self {
        Self::new(name, measured, theory, "info".into(), Gate::Info, note)
    }

    fn at_least(
        name: impl Into<String>,
        measured: f64,
        bound: f64,
        note: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            measured,
            bound,
            format!("≥ {bound}"),
            Gate::Pass(measured >= bound),
            note,
        )
    }

    fn at_most(
        name: impl Into<String>,
        measured: f64,
        bound: f64,
        rule: String,
        note: impl Into<String>,
    ) -> Self {
        Self::new(
            name,
            measured,
            0.0,
            rule,
            Gate::Pass(measured <= bound),
            note,
        )
    }

    fn within(
        name: impl Into<String>,
        measured: f64,
        lo: f64,
        hi: f64,
        note: impl Into<String>,
    ) -> Self {
        let ok = measured >= lo && measured <= hi;
        Self::new(
            name,
            measured,
            0.5 * (lo + hi),
            format!("in [{lo}, {hi}]"),
            Gate::Pass(ok),
            note,
        )
    }

    /// Relative deviation from the theory.
    pub fn error(&self) -> f64 {
        (self.measured - self.theory) / self.theory
    }
}

pub use crate::studies::fixtures::{centre_cracked_plate, strain_plate, stress_plate};

/// Runs a validation case in memory; a bundled case that fails to run is a
/// defect of the suite, not a user's input.
pub fn simulate(case: &Case) -> RunResult {
    crate::studies::fixtures::simulate(case)
        .unwrap_or_else(|e| panic!("a validation case failed to run: {e}"))
}

fn life(result: &RunResult) -> f64 {
    result.cycles_to_stiffness(0.5, 0).unwrap_or(f64::NAN)
}

/// Paris-integrated cycles (article constants, Tada's K) from `a0` to `a1`
/// at `case`'s amplitude and width.
fn paris_of(case: &Case, a0: f64, a1: f64) -> f64 {
    crate::theory::paris_cycles(
        crate::studies::fixtures::ARTICLE_PARIS.c,
        crate::studies::fixtures::ARTICLE_PARIS.m,
        case.loading.amplitude,
        case.geometry.width,
        a0,
        a1,
    )
}

fn mm(d: f64) -> String {
    format!("{} mm", d * 1e3)
}

/// Runs the suite and prints its table to `out` as the checks complete.
pub fn run_suite(full: bool, out: &mut dyn std::io::Write) -> Vec<Check> {
    let mut entries: Vec<Box<dyn Fn() -> Vec<Check>>> = vec![
        Box::new(lattice_counts),
        Box::new(move || {
            strain_life(if full {
                &[0.004, 0.002, 0.001]
            } else {
                &[0.004, 0.002]
            })
        }),
        Box::new(move || {
            ratio_life(if full {
                &[0.004, 0.002, 0.001]
            } else {
                &[0.004, 0.002]
            })
        }),
        Box::new(move || {
            stress_life(if full {
                &[0.004, 0.002, 0.001]
            } else {
                &[0.004, 0.002]
            })
        }),
        Box::new(|| jump_against_cycles(0.004, 1.5e6)),
        Box::new(move || kcal(if full { &[0.002, 0.001] } else { &[0.002] })),
        Box::new(|| crack_growth(0.010, 0.002, 0.0205)),
        Box::new(move || {
            convergence_in_d(
                Scheme::EVENTS,
                if full {
                    &[(0.002, 7), (0.001, 4), (0.0005, 1)]
                } else {
                    &[(0.002, 3)]
                },
            )
        }),
        Box::new(move || {
            resolved_own_paris(
                0.002,
                if full {
                    &[(0.02, 3), (0.01, 3), (0.005, 3)]
                } else {
                    &[(0.01, 2)]
                },
            )
        }),
        Box::new(move || {
            convergence_in_d(
                Scheme::resolved_elastic(0.02),
                if full {
                    &[(0.002, 3), (0.001, 1)]
                } else {
                    &[(0.002, 2)]
                },
            )
        }),
        Box::new(|| fig18_stiffness(&[0.0, 0.002])),
        Box::new(move || {
            specimens::four_point_elastic(if full { &[29, 58, 116] } else { &[29, 58] })
        }),
        Box::new(move || specimens::disc_elastic(if full { &[0.001, 0.0005] } else { &[0.001] })),
        Box::new(|| specimens::specimen_sn(0.004, 0.002)),
        Box::new(|| specimens::notched_beam_kcal(0.002, 0.15)),
        Box::new(histories::miner_two_levels),
        Box::new(|| histories::crack_growth_blocks(0.010, 0.002, 0.020, (1.1, 0.9))),
        Box::new(move || {
            mesostructure::two_phase_modulus(if full {
                &[0.002, 0.001, 0.0005]
            } else {
                &[0.002, 0.001]
            })
        }),
    ];
    if full {
        entries.push(Box::new(|| jump_against_cycles(0.002, 1.25e6)));
        entries.push(Box::new(|| crack_growth(0.005, 0.002, 0.030)));
        entries.push(Box::new(|| crack_growth(0.010, 0.001, 0.0205)));
        entries.push(Box::new(|| {
            load_spread(0.010, 0.002, &[0.99, 0.995, 0.998, 1.0, 1.002, 1.005, 1.01])
        }));
        entries.push(Box::new(|| load_spread(0.010, 0.001, &[0.99, 1.0, 1.01])));
        entries.push(Box::new(|| specimens::notched_beam_kcal(0.001, 0.08)));
        entries.push(Box::new(|| {
            mesostructure::crack_through_aggregates(&[1, 2, 3, 4, 5, 6, 7, 8])
        }));
    }
    let _ = writeln!(
        out,
        "{:<78} {:>14} {:>14} {:>9} {:>10}  {:<6} note",
        "check", "measured", "theory", "error", "rule", "result"
    );
    let mut all = Vec::new();
    for entry in entries {
        for c in entry() {
            let result = match c.gate {
                Gate::Pass(true) => "PASS",
                Gate::Pass(false) => "FAIL",
                Gate::Info => "info",
            };
            let err = if c.theory != 0.0 && c.theory.is_finite() && c.measured.is_finite() {
                format!("{:+.2} %", 100.0 * c.error())
            } else {
                "-".into()
            };
            let _ = writeln!(
                out,
                "{:<78} {:>14.6} {:>14.6} {:>9} {:>10}  {:<6} {}",
                c.name, c.measured, c.theory, err, c.rule, result, c.note
            );
            all.push(c);
        }
    }
    let failed = all.iter().filter(|c| !c.passed).count();
    let _ = writeln!(
        out,
        "{} checks, {} failed",
        all.iter().filter(|c| c.gate != Gate::Info).count(),
        failed
    );
    all
}
