//! ΔK from the elastic release of a tip contact (`paris.delta_k =
//! "elastic"`): the static K-calibration of SPEC §5 taken at the crack as
//! it stands.
//!
//! The lattice is solved at the peak load with its broken contacts and no
//! damage, once as it is and once with the tip contact c removed. For a
//! linear lattice the potential energy that removing c releases is
//! `ΔΠ = (N_0 dn_1 + T_0 dt_1)/2`: the forces of c in the first solve
//! times its openings in the second. (With `K = K' + B k Bᵀ`, k the
//! contact's spring stiffnesses and B its openings as rows on the DOFs,
//! Woodbury gives the forces before the removal from the openings after
//! it, `F_0 = k Bᵀ K⁻¹ f = (k⁻¹ + C')⁻¹ δ_1`, `δ_1 = Bᵀ K'⁻¹ f`,
//! `C' = Bᵀ K'⁻¹ B`; so `ΔΠ = ½ fᵀ (K'⁻¹ - K⁻¹) f = ½ δ_1ᵀ F_0`, which at
//! constant force is the calibration's `F (u_after - u_before)/2`.) Then
//! `ΔG = ΔΠ / (t da)` as for the damage path.
//!
//! This is the ΔK a crack-growth test computes from its load and crack
//! length with the specimen's K-calibration: the damage around the tip does
//! not enter it (it enters the time at which the tip reaches D = 1). The
//! damage path's ΔK does include that damage, whose zone spans more
//! contacts as d shrinks, so growth by it does not converge to the Paris
//! law with the specimen's K (docs/model.md).
//!
//! Each solve factorises afresh (no reuse), so that the result is a
//! function of the crack alone and a resumed run repeats it bit for bit;
//! the crack's own solve is kept until a contact breaks.

use crate::drive::quasi_static::GROUND_SPRING;
use crate::fracture::growth::{failed_intact, Growth, Tips};
use crate::lattice::ids::ContactId;
use crate::laws::contact::ContactField;
use crate::model::boundary::DofMap;
use crate::model::state::DamageState;
use crate::model::Model;
use crate::solver::quasi_static::{QuasiStatic, SolveError};

/// The elastic lattice of the crack as it stands, and its peak solve.
pub struct ElasticRelease {
    solver: QuasiStatic,
    /// The broken contacts `crack` was solved for.
    broken: Vec<bool>,
    /// The contact field of the crack as it stands (None: not solved yet).
    crack: Option<ContactField>,
    /// The releases computed for this crack, J.
    released: Vec<(usize, f64)>,
}

impl ElasticRelease {
    /// For `model`'s lattice under the boundary conditions `dofs` (the
    /// case's, not renumbered).
    pub fn new(model: &Model, dofs: DofMap) -> Result<Self, SolveError> {
        Ok(Self {
            solver: QuasiStatic::new(&model.lattice, dofs)?,
            broken: Vec::new(),
            crack: None,
            released: Vec::new(),
        })
    }

    /// Solves so far.
    pub fn solves(&self) -> u64 {
        self.solver.solves
    }

    /// Counts the solves from `solves` (a resumed run's).
    pub fn count_from(&mut self, solves: u64) {
        self.solver.solves = solves;
    }

    /// The time of those solves since the run started or resumed
    /// (assembly, factorisation, solve).
    pub fn time(&self) -> std::time::Duration {
        let t = &self.solver.timings;
        t.assembly + t.factorisation + t.solve
    }

    /// The potential energy (J) that removing contact `c` from the
    /// undamaged lattice with `state`'s broken contacts releases at the
    /// reference peak load.
    pub fn energy(
        &mut self,
        model: &Model,
        state: &DamageState,
        c: ContactId,
    ) -> Result<f64, SolveError> {
        if self.broken != state.broken {
            self.broken.clone_from(&state.broken);
            self.crack = None;
            self.released.clear();
        }
        if let Some(&(_, e)) = self.released.iter().find(|(k, _)| *k == c.idx()) {
            return Ok(e);
        }
        let mut cut = DamageState::undamaged(state.broken.len());
        cut.broken.clone_from(&state.broken);
        if self.crack.is_none() {
            self.crack = Some(self.field(model, &cut)?);
        }
        cut.broken[c.idx()] = true;
        let removed = self.field(model, &cut)?;
        let k = c.idx();
        let before = self.crack.as_ref().expect("solved above");
        let e =
            (0.5 * (before.normal[k] * removed.dn[k] + before.shear[k] * removed.dt[k])).max(0.0);
        self.released.push((k, e));
        Ok(e)
    }

