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
//!
//! Both schemes are also set against the law their rules integrate: each
//! rupture's Paris rate `c ΔK^m` uses the lattice's ΔK from the damage
//! path, and summing `da / (c ΔK^m)` along each tip gives the cycles that
//! law allows ([`own_paris`]). With the damage resolved inside the cycles
//! the crack follows it; with the damage held a tip reaches D = 1 late and
//! waits.

use super::crack::{cycles_to_crack, growth_plate, row_offsets};
use super::{mm, paris_of, references, simulate, Check};
use crate::case::Case;
use crate::drive::within_cycle::WithinCycle;
use crate::fracture::growth::{advance_length, Rupture};
use crate::laws::paris::DeltaK;

/// How a convergence study integrates the cycles and where its ΔK comes
/// from.
#[derive(Copy, Clone, Debug)]
pub struct Scheme {
    /// Within the cycle: events or resolved.
    pub mode: WithinCycle,
    /// The substep tolerance (None: the case's, the jump's damage
    /// tolerance).
    pub tolerance: Option<f64>,
    /// `paris.delta_k`.
    pub delta_k: DeltaK,
}

impl Scheme {
    /// Events, ΔK from the damage path (the defaults).
    pub const EVENTS: Self = Self {
        mode: WithinCycle::Events,
        tolerance: None,
        delta_k: DeltaK::DamagePath,
    };

    /// Resolved at `tolerance`, ΔK from the elastic release.
    pub fn resolved_elastic(tolerance: f64) -> Self {
        Self {
            mode: WithinCycle::Resolved,
            tolerance: Some(tolerance),
            delta_k: DeltaK::Elastic,
        }
    }

    fn label(&self) -> String {
        let dk = match self.delta_k {
            DeltaK::DamagePath => "",
            DeltaK::Elastic => ", elastic ΔK",
        };
        match (self.mode, self.tolerance) {
            (WithinCycle::Resolved, Some(t)) => format!("resolved (tolerance {t}){dk}"),
            (WithinCycle::Resolved, None) => format!("resolved{dk}"),
            (WithinCycle::Events, _) => format!("with events{dk}"),
            (WithinCycle::Held, _) => format!("held{dk}"),
        }
    }

    fn apply(&self, case: &mut Case) {
        case.solver.substeps.mode = self.mode;
        if let Some(t) = self.tolerance {
            case.solver.substeps.tolerance = t;
        }
        if let Some(p) = case.paris.as_mut() {
            p.delta_k = Some(self.delta_k);
        }
    }
}

/// The mean cycles from a0 = 10 mm to a = 20 mm with `scheme` at each
/// `(d, runs)`, against Paris with Tada's K within 10 % (gated); every
/// rupture within one row spacing of the crack's gap (gated); and, with
/// three d or more, the change of the mean between the two finest smaller
/// than the change before (gated); each tip's cycles against Paris with
/// the ΔK of its ruptures ([`own_paris`], info).
pub fn convergence_in_d(scheme: Scheme, runs: &[(f64, usize)]) -> Vec<Check> {
    let (a0, target) = (0.010, 0.020);
    let r = references().crack_growth;
    let mut checks = Vec::new();
    let mut means = Vec::new();
    for &(d, n) in runs {
        let mut cycles = Vec::new();
        let mut worst_row = 0.0f64;
        let mut off_gap = 0;
        let mut tips = (0.0, 0.0);
        let paris = paris_of(&growth_plate(a0, d, target), a0, target);
        for k in 0..n {
            let mut case = growth_plate(a0, d, target);
            case.loading.amplitude *= 1.0 + k as f64 * 1e-12;
            scheme.apply(&mut case);
            let result = simulate(&case);
            for rows in row_offsets(&case, &result.ruptures) {
                worst_row = worst_row.max(rows);
                off_gap += usize::from(rows > 0.0);
            }
            cycles.push(cycles_to_crack(&result.history, target).map_or(f64::NAN, |n| n as f64));
            let centre = 0.5 * case.geometry.width;
            let (m, p) =
                own_paris(&result.ruptures, centre, d, target).unwrap_or((f64::NAN, f64::NAN));
            tips = (tips.0 + m / n as f64, tips.1 + p / n as f64);
        }
        let mean = mean(&cycles);
        let listed = cycles
            .iter()
            .map(|c| format!("{c}"))
            .collect::<Vec<_>>()
            .join(", ");
        let label = format!("crack growth {}, a0 = 10 mm, d = {}", scheme.label(), mm(d));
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
        checks.push(Check::info(
            format!("{label}: each tip's cycles to 20 mm against Paris with its ruptures' ΔK"),
            tips.0,
            tips.1,
            format!("{:.3} x; Paris with Tada's K: {paris:.1}", tips.0 / tips.1),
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
            format!(
                "crack growth {}: change of the mean between the two finest d over the change before",
                scheme.label()
            ),
            last / before,
            1.0,
            "≤ 1".to_string(),
            format!("by d: {listed}"),
        ));
    }
    checks
}

