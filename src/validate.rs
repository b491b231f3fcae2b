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

use std::sync::atomic::AtomicBool;

use serde::Deserialize;

use crate::case::Case;
use crate::cycle::{cycles_to_stiffness, HistoryRow, RunResult};
use crate::damage::LoadRatio;
use crate::lattice::{Lattice, PlateSpec};
use crate::runner::{run_case, RunOptions};
use crate::theory;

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
    toml::from_str(include_str!("../validation/references.toml"))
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

/// The bundled uncracked plate under imposed strain.
pub fn strain_plate() -> Case {
    Case::from_toml(include_str!("../cases/uncracked_plate.toml")).expect("bundled case is valid")
}

/// The bundled uncracked plate under imposed stress.
pub fn stress_plate() -> Case {
    Case::from_toml(include_str!("../cases/uncracked_plate_stress.toml"))
        .expect("bundled case is valid")
}

/// Runs a case in memory.
pub fn simulate(case: &Case) -> RunResult {
    let stop = AtomicBool::new(false);
    run_case(
        case,
        &RunOptions {
            out: None,
            progress: false,
            interrupt: &stop,
        },
    )
    .expect("validation case runs")
    .1
}

fn life(result: &RunResult) -> f64 {
    result.cycles_to_stiffness(0.5).unwrap_or(f64::NAN)
}

fn mm(d: f64) -> String {
    format!("{} mm", d * 1e3)
}

/// Lattice counts of the article's plate (SPEC §1).
pub fn lattice_counts() -> Vec<Check> {
    let l = Lattice::rectangle(&PlateSpec {
        width: 0.080,
        height: 0.1178,
        diameter: 0.002,
    })
    .expect("article plate");
    let exact = |name: &str, got: usize, want: usize| {
        let mut c = Check::relative(name, got as f64, want as f64, 0.0, "article §4.2");
        c.rule = "exact".into();
        c
    };
    vec![
        exact("lattice 80 x 117.8 mm, d = 2 mm: rows", l.rows(), 69),
        exact(
            "lattice 80 x 117.8 mm, d = 2 mm: particles",
            l.particles.len(),
            2726,
        ),
        exact(
            "lattice 80 x 117.8 mm, d = 2 mm: contacts",
            l.contacts.len(),
            7961,
        ),
    ]
}

/// Life of the uncracked plate at each diameter (info) and its Richardson
/// extrapolation from the two finest (gating), against `theory`.
fn life_convergence(
    label: &str,
    base: &Case,
    diameters: &[f64],
    theory: f64,
    tol: f64,
) -> Vec<Check> {
    let mut checks = Vec::new();
    let mut lives = Vec::new();
    for &d in diameters {
        let mut case = base.clone();
        case.geometry.diameter = d;
        case.geometry.thickness = d;
        let n = life(&simulate(&case));
        lives.push((d, n));
        checks.push(Check::info(
            format!("{label}, d = {}: cycles to E/E0 = 0.5", mm(d)),
            n,
            theory,
            "single d: free-edge effect, first order in d",
        ));
    }
    let mut sorted = lives.clone();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let [(d1, n1), (d2, n2), ..] = sorted[..] {
        let extrapolated = (d2 * n1 - d1 * n2) / (d2 - d1);
        checks.push(Check::relative(
            format!(
                "{label}, d -> 0 (from {} and {}): cycles to E/E0 = 0.5",
                mm(d1),
                mm(d2)
            ),
            extrapolated,
            theory,
            tol,
            "Richardson extrapolation, first order",
        ));
    }
    if sorted.len() >= 3 {
        let r = references().convergence;
        let (n1, n2, n3) = (sorted[0].1, sorted[1].1, sorted[2].1);
        let ratio = sorted[1].0 / sorted[0].0;
        let order = ((n3 - n2) / (n2 - n1)).ln() / ratio.ln();
        checks.push(Check::within(
            format!("{label}: observed order of the d-dependence"),
            order,
            r.min_order,
            r.max_order,
            "from the three finest lattices",
        ));
        checks.push(Check::relative(
            format!("{label}, d = {}: cycles to E/E0 = 0.5", mm(sorted[0].0)),
            n1,
            theory,
            tol,
            "finest lattice alone",
        ));
    }
    checks
}

/// The article's plate under imposed strain, R = -1 (SPEC §3).
pub fn strain_life(diameters: &[f64]) -> Vec<Check> {
    let r = references().strain_plate;
    let case = strain_plate();
    let theory = theory::strain_cycles_to_damage(
        &case.damage,
        case.loading.amplitude,
        case.loading.ratio,
        0.5,
    );
    life_convergence(
        "imposed strain 1.25e-4, R = -1",
        &case,
        diameters,
        theory,
        r.tolerance,
    )
}

