//! The static model of a case (lattice, laws, boundary conditions), the
//! damage state, and the evaluation of one load peak from its solved
//! displacements: pair stresses, equivalent strains and the damage rate of
//! every contact.

pub mod boundary;
pub mod crack;
pub mod schedule;
pub mod specimen;
pub mod state;

use crate::lattice::Lattice;
use crate::laws::contact::{ContactField, ContactLaw};
use crate::laws::damage::{L2r, LoadRatio};
use crate::laws::material::Elastic;
use crate::laws::pairs::{ContactStrains, PairField, PairGeometry, PairInputs};
use crate::model::crack::CrackLine;
use crate::model::state::DamageState;

/// Everything that does not change during a run.
#[derive(Clone, Debug)]
pub struct Model {
    /// The lattice.
    pub lattice: Lattice,
    /// Undamaged elastic constants E0, ν.
    pub elastic: Elastic,
    /// Thickness t, m.
    pub thickness: f64,
    /// Contact law.
    pub law: ContactLaw,
    /// Damage law (the matrix's where the aggregates have their own).
    pub l2r: L2r,
    /// The aggregate phase's damage law and the contacts that follow it
    /// (those joining two aggregate discs); None: one law everywhere.
    pub phase_law: Option<PhaseLaw>,
    /// Load ratio R.
    pub ratio: LoadRatio,
    /// Pair geometry.
    pub pair_geometry: PairGeometry,
    /// The centre crack's row gap (always defined: the crack length is
    /// measured on it), and the initial half-length a0, m.
    pub crack: CrackLine,
    /// Initial crack half-length a0, m (none: uncracked).
    pub initial_crack: Option<f64>,
    /// Paris law: crack growth (none: damage only).
    pub paris: Option<crate::laws::paris::Paris>,
    /// The specimen's supports, loading head, cut contacts and probes.
    pub specimen: specimen::OnLattice,
    /// Normals (rad from x) of the row families the crack runs on (SPEC
    /// §5's ψ): the horizontal rows of the centre crack, those of the
    /// cuts' directions, all three for a crack that starts in intact
    /// material.
    pub crack_normals: Vec<f64>,
    /// Per-contact factors of the mesostructure's random fields (all 1
    /// without `[mesostructure]`).
    pub factors: crate::mesostructure::ContactFactors,
    /// Cracks may nucleate in intact material (SPEC §5's option): a tip
    /// needs no broken neighbour. On for a case with `[paris]` that starts
    /// with no broken contact (no centre crack, no cut).
    pub nucleation: bool,
}

/// A second damage law, followed by some contacts.
#[derive(Clone, Debug)]
pub struct PhaseLaw {
    /// The law (its C is the matrix's: the phase's C is a factor in
    /// [`Model::factors`]).
    pub l2r: L2r,
    /// Whether each contact follows it.
    pub contacts: Vec<bool>,
}

/// The solved peak of one cycle.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Peak {
    /// Full displacement vector at the peak (3 DOF per particle), m and rad.
    pub u: Vec<f64>,
    /// Contact displacements and forces.
    pub field: ContactField,
    /// Pair strains and stresses.
    pub pairs: PairField,
    /// Contact equivalent strains ε̄⁺, ε̄⁻.
    pub strains: ContactStrains,
    /// Reaction force (N, imposed strain) or platen displacement (m, imposed stress).
    pub response: f64,
    /// Damage rate `dY/dN` of every contact for one cycle at this state.
    pub rates: Vec<f64>,
}

impl Peak {
    /// The same state at `k` times the load (the lattice is linear at fixed
    /// damage): displacements, forces, strains, stresses and the response
    /// times `k`; the rates are left as they are.
    pub fn rescale(&mut self, k: f64) {
        let times = |v: &mut Vec<f64>| v.iter_mut().for_each(|x| *x *= k);
        times(&mut self.u);
        times(&mut self.field.dn);
        times(&mut self.field.dt);
        times(&mut self.field.normal);
        times(&mut self.field.shear);
        for x in self
            .pairs
            .strain
            .iter_mut()
            .chain(self.pairs.stress.iter_mut())
        {
            *x = *x * k;
        }
        for e in &mut self.pairs.equivalent {
            e[0] *= k;
            e[1] *= k;
        }
        times(&mut self.strains.plus);
        times(&mut self.strains.minus);
        self.response *= k;
    }
}

