//! Spatially correlated random fields of factors with mean 1 (SPEC §11).
//!
//! A standard Gaussian field `g` with the Gaussian correlation
//! `ρ(r) = exp(-r²/ℓ²)` by the spectral representation with random wave
//! numbers: `g(x) = sqrt(2/M) Σ_k cos(κ_k·x + φ_k)`, `M` waves, each
//! `κ_k` drawn from the field's spectral density (for this ρ: both
//! components normal with variance `2/ℓ²`, since `E cos(κ·r) =
//! exp(-|r|² var/2)`), `φ_k` uniform in [0, 2π). The correlation is exact
//! for every ℓ (no grid, no periodic images, so a correlation length far
//! above the specimen is no harder than a small one), and the marginal is
//! Gaussian to the central limit of `M` = 1024 cosines. `ℓ = 0` gives
//! independent normal values per point.
//!
//! The factor is `g` carried to the marginal through its distribution
//! function (a Gaussian copula, [`Marginal::factor`]): lognormal, Weibull or
//! normal truncated to positive values, each of mean 1 and the given
//! coefficient of variation.
//!
//! Random numbers: ChaCha8 (`rand_chacha`), seeded by
//! `seed_from_u64(seed)`, one stream per field (`set_stream`), so a seed
//! gives the same field on every platform and the fields of one case are
//! independent.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};
use statrs::function::gamma::gamma;

/// Waves of the spectral representation.
pub const WAVES: usize = 1024;

/// The marginal distribution of a factor field.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// `exp(μ + σ g)`, `σ² = ln(1 + cov²)`, `μ = -σ²/2`.
    Lognormal,
    /// Weibull of shape k and scale λ with mean 1 and the given cov.
    Weibull,
    /// Normal of mean 1 and standard deviation cov, truncated to positive
    /// values (its mean is then above 1 by `cov φ(1/cov)/(1 - Φ(-1/cov))`:
    /// 5e-4 at cov = 0.3).
    Normal,
}

/// A marginal with its parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Marginal {
    /// The family.
    pub distribution: Distribution,
    /// Coefficient of variation.
    pub cov: f64,
    /// Weibull shape k (Weibull only).
    shape: f64,
}

impl Marginal {
    /// The marginal of mean 1 and coefficient of variation `cov` (> 0).
    pub fn new(distribution: Distribution, cov: f64) -> Self {
        let shape = match distribution {
            Distribution::Weibull => weibull_shape(cov),
            _ => f64::NAN,
        };
        Self {
            distribution,
            cov,
            shape,
        }
    }

    /// The factor at a standard normal value `g`.
    pub fn factor(&self, g: f64) -> f64 {
        let unit = Normal::standard();
        match self.distribution {
            Distribution::Lognormal => {
                let s2 = (1.0 + self.cov * self.cov).ln();
                (-0.5 * s2 + s2.sqrt() * g).exp()
            }
            Distribution::Weibull => {
                let k = self.shape;
                let scale = 1.0 / gamma(1.0 + 1.0 / k);
                // 1 - Φ(g) from the upper tail, exact for large g.
                scale * (-unit.sf(g).ln()).powf(1.0 / k)
            }
            Distribution::Normal => {
                let p0 = unit.cdf(-1.0 / self.cov);
                let p = p0 + unit.cdf(g) * (1.0 - p0);
                1.0 + self.cov * unit.inverse_cdf(p.min(1.0 - 1e-16))
            }
        }
    }
}

/// The Weibull shape k whose coefficient of variation is `cov`:
/// `Γ(1 + 2/k) / Γ(1 + 1/k)² - 1 = cov²`, by bisection on ln k (the cov
/// falls as k grows).
pub fn weibull_shape(cov: f64) -> f64 {
    let cov_of = |k: f64| (gamma(1.0 + 2.0 / k) / gamma(1.0 + 1.0 / k).powi(2) - 1.0).sqrt();
    let (mut lo, mut hi) = (0.05f64.ln(), 200f64.ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if cov_of(mid.exp()) > cov {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// A standard Gaussian field of correlation length `length` (m) drawn from
/// `seed` and `stream`, evaluated at `points` (m).
pub fn gaussian_field(seed: u64, stream: u64, length: f64, points: &[[f64; 2]]) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    if length == 0.0 {
        return points.iter().map(|_| rng.sample(StandardNormal)).collect();
    }
    let spread = std::f64::consts::SQRT_2 / length;
    let waves: Vec<[f64; 3]> = (0..WAVES)
        .map(|_| {
            let kx: f64 = rng.sample(StandardNormal);
            let ky: f64 = rng.sample(StandardNormal);
            let phase = rng.random::<f64>() * std::f64::consts::TAU;
            [spread * kx, spread * ky, phase]
        })
        .collect();
    let amplitude = (2.0 / WAVES as f64).sqrt();
    points
        .iter()
        .map(|p| {
            amplitude
                * waves
                    .iter()
                    .map(|w| (w[0] * p[0] + w[1] * p[1] + w[2]).cos())
                    .sum::<f64>()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments(v: &[f64]) -> (f64, f64) {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt() / mean)
    }

    #[test]
    fn the_weibull_shape_gives_its_cov() {
        // k = 1 is the exponential (cov 1); k = 2 the Rayleigh,
        // cov = sqrt(4/π - 1) = 0.52272.
        assert!((weibull_shape(1.0) - 1.0).abs() < 1e-9);
        assert!((weibull_shape((4.0 / std::f64::consts::PI - 1.0).sqrt()) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn independent_factors_have_mean_one_and_their_cov() {
        // 40 000 independent values: the standard error of the mean is
        // cov/200 = 0.15 %, of the cov about 0.5 %.
        let points = vec![[0.0, 0.0]; 40_000];
        let g = gaussian_field(7, 0, 0.0, &points);
        for d in [
            Distribution::Lognormal,
            Distribution::Weibull,
            Distribution::Normal,
        ] {
            let m = Marginal::new(d, 0.3);
            let x: Vec<f64> = g.iter().map(|&g| m.factor(g)).collect();
            let (mean, cov) = moments(&x);
            assert!((mean - 1.0).abs() < 0.01, "{d:?}: mean {mean}");
            assert!((cov / 0.3 - 1.0).abs() < 0.03, "{d:?}: cov {cov}");
            assert!(x.iter().all(|v| *v > 0.0));
        }
    }

    #[test]
    fn a_seed_gives_one_field_and_streams_differ() {
        let points: Vec<[f64; 2]> = (0..50).map(|k| [0.001 * k as f64, 0.0]).collect();
        let a = gaussian_field(3, 0, 0.01, &points);
        assert_eq!(a, gaussian_field(3, 0, 0.01, &points));
        assert_ne!(a, gaussian_field(4, 0, 0.01, &points));
        assert_ne!(a, gaussian_field(3, 1, 0.01, &points));
    }
}
