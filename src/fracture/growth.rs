//! Fatigue crack growth coupled to damage (SPEC §5, article §5): crack tips
//! found from the damage rate field, the energy released along a contact's
//! damage path, ΔK from it, and the Paris-law rupture criterion.
//!
//! - A contact is a **tip** when it shares a particle with a broken contact
//!   and its dD/dN over the last step is the largest among the intact
//!   contacts whose midpoints lie within 2d of its own.
//! - Energy path: between two solved peaks a and b a contact adds
//!   `g = |dn_a N_b - dn_b N_a|/2 + |dt_a T_b - dt_b T_a|/2`, summed from its
//!   last reset. The state at which a contact reaches D = 1 is solved with
//!   that contact at zero stiffness (the jump controller lands on it), so the
//!   last triangle is the closing term `max(N_last, 0) max(dn_1, 0)/2`.
//!   With `paris.delta_k = "elastic"` the tip's elastic release from the
//!   undamaged lattice with the crack as it stands takes the place of Σ g
//!   ([`super::release`]).
//! - `ΔG = Σ g / (t da)`, `da = (d/2) cos ψ`, ψ between the principal
//!   direction of the tip's stress and the normal of the row family the
//!   crack runs along (the one closest to the plane the stress opens,
//!   [`advance_cosine`]);
//!   `ΔK = sqrt(E0 ΔG)` (G_min = 0 for R ≤ 0).
//! - A tip at D = 1 breaks when `c ΔK^m N_c ≥ da`, N_c the cycles since the
//!   last rupture of a contact sharing a particle with it (since cycle 0 at
//!   first). A contact at D = 1 that is not a tip, or fails the criterion,
//!   is reset to D = 0 and regains its stiffness.

use crate::lattice::ids::ContactId;
use crate::laws::contact::ContactField;
use crate::laws::damage::L2r;
use crate::laws::pairs::{contact_stress, PairField};
use crate::laws::paris::{range_fraction, Paris};
use crate::mesostructure::Parameter;
use crate::model::schedule::Load;
use crate::model::state::DamageState;
use crate::model::Model;

/// The normals (rad from x) of the lattice's row families: rows at 0°,
/// 60° and 120°.
pub const ROW_NORMALS: [f64; 3] = [
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_6,
    5.0 * std::f64::consts::FRAC_PI_6,
];

/// The normals of the row families a crack along `direction` (rad from x)
/// runs on: the families closest to parallel with it (two when it lies
/// between them, as a vertical crack does).
pub fn crack_normals(direction: f64) -> Vec<f64> {
    let off = |n: f64| (direction - (n - std::f64::consts::FRAC_PI_2)).sin().abs();
    let best = ROW_NORMALS
        .iter()
        .map(|&n| off(n))
        .fold(f64::INFINITY, f64::min);
    ROW_NORMALS
        .iter()
        .copied()
        .filter(|&n| off(n) <= best + 1e-9)
        .collect()
}

/// The crack advance of one rupture, `da = (d/2) cos ψ`, m (eq. 14), for
/// discs of diameter `diameter` and the tip's [`advance_cosine`].
#[inline]
pub fn advance_length(diameter: f64, cos_psi: f64) -> f64 {
    0.5 * diameter * cos_psi
}

/// `cos ψ` of a tip whose major principal stress points at `angle` (rad
/// from x), ψ the angle between that direction and the normal of the row
/// family the crack runs on: the largest `|cos(angle - n)|` over `normals`
/// (the crack's families, [`crack_normals`]; all three when the crack
/// started in intact material, so that `cos ψ ≥ cos 30°`). For the
/// horizontal rows alone it is `|sin(angle)|`.
pub fn advance_cosine(angle: f64, normals: &[f64]) -> f64 {
    normals
        .iter()
        .map(|&n| {
            if n == std::f64::consts::FRAC_PI_2 {
                angle.sin().abs()
            } else {
                (angle - n).cos().abs()
            }
        })
        .fold(0.0, f64::max)
}

/// One contact rupture (a row of `events.csv`).
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rupture {
    /// Cycle of the rupture.
    pub cycle: u64,
    /// The contact.
    pub contact: ContactId,
    /// Midpoint x, m.
    pub x: f64,
    /// Midpoint y, m.
    pub y: f64,
    /// Crack length after the rupture, m.
    pub crack_length: f64,
    /// Energy release rate range ΔG, J/m².
    pub delta_g: f64,
    /// Stress intensity range ΔK, Pa·√m.
    pub delta_k: f64,
    /// Paris rate `c ΔK^m`, m/cycle.
    pub dadn: f64,
}

