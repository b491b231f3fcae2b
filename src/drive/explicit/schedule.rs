//! The explicit mode's damage schedule (`solver.strain_tolerance` = t): the
//! pair strains and the damage are evaluated at the steps where some
//! contact's tensile spring force `kn <δn>+ + kt |δt|` has risen by more than
//! t times the largest spring force of the reference peak since the last
//! evaluation, or its spring force has moved (`kn |Δδn| + kt |Δδt|`, either
//! way) by more than [`FALL_FACTOR`] times that; at the turns of the load
//! (the step after each extremum of |λ|); and at every peak of the history.
//! After a cycle that evaluated more than [`DENSE_SHARE`] of its steps (few
//! steps a cycle), every step is evaluated.
//!
//! What it bounds: between two evaluations no contact's tensile force rises
//! by more than t times the reference's largest force, and no contact's force
//! moves by more than [`FALL_FACTOR`] t times it. The pair stresses are
//! linear in those forces, so the equivalent strains move by a like
//! fraction. Damage grows only where a contact's ε̄⁺ rises, which it does
//! with the contact's tension and shear: the rises, which give the Y and
//! change the stiffness, are followed at t. The falls give neither; they
//! only set the valley from which the next rise counts, so they are followed
//! at the coarser bound. The Y of a monotone rise of ε̄ is exact at the
//! evaluations (it depends on its end points only), and the load's own
//! extrema are evaluated. What it leaves: the stiffness of a contact is that
//! of its D at the last evaluation, so where D feeds back on ε̄ (a contact
//! near failure) the damage lags by up to one interval, and a rise and fall
//! of ε̄ smaller than the interval's movement (a wave) is not counted.
//! docs/model.md gives the measured effect of both.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::grid::RowWatch;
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

/// The tolerance of an explicit case that gives neither
/// `solver.strain_tolerance` nor `solver.damage_interval`: on the bundled
/// small plate it keeps the largest D within 0.5 % of every step up to the
/// cycle before failure (docs/model.md).
pub const DEFAULT_TOLERANCE: f64 = 1e-4;

/// The share of a cycle's steps above which the schedule evaluates every
/// step from the next cycle on.
pub const DENSE_SHARE: f64 = 0.75;

/// How far, as a multiple of the threshold, a contact's spring force may
/// move (either way) between evaluations, where its tensile force may rise
/// by the threshold.
pub const FALL_FACTOR: f64 = 10.0;

/// The undamaged spring force `kn |δn| + kt |δt|` of a contact's
/// deformation `(δn, δt)` with springs `(kn, kt)`, N.
#[inline]
fn spring_force([kn, kt]: [f64; 2], dn: f64, dt: f64) -> f64 {
    kn * dn.abs() + kt * dt.abs()
}

/// The springs `(kn, kt)` of `model`'s contact law, N/m.
fn springs_of(model: &Model) -> [f64; 2] {
    [model.law.springs.kn, model.law.springs.kt]
}

/// Whether a contact at `(δn, δt)`, evaluated last at `(δn0, δt0)`, is due
/// with springs `(kn, kt)` and threshold `limit` (N): its tensile force
/// `kn <δn>+ + kt |δt|` rose by more than `limit`, or its spring force moved
/// by more than [`FALL_FACTOR`] times it.
#[inline]
fn is_moved(springs: [f64; 2], limit: f64, [dn0, dt0]: [f64; 2], [dn, dt]: [f64; 2]) -> bool {
    let tensile = |n: f64, t: f64| spring_force(springs, n.max(0.0), t);
    // Both tests, without a branch (one per contact and step).
    let rose = tensile(dn, dt) - tensile(dn0, dt0) > limit;
    let moved = spring_force(springs, dn - dn0, dt - dt0) > FALL_FACTOR * limit;
    rose | moved
}

/// The schedule's test of the contacts against their last evaluation
/// ([`DamageSchedule::watching`]).
#[derive(Copy, Clone, Debug)]
pub struct Watch<'a> {
    springs: [f64; 2],
    limit: f64,
    dn0: &'a [f64],
    dt0: &'a [f64],
}

impl Watch<'_> {
    /// Whether contact `c` at `(δn, δt)` is due.
    #[inline]
    pub fn is_due(&self, c: usize, dn: f64, dt: f64) -> bool {
        is_moved(
            self.springs,
            self.limit,
            [self.dn0[c], self.dt0[c]],
            [dn, dt],
        )
    }
}