    /// The intact contacts of `state` at D = 1 that are tips, and the
    /// elastic release (J) of each. A tip releases the most among the
    /// intact contacts within 2d of it that share a particle with a broken
    /// contact (the largest energy release rate picks the crack's path, as
    /// the largest dD/dN does by default). A contact with no broken
    /// neighbour is a tip only where cracks nucleate, by the damage rates
    /// `rate_d` ([`Growth::is_tip`]).
    pub fn tips(
        &mut self,
        model: &Model,
        state: &DamageState,
        rate_d: &[f64],
    ) -> Result<Tips, SolveError> {
        let l = &model.lattice;
        let beside_crack = |k: ContactId| l.neighbours(k).any(|n| state.broken[n.idx()]);
        let failed: Vec<ContactId> = failed_intact(state).collect();
        let mut tips = Tips::default();
        for c in failed {
            let tip = if beside_crack(c) {
                let own = self.energy(model, state, c)?;
                let mut largest = true;
                for k in l.contacts_within(c, 2.0 * l.diameter) {
                    if k != c && !state.broken[k.idx()] && beside_crack(k) {
                        largest &= self.energy(model, state, k)? <= own;
                    }
                }
                largest
            } else {
                Growth::is_tip(model, state, rate_d, c)
            };
            if tip {
                tips.contacts.push(c);
                tips.released.push((c.idx(), self.energy(model, state, c)?));
            }
        }
        Ok(tips)
    }

    /// The contact field of `state` solved at the reference peak; when the
    /// cut leaves a mechanism (a fragment), with ground springs of
    /// [`GROUND_SPRING`]` · kn` on every particle from then on.
    fn field(&mut self, model: &Model, state: &DamageState) -> Result<ContactField, SolveError> {
        let factors = model.stiffness_factors(state);
        let u = match self.solver.solve(&model.lattice, &model.law, &factors) {
            Err(SolveError::Singular { .. }) if self.solver.ground_stiffness() == 0.0 => {
                self.solver
                    .ground_springs(GROUND_SPRING * model.law.springs.kn);
                self.solver.solve(&model.lattice, &model.law, &factors)
            }
            u => u,
        }?;
        Ok(ContactField::evaluate(
            &model.lattice,
            &model.law,
            &factors,
            &u,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::fixtures::{centre_cracked_plate, next_right_contact, ARTICLE_PARIS};
    use approx::assert_relative_eq;

    #[test]
    fn the_release_is_the_potential_energy_that_removing_the_tip_frees() {
        // The centre crack a0 = 10 mm at d = 4 mm under the platen's constant
        // force F: removing the next crossing contact right of the centre
        // releases ΔΠ = F (u_after - u_before)/2 (SPEC §5's calibration),
        // which the contact's own forces and openings must give.
        let mut case = centre_cracked_plate(0.010, 0.004);
        case.paris = Some(ARTICLE_PARIS);
        let model = Model::from_case(&case).unwrap();
        let l = &model.lattice;
        let state = model.initial_state();
        let tip = next_right_contact(&model, &state).unwrap();
        let mut release = ElasticRelease::new(&model, model.dofs(&case)).unwrap();
        let e = release.energy(&model, &state, tip).unwrap();

        let mut solver = QuasiStatic::new(l, model.dofs(&case)).unwrap();
        let platen = l.top_row()[0].idx() * 3 + 1;
        let force = case.loading.amplitude * l.carrying_width() * model.thickness;
        let before = solver
            .solve(l, &model.law, &model.stiffness_factors(&state))
            .unwrap()[platen];
        let mut cut = state.clone();
        cut.broken[tip.idx()] = true;
        let after = solver
            .solve(l, &model.law, &model.stiffness_factors(&cut))
            .unwrap()[platen];
        let by_platen = 0.5 * force * (after - before);
        assert!(by_platen > 0.0);
        assert_relative_eq!(e, by_platen, max_relative = 1e-9);
        // Damage does not enter it; a second tip of the same crack reuses
        // the crack's solve and gives the same as a fresh one.
        let mut damaged = state.clone();
        damaged.damage.iter_mut().for_each(|d| *d = 0.5);
        assert_eq!(release.energy(&model, &damaged, tip).unwrap(), e);
        let mut fresh = ElasticRelease::new(&model, model.dofs(&case)).unwrap();
        assert_eq!(fresh.energy(&model, &damaged, tip).unwrap(), e);

        // Every intact neighbour of the crack within 2d of the tip at D = 1
        // with it: the contact ahead on the crack's line releases the most
        // and is the only tip; without it, none of them is one.
        let near: Vec<ContactId> = l
            .contacts_within(tip, 2.0 * l.diameter)
            .into_iter()
            .filter(|&k| k != tip && l.neighbours(k).any(|n| state.broken[n.idx()]))
            .collect();
        assert!(near.len() >= 4, "{} neighbours", near.len());
        let rates = vec![0.0; l.contacts.len()];
        let mut failed = state.clone();
        for &k in near.iter().chain([&tip]) {
            failed.set_y(&model.l2r, k.idx(), model.l2r.y_at_failure());
        }
        let tips = release.tips(&model, &failed, &rates).unwrap();
        assert_eq!(tips.contacts, vec![tip]);
        assert_eq!(tips.released, vec![(tip.idx(), e)]);
        failed.set_y(&model.l2r, tip.idx(), 0.0);
        assert!(release
            .tips(&model, &failed, &rates)
            .unwrap()
            .contacts
            .is_empty());
    }
}
