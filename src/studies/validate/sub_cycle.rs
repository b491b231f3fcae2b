//! Crack growth with the crack rules at the failure points inside a cycle
//! (`solver.within_cycle = "events"`, SPEC §4a): the cycles to a given
//! crack length converge as d shrinks, to the Paris-integrated value within
//! 10 %, and the crack stays on its row.
//!
//! One run is one sample: where several tips are near D = 1 together, a
//! change at the solver's rounding decides which breaks first, and the
//! cycle at which the crack passes 20 mm moves by a few. Each d is
//! therefore run at the amplitude times `1 + k · 1e-12`, k = 0 … runs - 1,
//! and the mean is compared.

use super::crack::{cycles_to_crack, growth_plate, row_offsets};
use super::{mm, paris_of, references, simulate, Check};
use crate::drive::within_cycle::WithinCycle;

/// The mean cycles from a0 = 10 mm to a = 20 mm with events at each `(d,
/// runs)`, against Paris with Tada's K within 10 % (gated); every rupture
/// within one row spacing of the crack's gap (gated); and, with three d or
/// more, the change of the mean between the two finest smaller than the
/// change before (gated).
pub fn events_convergence(runs: &[(f64, usize)]) -> Vec<Check> {
    let (a0, target) = (0.010, 0.020);
    let r = references().crack_growth;
    let mut checks = Vec::new();
    let mut means = Vec::new();
    for &(d, n) in runs {
        let mut cycles = Vec::new();
        let mut worst_row = 0.0f64;
        let mut off_gap = 0;
        let paris = paris_of(&growth_plate(a0, d, target), a0, target);
        for k in 0..n {
            let mut case = growth_plate(a0, d, target);
            case.loading.amplitude *= 1.0 + k as f64 * 1e-12;
            case.solver.substeps.mode = WithinCycle::Events;
            let result = simulate(&case);
            for rows in row_offsets(&case, &result.ruptures) {
                worst_row = worst_row.max(rows);
                off_gap += usize::from(rows > 0.0);
            }
            cycles.push(cycles_to_crack(&result.history, target).map_or(f64::NAN, |n| n as f64));
        }
        let mean = cycles.iter().sum::<f64>() / cycles.len() as f64;
        let listed = cycles
            .iter()
            .map(|c| format!("{c}"))
            .collect::<Vec<_>>()
            .join(", ");
        let label = format!("crack growth with events, a0 = 10 mm, d = {}", mm(d));
        checks.push(Check::relative(
            format!("{label}: mean cycles to a = 20 mm over {n} runs (Paris with Tada's K)"),
            mean,
            paris,
            0.10,
            format!("{:.3} x Paris; runs: {listed}", mean / paris),
        ));
        checks.push(Check::at_most(
            format!("{label}: largest rupture offset from the crack's row gap (row spacings)"),
            worst_row,
            r.max_row_offset,
            format!("≤ {}", r.max_row_offset),
            format!("{off_gap} ruptures off the gap in {n} runs"),
        ));
        means.push((d, mean, paris));
    }
    if means.len() > 2 {
        let listed = means
            .iter()
            .map(|(d, m, p)| format!("{}: {m:.2} ({:+.1} %)", mm(*d), 100.0 * (m / p - 1.0)))
            .collect::<Vec<_>>()
            .join(", ");
        let k = means.len();
        let last = (means[k - 1].1 - means[k - 2].1).abs();
        let before = (means[k - 2].1 - means[k - 3].1).abs();
        checks.push(Check::at_most(
            "crack growth with events: change of the mean between the two finest d over the change before"
                .to_string(),
            last / before,
            1.0,
            "≤ 1".to_string(),
            format!("by d: {listed}"),
        ));
    }
    checks
}
