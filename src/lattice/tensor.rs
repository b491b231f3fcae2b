//! Symmetric 2×2 tensors (stress, strain) and their principal values.

use std::ops::{Add, Mul};

/// Symmetric tensor `[[xx, xy], [xy, yy]]` (Pa for stress, - for strain).
#[derive(Copy, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sym2 {
    /// xx component.
    pub xx: f64,
    /// yy component.
    pub yy: f64,
    /// xy component.
    pub xy: f64,
}

/// Principal values of a [`Sym2`], `first ≥ second`, and the angle of the
/// first principal axis from x, rad in (-π/2, π/2].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Principal {
    /// Major principal value (σ_I).
    pub first: f64,
    /// Minor principal value (σ_II).
    pub second: f64,
    /// Angle of the σ_I axis from x, rad.
    pub angle: f64,
}

impl Sym2 {
    /// Tensor from components.
    pub const fn new(xx: f64, yy: f64, xy: f64) -> Self {
        Self { xx, yy, xy }
    }

    /// `a n⊗n + b t⊗t + c (n⊗t + t⊗n)`: a tensor given in the orthonormal
    /// frame `(n, t)`.
    pub fn from_frame(n: [f64; 2], t: [f64; 2], nn: f64, tt: f64, nt: f64) -> Self {
        Self {
            xx: nn * n[0] * n[0] + tt * t[0] * t[0] + 2.0 * nt * n[0] * t[0],
            yy: nn * n[1] * n[1] + tt * t[1] * t[1] + 2.0 * nt * n[1] * t[1],
            xy: nn * n[0] * n[1] + tt * t[0] * t[1] + nt * (n[0] * t[1] + t[0] * n[1]),
        }
    }

    /// Principal values `(σ_I, σ_II)`, `σ_I ≥ σ_II`, without the angle.
    #[inline]
    pub fn principal_values(&self) -> (f64, f64) {
        let mean = 0.5 * (self.xx + self.yy);
        let half = 0.5 * (self.xx - self.yy);
        let radius = (half * half + self.xy * self.xy).sqrt();
        (mean + radius, mean - radius)
    }

    /// Principal values by Mohr's circle (SPEC §2):
    /// `(s_nn + s_tt)/2 ± sqrt(((s_nn - s_tt)/2)² + s_nt²)`.
    pub fn principal(&self) -> Principal {
        let (first, second) = self.principal_values();
        Principal {
            first,
            second,
            angle: 0.5 * self.xy.atan2(0.5 * (self.xx - self.yy)),
        }
    }
}

impl Add for Sym2 {
    type Output = Sym2;
    fn add(self, o: Sym2) -> Sym2 {
        Sym2::new(self.xx + o.xx, self.yy + o.yy, self.xy + o.xy)
    }
}

impl Mul<f64> for Sym2 {
    type Output = Sym2;
    fn mul(self, s: f64) -> Sym2 {
        Sym2::new(self.xx * s, self.yy * s, self.xy * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn principal_of_rotated_uniaxial() {
        // σ = 5 e⊗e with e at 30°: principal (5, 0) at 30°.
        let a = 30f64.to_radians();
        let e = [a.cos(), a.sin()];
        let s = Sym2::from_frame(e, [-e[1], e[0]], 5.0, 0.0, 0.0);
        let p = s.principal();
        assert_relative_eq!(p.first, 5.0, epsilon = 1e-14);
        assert_relative_eq!(p.second, 0.0, epsilon = 1e-14);
        assert_relative_eq!(p.angle, a, epsilon = 1e-14);
    }

    #[test]
    fn principal_of_pure_shear() {
        // xy = 2: principal ±2 at 45°.
        let p = Sym2::new(0.0, 0.0, 2.0).principal();
        assert_relative_eq!(p.first, 2.0);
        assert_relative_eq!(p.second, -2.0);
        assert_relative_eq!(p.angle, std::f64::consts::FRAC_PI_4);
    }
}
