//! Closed-form and integrated predictions of the L2R law for a homogeneous
//! uniaxial state (SPEC §3), the references the validations compare with.
//!
//! Per cycle, `ΔY = C/(β+1) ε̄^(β+1) g(R)` with `g(R) = 1 - R^(β+1)` for
//! `0 ≤ R < 1` and `g = 1` for `R < 0` (under uniaxial tension the negated
//! principal stresses are ≤ 0, so the compressive half adds nothing).
//! - Imposed strain ε0: `ε̄ = ε0` whatever D, so
//!   `D(N) = ((1-α) N ΔY)^(1/(1-α))` and the stiffness ratio is `1 - D`.
//! - Imposed stress σ0: `ε̄ = σ0/(E0 (1-D))`, so
//!   `dN = D^(-α) (1-D)^(β+1) dD (β+1) / (C (σ0/E0)^(β+1) g(R))`.
//!
//! Everything here is written from the law's parameters (α, β, C) alone:
//! no method of the model's [`L2r`] is called, so that a fault in the
//! model's damage law shows in the validation instead of cancelling out.

use crate::laws::damage::{L2r, LoadRatio};

/// `g(R)` of the uniaxial cycle (see the module docs).
pub fn ratio_factor(law: &L2r, ratio: LoadRatio) -> f64 {
    let r = ratio.value();
    if r >= 0.0 {
        1.0 - r.powf(law.beta + 1.0)
    } else {
        1.0
    }
}

/// Imposed strain: cycles to reach damage `d` (stiffness ratio `1 - d`).
pub fn strain_cycles_to_damage(law: &L2r, strain: f64, ratio: LoadRatio, d: f64) -> f64 {
    let per_cycle =
        law.c / (law.beta + 1.0) * strain.powf(law.beta + 1.0) * ratio_factor(law, ratio);
    let q = 1.0 - law.alpha;
    d.powf(q) / q / per_cycle
}

/// Imposed strain: damage after `n` cycles.
pub fn strain_damage_after(law: &L2r, strain: f64, ratio: LoadRatio, n: f64) -> f64 {
    let per_cycle =
        law.c / (law.beta + 1.0) * strain.powf(law.beta + 1.0) * ratio_factor(law, ratio);
    let q = 1.0 - law.alpha;
    (q * n * per_cycle).powf(1.0 / q).min(1.0)
}

/// Imposed stress `stress` (Pa) on a material of modulus `young` (Pa):
/// cycles to reach damage `d`, by composite Simpson integration of
/// `dN/dD` with 20 000 intervals.
pub fn stress_cycles_to_damage(
    law: &L2r,
    stress: f64,
    young: f64,
    ratio: LoadRatio,
    d: f64,
) -> f64 {
    let p = law.beta + 1.0;
    let scale = p / (law.c * (stress / young).powf(p) * ratio_factor(law, ratio));
    scale * simpson(|x| x.powf(-law.alpha) * (1.0 - x).powf(p), 0.0, d)
}

/// Composite Simpson rule of `f` over `[a, b]` with 20 000 intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = 20_000;
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for k in 1..n {
        sum += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// Imposed stress: damage after `n` cycles, the inverse of
/// [`stress_cycles_to_damage`] by bisection (to 1e-12 in D).
pub fn stress_damage_after(law: &L2r, stress: f64, young: f64, ratio: LoadRatio, n: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-12);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if stress_cycles_to_damage(law, stress, young, ratio, mid) < n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Tada's stress intensity factor of a centre crack of half-length `a` in
/// a plate of width `width` under remote stress `stress`, Pa·√m:
/// `K = σ sqrt(π a) (1 - 0.025 x² + 0.06 x⁴) sqrt(sec(π x/2))`, `x = 2a/W`.
pub fn tada(stress: f64, a: f64, width: f64) -> f64 {
    let x = 2.0 * a / width;
    let sec = 1.0 / (std::f64::consts::FRAC_PI_2 * x).cos();
    stress
        * (std::f64::consts::PI * a).sqrt()
        * (1.0 - 0.025 * x * x + 0.06 * x.powi(4))
        * sec.sqrt()
}

/// Cycles for a centre crack to grow from `a0` to `a1` (m) under the Paris
/// law `da/dN = c ΔK^m` with Tada's K at stress range `stress` (Pa):
/// `N = ∫ da / (c K(a)^m)`, composite Simpson with 20 000 intervals.
pub fn paris_cycles(c: f64, m: f64, stress: f64, width: f64, a0: f64, a1: f64) -> f64 {
    simpson(|a| 1.0 / (c * tada(stress, a, width).powf(m)), a0, a1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn tada_small_crack_is_griffith() {
        // x -> 0: K -> σ sqrt(π a); x = 0.5: (1 - 0.025/4 + 0.06/16) sqrt(sec(π/4)).
        assert_relative_eq!(
            tada(1e6, 1e-6, 1.0),
            1e6 * (std::f64::consts::PI * 1e-6).sqrt(),
            max_relative = 1e-9
        );
        let k = tada(1.0, 0.25, 1.0);
        assert_relative_eq!(
            k,
            (std::f64::consts::PI * 0.25).sqrt() * 0.9975 * 2f64.sqrt().sqrt(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn stress_damage_inverts_the_life() {
        let law = L2r {
            alpha: -2.25,
            beta: 4.0,
            c: 5e16,
        };
        let r = LoadRatio::new(-1.0).unwrap();
        let n = stress_cycles_to_damage(&law, 1.25e6, 30e9, r, 0.3);
        assert_relative_eq!(
            stress_damage_after(&law, 1.25e6, 30e9, r, n),
            0.3,
            max_relative = 1e-9
        );
    }

    #[test]
    fn paris_with_constant_k_is_linear() {
        // m = 0: da/dN = c, N = (a1 - a0)/c exactly.
        assert_relative_eq!(
            paris_cycles(1e-4, 0.0, 1e6, 0.08, 0.01, 0.02),
            100.0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn simpson_against_a_closed_form() {
        // α = -1, β = 0: dN/dD = D (1-D) / (C σ/E); ∫0^0.5 D(1-D) dD = 1/12.
        let law = L2r {
            alpha: -1.0,
            beta: 0.0,
            c: 2.0,
        };
        let r = LoadRatio::new(-1.0).unwrap();
        let n = stress_cycles_to_damage(&law, 1.0, 4.0, r, 0.5);
        assert_relative_eq!(n, (1.0 / 12.0) / (2.0 * 0.25), max_relative = 1e-12);
    }

    #[test]
    fn strain_life_is_the_inverse_of_damage() {
        let law = L2r {
            alpha: -2.25,
            beta: 4.0,
            c: 5e16,
        };
        let r = LoadRatio::new(0.5).unwrap();
        let n = strain_cycles_to_damage(&law, 1.25e-4, r, 0.5);
        assert_relative_eq!(
            strain_damage_after(&law, 1.25e-4, r, n),
            0.5,
            max_relative = 1e-13
        );
        // g(0.5) = 1 - 0.5^5.
        assert_relative_eq!(ratio_factor(&law, r), 0.96875);
    }
}
