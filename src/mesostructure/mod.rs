//! The mesostructure (SPEC §11): per-contact factors with mean 1 on the
//! contact parameters, from seeded random fields ([`field`]).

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
}

impl ContactFactors {
    /// The factors of `meso` at the contact midpoints of `lattice`; fields
    /// on one parameter multiply.
    pub fn new(lattice: &Lattice, meso: &Mesostructure) -> Self {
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
        out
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
