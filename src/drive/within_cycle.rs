//! Sub-cycle resolution of the damage and of the crack rules (SPEC §4a).
//!
//! Held (the cycle-by-cycle scheme of SPEC §3), a cycle adds to every
//! contact the ΔY of its equivalent strain at the start-of-cycle damage,
//! and the crack rules run at its peak. Where ε̄ grows as D grows (edges,
//! crack tips, imposed stress) that under-predicts a cycle whose ΔD is
//! large, and a tip breaks at most once a cycle.
//!
//! Events ([`WithinCycle::Events`]): the damage held, but the rise ends
//! where the first contact reaches D = 1 ([`failure_point`]: with one
//! solve's strains, each contact's Y grows linearly in its strain power);
//! there the crack rules run (through
//! [`crate::drive::stepper::CycleEvents`], N_c in fractional cycles) and
//! the rest of the rise goes on on the changed lattice.
//!
//! Resolved ([`WithinCycle::Resolved`]): as events, and a cycle whose
//! predicted ΔD exceeds the tolerance has its rise split into load steps
//! `λ_1 < … < λ_K = 1`, each solved with the damage reached so far; each
//! contact adds the exact Y of its rise of ε̄ over the step,
//! `C/(β+1) (ε̄_k^(β+1) - ε̄_(k-1)^(β+1))` when positive, with
//! `ε̄_k = λ_k ε̄⁺(D_(k-1))` (the structure is linear at fixed D). The steps
//! are taken in `x = λ^(β+1)`, in which a step adds the same Y at fixed
//! damage: the first is `1/K` of the rise, K the cycle's predicted largest
//! ΔD (from the start-of-cycle rates) over the tolerance, and each next one
//! is scaled by the tolerance over the largest ΔD the last step gave
//! ([`Substeps::next_step`]), so that steps shrink where damage
//! accelerates. A cycle whose predicted ΔD is within the tolerance and in
//! which nothing fails stays one solve and gives the held result bit for
//! bit. The compressive half of a cycle with R < 0 is added first, at the
//! start-of-cycle damage.
//!
//! A contact reset inside a rise stays at D = 0 for the rest of it
//! ([`Frozen`]), but for a tip that waits for its Paris time
//! ([`sawtooth_point`]).

use serde::{Deserialize, Serialize};

use crate::laws::contact::ContactField;
use crate::model::state::DamageState;
use crate::model::{Model, Peak};

/// How the damage of one cycle is integrated.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WithinCycle {
    /// D held at its start-of-cycle value for the whole cycle (one solve);
    /// the crack rules at its peak.
    Held,
    /// D held within each cycle, but a cycle in which a contact reaches
    /// D = 1 is cut there: the crack rules run at that point of the rise
    /// and the rest of it goes on on the changed lattice.
    Events,
    /// As `Events`, and cycles whose predicted ΔD exceeds the tolerance
    /// solved in load steps.
    Resolved,
}