impl RowWatch for Watch<'_> {
    /// Whether one of the contacts `first, first + stride, ...` at `dn`,
    /// `dt` is due: their displacements at the last evaluation gathered
    /// into `scratch` first, so that the test runs in a loop without
    /// indices (which the compiler vectorises).
    fn any_due(
        &self,
        first: usize,
        stride: usize,
        dn: &[f64],
        dt: &[f64],
        scratch: &mut [Vec<f64>; 2],
    ) -> bool {
        let n = dn.len();
        let [r0, r1] = scratch;
        r0.resize(n, 0.0);
        r1.resize(n, 0.0);
        let (r0, r1, dt) = (&mut r0[..n], &mut r1[..n], &dt[..n]);
        for l in 0..n {
            let c = first + l * stride;
            r0[l] = self.dn0[c];
            r1[l] = self.dt0[c];
        }
        let (springs, limit) = (self.springs, self.limit);
        crate::simd::run(
            pulp::Arch::new(),
            AnyMoved {
                springs,
                limit,
                from: [r0, r1],
                to: [&dn[..n], dt],
            },
        )
    }
}

/// [`RowWatch::any_due`]'s test of a run, compiled for the processor's vector
/// instructions.
struct AnyMoved<'a> {
    springs: [f64; 2],
    limit: f64,
    from: [&'a [f64]; 2],
    to: [&'a [f64]; 2],
}

impl pulp::WithSimd for AnyMoved<'_> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> bool {
        let ([r0, r1], [dn, dt]) = (self.from, self.to);
        let n = dn.len();
        let (r0, r1, dt) = (&r0[..n], &r1[..n], &dt[..n]);
        let mut due = false;
        for l in 0..n {
            due |= is_moved(self.springs, self.limit, [r0[l], r1[l]], [dn[l], dt[l]]);
        }
        due
    }
}

