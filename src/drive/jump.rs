//! Adaptive jump-in-cycle controller (SPEC §4).
//!
//! From a solved state every contact has a rate `y = dY/dN`. A jump of ΔN
//! cycles is the largest for which
//! - accuracy: no contact's damage changes by more than `damage_tolerance`,
//!   using the exact `D(Y + y ΔN)`;
//! - events: no contact passes `D = 1`; the jump lands on the first cycle at
//!   which one reaches it;
//! - the remaining cycles allow it.
//!
//! The quasi-static stepper ([`crate::drive::quasi_static`]) then advances
//! Y by the second-order Adams-Bashforth formula, solves at the new state
//! (one solve per accepted step), and halves the jump when the controlling
//! contact's rate moved by more than `rate_tolerance`.

use crate::lattice::ids::ContactId;
use crate::laws::damage::L2r;
use crate::model::state::DamageState;

/// Settings of the jump controller.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct JumpParams {
    /// Largest damage change of any contact over one jump. Default 0.02.
    pub damage_tolerance: f64,
    /// Largest relative change of the controlling contact's rate between
    /// the start and the end of a jump before it is redone shorter. Default 0.5.
    pub rate_tolerance: f64,
}

impl Default for JumpParams {
    fn default() -> Self {
        Self {
            damage_tolerance: 0.02,
            rate_tolerance: 0.5,
        }
    }
}

/// A chosen jump.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Jump {
    /// Cycles to jump, ≥ 1.
    pub cycles: u64,
    /// The contact whose accuracy or failure limits the jump.
    pub controlling: Option<ContactId>,
    /// True when the jump lands on a contact reaching `D = 1`.
    pub lands_on_failure: bool,
}

/// Chooses the jump from the state, the rates `dY/dN` and the cycles left.
pub fn choose<'a>(
    law: impl Fn(usize) -> &'a L2r,
    state: &DamageState,
    rates: &[f64],
    params: &JumpParams,
    remaining: u64,
) -> Jump {
    let mut best = Jump {
        cycles: remaining.max(1),
        controlling: None,
        lands_on_failure: false,
    };
    let mut accuracy = f64::INFINITY;
    let mut accuracy_contact = None;
    let mut failure = u64::MAX;
    let mut failure_contact = None;
    for (c, &rate) in rates.iter().enumerate() {
        if state.broken[c] || rate <= 0.0 || state.damage[c] >= 1.0 {
            continue;
        }
        let (law, y) = (law(c), state.y[c]);
        let target = state.damage[c] + params.damage_tolerance;
        if target < 1.0 {
            let n = (law.y_of_damage(target) - y) / rate;
            if n < accuracy {
                accuracy = n;
                accuracy_contact = Some(ContactId::from_usize(c));
            }
        }
        let to_fail = ((law.y_at_failure() - y) / rate).ceil().max(1.0);
        let to_fail = if to_fail >= u64::MAX as f64 {
            u64::MAX
        } else {
            to_fail as u64
        };
        if to_fail < failure {
            failure = to_fail;
            failure_contact = Some(ContactId::from_usize(c));
        }
    }
    if accuracy.is_finite() {
        let n = accuracy.floor().max(1.0) as u64;
        if n < best.cycles {
            best = Jump {
                cycles: n,
                controlling: accuracy_contact,
                lands_on_failure: false,
            };
        }
    }
    if failure <= best.cycles {
        best = Jump {
            cycles: failure,
            controlling: failure_contact,
            lands_on_failure: true,
        };
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: L2r = L2r {
        alpha: -2.25,
        beta: 4.0,
        c: 5e16,
    };

    #[test]
    fn accuracy_limits_the_jump() {
        // One contact at D = 0.3 with rate y: the jump is floor((Y(0.32) - Y(0.3)) / y).
        let mut s = DamageState::undamaged(2);
        s.set_y(&LAW, 0, LAW.y_of_damage(0.3));
        let rate = 3.0517578125e-4;
        let j = choose(|_| &LAW, &s, &[rate, 0.0], &JumpParams::default(), 1000);
        let expect = ((LAW.y_of_damage(0.32) - LAW.y_of_damage(0.3)) / rate).floor() as u64;
        assert_eq!(j.cycles, expect);
        assert_eq!(j.controlling, Some(ContactId(0)));
        assert!(!j.lands_on_failure);
    }

    #[test]
    fn lands_on_failure_and_respects_remaining() {
        let mut s = DamageState::undamaged(1);
        s.set_y(&LAW, 0, LAW.y_of_damage(0.99));
        let rate = (LAW.y_at_failure() - s.y[0]) / 2.5;
        let j = choose(|_| &LAW, &s, &[rate], &JumpParams::default(), 1000);
        assert_eq!(j.cycles, 3);
        assert!(j.lands_on_failure);
        let j = choose(
            |_| &LAW,
            &DamageState::undamaged(1),
            &[1e-12],
            &JumpParams::default(),
            7,
        );
        assert_eq!(j.cycles, 7);
    }

    #[test]
    fn at_least_one_cycle() {
        let s = DamageState::undamaged(1);
        let j = choose(|_| &LAW, &s, &[1.0], &JumpParams::default(), 100);
        assert_eq!(j.cycles, 1);
    }
}