/// Settings of the sub-cycle resolution.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Substeps {
    /// Held, events or resolved. Default [`WithinCycle::Held`].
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
    /// 1 when held, events only or when `predicted ≤ tolerance`, else
    /// `ceil(predicted / tolerance)`, at most `max_steps`.
    pub fn count(&self, predicted: f64) -> u64 {
        match self.mode {
            WithinCycle::Held | WithinCycle::Events => 1,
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

/// Inside a cycle's rise, a contact whose stiffness factor moved by less
/// than this fraction of the sub-step tolerance keeps its start-of-cycle
/// factor in the load steps' solves ([`within_factors`]).
pub const ACTIVE: f64 = 0.25;

/// The stiffness factors of the solves inside a cycle that started
/// at `start`: those `now` for the contacts whose factor moved by more
/// than `threshold` (the few damaging fast, reset or broken in the cycle),
/// the start-of-cycle ones for the others. The solver then corrects its
/// factorisation for the few only (an exact low-rank update, a fraction of
/// a refactorisation), and the others' ε̄ differ from a full solve's by
/// the effect of a stiffness change below `threshold`. The cycle's end
/// state is solved in full.
pub fn within_factors(start: &[f64], now: &[f64], threshold: f64) -> Vec<f64> {
    start
        .iter()
        .zip(now.iter().copied())
        .map(|(&s0, s)| if (s - s0).abs() > threshold { s } else { s0 })
        .collect()
}

/// The last solve inside a cycle: its stiffness factors and solution.
pub struct LastSolve {
    /// The stiffness factors it was solved with.
    pub factors: Vec<f64>,
    /// Its displacements, m and rad.
    pub u: Vec<f64>,
    /// Its contact field.
    pub field: ContactField,
    /// Its response (reaction force, N, or platen displacement, m).
    pub response: f64,
}

impl LastSolve {
    /// `peak`, solved with the stiffness factors `factors`.
    pub fn of(factors: &[f64], peak: &Peak) -> Self {
        Self {
            factors: factors.to_vec(),
            u: peak.u.clone(),
            field: peak.field.clone(),
            response: peak.response,
        }
    }
}

/// One cycle's rise from the load factor `λ_lo`, in `x = λ^p` (`p` the
/// matrix law's `β + 1`).
pub struct Rise<'a> {
    /// The model (each contact's law and C factor).
    pub model: &'a Model,
    /// The cycle's load: the reference strains times `scale`...
    pub scale: f64,
    /// ... and its weight (a half cycle of a counted history adds half).
    pub weight: f64,
    /// The matrix law's `β + 1`.
    pub p: f64,
    /// Failures this close (in x) after the first are taken with it.
    pub group: f64,
}

/// A segment of a rise: the state where it ends.
pub struct Trial {
    /// The damage at the segment's end.
    pub state: DamageState,
    /// Each contact's strain power there.
    pub base: Vec<f64>,
    /// Y each contact's rise over the segment adds (also for the contacts
    /// reset earlier in the rise, which do not take it).
    pub gained: Vec<f64>,
}

/// The contacts reset inside a cycle's rise: at D = 0 for the rest of it
/// (reset at every D = 1 they pass, their D would be a sawtooth, each tooth
/// a solve), except that a tip reset before its Paris cycles breaks where
/// that sawtooth would next reach D = 1 once it has had them.
#[derive(Clone, Debug)]
pub struct Frozen {
    /// Reset in this rise.
    pub reset: Vec<bool>,
    /// The Y that each one's rise has added since its reset (not taken).
    pub climb: Vec<f64>,
    /// The x from which each may break (infinite: not in this rise).
    pub wake: Vec<f64>,
    /// The cycles a waiting tip needs after the last rupture beside it
    /// (`da / (c ΔK^m)`; NaN for the others).
    pub paris: Vec<f64>,
}

impl Frozen {
    /// Nothing reset yet, for `n` contacts.
    pub fn new(n: usize) -> Self {
        Self {
            reset: vec![false; n],
            climb: vec![0.0; n],
            wake: vec![f64::INFINITY; n],
            paris: vec![f64::NAN; n],
        }
    }

    /// Contact `c` reset at this point of the rise.
    pub fn freeze(&mut self, c: usize) {
        self.reset[c] = true;
        self.climb[c] = 0.0;
        self.wake[c] = f64::INFINITY;
        self.paris[c] = f64::NAN;
    }

    /// Contact `c`, frozen, may break from `wake` (x), needing `paris`
    /// cycles after a rupture beside it.
    pub fn wait(&mut self, c: usize, wake: f64, paris: f64) {
        self.wake[c] = wake;
        self.paris[c] = paris;
    }
}

impl Rise<'_> {
    /// Contact `c`'s strain power at the load factor `lambda`, its strain
    /// at unit load `plus[c]`.
    pub fn power(&self, c: usize, lambda: f64, plus: &[f64]) -> f64 {
        self.model
            .l2r_of(c)
            .strain_power(lambda * self.scale * plus[c])
    }

    /// Where the first contact of `state` reaches D = 1 (1 when none does
    /// by the peak) with the strains at unit load `plus`, and each
    /// contact's own point; each contact's strain power is `base` now. A
    /// contact in `frozen` counts at its sawtooth point only
    /// ([`sawtooth_point`]; none unless it waits for its Paris time).
    pub fn first_failure(
        &self,
        state: &DamageState,
        base: &[f64],
        plus: &[f64],
        frozen: &Frozen,
    ) -> (f64, Vec<Option<f64>>) {
        let m = self.model;
        let points: Vec<Option<f64>> = (0..state.y.len())
            .map(|c| {
                if !self.live(state, c) {
                    return None;
                }
                let law = m.l2r_of(c);
                let top = self.power(c, 1.0, plus);
                let q = (law.beta + 1.0) / self.p;
                let (y_fail, gain) = (law.y_at_failure(), self.gain(c));
                if !frozen.reset[c] {
                    return failure_point(state.y[c], y_fail, gain, base[c], top, q);
                }
                let rise = (gain, base[c], top, q);
                sawtooth_point(frozen.climb[c], y_fail, rise, frozen.wake[c])
            })
            .collect();
        let first = points.iter().flatten().copied().fold(1.0f64, f64::min);
        (first, points)
    }

    /// Whether contact `c` of `state` can still damage.
    pub fn live(&self, state: &DamageState, c: usize) -> bool {
        !state.broken[c] && state.damage[c] < 1.0 && self.model.specimen.damages(c)
    }

    /// Y per unit of contact `c`'s strain power in this cycle's rise.
    pub fn gain(&self, c: usize) -> f64 {
        let m = self.model;
        self.weight * m.damage_factor(c) * m.l2r_of(c).rise_of_powers(0.0, 1.0)
    }

    /// The segment of `state` (each contact's strain power `base` there)
    /// to `x` with the strains at unit load `plus`; the contacts whose
    /// failure `points` lie within [`Self::group`] after `x` reach D = 1
    /// there. The contacts in `again` (reset earlier in the cycle) stay at
    /// D = 0 for the rest of the rise, but for a waiting tip's sawtooth
    /// point ([`Frozen`]).
    pub fn trial(
        &self,
        state: &DamageState,
        base: &[f64],
        plus: &[f64],
        again: &[bool],
        (x, points): (f64, &[Option<f64>]),
    ) -> Trial {
        let m = self.model;
        let lambda = load_factor(x, self.p);
        let mut out = Trial {
            state: state.clone(),
            base: base.to_vec(),
            gained: vec![0.0; state.y.len()],
        };
        for c in (0..state.y.len()).filter(|&c| self.live(state, c)) {
            let law = m.l2r_of(c);
            let y_fail = law.y_at_failure();
            let e = self.power(c, lambda, plus);
            let mut y = state.y[c];
            if e > base[c] {
                y += self.weight * m.damage_factor(c) * law.rise_of_powers(base[c], e);
            }
            let hit = points[c].is_some_and(|xc| xc <= x + self.group);
            out.gained[c] = y - state.y[c];
            if hit {
                y = y_fail;
            } else if again[c] {
                // Reset earlier in this rise: at D = 0 until the next.
                y = state.y[c];
            } else if y >= y_fail {
                y = y_fail;
            }
            out.base[c] = e;
            out.state.set_y(law, c, y);
        }
        out
    }
}

