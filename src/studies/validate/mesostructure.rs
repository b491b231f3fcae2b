//! The mesostructure (SPEC §11) in the elastic state: the effective
//! modulus of the plate with aggregates 3 × stiffer than the matrix at 40 %
//! of the area, against the 2D Hashin-Shtrikman bounds, as d shrinks.

use super::{mm, Check};
use crate::case::Case;
use crate::mesostructure::aggregates::{AggregateSpec, PhaseFactors};
use crate::mesostructure::Mesostructure;
use crate::studies::fixtures::strain_plate;
use crate::studies::scatter::LifeStats;
use crate::theory;

/// The uncracked plate under imposed strain at disc diameter `d` with
/// aggregates of 4-16 mm at 40 % of the area, `stiffer` × the matrix's
/// Young's modulus (seed 1: the same placement at every d).
pub fn two_phase_plate(d: f64, stiffer: f64) -> Case {
    let mut case = strain_plate();
    case.geometry.diameter = d;
    case.geometry.thickness = d;
    let one = PhaseFactors {
        young: 1.0,
        damage_c: 1.0,
        paris_c: 1.0,
    };
    case.mesostructure = Some(Mesostructure {
        seed: 1,
        fields: Vec::new(),
        aggregates: Some(AggregateSpec {
            fraction: 0.4,
            min_size: 0.004,
            max_size: 0.016,
            phase: PhaseFactors {
                young: stiffer,
                ..one
            },
            alpha: None,
            beta: None,
            itz: one,
        }),
    });
    case
}

/// `(E_eff / E_m, the lattice's aggregate fraction)` of the two-phase plate
/// at `d`: the undamaged reactions with and without the aggregates (the
/// same strain, the same free edges), and the share of its discs in
/// aggregates.
pub fn effective_modulus(d: f64, stiffer: f64) -> (f64, f64) {
    let two = two_phase_plate(d, stiffer);
    let mut one = two.clone();
    one.mesostructure = None;
    let (model, with) = super::specimens::elastic(&two);
    let (_, without) = super::specimens::elastic(&one);
    let phase = model.factors.aggregate.unwrap_or_default();
    let f = phase.iter().filter(|p| **p).count() as f64 / phase.len() as f64;
    (with.history[0].response / without.history[0].response, f)
}

/// The effective modulus at each of `diameters` (halving; info), and its
/// extrapolation d → 0 from the two finest inside the Hashin-Shtrikman
/// bounds (gated). A contact joining an aggregate disc to a matrix disc has
/// the matrix's modulus, so each aggregate's stiff part is short of its disc
/// area by a layer of order d along its boundary: the error is first order
/// in d, and the extrapolation is Richardson's of order 1 (with three or
/// more diameters, of the observed order, which is reported).
pub fn two_phase_modulus(diameters: &[f64]) -> Vec<Check> {
    let mut checks = Vec::new();
    let mut values = Vec::new();
    let mut fraction = 0.0;
    for &d in diameters {
        let (e, f) = effective_modulus(d, 3.0);
        let (lo, hi) = theory::hashin_shtrikman_2d(1.0, 3.0, f, 1.0 / 3.0);
        checks.push(Check::info(
            format!("aggregates 3 × E at 40 %, d = {}: E_eff/E_m", mm(d)),
            e,
            f64::NAN,
            format!("disc fraction {f:.4}; Hashin-Shtrikman {lo:.4} … {hi:.4}"),
        ));
        values.push(e);
        fraction = f;
    }
    let n = values.len();
    if n < 2 {
        return checks;
    }
    let (coarse, fine) = (values[n - 2], values[n - 1]);
    let order = if n >= 3 {
        let p = ((values[n - 2] - values[n - 3]) / (fine - coarse))
            .abs()
            .log2();
        checks.push(Check::info(
            "aggregates 3 × E at 40 %: observed order of E_eff/E_m in d",
            p,
            1.0,
            "the phase boundary's layer of matrix contacts: first order",
        ));
        p
    } else {
        1.0
    };
    let extrapolated = fine + (fine - coarse) / (2f64.powf(order) - 1.0);
    let (lo, hi) = theory::hashin_shtrikman_2d(1.0, 3.0, fraction, 1.0 / 3.0);
    let label =
        format!("aggregates 3 × E at 40 %: E_eff/E_m extrapolated to d → 0 (order {order:.2})");
    let note = format!("disc fraction {fraction:.4} at the finest d");
    checks.push(Check::at_least(
        format!("{label}, above the lower Hashin-Shtrikman bound"),
        extrapolated,
        lo,
        note.clone(),
    ));
    checks.push(Check::at_most(
        format!("{label}, below the upper Hashin-Shtrikman bound"),
        extrapolated,
        hi,
        format!("≤ {hi:.4}"),
        note,
    ));
    checks
}

