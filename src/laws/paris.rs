//! The Paris law of fatigue crack growth, `da/dN = c ΔK^m`, with its
//! optional threshold and toughness (SPEC §5).

use serde::{Deserialize, Serialize};

use crate::laws::damage::LoadRatio;

/// Paris-law parameters (crack growth), SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paris {
    /// Coefficient c, m/cycle/(Pa·√m)^m.
    pub c: f64,
    /// Exponent m.
    pub m: f64,
    /// Threshold ΔK_th, Pa·√m.
    pub threshold: Option<f64>,
    /// Toughness K_c, Pa·√m.
    pub toughness: Option<f64>,
    /// Where a tip's ΔK comes from; None: the one of the run's scheme
    /// ([`crate::case::Case::delta_k`]).
    pub delta_k: Option<DeltaK>,
}

/// Where the ΔK of the rupture criterion comes from (`paris.delta_k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaK {
    /// The energy released along the tip contact's own damage path (SPEC
    /// §5): the damage around the tip adds to it.
    DamagePath,
    /// The elastic release of the tip contact from the undamaged lattice
    /// with the crack as it stands ([`crate::fracture::release`]): the
    /// lattice's static K-calibration at the current crack.
    Elastic,
}

/// `ΔK / K_max` of a cycle at load ratio R: `1 - R` when R > 0, and 1 when
/// R ≤ 0 (the compressive part of a cycle closes the crack and adds no
/// range).
pub fn range_fraction(ratio: LoadRatio) -> f64 {
    1.0 - ratio.value().max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_tensile_part_of_a_cycle_is_its_range() {
        let r = |v| range_fraction(LoadRatio::new(v).unwrap());
        assert_eq!(r(-1.0), 1.0);
        assert_eq!(r(0.0), 1.0);
        assert_eq!(r(0.1), 0.9);
        assert_eq!(r(0.5), 0.5);
    }
}