/// What the contacts at D = 1 led to.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Resolution {
    /// Contacts that broke.
    pub ruptures: Vec<Rupture>,
    /// Contacts reset to D = 0.
    pub resets: usize,
    /// A tip whose K_max reached the toughness: unstable fracture.
    pub unstable: bool,
    /// The tips reset because Paris had not had its cycles yet: each with
    /// the time (the clock of `at`) from which it holds and the cycles it
    /// needs, `da / (c ΔK^m)`.
    pub waits: Vec<(usize, f64, f64)>,
}

impl Resolution {
    /// True when the state changed.
    pub fn changed(&self) -> bool {
        !self.ruptures.is_empty() || self.resets > 0
    }
}

/// Crack-growth state of every contact.
#[derive(Clone, Debug)]
pub struct Growth {
    paris: Paris,
    /// Σ g of each contact since its last reset, J.
    pub energy: Vec<f64>,
    /// Cycle of the last rupture of a contact sharing a particle with each.
    pub since: Vec<f64>,
    /// The previous solved peak's contact field.
    previous: Option<ContactField>,
    /// Contacts reset since the previous peak: their path restarts.
    restart: Vec<bool>,
    /// Pair fields of the latest peak and of the one before it: a tip's
    /// principal direction is read before the step that took it to D = 1
    /// (at D = 1 its pairs carry only their other contact's force).
    latest_pairs: Option<PairField>,
    earlier_pairs: Option<PairField>,
}

/// The tips among the contacts at D = 1, for [`Growth::resolve`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tips {
    /// The tips.
    pub contacts: Vec<ContactId>,
    /// The energy (J) of tips whose ΔK comes from their elastic release
    /// ([`super::release`]), in place of their energy paths.
    pub released: Vec<(usize, f64)>,
}

/// What of [`Growth`] a checkpoint must keep: the rest is the current
/// peak's field and pairs, which a resumed run solves again.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct GrowthCheckpoint {
    energy: Vec<f64>,
    since: Vec<f64>,
    restart: Vec<bool>,
    earlier_pairs: Option<PairField>,
}

impl Growth {
    /// The state to checkpoint, taken right after the current peak was
    /// accumulated.
    pub fn checkpoint(&self) -> GrowthCheckpoint {
        GrowthCheckpoint {
            energy: self.energy.clone(),
            since: self.since.clone(),
            restart: self.restart.clone(),
            earlier_pairs: self.earlier_pairs.clone(),
        }
    }

    /// Rebuilds the state of [`Self::checkpoint`] with the re-solved
    /// current peak (`field`, `pairs`).
    pub fn restore(
        paris: Paris,
        cp: GrowthCheckpoint,
        field: &ContactField,
        pairs: &PairField,
    ) -> Self {
        Self {
            paris,
            energy: cp.energy,
            since: cp.since,
            previous: Some(field.clone()),
            restart: cp.restart,
            latest_pairs: Some(pairs.clone()),
            earlier_pairs: cp.earlier_pairs,
        }
    }

    /// No energy yet, every N_c counted from cycle 0.
    pub fn new(paris: Paris, contacts: usize) -> Self {
        Self {
            paris,
            energy: vec![0.0; contacts],
            since: vec![0.0; contacts],
            previous: None,
            restart: vec![false; contacts],
            latest_pairs: None,
            earlier_pairs: None,
        }
    }

    /// Adds the triangle between the previous peak and this one (`field`,
    /// `pairs`) to every intact contact's energy path.
    pub fn accumulate(&mut self, state: &DamageState, field: &ContactField, pairs: &PairField) {
        self.earlier_pairs = self.latest_pairs.replace(pairs.clone());
        if let Some(a) = &self.previous {
            for c in 0..self.energy.len() {
                if state.broken[c] || self.restart[c] {
                    continue;
                }
                self.energy[c] += 0.5
                    * (a.dn[c] * field.normal[c] - field.dn[c] * a.normal[c]).abs()
                    + 0.5 * (a.dt[c] * field.shear[c] - field.dt[c] * a.shear[c]).abs();
            }
        }
        self.restart.iter_mut().for_each(|r| *r = false);
        self.previous = Some(field.clone());
    }

    /// Restarts contact `c`'s energy path (it was reset): Σ g = 0, and the
    /// triangle to the next peak is not added.
    pub fn restart_path(&mut self, c: usize) {
        self.energy[c] = 0.0;
        self.restart[c] = true;
    }