/// The centre-cracked plate (a0 = 10 mm, d = 2 mm, the article's Paris law)
/// with aggregates of 4-12 mm at 30 % of the area, 3 × the matrix's E, 1/100
/// of its damage C and 1/10 of its Paris c, an ITZ four times as
/// damageable, placed from `seed`.
pub fn cracked_plate_with_aggregates(seed: u64) -> Case {
    let mut case = crate::studies::fixtures::centre_cracked_plate(0.010, 0.002);
    case.paris = Some(crate::studies::fixtures::ARTICLE_PARIS);
    case.stop.crack_length = Some(0.020);
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 2000;
    case.mesostructure = Some(Mesostructure {
        seed,
        fields: Vec::new(),
        aggregates: Some(AggregateSpec {
            fraction: 0.3,
            min_size: 0.004,
            max_size: 0.012,
            phase: PhaseFactors {
                young: 3.0,
                damage_c: 0.01,
                paris_c: 0.1,
            },
            alpha: None,
            beta: None,
            itz: PhaseFactors {
                young: 1.0,
                damage_c: 4.0,
                paris_c: 1.0,
            },
        }),
    });
    case
}

/// Crack growth through aggregates over `seeds` (info): the cycles to
/// a = 20 mm (mean, std of ln N), the share of the ruptures off the crack's
/// row gap, and their RMS distance from it, in d.
pub fn crack_through_aggregates(seeds: &[u64]) -> Vec<Check> {
    let d = 0.002;
    let mut lives = LifeStats {
        values: Vec::new(),
        members: seeds.len(),
        lives: Vec::new(),
    };
    let (mut off, mut offset) = (Vec::new(), Vec::new());
    for &seed in seeds {
        let case = cracked_plate_with_aggregates(seed);
        let model = crate::model::Model::from_case(&case)
            .unwrap_or_else(|e| unreachable!("the validation case builds: {e}"));
        let result = super::simulate(&case);
        let gap_y = model.crack.y(&model.lattice);
        if let Some(row) = result
            .history
            .iter()
            .find(|r| r.crack_length >= 0.020 - 1e-9)
        {
            lives.lives.push(row.cycle as f64);
        }
        let n = result.ruptures.len().max(1) as f64;
        off.push(
            result
                .ruptures
                .iter()
                .filter(|e| (e.y - gap_y).abs() > 1e-9)
                .count() as f64
                / n,
        );
        offset.push(
            (result
                .ruptures
                .iter()
                .map(|e| ((e.y - gap_y) / d).powi(2))
                .sum::<f64>()
                / n)
                .sqrt(),
        );
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let label = format!(
        "crack through aggregates (30 %, a0 = 10 mm, d = 2 mm), {} seeds",
        seeds.len()
    );
    let paris = theory::paris_cycles(3e-10, 1.03, 1.25e6, 0.080, 0.010, 0.020);
    vec![
        Check::info(
            format!("{label}: mean cycles to a = 20 mm (theory: Paris-Tada, homogeneous)"),
            lives.mean(),
            paris,
            format!("{} of {} reached it", lives.lives.len(), seeds.len()),
        ),
        Check::info(
            format!("{label}: std of ln N to a = 20 mm"),
            lives.std_ln(),
            f64::NAN,
            "",
        ),
        Check::info(
            format!("{label}: share of the ruptures off the crack's row gap (mean)"),
            mean(&off),
            0.0,
            "0 for the homogeneous plate",
        ),
        Check::info(
            format!("{label}: RMS distance of the ruptures from the row gap, d (mean)"),
            mean(&offset),
            0.0,
            "",
        ),
    ]
}