impl Model {
    /// The stiffness factor of every contact: `1 - D` (at least the
    /// residual; 0 when broken) times its Young's-modulus factor.
    pub fn stiffness_factors(&self, state: &DamageState) -> Vec<f64> {
        let mut f = state.stiffness_factors();
        if let Some(young) = &self.factors.young {
            f.iter_mut().zip(young).for_each(|(f, y)| *f *= y);
        }
        f
    }

    /// The damage law of contact `c`.
    #[inline]
    pub fn l2r_of(&self, c: usize) -> &L2r {
        match &self.phase_law {
            Some(p) if p.contacts[c] => &p.l2r,
            _ => &self.l2r,
        }
    }

    /// The damage law's C factor of contact `c` (1 without a field).
    pub fn damage_factor(&self, c: usize) -> f64 {
        self.factors.of(crate::mesostructure::Parameter::DamageC, c)
    }

    /// The undamaged state, with the contacts across the initial crack broken.
    pub fn initial_state(&self) -> DamageState {
        let mut state = DamageState::undamaged(self.lattice.contacts.len());
        if let Some(a0) = self.initial_crack {
            for c in self.crack.initial_crack(&self.lattice, a0) {
                state.broken[c.idx()] = true;
            }
        }
        for c in &self.specimen.cut {
            state.broken[c.idx()] = true;
        }
        state
    }

    /// Crack length of a state, m: on the plate, the centre crack's (SPEC
    /// §8); on a general specimen, the growth from the cuts' tips or the
    /// extent of a nucleated crack ([`crack::grown_length`], SPEC §9).
    pub fn crack_length(&self, state: &DamageState) -> f64 {
        if self.specimen.plate {
            return self.crack.length(&self.lattice, &state.broken);
        }
        let mut initial = vec![false; state.broken.len()];
        for c in &self.specimen.cut {
            initial[c.idx()] = true;
        }
        crack::grown_length(&self.lattice, &state.broken, &initial, &self.specimen.tips)
    }

    /// The inputs of the pair stresses of `state` with the contact field `field`.
    pub fn pair_inputs<'a>(
        &'a self,
        state: &'a DamageState,
        field: &'a ContactField,
    ) -> PairInputs<'a> {
        PairInputs {
            lattice: &self.lattice,
            geometry: &self.pair_geometry,
            elastic: self.elastic,
            thickness: self.thickness,
            damage: &state.damage,
            broken: &state.broken,
            field,
        }
    }

    /// The peak of `state` from its solved displacements `u` (full vector),
    /// their contact field and the response read from them: pair stresses,
    /// equivalent strains and the damage rate `dY/dN` of every contact for
    /// one cycle at this state.
    pub fn peak(
        &self,
        state: &DamageState,
        u: Vec<f64>,
        field: ContactField,
        response: f64,
    ) -> Peak {
        let pairs = PairField::evaluate(self.pair_inputs(state, &field));
        let strains = ContactStrains::average(&self.lattice, &pairs);
        let rates = self.rates(state, &strains, None);
        Peak {
            u,
            field,
            pairs,
            strains,
            response,
            rates,
        }
    }

    /// The damage rate `dY/dN` of every contact of `state` whose peak
    /// strains are `strains`, for one cycle of the reference load (None:
    /// `loading.amplitude` at the case's ratio) or of `load` (the strains
    /// times its scale, at its ratio: a block of a load history).
    pub fn rates(
        &self,
        state: &DamageState,
        strains: &ContactStrains,
        load: Option<crate::model::schedule::Load>,
    ) -> Vec<f64> {
        strains
            .plus
            .iter()
            .zip(&strains.minus)
            .enumerate()
            .map(|(c, (p, m))| {
                // Broken and fully damaged contacts accumulate no more
                // damage, nor do those of elastic regions.
                if state.broken[c] || state.damage[c] >= 1.0 || !self.specimen.damages(c) {
                    return 0.0;
                }
                let rate = match load {
                    None => self.l2r_of(c).cycle_increment(*p, *m, self.ratio),
                    Some(l) if l.scale == 0.0 => 0.0,
                    Some(l) => {
                        l.weight
                            * self
                                .l2r_of(c)
                                .cycle_increment(l.scale * p, l.scale * m, l.ratio)
                    }
                };
                match &self.factors.damage_c {
                    None => rate,
                    Some(f) => f[c] * rate,
                }
            })
            .collect()
    }
}
