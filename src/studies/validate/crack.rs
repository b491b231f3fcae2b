//! Validation of the centre-cracked plate (SPEC §5): K-calibration against
//! Tada and fatigue crack growth next to the independent figures.

use super::{mm, paris_of, references, simulate, Check, Gate};
use crate::case::Case;
use crate::drive::history::HistoryRow;
use crate::fracture::growth::Rupture;
use crate::studies::fixtures::{centre_cracked_plate, ARTICLE_PARIS};
use crate::theory;

/// Static K-calibration against Tada (SPEC §5) at each diameter; with two
/// or more diameters, the largest error must shrink with d.
pub fn kcal(diameters: &[f64]) -> Vec<Check> {
    let r = references().kcal;
    let mut checks = Vec::new();
    let mut worst = Vec::new();
    for &d in diameters {
        let rows = crate::studies::kcal::calibrate(&centre_cracked_plate(r.crack_lengths[0], d))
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
pub(super) fn cycles_to_crack(history: &[HistoryRow], a: f64) -> Option<u64> {
    history
        .iter()
        .find(|r| r.crack_length >= a - 1e-9)
        .map(|r| r.cycle)
}

/// The centre-cracked plate (a0, d) with the article's Paris law, run
/// until the crack reaches `until` (at most 2000 cycles).
pub(super) fn growth_plate(a0: f64, d: f64, until: f64) -> Case {
    let mut case = centre_cracked_plate(a0, d);
    case.paris = Some(ARTICLE_PARIS);
    case.stop.crack_length = Some(until);
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 2000;
    case
}

/// Each rupture's distance from the crack's row gap in row spacings (to
/// 1e-6 of one), for `case`'s lattice.
pub(super) fn row_offsets(case: &Case, ruptures: &[Rupture]) -> Vec<f64> {
    let model = crate::model::Model::from_case(case).expect("model");
    let gap_y = model.crack.y(&model.lattice);
    let dy = crate::lattice::row_spacing(case.geometry.diameter);
    ruptures
        .iter()
        .map(|e| ((e.y - gap_y).abs() / dy * 1e6).round() / 1e6)
        .collect()
}

/// The last row at or before cycle `n`.
fn row_at(history: &[HistoryRow], n: u64) -> Option<&HistoryRow> {
    history.iter().take_while(|r| r.cycle <= n).last()
}

/// The stiffness ratio of the last row at or before cycle `n`.
fn stiffness_at(history: &[HistoryRow], n: u64) -> f64 {
    row_at(history, n).map_or(f64::NAN, |r| r.stiffness_ratio)
}

/// Crack growth on the centre-cracked plate (SPEC §5): the path, the two
/// tips, ΔK from the damage path against Tada, a(N) against Paris, and the
/// stiffness, each next to what the independent implementation measured.
///
/// The path, the tips and a(N) against Paris to 20 mm are gated for the
/// reference case (a0 = 10 mm to 20.5 mm, at every d); longer cracks
/// are reported. The Paris gate is ±20 %: the lattice's ΔK from the damage
/// path runs 1.1-1.5 × Tada's (faster growth), and a rupture waits for the
/// first whole cycle at which the tip is at D = 1 with N_c past its Paris
/// time (slower growth, by up to one cycle in ceil(T_P) at each rupture).
pub fn crack_growth(a0: f64, d: f64, until: f64) -> Vec<Check> {
    let reference = (a0 - 0.010).abs() < 1e-12;
    let gated = reference && until <= 0.0205 + 1e-12;
    let r = references().crack_growth;
    let case = growth_plate(a0, d, until);
    let result = simulate(&case);
    let model = crate::model::Model::from_case(&case).expect("model");
    let line = model.crack;
    let gap_y = line.y(&model.lattice);
    let label = format!("crack growth a0 = {} mm, d = {}", a0 * 1e3, mm(d));
    let mut checks = Vec::new();
    // Path: every rupture within one row spacing of the crack's gap.
    let worst_row = row_offsets(&case, &result.ruptures)
        .into_iter()
        .fold(0.0, f64::max);
    let on_gap = result
        .ruptures
        .iter()
        .filter(|e| (e.y - gap_y).abs() < 1e-9)
        .count();
    checks.push(bounded(
        gated,
        format!("{label}: largest rupture offset from the crack's row gap (row spacings)"),
        worst_row,
        r.max_row_offset,
        &format!(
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
            let id = crate::lattice::ids::ContactId::from_usize(c);
            if broken[c] && line.crosses(&model.lattice, id) {
                let x = model.lattice.midpoint(id)[0] - line.centre_x;
                left = left.max(-x);
                right = right.max(x);
            }
        }
        // A whole number of contacts (midpoints d/2 apart), up to round-off.
        worst_tip = worst_tip.max(((right - left).abs() / (0.5 * d)).round());
    }
    checks.push(bounded(
        gated,
        format!("{label}: largest difference of the two tips (contacts)"),
        worst_tip,
        r.max_tip_offset,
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
        let paris = paris_of(&case, a0, target);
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
        let name = format!(
            "{label}: cycles to a = {} mm (theory: Paris with Tada's K)",
            target * 1e3
        );
        let note = format!("{:.2} x Paris{independent}", got / paris);
        checks.push(if reference && (target - 0.020).abs() < 1e-12 {
            Check::relative(name, got, paris, r.paris_tolerance, note)
        } else {
            Check::info(name, got, paris, note)
        });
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

/// A bound that gates the reference case and is reported elsewhere
/// (with the bound in the note).
fn bounded(gated: bool, name: String, measured: f64, bound: f64, note: &str) -> Check {
    if gated {
        Check::at_most(name, measured, bound, format!("≤ {bound}"), note)
    } else {
        Check::info(
            name,
            measured,
            f64::NAN,
            format!("{note}; ≤ {bound} gated at a0 = 10 mm (to 20.5 mm) only"),
        )
    }
}

/// How much the cycles to a = 20.5 mm move with the load: the same plate
/// at `amplitude × f` for each factor. Each rupture waits for a whole
/// cycle at which the tip is at D = 1 past its Paris time, so a(N) of one
/// run is one sample of a threshold process; the median over a small load
/// band is the robust figure to compare across d. (With the tips' dD/dN
/// capped at D = 1, the band spread over 109-171 cycles at d = 2 mm; with
/// the law's own rate, 82-90.)
pub fn load_spread(a0: f64, d: f64, factors: &[f64]) -> Vec<Check> {
    let target = 0.0205;
    let mut cycles: Vec<f64> = factors
        .iter()
        .map(|f| {
            let mut case = growth_plate(a0, d, target);
            case.loading.amplitude *= f;
            let result = simulate(&case);
            cycles_to_crack(&result.history, target).map_or(f64::NAN, |n| n as f64)
        })
        .collect();
    let listed = cycles
        .iter()
        .map(|n| format!("{n}"))
        .collect::<Vec<_>>()
        .join(", ");
    cycles.sort_by(f64::total_cmp);
    let median = cycles[cycles.len() / 2];
    let (lo, hi) = (factors[0], factors[factors.len() - 1]);
    let paris = theory::paris_cycles(ARTICLE_PARIS.c, ARTICLE_PARIS.m, 1.25e6, 0.080, a0, target);
    vec![Check::info(
        format!(
            "crack growth a0 = {} mm, d = {}: median cycles to 20.5 mm, load x {lo}-{hi} ({} runs)",
            a0 * 1e3,
            mm(d),
            factors.len()
        ),
        median,
        paris,
        format!(
            "{:.2} x Paris; min {}, max {}; by load: {listed}",
            median / paris,
            cycles[0],
            cycles[cycles.len() - 1]
        ),
    )]
}

/// The article's Fig. 18 plates with crack growth on: the uncracked one
/// (a0 = 0) must follow the L2R theory under imposed stress (its D = 1
/// contacts are not tips and are reset), the cracked ones are reported.
pub fn fig18_stiffness(a0s: &[f64]) -> Vec<Check> {
    let tol = references().stress_plate.tolerance;
    let mut checks = Vec::new();
    for &a0 in a0s {
        let mut case = centre_cracked_plate(a0, 0.002);
        case.geometry.crack_half_length = (a0 > 0.0).then_some(a0);
        case.paris = Some(ARTICLE_PARIS);
        case.stop.max_cycles = 400;
        case.stop.crack_length = Some(0.030);
        let result = simulate(&case);
        let label = format!("Fig. 18, a0 = {} mm, d = 2 mm, crack growth on", a0 * 1e3);
        if a0 == 0.0 {
            let d = theory::stress_damage_after(
                &case.damage,
                case.loading.amplitude,
                case.material.young,
                case.loading.ratio,
                400.0,
            );
            checks.push(Check::relative(
                format!("{label}: stiffness ratio at N = 400"),
                stiffness_at(&result.history, 400),
                1.0 - d,
                tol,
                "L2R theory under imposed stress, 1 - D(400)",
            ));
        } else {
            for n in [100, 200, 400] {
                if result.cycles() >= n {
                    checks.push(Check::info(
                        format!("{label}: stiffness ratio at N = {n}"),
                        stiffness_at(&result.history, n),
                        f64::NAN,
                        format!(
                            "crack length {:.1} mm",
                            1e3 * row_at(&result.history, n).map_or(f64::NAN, |r| r.crack_length)
                        ),
                    ));
                }
            }
        }
    }
    checks
}
