//! The Paris law of fatigue crack growth, `da/dN = c ΔK^m`, with its
//! optional threshold and toughness (SPEC §5).

use serde::Serialize;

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
}