    /// dD/dN of every contact over a step of `cycles` cycles, from its
    /// damage `before` and its Y `after` the step: the law's own increment,
    /// not capped at D = 1. (With the cap, the contact that reaches D = 1
    /// shows only `1 - D_before`, which can be a hundredth of its real rate;
    /// a neighbour at lower D then has the larger dD/dN, the tip is not a
    /// tip and is reset, and the crack waits for it to damage again.)
    /// `law(c)` is contact c's damage law.
    pub fn damage_rates<'a>(
        law: impl Fn(usize) -> &'a L2r,
        before: &[f64],
        after: &[f64],
        cycles: u64,
    ) -> Vec<f64> {
        before
            .iter()
            .zip(after)
            .enumerate()
            .map(|(c, (d, y))| ((law(c).damage_uncapped(*y) - d) / cycles as f64).max(0.0))
            .collect()
    }

    /// Whether contact `c` is a crack tip for the damage rates `rate_d`
    /// (dD/dN): its rate the largest within 2d, and (unless the model
    /// lets cracks nucleate in intact material) a broken contact beside it.
    pub fn is_tip(model: &Model, state: &DamageState, rate_d: &[f64], c: ContactId) -> bool {
        let l = &model.lattice;
        if !model.nucleation && !l.neighbours(c).any(|k| state.broken[k.idx()]) {
            return false;
        }
        l.contacts_within(c, 2.0 * l.diameter)
            .into_iter()
            .filter(|k| !state.broken[k.idx()])
            .all(|k| rate_d[k.idx()] <= rate_d[c.idx()])
    }

    /// The intact contacts of `state` at D = 1 that are tips by the damage
    /// rates `rate_d` ([`Self::is_tip`]).
    /// Their ΔK comes from their energy paths.
    pub fn tips_by_rate(model: &Model, state: &DamageState, rate_d: &[f64]) -> Tips {
        Tips {
            contacts: failed_intact(state)
                .filter(|&c| Self::is_tip(model, state, rate_d, c))
                .collect(),
            released: Vec::new(),
        }
    }

    /// Resolves every intact contact at D = 1 (SPEC §5): those of `tips`
    /// that pass the Paris criterion break, all others are reset. `cycle` labels the
    /// ruptures; `at` is the time from which N_c is counted: cycles
    /// (fractional inside a cycle) at constant amplitude, the Paris clock
    /// of a load history (`Schedule::paris_clock`: reference cycles), whose
    /// running `load` then scales the ΔK and K_max that the energy path
    /// gives at the reference load (the threshold and the toughness apply
    /// to the running load's; the ruptures report it).
    pub fn resolve(
        &mut self,
        model: &Model,
        state: &mut DamageState,
        cycle: u64,
        at: f64,
        load: Option<Load>,
        tips: &Tips,
    ) -> Resolution {
        let l = &model.lattice;
        let at_one: Vec<ContactId> = failed_intact(state).collect();
        let released = &tips.released;
        let tips: Vec<bool> = at_one.iter().map(|c| tips.contacts.contains(c)).collect();
        let mut out = Resolution::default();
        let mut broke = Vec::new();
        let mut waiting = Vec::new();
        for (&c, &tip) in at_one.iter().zip(&tips) {
            let k = c.idx();
            let mut breaks = false;
            if tip {
                let pairs = self.earlier_pairs.as_ref().or(self.latest_pairs.as_ref());
                let cos_psi = pairs
                    .and_then(|p| contact_stress(l, p, c))
                    .map(|s| advance_cosine(s.principal().angle, &model.crack_normals))
                    .unwrap_or(1.0)
                    .max(1e-6);
                let da = advance_length(l.diameter, cos_psi);
                // At the reference load, then for the running one.
                let energy = released
                    .iter()
                    .find(|(r, _)| *r == k)
                    .map_or(self.energy[k], |&(_, e)| e);
                let delta_g = energy / (model.thickness * da);
                let delta_k = (model.elastic.young * delta_g).sqrt();
                let c_here = self.paris.c * model.factors.of(Parameter::ParisC, k);
                let dadn = c_here * delta_k.powf(self.paris.m);
                let n_c = (at - self.since[k]).max(0.0);
                let k_max = delta_k / range_fraction(model.ratio);
                let (range, peak) =
                    load.map_or((1.0, 1.0), |l| (l.range_scale(model.ratio), l.scale));
                let (delta_k_now, k_max_now) = (range * delta_k, peak * k_max);
                if self.paris.toughness.is_some_and(|kc| k_max_now >= kc) {
                    out.unstable = true;
                }
                let above_threshold = self.paris.threshold.is_none_or(|th| delta_k_now >= th);
                if above_threshold && dadn > 0.0 && dadn * n_c < da {
                    waiting.push((k, da / dadn));
                }
                if above_threshold && dadn * n_c >= da {
                    breaks = true;
                    let m = l.midpoint(c);
                    let dadn_now = c_here * delta_k_now.powf(self.paris.m);
                    broke.push((c, m, range * range * delta_g, delta_k_now, dadn_now));
                }
            }
            if breaks {
                state.broken[k] = true;
            } else {
                state.set_y(model.l2r_of(k), k, 0.0);
                self.restart_path(k);
                out.resets += 1;
            }
        }
        for (c, _, _, _, _) in &broke {
            for n in l.neighbours(*c) {
                self.since[n.idx()] = at;
            }
        }
        out.waits = waiting
            .into_iter()
            .map(|(k, cycles)| (k, self.since[k] + cycles, cycles))
            .collect();
        let crack_length = model.crack_length(state);
        out.ruptures = broke
            .into_iter()
            .map(|(contact, m, delta_g, delta_k, dadn)| Rupture {
                cycle,
                contact,
                x: m[0],
                y: m[1],
                crack_length,
                delta_g,
                delta_k,
                dadn,
            })
            .collect();
        out
    }
}