/// The same plate at R = 0.5.
pub fn ratio_life(diameters: &[f64]) -> Vec<Check> {
    let r = references().ratio_plate;
    let mut case = strain_plate();
    case.loading.ratio = LoadRatio::new(0.5).expect("R = 0.5");
    case.stop.max_cycles = 1000;
    let theory = theory::strain_cycles_to_damage(
        &case.damage,
        case.loading.amplitude,
        case.loading.ratio,
        0.5,
    );
    life_convergence(
        "imposed strain 1.25e-4, R = 0.5",
        &case,
        diameters,
        theory,
        r.tolerance,
    )
}

/// The plate under imposed stress 1.25 MPa with the rigid platen (SPEC §3, §7).
pub fn stress_life(diameters: &[f64]) -> Vec<Check> {
    let r = references().stress_plate;
    let case = stress_plate();
    let theory = theory::stress_cycles_to_damage(
        &case.damage,
        case.loading.amplitude,
        case.material.young,
        case.loading.ratio,
        0.5,
    );
    life_convergence(
        "imposed stress 1.25 MPa, R = -1",
        &case,
        diameters,
        theory,
        r.tolerance,
    )
}

/// Largest relative difference between the stiffness ratio of `jumped` at
/// each of its rows and `reference` (every cycle) at the same cycle.
pub fn curve_difference(jumped: &[HistoryRow], reference: &[HistoryRow]) -> f64 {
    jumped
        .iter()
        .filter_map(|row| {
            let r = reference.iter().find(|r| r.cycle == row.cycle)?;
            Some(((row.stiffness_ratio - r.stiffness_ratio) / r.stiffness_ratio).abs())
        })
        .fold(0.0, f64::max)
}

/// Jump-in-cycle against cycle by cycle on the imposed-stress plate (SPEC §4).
pub fn jump_against_cycles(diameter: f64, stress: f64) -> Vec<Check> {
    let r = references().jump;
    let mut case = stress_plate();
    case.geometry.diameter = diameter;
    case.geometry.thickness = diameter;
    case.loading.amplitude = stress;
    case.solver.jump = true;
    let jumped = simulate(&case);
    case.solver.jump = false;
    let cycles = simulate(&case);
    let label = format!(
        "jump vs cycle by cycle, {} MPa, d = {}",
        stress / 1e6,
        mm(diameter)
    );
    let (lj, lc) = (life(&jumped), life(&cycles));
    let reference_at_stop = cycles_to_stiffness(&cycles.history, 0.5).unwrap_or(f64::NAN);
    vec![
        Check::at_least(
            format!("{label}: solves, cycle by cycle / jumped"),
            cycles.solves as f64 / jumped.solves as f64,
            r.min_solve_ratio,
            format!("{} / {} solves", cycles.solves, jumped.solves),
        ),
        Check::relative(
            format!("{label}: life"),
            lj,
            reference_at_stop,
            r.life_tolerance,
            "vs cycle by cycle",
        ),
        Check::at_most(
            format!("{label}: stiffness curve, largest difference"),
            curve_difference(&jumped.history, &cycles.history),
            r.curve_tolerance,
            format!("≤ {} %", r.curve_tolerance * 100.0),
            format!("at every jumped row, life cycle by cycle {lc:.1}"),
        ),
    ]
}

/// The centre-cracked plate of SPEC §5 (80 x 120 mm, 1.25 MPa) with
/// crack half-length `a0` and disc diameter `d`.
pub fn centre_cracked_plate(a0: f64, d: f64) -> Case {
    let mut case = stress_plate();
    case.geometry.height = 0.120;
    case.geometry.diameter = d;
    case.geometry.thickness = d;
    case.geometry.crack_half_length = Some(a0);
    case
}