/// Each tip's growth to `a1` against the Paris law with the lattice's own
/// ΔK: for the tips left and right of `centre`, the cycle of the last
/// rupture that advanced the tip to at most `a1` from the centre, and the
/// sum over those advancing ruptures of `da / (c ΔK^m)` (the events'
/// `dadn`), `da = d/2` (the centre crack's cos ψ = 1). Ruptures behind a
/// tip (face contacts) do not advance it and are left out. Means over the
/// two tips; None unless both have advanced.
pub fn own_paris(ruptures: &[Rupture], centre: f64, d: f64, a1: f64) -> Option<(f64, f64)> {
    let mut measured = Vec::new();
    let mut predicted = Vec::new();
    for side in [-1.0, 1.0] {
        let (mut reach, mut last, mut time) = (0.0f64, None, 0.0);
        for r in ruptures {
            let from_centre = (r.x - centre) * side;
            if from_centre > reach + 1e-9 && from_centre <= a1 + 1e-9 {
                reach = from_centre;
                last = Some(r.cycle as f64);
                time += advance_length(d, 1.0) / r.dadn;
            }
        }
        measured.push(last?);
        predicted.push(time);
    }
    Some((mean(&measured), mean(&predicted)))
}

/// Crack growth with the damage resolved inside the cycles
/// (`solver.within_cycle = "resolved"`) against the crack law it
/// integrates: a0 = 10 mm to 20 mm at `d`, for each `(substep tolerance,
/// runs)`, each tip's cycles against the Paris law with the lattice's own
/// ΔK ([`own_paris`]; mean over the runs within 10 %, gated), that law's
/// cycles against Paris with Tada's K (info: the lattice's ΔK from the
/// damage path runs above Tada's), and the excess by tolerance (info).
pub fn resolved_own_paris(d: f64, tolerances: &[(f64, usize)]) -> Vec<Check> {
    let (a0, target) = (0.010, 0.020);
    let mut checks = Vec::new();
    let mut excess = Vec::new();
    let case0 = growth_plate(a0, d, target);
    let centre = 0.5 * case0.geometry.width;
    let tada = paris_of(&case0, a0, target);
    for &(tolerance, n) in tolerances {
        let (mut measured, mut predicted) = (Vec::new(), Vec::new());
        for k in 0..n {
            let mut case = growth_plate(a0, d, target);
            case.loading.amplitude *= 1.0 + k as f64 * 1e-12;
            case.solver.substeps.mode = WithinCycle::Resolved;
            case.solver.substeps.tolerance = tolerance;
            if let Some(p) = case.paris.as_mut() {
                p.delta_k = Some(DeltaK::DamagePath);
            }
            let result = simulate(&case);
            let (m, p) =
                own_paris(&result.ruptures, centre, d, target).unwrap_or((f64::NAN, f64::NAN));
            measured.push(m);
            predicted.push(p);
        }
        let (m, p) = (mean(&measured), mean(&predicted));
        let listed = measured
            .iter()
            .zip(&predicted)
            .map(|(m, p)| format!("{m:.1}/{p:.1}"))
            .collect::<Vec<_>>()
            .join(", ");
        let label = format!(
            "resolved crack growth, damage-path ΔK, a0 = 10 mm, d = {}, substep tolerance {tolerance}",
            mm(d)
        );
        checks.push(Check::relative(
            format!(
                "{label}: each tip's cycles to 20 mm over {n} runs (Paris with the lattice's ΔK)"
            ),
            m,
            p,
            0.10,
            format!("{:.3} x; runs (cycles/own Paris): {listed}", m / p),
        ));
        checks.push(Check::info(
            format!("{label}: Paris with the lattice's ΔK against Paris with Tada's K (cycles)"),
            p,
            tada,
            "the damage path's ΔK runs above Tada's",
        ));
        excess.push((tolerance, m / p - 1.0));
    }
    if excess.len() > 1 {
        let listed = excess
            .iter()
            .map(|(t, e)| format!("{t}: {:+.1} %", 100.0 * e))
            .collect::<Vec<_>>()
            .join(", ");
        let (first, last) = (excess[0].1, excess[excess.len() - 1].1);
        checks.push(Check::info(
            "resolved crack growth, damage-path ΔK: excess over the lattice's Paris, finest tolerance (theory: coarsest)"
                .to_string(),
            last,
            first,
            format!("by tolerance: {listed}; three runs each, so within a few % of sampling"),
        ));
    }
    checks
}

/// The mean of `v`.
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::ids::ContactId;

    fn rupture(cycle: u64, x: f64, dadn: f64) -> Rupture {
        Rupture {
            cycle,
            contact: ContactId::from_usize(0),
            x,
            y: 0.06,
            crack_length: 0.0,
            delta_g: 0.0,
            delta_k: 0.0,
            dadn,
        }
    }

    #[test]
    fn own_paris_by_hand() {
        // d = 2 mm: da = 1 mm. Left tip: advances at cycle 5 (dadn 1e-4:
        // 10 cycles) and 9 (2e-4: 5 cycles); a face contact behind it
        // breaks at cycle 6 (it would add 1000). Right tip: cycle 4 (10
        // cycles); its rupture beyond a1 = 20 mm is left out.
        let c = 0.04;
        let ruptures = [
            rupture(4, c + 0.0105, 1e-4),
            rupture(5, c - 0.0105, 1e-4),
            rupture(6, c - 0.009, 1e-6),
            rupture(9, c - 0.011, 2e-4),
            rupture(12, c + 0.021, 1e-4),
        ];
        let (measured, predicted) = own_paris(&ruptures, c, 0.002, 0.020).unwrap();
        assert!((measured - 6.5).abs() < 1e-12);
        assert!((predicted - 12.5).abs() < 1e-9);
        // One tip only: no figure.
        assert!(own_paris(&ruptures[..1], c, 0.002, 0.020).is_none());
    }
}
