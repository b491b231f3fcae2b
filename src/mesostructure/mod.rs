//! The mesostructure (SPEC §11): per-contact factors with mean 1 on the
//! contact parameters, from seeded random fields ([`field`]).

pub mod aggregates;
pub mod field;

use crate::lattice::ids::ContactId;
use crate::lattice::Lattice;
use field::{gaussian_field, Marginal};

/// A contact parameter a field multiplies.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Parameter {
    /// Young's modulus (both springs of the contact).
    #[serde(rename = "young")]
    Young,
    /// The damage law's C.
    #[serde(rename = "damage.c")]
    DamageC,
    /// The Paris law's c.
    #[serde(rename = "paris.c")]
    ParisC,
}

/// One `[[mesostructure.field]]`.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct FieldSpec {
    /// What it multiplies.
    pub parameter: Parameter,
    /// Its marginal: family and coefficient of variation.
    pub distribution: field::Distribution,
    /// Coefficient of variation of the factor.
    pub cov: f64,
    /// Correlation length ℓ of `ρ(r) = exp(-r²/ℓ²)`, m (0: independent per
    /// contact).
    pub correlation_length: f64,
}

/// `[mesostructure]`: the seed and the fields.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mesostructure {
    /// Seed of every field (the k-th field on stream k).
    pub seed: u64,
    /// The fields.
    pub fields: Vec<FieldSpec>,
    /// Aggregates (None: one phase).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aggregates: Option<aggregates::AggregateSpec>,
}

/// The factor of each contact on each parameter (None: 1 everywhere).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactFactors {
    /// Young's modulus.
    pub young: Option<Vec<f64>>,
    /// The damage law's C.
    pub damage_c: Option<Vec<f64>>,
    /// The Paris law's c.
    pub paris_c: Option<Vec<f64>>,
    /// Whether each particle lies in an aggregate (None: one phase).
    pub aggregate: Option<Vec<bool>>,
}

impl ContactFactors {
    /// The factors of `meso` at the contact midpoints of `lattice`, the
    /// aggregates placed in `outline`; fields and phases on one parameter
    /// multiply.
    ///
    /// # Errors
    /// Aggregates that do not fit (the message names the fraction).
    pub fn new(
        lattice: &Lattice,
        meso: &Mesostructure,
        outline: &crate::lattice::outline::Outline,
    ) -> Result<Self, String> {
        let points: Vec<[f64; 2]> = (0..lattice.contacts.len())
            .map(|c| lattice.midpoint(ContactId::from_usize(c)))
            .collect();
        let mut out = Self::default();
        for (k, f) in meso.fields.iter().enumerate() {
            let marginal = Marginal::new(f.distribution, f.cov);
            let g = gaussian_field(meso.seed, k as u64, f.correlation_length, &points);
            let slot = match f.parameter {
                Parameter::Young => &mut out.young,
                Parameter::DamageC => &mut out.damage_c,
                Parameter::ParisC => &mut out.paris_c,
            };
            let values = slot.get_or_insert_with(|| vec![1.0; points.len()]);
            for (v, g) in values.iter_mut().zip(&g) {
                *v *= marginal.factor(*g);
            }
        }
        if let Some(spec) = &meso.aggregates {
            let placed = aggregates::place(outline, spec, meso.seed)?;
            let p = &lattice.particles;
            let phase = aggregates::inside((0..p.len()).map(|k| [p.x[k], p.y[k]]), &placed);
            let cs = &lattice.contacts;
            let n = cs.len();
            let apply = |slot: &mut Option<Vec<f64>>, of: fn(&aggregates::PhaseFactors) -> f64| {
                if of(&spec.phase) == 1.0 && of(&spec.itz) == 1.0 {
                    return;
                }
                let values = slot.get_or_insert_with(|| vec![1.0; n]);
                for (c, v) in values.iter_mut().enumerate() {
                    match (phase[cs.i[c].idx()], phase[cs.j[c].idx()]) {
                        (true, true) => *v *= of(&spec.phase),
                        (false, false) => {}
                        _ => *v *= of(&spec.itz),
                    }
                }
            };
            apply(&mut out.young, |f| f.young);
            apply(&mut out.damage_c, |f| f.damage_c);
            apply(&mut out.paris_c, |f| f.paris_c);
            out.aggregate = Some(phase);
        }
        Ok(out)
    }

    /// Whether each contact of `lattice` joins two aggregate discs (None:
    /// one phase).
    pub fn aggregate_contacts(&self, lattice: &Lattice) -> Option<Vec<bool>> {
        let phase = self.aggregate.as_ref()?;
        let cs = &lattice.contacts;
        Some(
            (0..cs.len())
                .map(|c| phase[cs.i[c].idx()] && phase[cs.j[c].idx()])
                .collect(),
        )
    }

    /// The factor of contact `c` on `parameter`.
    pub fn of(&self, parameter: Parameter, c: usize) -> f64 {
        let v = match parameter {
            Parameter::Young => &self.young,
            Parameter::DamageC => &self.damage_c,
            Parameter::ParisC => &self.paris_c,
        };
        v.as_ref().map_or(1.0, |v| v[c])
    }
}
