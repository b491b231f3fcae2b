//! Sub-cycle resolution of the damage (SPEC §4a).
//!
//! Held (the cycle-by-cycle scheme of SPEC §3), a cycle adds to every
//! contact the ΔY of its equivalent strain at the start-of-cycle damage.
//! Where ε̄ grows as D grows (edges, crack tips, imposed stress) that
//! under-predicts a cycle whose ΔD is large. Resolved, such a cycle's load
//! rise is split into load steps `λ_1 < … < λ_K = 1`, each solved with the
//! damage reached so far; each contact adds the exact Y of its rise of ε̄
//! over the step, `C/(β+1) (ε̄_k^(β+1) - ε̄_(k-1)^(β+1))` when positive, with
//! `ε̄_k = λ_k ε̄⁺(D_(k-1))` (the structure is linear at fixed D). The steps
//! are taken in `x = λ^(β+1)`, in which a step adds the same Y at fixed
//! damage: the first is `1/K` of the rise, K the cycle's predicted largest
//! ΔD (from the start-of-cycle rates) over the tolerance, and each next one
//! is scaled by the tolerance over the largest ΔD the last step gave
//! ([`Substeps::next_step`]), so that steps shrink where damage
//! accelerates. A cycle whose predicted ΔD is within the tolerance stays
//! one solve and gives the held result bit for bit. The compressive half
//! of a cycle with R < 0 is added first, at the start-of-cycle damage.
//! With a crack law, the contacts that reach D = 1 at a step are reset or
//! break there (the run loop's crack rules, through
//! [`crate::drive::stepper::CycleEvents`]), N_c counted in fractional
//! cycles, and the rest of the rise goes on on the changed lattice.

use serde::{Deserialize, Serialize};

/// How the damage of one cycle is integrated.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WithinCycle {
    /// D held at its start-of-cycle value for the whole cycle (one solve).
    Held,
    /// Cycles whose predicted ΔD exceeds the tolerance solved in load steps.
    Resolved,
}

/// Settings of the sub-cycle resolution.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Substeps {
    /// Held or resolved. Default [`WithinCycle::Held`].
    pub mode: WithinCycle,
    /// Largest predicted ΔD of any contact in one load step, -. Default
    /// 0.02 (the jump's damage tolerance).
    pub tolerance: f64,
    /// Load steps in one cycle at most. Default 256.
    pub max_steps: u64,
}

impl Default for Substeps {
    fn default() -> Self {
        Self {
            mode: WithinCycle::Held,
            tolerance: 0.02,
            max_steps: 256,
        }
    }
}

impl Substeps {
    /// Load steps for a cycle whose largest predicted ΔD is `predicted`:
    /// 1 when held or when `predicted ≤ tolerance`, else
    /// `ceil(predicted / tolerance)`, at most `max_steps`.
    pub fn count(&self, predicted: f64) -> u64 {
        match self.mode {
            WithinCycle::Held => 1,
            WithinCycle::Resolved if predicted.is_nan() || predicted <= self.tolerance => 1,
            WithinCycle::Resolved => {
                let k = (predicted / self.tolerance).ceil();
                if k >= self.max_steps as f64 {
                    self.max_steps
                } else {
                    k as u64
                }
            }
        }
    }
}

impl Substeps {
    /// The next step in `x = λ^(β+1)` after a step `h` whose largest ΔD
    /// was `largest`: `h · 0.9 tolerance / largest`, within [h/5, 5h]
    /// (5h when nothing damaged).
    pub fn next_step(&self, h: f64, largest: f64) -> f64 {
        if largest > 0.0 {
            h * (0.9 * self.tolerance / largest).clamp(0.2, 5.0)
        } else {
            5.0 * h
        }
    }
}

/// The load factor `λ = x^(1/p)` at `x = λ^p` (`p = β + 1`) of a rise, 1
/// from `x = 1` on.
pub fn load_factor(x: f64, p: f64) -> f64 {
    if x >= 1.0 {
        1.0
    } else {
        x.powf(1.0 / p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::damage::L2r;
    use approx::assert_relative_eq;

    #[test]
    fn steps_are_equal_increments_of_the_strain_power() {
        // p = 5, from 0 in 2 steps: λ_1 = 0.5^(1/5) = 0.870550563296124.
        let l = [load_factor(0.5, 5.0), load_factor(1.0, 5.0)];
        assert_relative_eq!(l[0], 0.870_550_563_296_124, max_relative = 1e-14);
        assert_eq!(l[1], 1.0);
        // From R = 0.5: λ_1^5 = (0.5^5 + 1)/2 = 0.515625.
        let l = [load_factor((0.5f64.powi(5) + 1.0) / 2.0, 5.0)];
        assert_relative_eq!(l[0].powi(5), 0.515625, max_relative = 1e-14);
    }

    #[test]
    fn the_steps_of_a_fixed_strain_add_the_held_rise() {
        // At fixed damage the rises telescope: Σ_k rise(λ_(k-1) e, λ_k e)
        // = rise(lo e, e) = C/(β+1) e^(β+1) (1 - lo^(β+1)).
        let law = L2r {
            alpha: -2.25,
            beta: 4.0,
            c: 5e16,
        };
        let (e, lo) = (2e-4, 0.25f64);
        let mut prev = lo;
        let mut sum = 0.0;
        let (p, steps) = (law.beta + 1.0, 7);
        for k in 1..=steps {
            let lam = load_factor(lo.powf(p) + (1.0 - lo.powf(p)) * k as f64 / steps as f64, p);
            sum += law.rise(prev * e, lam * e);
            prev = lam;
        }
        let held = law.c / 5.0 * e.powi(5) * (1.0 - lo.powi(5));
        assert_relative_eq!(sum, held, max_relative = 1e-12);
    }

    #[test]
    fn the_count_follows_the_tolerance() {
        let resolved = Substeps {
            mode: WithinCycle::Resolved,
            ..Substeps::default()
        };
        assert_eq!(resolved.count(0.02), 1);
        assert_eq!(resolved.count(0.021), 2);
        assert_eq!(resolved.count(0.1), 5);
        assert_eq!(resolved.count(10.0), 256);
        assert_eq!(resolved.count(f64::NAN), 1);
        assert_eq!(Substeps::default().count(0.5), 1);
    }

    #[test]
    fn the_next_step_follows_the_damage_of_the_last() {
        let s = Substeps {
            mode: WithinCycle::Resolved,
            ..Substeps::default()
        };
        // ΔD = 0.036 against 0.9 × 0.02: half the step; bounded by 1/5 and 5.
        assert_relative_eq!(s.next_step(0.1, 0.036), 0.05, max_relative = 1e-12);
        assert_relative_eq!(s.next_step(0.1, 1.0), 0.02, max_relative = 1e-12);
        assert_relative_eq!(s.next_step(0.1, 1e-9), 0.5, max_relative = 1e-12);
        assert_relative_eq!(s.next_step(0.1, 0.0), 0.5, max_relative = 1e-12);
    }
}