/// The intact contacts of `state` at D = 1, in order.
pub fn failed_intact(state: &DamageState) -> impl Iterator<Item = ContactId> + '_ {
    (0..state.damage.len())
        .filter(|&c| !state.broken[c] && state.damage[c] >= 1.0)
        .map(ContactId::from_usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::fixtures::{centre_cracked_plate, next_right_contact, ARTICLE_PARIS};
    use approx::assert_relative_eq;

    const PARIS: Paris = ARTICLE_PARIS;

    fn field(dn: f64, n: f64, dt: f64, t: f64) -> ContactField {
        ContactField {
            dn: vec![dn],
            dt: vec![dt],
            normal: vec![n],
            shear: vec![t],
        }
    }

    #[test]
    fn energy_path_adds_the_triangles_of_its_peaks() {
        // a = (1 um, 10 N), b = (2 um, 5 N): |1e-6 * 5 - 2e-6 * 10| / 2 = 7.5e-6 J;
        // tangential a = (1 um, 1 N), b = (3 um, 2 N): |2e-6 - 3e-6| / 2 = 0.5e-6 J.
        let mut g = Growth::new(PARIS, 1);
        let state = DamageState::undamaged(1);
        let pairs = PairField::default();
        g.accumulate(&state, &field(1e-6, 10.0, 1e-6, 1.0), &pairs);
        assert_eq!(g.energy[0], 0.0);
        g.accumulate(&state, &field(2e-6, 5.0, 3e-6, 2.0), &pairs);
        assert_relative_eq!(g.energy[0], 8.0e-6, max_relative = 1e-12);
        // A reset contact restarts its path at the next peak.
        g.restart[0] = true;
        g.energy[0] = 0.0;
        g.accumulate(&state, &field(9e-6, 1.0, 0.0, 0.0), &pairs);
        assert_eq!(g.energy[0], 0.0);
        g.accumulate(&state, &field(9e-6, 0.0, 0.0, 0.0), &pairs);
        assert_relative_eq!(g.energy[0], 4.5e-6, max_relative = 1e-12);
    }

    #[test]
    fn the_advance_follows_the_crack_rows() {
        use std::f64::consts::PI;
        let horizontal = crack_normals(0.0);
        assert_eq!(horizontal, vec![0.5 * PI]);
        // Vertical tension on a horizontal crack: cos ψ = 1; 20° off: cos 20°.
        assert_eq!(advance_cosine(0.5 * PI, &horizontal), 1.0);
        assert_relative_eq!(
            advance_cosine(70f64.to_radians(), &horizontal),
            20f64.to_radians().cos(),
            max_relative = 1e-12
        );
        // A vertical crack runs on the 60° and 120° rows: horizontal
        // tension is 30° off both normals.
        let vertical = crack_normals(0.5 * PI);
        assert_eq!(vertical.len(), 2);
        assert_relative_eq!(
            advance_cosine(0.0, &vertical),
            (PI / 6.0).cos(),
            max_relative = 1e-12
        );
        // A crack along 60°: its normal at 150°.
        assert_eq!(crack_normals(PI / 3.0), vec![ROW_NORMALS[2]]);
        assert_relative_eq!(ROW_NORMALS[2], 5.0 * PI / 6.0, max_relative = 1e-15);
        // In intact material all three families: never below cos 30°.
        for k in 0..360 {
            let a = f64::from(k).to_radians();
            assert!(advance_cosine(a, &ROW_NORMALS) >= (PI / 6.0).cos() - 1e-12);
        }
    }

    #[test]
    fn damage_rates_are_not_cut_at_failure() {
        // α = -2.25: D = (3.25 Y)^(1/3.25). A contact at D = 0.99 whose Y
        // after one cycle corresponds to D = 1.1 has dD/dN = 0.11 (capped:
        // 0.01); one going from D = 0.2 to 0.5 has 0.3 in one cycle and 0.15
        // over two; a contact reset to D = 0 keeps a rate ≥ 0.
        let l2r = L2r {
            alpha: -2.25,
            beta: 4.0,
            c: 5e16,
        };
        let y = |d: f64| d.powf(3.25) / 3.25;
        let r = Growth::damage_rates(|_| &l2r, &[0.99, 0.2, 0.3], &[y(1.1), y(0.5), 0.0], 1);
        assert_relative_eq!(r[0], 0.11, max_relative = 1e-12);
        assert_relative_eq!(r[1], 0.3, max_relative = 1e-12);
        assert_eq!(r[2], 0.0);
        let two = Growth::damage_rates(|_| &l2r, &[0.2], &[y(0.5)], 2);
        assert_relative_eq!(two[0], 0.15, max_relative = 1e-12);
    }

    #[test]
    fn a_tip_breaks_when_paris_has_had_its_cycles_and_resets_otherwise() {
        // d = 4 mm plate, a0 = 10 mm. The crossing contact just beyond the right
        // tip is a tip when its rate is the largest within 2d.
        let mut case = centre_cracked_plate(0.010, 0.004);
        case.paris = Some(PARIS);
        let model = Model::from_case(&case).unwrap();
        let l = &model.lattice;
        let state = model.initial_state();
        let tip = next_right_contact(&model, &state).unwrap();
        let mut rate = vec![0.01; l.contacts.len()];
        rate[tip.idx()] = 0.1;
        assert!(Growth::is_tip(&model, &state, &rate, tip));
        let far = ContactId(0);
        assert!(
            !Growth::is_tip(&model, &state, &rate, far),
            "no broken neighbour"
        );
        // ΔG = E / (t da) with t = d = 4 mm, da = d/2 (no pair field: cos ψ = 1);
        // energy 8e-6 J: ΔG = 1 J/m², ΔK = sqrt(3e10) = 1.732e5, c ΔK^m = 3e-10 ΔK^1.03,
        // Paris time da / (c ΔK^m).
        let energy = 8e-6;
        let delta_k = (30e9f64 * 1.0).sqrt();
        let dadn = 3e-10 * delta_k.powf(1.03);
        let paris_cycles = 0.002 / dadn;
        for (cycle, breaks) in [
            ((paris_cycles * 0.9) as u64, false),
            (paris_cycles.ceil() as u64, true),
        ] {
            let mut g = Growth::new(PARIS, l.contacts.len());
            g.energy[tip.idx()] = energy;
            let mut s = state.clone();
            s.set_y(&model.l2r, tip.idx(), model.l2r.y_at_failure());
            let tips = Growth::tips_by_rate(&model, &s, &rate);
            let res = g.resolve(&model, &mut s, cycle, cycle as f64, None, &tips);
            assert_eq!(s.broken[tip.idx()], breaks, "cycle {cycle}");
            if breaks {
                assert_eq!(res.ruptures.len(), 1);
                assert_relative_eq!(res.ruptures[0].delta_g, 1.0, max_relative = 1e-12);
                assert_relative_eq!(res.ruptures[0].delta_k, delta_k, max_relative = 1e-12);
                assert_relative_eq!(res.ruptures[0].dadn, dadn, max_relative = 1e-12);
                // The crack grew by one contact: a0 + d/2.
                assert_relative_eq!(res.ruptures[0].crack_length, 0.012, max_relative = 1e-9);
                // N_c restarts for the contacts around it.
                assert!(l.neighbours(tip).all(|n| g.since[n.idx()] == cycle as f64));
            } else {
                assert_eq!(res.resets, 1);
                assert_eq!(s.damage[tip.idx()], 0.0);
                assert_eq!(g.energy[tip.idx()], 0.0);
                // It waits for Paris from cycle 0 (the initial crack's N_c).
                assert_eq!(res.waits.len(), 1);
                let (c, wake, cycles) = res.waits[0];
                assert_eq!(c, tip.idx());
                assert_relative_eq!(cycles, paris_cycles, max_relative = 1e-12);
                assert_relative_eq!(wake, paris_cycles, max_relative = 1e-12);
            }
            if breaks {
                assert!(res.waits.is_empty());
            }
        }
    }
}