/// See the module documentation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DamageSchedule {
    /// The tensile force by which a contact rises before the next
    /// evaluation, N ([`FALL_FACTOR`] times it: its spring force moves).
    threshold: f64,
    /// Each contact's normal and tangential displacement at the last
    /// evaluation, m (empty before the first).
    evaluated_at: (Vec<f64>, Vec<f64>),
    /// The load's turns.
    pub turns: Turns,
    /// Evaluations so far.
    #[serde(default)]
    evaluations: u64,
    /// Evaluations and steps when the running cycle began.
    #[serde(default)]
    cycle_start: (u64, u64),
    /// Whether every step is evaluated: a cycle evaluated more than
    /// [`DENSE_SHARE`] of its steps, where watching costs more than it saves.
    #[serde(default)]
    dense: bool,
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
            .map(|(&n, &t)| spring_force(springs_of(model), n, t))
            .fold(0.0, f64::max);
        Self {
            threshold: tolerance * largest,
            evaluated_at: (Vec::new(), Vec::new()),
            turns: Turns::default(),
            evaluations: 0,
            cycle_start: (0, 0),
            dense: false,
        }
    }

    /// Whether a contact of `field` is due (see the module documentation)
    /// since the last evaluation (always before the first).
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
        let w = self.watching(model)?;
        Some(move |c: usize, n: f64, t: f64| w.is_due(c, n, t))
    }

    /// The test of [`Self::watch`] as a [`Watch`], which the grid step
    /// also runs over rows of contacts at once.
    pub fn watching<'a>(&'a self, model: &Model) -> Option<Watch<'a>> {
        let (dn0, dt0) = &self.evaluated_at;
        if dn0.is_empty() || self.dense {
            return None;
        }
        Some(Watch {
            springs: springs_of(model),
            limit: self.threshold,
            dn0,
            dt0,
        })
    }

    /// The damage was evaluated on `field`.
    pub fn evaluated(&mut self, field: &ContactField) {
        if !self.dense {
            self.evaluated_at.0.clone_from(&field.dn);
            self.evaluated_at.1.clone_from(&field.dt);
        }
        self.evaluations += 1;
    }

    /// A cycle begins after `steps` steps: when the one before evaluated
    /// more than [`DENSE_SHARE`] of its steps, every step is evaluated from
    /// now on (the load alone moves the forces by the threshold in most
    /// steps: few steps a cycle).
    pub fn begin_cycle(&mut self, steps: u64) {
        let (e0, n0) = self.cycle_start;
        let (evaluated, stepped) = (self.evaluations - e0, steps.saturating_sub(n0));
        if stepped > 0 && evaluated as f64 > DENSE_SHARE * stepped as f64 {
            self.dense = true;
        }
        self.cycle_start = (self.evaluations, steps);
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
    fn a_contact_is_due_when_its_tension_rises_by_the_threshold_or_it_moves_by_ten() {
        // kn = 2, kt = 1 N/m, threshold 1 N, evaluated at (δn, δt) = (1, 1) m:
        // its tensile force there is 2·1 + 1·1 = 3 N.
        let due = |dn: f64, dt: f64| is_moved([2.0, 1.0], 1.0, [1.0, 1.0], [dn, dt]);
        // Rises: the tensile force 3 → 4.2 (normal), 3 → 4.5 (shear) are due;
        // 3 → 3.8 is not.
        assert!(due(1.6, 1.0));
        assert!(due(1.0, -2.5));
        assert!(!due(1.4, 1.0));
        // Falls and compression: tensile force 3 → 0, the spring force moves
        // 2·4 + 1·1 = 9 N < 10 N: not due; by 2·5.2 + 0 = 10.4 N: due.
        assert!(!due(-3.0, 0.0));
        assert!(due(-4.2, 1.0));
        // Only the positive part of δn counts as tension: from -1 to -4 the
        // tensile force stays 1 N and the force moves 6 N.
        assert!(!is_moved([2.0, 1.0], 1.0, [-1.0, 1.0], [-4.0, 1.0]));
        assert_eq!(FALL_FACTOR, 10.0);
    }

    #[test]
    fn a_run_of_contacts_is_due_where_one_of_them_is() {
        // Contacts 1, 4, 7 (stride 3) of a reference at rest: due where
        // one's tensile force rises by more than the limit (2 kn δn > 1).
        let zeros = vec![0.0; 9];
        let w = Watch {
            springs: [2.0, 1.0],
            limit: 1.0,
            dn0: &zeros,
            dt0: &zeros,
        };
        let mut scratch = [Vec::new(), Vec::new()];
        let quiet = [0.4, -3.0, 0.1];
        assert!(!w.any_due(1, 3, &quiet, &[0.0; 3], &mut scratch));
        assert!(w.any_due(1, 3, &[0.4, -3.0, 0.6], &[0.0; 3], &mut scratch));
        // Each contact's answer is the one of `is_due`.
        for (l, dn) in [0.4, 0.6, -6.0].into_iter().enumerate() {
            let alone = w.any_due(1 + 3 * l, 3, &[dn], &[0.0], &mut scratch);
            assert_eq!(alone, w.is_due(1 + 3 * l, dn, 0.0));
        }
        assert!(!w.is_due(1, 0.4, 0.0) && w.is_due(4, 0.6, 0.0) && w.is_due(7, -6.0, 0.0));
    }

    #[test]
    fn a_cycle_evaluated_on_most_of_its_steps_makes_the_schedule_dense() {
        let mut s = DamageSchedule {
            threshold: 1.0,
            evaluated_at: (vec![0.0], vec![0.0]),
            turns: Turns::default(),
            evaluations: 0,
            cycle_start: (0, 0),
            dense: false,
        };
        let field = ContactField {
            dn: vec![1.0],
            dt: vec![2.0],
            normal: vec![0.0],
            shear: vec![0.0],
        };
        s.begin_cycle(0);
        // 75 evaluations in 100 steps: not more than the share.
        for _ in 0..75 {
            s.evaluated(&field);
        }
        s.begin_cycle(100);
        assert!(!s.dense);
        assert_eq!(s.evaluated_at, (vec![1.0], vec![2.0]));
        // 76 in the next 100: dense, and it stays so.
        for _ in 0..76 {
            s.evaluated(&field);
        }
        s.begin_cycle(200);
        assert!(s.dense);
        s.begin_cycle(1000);
        assert!(s.dense);
        assert_eq!(s.evaluations(), 151);
        assert_eq!(DENSE_SHARE, 0.75);
    }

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
