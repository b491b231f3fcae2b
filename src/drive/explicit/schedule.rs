//! The explicit mode's damage schedule (`solver.strain_tolerance`): the pair
//! strains and the damage are evaluated at the steps where a contact's
//! spring force `kn |Δδn| + kt |Δδt|` has moved by more than the tolerance
//! times the largest of the reference peak since the last evaluation, at
//! the turns of the load (the step after each extremum of |λ|) and at every
//! peak of the history, instead of at every step.
//!
//! What it bounds: between two evaluations no contact's spring force moves
//! by more than the tolerance times the reference's largest, so the pair
//! stresses, which are linear in those forces, and the equivalent strains
//! move by a like fraction; the Y of a rise of ε̄ is exact at the
//! evaluations (it depends on the end points of a monotone rise only), and
//! the load's own extrema are evaluated. What it leaves: the stiffness of a
//! contact is that of its D at the last evaluation, so where D feeds back on
//! ε̄ (a contact near failure) the damage lags by up to one interval, and a
//! rise and fall of ε̄ smaller than the interval's movement (a wave) is not
//! counted. docs/model.md gives the measured effect of both.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::laws::contact::ContactField;
use crate::model::Model;

/// Where the load factor's magnitude turns from rising to falling.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Turns {
    /// |λ| at the last tick.
    last: f64,
    /// Whether |λ| rose at the last tick.
    rising: bool,
}

impl Turns {
    /// The next load factor `lambda`: true where |λ| fell after rising
    /// (the extremum was the tick before).
    pub fn tick(&mut self, lambda: f64) -> bool {
        let a = lambda.abs();
        let turned = self.rising && a < self.last;
        if a != self.last {
            self.rising = a > self.last;
        }
        self.last = a;
        turned
    }
}

/// The measure of a contact's deformation `(δn, δt)` the schedule uses:
/// its undamaged spring force `kn |δn| + kt |δt|`, N.
#[inline]
fn spring_force(model: &Model, dn: f64, dt: f64) -> f64 {
    model.law.springs.kn * dn.abs() + model.law.springs.kt * dt.abs()
}

/// See the module documentation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DamageSchedule {
    /// The spring force by which a contact moves before the next
    /// evaluation, N.
    threshold: f64,
    /// Each contact's normal and tangential displacement at the last
    /// evaluation, m (empty before the first).
    evaluated_at: (Vec<f64>, Vec<f64>),
    /// The load's turns.
    pub turns: Turns,
    /// Evaluations so far.
    #[serde(default)]
    evaluations: u64,
}

impl DamageSchedule {
    /// With `tolerance`, a fraction of the largest spring force
    /// `kn |δn| + kt |δt|` of `reference` (the undamaged lattice's peak
    /// field at the reference load).
    pub fn new(model: &Model, reference: &ContactField, tolerance: f64) -> Self {
        let largest = reference
            .dn
            .iter()
            .zip(&reference.dt)
            .map(|(&n, &t)| spring_force(model, n, t))
            .fold(0.0, f64::max);
        Self {
            threshold: tolerance * largest,
            evaluated_at: (Vec::new(), Vec::new()),
            turns: Turns::default(),
            evaluations: 0,
        }
    }

    /// Whether a contact's spring force in `field` moved by more than the
    /// threshold since the last evaluation (always before the first).
    pub fn is_due(&self, model: &Model, field: &ContactField) -> bool {
        let Some(moved) = self.watch(model) else {
            return true;
        };
        let size = crate::parallel::share(field.dn.len(), 1024);
        field
            .dn
            .par_chunks(size)
            .zip(field.dt.par_chunks(size))
            .enumerate()
            .any(|(k, (n, t))| (0..n.len()).any(|l| moved(k * size + l, n[l], t[l])))
    }

    /// The test of [`Self::is_due`] for one contact, `moved(c, δn, δt)`,
    /// for the pass that computes the field
    /// ([`crate::drive::explicit::integrator::Dynamics::step_watching`]);
    /// None before the first evaluation (due whatever the field).
    pub fn watch<'a>(
        &'a self,
        model: &'a Model,
    ) -> Option<impl Fn(usize, f64, f64) -> bool + Sync + 'a> {
        let (dn0, dt0) = &self.evaluated_at;
        if dn0.is_empty() {
            return None;
        }
        let limit = self.threshold;
        Some(move |c: usize, n: f64, t: f64| spring_force(model, n - dn0[c], t - dt0[c]) > limit)
    }

    /// The damage was evaluated on `field`.
    pub fn evaluated(&mut self, field: &ContactField) {
        self.evaluated_at.0.clone_from(&field.dn);
        self.evaluated_at.1.clone_from(&field.dt);
        self.evaluations += 1;
    }

    /// Evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_turns_are_the_ticks_after_each_extremum_of_the_magnitude() {
        // λ = 0, 0.5, 1, 0.5, 0, -0.5, -1, -0.5: |λ| peaks at the 3rd and
        // the 7th tick, so the 4th and the 8th report the turn.
        let mut turns = Turns::default();
        let turned: Vec<bool> = [0.0, 0.5, 1.0, 0.5, 0.0, -0.5, -1.0, -0.5]
            .iter()
            .map(|&l| turns.tick(l))
            .collect();
        assert_eq!(
            turned,
            [false, false, false, true, false, false, false, true]
        );
    }
}