/// Static K-calibration against Tada (SPEC §5) at each diameter; with two
/// or more diameters, the largest error must shrink with d.
pub fn kcal(diameters: &[f64]) -> Vec<Check> {
    let r = references().kcal;
    let mut checks = Vec::new();
    let mut worst = Vec::new();
    for &d in diameters {
        let rows = crate::kcal::calibrate(&centre_cracked_plate(r.crack_lengths[0], d))
            .expect("kcal runs");
        let tol = if d <= 0.001 + 1e-12 {
            r.tolerance_d1
        } else {
            r.tolerance_d2
        };
        let mut max_err = 0.0f64;
        for (k, &a) in r.crack_lengths.iter().enumerate() {
            let Some(row) = rows.iter().find(|row| (row.a - a).abs() < 1e-9) else {
                checks.push(Check::new(
                    format!("kcal d = {}: a = {} mm", mm(d), a * 1e3),
                    f64::NAN,
                    1.0,
                    "row".into(),
                    Gate::Pass(false),
                    "no row at this a",
                ));
                continue;
            };
            let ratio = row.k_lattice / row.k_tada;
            max_err = max_err.max((ratio - 1.0).abs());
            let note = if (d - 0.002).abs() < 1e-12 {
                format!("independent implementation: {}", r.independent_d2[k])
            } else {
                String::new()
            };
            checks.push(Check::relative(
                format!(
                    "K-calibration, d = {}, a = {} mm: K / K_Tada",
                    mm(d),
                    a * 1e3
                ),
                ratio,
                1.0,
                tol,
                note,
            ));
        }
        worst.push((d, max_err));
    }
    worst.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let [(d1, e1), (d2, e2), ..] = worst[..] {
        checks.push(Check::new(
            format!(
                "K-calibration: largest error shrinks from d = {} to {}",
                mm(d2),
                mm(d1)
            ),
            e1,
            e2,
            format!("< {e2:.4}"),
            Gate::Pass(e1 < e2),
            "largest |K/K_Tada - 1| over the checked a",
        ));
    }
    checks
}

/// The first cycle at which the crack length of `history` reaches `a`.
fn cycles_to_crack(history: &[HistoryRow], a: f64) -> Option<u64> {
    history
        .iter()
        .find(|r| r.crack_length >= a - 1e-9)
        .map(|r| r.cycle)
}

/// The stiffness ratio of the last row at or before cycle `n`.
fn stiffness_at(history: &[HistoryRow], n: u64) -> f64 {
    history
        .iter()
        .take_while(|r| r.cycle <= n)
        .last()
        .map_or(f64::NAN, |r| r.stiffness_ratio)
}