/// Where in a rise a contact reaches D = 1: with Y `y` now, `y_fail` at
/// failure, its strain power `base` now and `top` at the end of the rise
/// (`x = 1`), and its Y growing by `gain · (e - base)` as its strain power
/// `e = x^q · top` rises (`q = p_c / p`: its own law's `β + 1` over the
/// matrix's), the `x` at which Y reaches `y_fail`; None when it does not
/// by the end of the rise.
pub fn failure_point(y: f64, y_fail: f64, gain: f64, base: f64, top: f64, q: f64) -> Option<f64> {
    if top <= base || gain <= 0.0 {
        return None;
    }
    let needed = base + (y_fail - y).max(0.0) / gain;
    if needed > top {
        return None;
    }
    Some((needed / top).powf(1.0 / q))
}

/// Where a contact reset earlier in the rise, which has climbed `climb`
/// since (the Y its rise would have added), would next reach D = 1 at or
/// after `wake` if it were reset at every D = 1 on the way: the first
/// multiple of `y_fail` its climb passes after `wake`. `(gain, base, top,
/// q)` as in [`failure_point`]; None when that is not by the peak.
pub fn sawtooth_point(
    climb: f64,
    y_fail: f64,
    (gain, base, top, q): (f64, f64, f64, f64),
    wake: f64,
) -> Option<f64> {
    if wake > 1.0 || top <= base {
        return None;
    }
    let at_wake = climb + gain * (wake.powf(q) * top - base).max(0.0);
    let teeth = (at_wake / y_fail).floor() + 1.0;
    failure_point(climb, teeth * y_fail, gain, base, top, q)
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
    fn the_failure_point_inverts_the_rise() {
        // Y = 0.1 of 0.4, gain 2, strain power 0.05 now and 0.3 at the peak:
        // Y reaches 0.4 at e = 0.05 + 0.3/2 = 0.2, x = 0.2/0.3 = 2/3.
        let x = failure_point(0.1, 0.4, 2.0, 0.05, 0.3, 1.0).unwrap();
        assert_relative_eq!(x, 2.0 / 3.0, max_relative = 1e-15);
        // Another law's q = 1.2: x^1.2 = 2/3.
        let x = failure_point(0.1, 0.4, 2.0, 0.05, 0.3, 1.2).unwrap();
        assert_relative_eq!(x.powf(1.2), 2.0 / 3.0, max_relative = 1e-14);
        // Not by the peak: e would have to reach 0.35.
        assert_eq!(failure_point(0.0, 0.4, 1.0, 0.05, 0.3, 1.0), None);
        // A falling strain adds nothing.
        assert_eq!(failure_point(0.39, 0.4, 1.0, 0.3, 0.2, 1.0), None);
    }

    #[test]
    fn a_waiting_tip_breaks_at_its_next_tooth_after_the_wake() {
        // Climb 0 at e = 0 now, gain 1, e = x · 1 by the peak (q = 1): the
        // climb is x, a tooth every 0.3 of Y.
        let rise = (1.0, 0.0, 1.0, 1.0);
        // Waking at 0.5 (climb 0.5): the second tooth, x = 0.6.
        let x = sawtooth_point(0.0, 0.3, rise, 0.5).unwrap();
        assert_relative_eq!(x, 0.6, max_relative = 1e-14);
        // Waking at 0.1: the first, x = 0.3; at 0.95: none by the peak.
        let x = sawtooth_point(0.0, 0.3, rise, 0.1).unwrap();
        assert_relative_eq!(x, 0.3, max_relative = 1e-14);
        assert_eq!(sawtooth_point(0.0, 0.3, rise, 0.95), None);
        // Not waking in this rise.
        assert_eq!(sawtooth_point(0.0, 0.3, rise, f64::INFINITY), None);
        // Already climbed 0.25 at e = 0.2: the climb at x is 0.05 + x, the
        // tooth at 0.3 comes at x = 0.25 when it wakes at once.
        let x = sawtooth_point(0.25, 0.3, (1.0, 0.2, 1.0, 1.0), 0.2).unwrap();
        assert_relative_eq!(x, 0.25, max_relative = 1e-14);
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
        let events = Substeps {
            mode: WithinCycle::Events,
            ..Substeps::default()
        };
        assert_eq!(events.count(0.5), 1);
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
