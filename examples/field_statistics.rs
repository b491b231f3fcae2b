//! The statistics of the mesostructure's factor fields over 200 seeds
//! (cov 0.3, ℓ = 10 mm, a 16 × 16 grid at ℓ/4): mean, cov and the fitted
//! correlation length, for each marginal:
//! `cargo run --release --example field_statistics`.
use demfat::mesostructure::field::{Distribution, Marginal};
use demfat::studies::scatter::field_statistics;

fn main() {
    let ell = 0.010;
    for d in [
        Distribution::Lognormal,
        Distribution::Weibull,
        Distribution::Normal,
    ] {
        let (mean, cov, fitted) = field_statistics(Marginal::new(d, 0.3), ell, 200);
        println!(
            "{d:?}: mean {mean:.4}, cov {cov:.4}, fitted ℓ {:.3} ℓ",
            fitted / ell
        );
    }
}
