//! Elastic constants and the contact springs that reproduce them (SPEC §1,
//! article eq. 6, plane stress).

/// Isotropic elastic constants of the continuum the lattice represents.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct Elastic {
    /// Young's modulus E, Pa.
    pub young: f64,
    /// Poisson's ratio ν, in (-1, 1/3].
    pub poisson: f64,
}

/// Smallest tangential stiffness, as a fraction of `kn`: ν = 1/3 would give
/// `kt = 0` and leave the rotations undetermined (SPEC §1; the article's
/// 5.2e7 / 5.2e4 N/m is this ratio).
pub const MIN_KT_OVER_KN: f64 = 1e-3;

/// Normal and tangential spring stiffness of an undamaged contact.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct Springs {
    /// Normal stiffness kn, N/m.
    pub kn: f64,
    /// Tangential stiffness kt, N/m.
    pub kt: f64,
}

impl Springs {
    /// Eq. 6, plane stress: `kn = E t / (sqrt(3) (1 - ν))`,
    /// `kt = kn (1 - 3ν)/(1 + ν)`, with `kt ≥ 1e-3 kn`. `thickness` in m.
    pub fn from_elastic(e: Elastic, thickness: f64) -> Self {
        let kn = e.young * thickness / (3f64.sqrt() * (1.0 - e.poisson));
        let kt = (kn * (1.0 - 3.0 * e.poisson) / (1.0 + e.poisson)).max(MIN_KT_OVER_KN * kn);
        Self { kn, kt }
    }

    /// The elastic constants the hexagonal lattice actually has with these
    /// springs (energy of a uniform strain over the cell area `sqrt(3)/2 d²`):
    /// `ν = (kn - kt)/(3 kn + kt)`, `E = 2 sqrt(3) kn (kn + kt) / ((3 kn + kt) t)`.
    /// Equal to the input of [`Springs::from_elastic`] unless `kt` was clamped.
    pub fn lattice_elastic(&self, thickness: f64) -> Elastic {
        let (kn, kt) = (self.kn, self.kt);
        Elastic {
            young: 2.0 * 3f64.sqrt() * kn * (kn + kt) / ((3.0 * kn + kt) * thickness),
            poisson: (kn - kt) / (3.0 * kn + kt),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn article_springs() {
        // Article §4.2: E = 30 GPa, ν = 1/3, t = d = 2 mm: kn = 5.2e7 N/m, kt = 5.2e4 N/m.
        let s = Springs::from_elastic(
            Elastic {
                young: 30e9,
                poisson: 1.0 / 3.0,
            },
            0.002,
        );
        // kn = 30e9 * 0.002 / (sqrt(3) * 2/3) = 6e7 * 3 / (2 sqrt 3) = 5.196e7
        assert_relative_eq!(s.kn, 9e7 / 3f64.sqrt(), max_relative = 1e-14);
        assert_relative_eq!(s.kt, 9e4 / 3f64.sqrt(), max_relative = 1e-14);
    }

    #[test]
    fn lattice_constants_invert_eq6() {
        for nu in [-0.5, 0.0, 0.1, 0.25, 0.3] {
            let e = Elastic {
                young: 12e9,
                poisson: nu,
            };
            let back = Springs::from_elastic(e, 0.003).lattice_elastic(0.003);
            assert_relative_eq!(back.young, e.young, max_relative = 1e-13);
            assert_relative_eq!(back.poisson, e.poisson, epsilon = 1e-14);
        }
        // ν = 1/3: clamped kt; E = 3 E (1 + 1e-3)/(3 + 1e-3), ν = 0.999/3.001.
        let back = Springs::from_elastic(
            Elastic {
                young: 30e9,
                poisson: 1.0 / 3.0,
            },
            0.002,
        )
        .lattice_elastic(0.002);
        assert_relative_eq!(back.young, 30e9 * 3.003 / 3.001, max_relative = 1e-13);
        assert_relative_eq!(back.poisson, 0.999 / 3.001, max_relative = 1e-13);
    }
}