/// Crack growth on the centre-cracked plate (SPEC §5): the path, the two
/// tips, ΔK from the damage path against Tada, a(N) against Paris, and the
/// stiffness, each next to what the independent implementation measured.
pub fn crack_growth(a0: f64, d: f64, until: f64) -> Vec<Check> {
    let r = references().crack_growth;
    let mut case = centre_cracked_plate(a0, d);
    case.paris = Some(crate::case::Paris {
        c: 3e-10,
        m: 1.03,
        threshold: None,
        toughness: None,
    });
    case.stop.crack_length = Some(until);
    case.stop.max_cycles = 2000;
    let result = simulate(&case);
    let model = crate::model::Model::from_case(&case).expect("model");
    let line = model.crack;
    let dy = crate::lattice::row_spacing(d);
    let gap_y = 0.5
        * (model.lattice.particles.y[model.lattice.row(line.lower as usize)[0].idx()]
            + model.lattice.particles.y[model.lattice.row(line.lower as usize + 1)[0].idx()]);
    let label = format!("crack growth a0 = {} mm, d = {}", a0 * 1e3, mm(d));
    let mut checks = Vec::new();
    // Path: every rupture within one row spacing of the crack's gap.
    let worst_row = result
        .ruptures
        .iter()
        .map(|e| (e.y - gap_y).abs() / dy)
        .fold(0.0, f64::max);
    let on_gap = result
        .ruptures
        .iter()
        .filter(|e| (e.y - gap_y).abs() < 1e-9)
        .count();
    checks.push(Check::at_most(
        format!("{label}: largest rupture offset from the crack's row gap (row spacings)"),
        worst_row,
        r.max_row_offset,
        format!("≤ {}", r.max_row_offset),
        format!(
            "{} ruptures, {on_gap} on the gap, to a = {} mm",
            result.ruptures.len(),
            until * 1e3
        ),
    ));
    // Tips in step: left and right extents of the broken contacts on the gap.
    let n = model.lattice.contacts.len();
    let mut broken = model.initial_state().broken;
    let mut worst_tip = 0.0f64;
    for e in &result.ruptures {
        broken[e.contact.idx()] = true;
        let (mut left, mut right) = (0.0f64, 0.0f64);
        for c in 0..n {
            let id = crate::ids::ContactId::from_usize(c);
            if broken[c] && line.crosses(&model.lattice, id) {
                let x = model.lattice.midpoint(id)[0] - line.centre_x;
                left = left.max(-x);
                right = right.max(x);
            }
        }
        worst_tip = worst_tip.max((right - left).abs() / (0.5 * d));
    }
    checks.push(Check::at_most(
        format!("{label}: largest difference of the two tips (contacts)"),
        worst_tip,
        r.max_tip_offset,
        format!("≤ {}", r.max_tip_offset),
        "after every rupture",
    ));
    // ΔK from the damage path against Tada at the crack length before the rupture.
    let ratios: Vec<(f64, f64)> = result
        .ruptures
        .iter()
        .filter(|e| (e.y - gap_y).abs() < 1e-9)
        .map(|e| {
            let a = (e.x - line.centre_x).abs() - 0.25 * d;
            (
                a,
                e.delta_k / theory::tada(case.loading.amplitude, a, case.geometry.width),
            )
        })
        .collect();
    for (lo, hi, independent) in [(0.0, 0.0175, "1.07-1.41"), (0.018, 1.0, "1.6-2")] {
        let sel: Vec<f64> = ratios
            .iter()
            .filter(|(a, _)| *a >= lo && *a < hi)
            .map(|x| x.1)
            .collect();
        if sel.is_empty() {
            continue;
        }
        let (mn, mx) = sel
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
        checks.push(Check::info(
            format!(
                "{label}: ΔK / K_Tada, {} <= a < {} mm (min; max in note)",
                lo * 1e3,
                (hi * 1e3).min(40.0)
            ),
            mn,
            1.0,
            format!("max {mx:.3}; independent implementation {independent}"),
        ));
    }
    // a(N) against the Paris law integrated with Tada's K.
    for target in [0.020, 0.0205, 0.030] {
        if target > until + 1e-12 {
            continue;
        }
        let paris = theory::paris_cycles(
            3e-10,
            1.03,
            case.loading.amplitude,
            case.geometry.width,
            a0,
            target,
        );
        let got = cycles_to_crack(&result.history, target).map_or(f64::NAN, |n| n as f64);
        let independent = match (
            (a0 * 1e3).round() as i64,
            (target * 1e4).round() as i64,
            (d * 1e3).round() as i64,
        ) {
            (10, 205, 2) => format!(
                "; independent implementation {}",
                r.independent_a0_10mm_cycles_to_20_5mm
            ),
            (5, 205, 2) => format!(
                "; independent implementation ≈{}",
                r.independent_a0_5mm_cycles_to_20_5mm
            ),
            (10, 205, 1) => format!(
                "; independent implementation {} to 20.2 mm",
                r.independent_d1_a0_10mm_cycles_to_20_2mm
            ),
            _ => String::new(),
        };
        checks.push(Check::info(
            format!(
                "{label}: cycles to a = {} mm (theory: Paris with Tada's K)",
                target * 1e3
            ),
            got,
            paris,
            format!("{:.2} x Paris{independent}", got / paris),
        ));
    }
    if let Some(first) = result.ruptures.first() {
        let note = if (a0 - 0.005).abs() < 1e-12 && (d - 0.002).abs() < 1e-12 {
            format!(
                "independent implementation {}",
                r.independent_a0_5mm_first_rupture
            )
        } else {
            String::new()
        };
        checks.push(Check::info(
            format!("{label}: first rupture (cycle)"),
            first.cycle as f64,
            f64::NAN,
            note,
        ));
    }
    for (n, independent) in [
        (
            100,
            if (a0 - 0.01).abs() < 1e-12 {
                Some(r.independent_a0_10mm_stiffness_100)
            } else {
                None
            },
        ),
        (
            200,
            if (a0 - 0.01).abs() < 1e-12 {
                Some(r.independent_a0_10mm_stiffness_200)
            } else if (a0 - 0.005).abs() < 1e-12 {
                Some(r.independent_a0_5mm_stiffness_200)
            } else {
                None
            },
        ),
    ] {
        if result.cycles() >= n {
            checks.push(Check::info(
                format!("{label}: stiffness ratio at N = {n}"),
                stiffness_at(&result.history, n),
                f64::NAN,
                independent.map_or(String::new(), |v| format!("independent implementation {v}")),
            ));
        }
    }
    checks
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
    ];
    if full {
        entries.push(Box::new(|| jump_against_cycles(0.002, 1.25e6)));
        entries.push(Box::new(|| crack_growth(0.005, 0.002, 0.030)));
        entries.push(Box::new(|| crack_growth(0.010, 0.001, 0.0205)));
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
