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

/// Midspan deflection of a beam in four-point bending (Timoshenko: bending
/// and shear), m: total load `p` (N) split over two points at distance `a`
/// from the supports of span `span` (m), rectangular section `t × h` (m),
/// plane stress with E (Pa), ν:
/// `δ = P a (3L² - 4a²) / (48 E I) + P a / (2 κ G A)`, `I = t h³/12`,
/// `A = t h`, `κ = 5/6`, `G = E / (2 (1 + ν))`.
pub fn timoshenko_four_point(
    p: f64,
    span: f64,
    a: f64,
    young: f64,
    poisson: f64,
    t: f64,
    h: f64,
) -> f64 {
    let i = t * h.powi(3) / 12.0;
    let g = young / (2.0 * (1.0 + poisson));
    let bending = p * a * (3.0 * span * span - 4.0 * a * a) / (48.0 * young * i);
    let shear = p * a / (2.0 * (5.0 / 6.0) * g * t * h);
    bending + shear
}

/// The four-point bending response of AASHTO T 321 / EN 12697-24 annex D
/// from a total load `p` (N) and the midspan deflection relative to the
/// supports `delta` (m), loads at `a` from the supports of span `span`,
/// section `b × h` (m): the extreme fibre's stress `σ_t = 3 a P / (b h²)`
/// (T 321's `0.357 P / (b h²)` for a = 0.119 m), strain
/// `ε_t = 12 δ h / (3L² - 4a²)` and the flexural stiffness `S = σ_t / ε_t`
/// (Pa, -, Pa). Bending only: the shear deflection is left out.
pub fn four_point_flexural(
    p: f64,
    delta: f64,
    span: f64,
    a: f64,
    b: f64,
    h: f64,
) -> (f64, f64, f64) {
    let stress = 3.0 * a * p / (b * h * h);
    let strain = 12.0 * delta * h / (3.0 * span * span - 4.0 * a * a);
    (stress, strain, stress / strain)
}

/// The 2D Hashin-Shtrikman bounds on the Young's modulus of a two-phase
/// plane-stress composite, phase 1 of modulus `e1` at area fraction `1 - f`
/// and phase 2 of `e2` at `f`, one Poisson's ratio `nu` (Pa): with the 2D
/// bulk and shear moduli `k = E/(2(1-ν))`, `μ = E/(2(1+ν))`,
/// `k* = k_a + f_b / (1/(k_b - k_a) + f_a/(k_a + μ_a))`,
/// `μ* = μ_a + f_b / (1/(μ_b - μ_a) + f_a (k_a + 2μ_a)/(2μ_a (k_a + μ_a)))`,
/// `E* = 4 k* μ* / (k* + μ*)`, with a the softer phase for the lower bound
/// and the stiffer for the upper. Returns (lower, upper).
pub fn hashin_shtrikman_2d(e1: f64, e2: f64, f: f64, nu: f64) -> (f64, f64) {
    let k = |e: f64| e / (2.0 * (1.0 - nu));
    let mu = |e: f64| e / (2.0 * (1.0 + nu));
    // a the reference phase at fraction fa, b the other.
    let bound = |ea: f64, fa: f64, eb: f64| {
        let fb = 1.0 - fa;
        let (ka, ma, kb, mb) = (k(ea), mu(ea), k(eb), mu(eb));
        let ks = ka + fb / (1.0 / (kb - ka) + fa / (ka + ma));
        let ms = ma + fb / (1.0 / (mb - ma) + fa * (ka + 2.0 * ma) / (2.0 * ma * (ka + ma)));
        4.0 * ks * ms / (ks + ms)
    };
    let (soft, fs, stiff) = if e1 <= e2 {
        (e1, 1.0 - f, e2)
    } else {
        (e2, f, e1)
    };
    (bound(soft, fs, stiff), bound(stiff, 1.0 - fs, soft))
}

/// The stress across the loaded diameter at the centre of a disc of
/// diameter `diameter` and thickness `t` (m) under a total load `p` (N)
/// spread over strips of half-width `half_width` (m) at both ends of the
/// diameter (Hondros): `σ = 2P/(π D t) (sin 2α - α)/α`, `α = asin(2 w / D)`,
/// tensile, Pa. `2P/(π D t)` as the strips shrink.
pub fn hondros_centre_stress(p: f64, diameter: f64, t: f64, half_width: f64) -> f64 {
    let alpha = (2.0 * half_width / diameter).asin();
    2.0 * p / (std::f64::consts::PI * diameter * t) * ((2.0 * alpha).sin() - alpha) / alpha
}

/// ASTM E399's stress intensity of a single-edge notched bend specimen,
/// SE(B), span S = 4 W: `K = P S / (B W^1.5) f(a/W)`,
/// `f(x) = 3 sqrt(x) (1.99 - x (1 - x)(2.15 - 3.93 x + 2.7 x²)) / (2 (1 + 2x) (1 - x)^1.5)`,
/// for a load `p` (N), span, thickness `b`, depth `w` and crack length `a`
/// (m), Pa·√m.
pub fn astm_e399_seb(p: f64, span: f64, b: f64, w: f64, a: f64) -> f64 {
    let x = a / w;
    let f = 3.0 * x.sqrt() * (1.99 - x * (1.0 - x) * (2.15 - 3.93 * x + 2.7 * x * x))
        / (2.0 * (1.0 + 2.0 * x) * (1.0 - x).powf(1.5));
    p * span / (b * w.powf(1.5)) * f
}

#[cfg(test)]
mod tests {
    #[test]
    fn hashin_shtrikman_bounds_by_hand() {
        // ν = 1/3: k = 3E/4, μ = 3E/8. E_m = 1, E_a = 3, f = 0.4.
        // Lower (matrix reference): k = 0.75 + 0.4/(1/1.5 + 0.6/1.125)
        // = 0.75 + 0.4/1.2 = 1.083333; μ = 0.375 + 0.4/(1/0.75 + 0.6·1.5/
        // (0.75·1.125)) = 0.375 + 0.4/2.4 = 0.541667; E = 4kμ/(k+μ) = 1.444444.
        // Upper (aggregate reference): k = 2.25 + 0.6/(-1/1.5 + 0.4/3.375)
        // = 1.155405; μ = 1.125 + 0.6/(-1/0.75 + 0.4·4.5/(2.25·3.375))
        // = 0.577703; E = 1.540541.
        let (lo, hi) = super::hashin_shtrikman_2d(1.0, 3.0, 0.4, 1.0 / 3.0);
        approx::assert_relative_eq!(lo, 1.444444, max_relative = 1e-6);
        approx::assert_relative_eq!(hi, 1.540541, max_relative = 1e-6);
        // Equal phases: both bounds are the modulus.
        let (lo, hi) = super::hashin_shtrikman_2d(2.0, 2.0 + 1e-12, 0.3, 0.25);
        approx::assert_relative_eq!(lo, 2.0, max_relative = 1e-9);
        approx::assert_relative_eq!(hi, 2.0, max_relative = 1e-9);
    }

    #[test]
    fn t321_response_by_hand() {
        // P = 643.8 N, δ = 0.1675 mm, L = 357 mm, a = 119 mm, b = 63 mm,
        // h = 50 mm: σ_t = 0.357·643.8/(0.063·0.0025) = 1.45928 MPa,
        // ε_t = 12·0.1675e-3·0.05/(3·0.127449 - 4·0.014161) = 1.005e-4/0.325703
        // = 3.08563e-4, S = 4.7293 GPa.
        let (s, e, k) = super::four_point_flexural(643.8, 0.1675e-3, 0.357, 0.119, 0.063, 0.05);
        approx::assert_relative_eq!(s, 1.45928e6, max_relative = 1e-5);
        approx::assert_relative_eq!(e, 3.08563e-4, max_relative = 1e-5);
        approx::assert_relative_eq!(k, 4.7293e9, max_relative = 1e-4);
    }

    #[test]
    fn e399_seb_by_hand() {
        // x = 0.5: f = 3·0.70711·(1.99 - 0.25·(2.15 - 1.965 + 0.675))
        // / (2·2·0.35355) = 2.12132·1.775/1.41421 = 2.66250.
        let k = super::astm_e399_seb(1000.0, 0.4, 0.1, 0.1, 0.05);
        let f = 3.0 * 0.5f64.sqrt() * 1.775 / (4.0 * 0.5f64.powf(1.5));
        approx::assert_relative_eq!(f, 2.6625, max_relative = 1e-4);
        approx::assert_relative_eq!(
            k,
            1000.0 * 0.4 / (0.1 * 0.1f64.powf(1.5)) * f,
            max_relative = 1e-12
        );
    }

    #[test]
    fn four_point_bending_deflection_by_hand() {
        // P = 1000 N, L = 0.3 m, a = 0.1 m, E = 1e9 Pa, ν = 0.25, t = h = 0.05 m:
        // I = 5.2083e-7 m⁴; bending = 1000·0.1·(0.27 - 0.04)/(48e9·5.2083e-7)
        // = 23/24999.84 = 9.2000e-4 m; G = 4e8, shear = 100/(2·(5/6)·4e8·2.5e-3)
        // = 6.0e-5 m.
        let d = super::timoshenko_four_point(1000.0, 0.3, 0.1, 1e9, 0.25, 0.05, 0.05);
        approx::assert_relative_eq!(d, 9.2e-4 + 6.0e-5, max_relative = 1e-12);
    }

    #[test]
    fn hondros_centre_stress_by_hand() {
        // D = 0.1 m, w = 6 mm: α = asin(0.12) = 0.120289882394788 rad,
        // (sin 2α - α)/α = 0.980763; 2P/(πDt) = 2·1000/(π·0.1·0.01)
        // = 636619.772 Pa.
        let alpha = 0.12f64.asin();
        let factor = ((2.0 * alpha).sin() - alpha) / alpha;
        approx::assert_relative_eq!(factor, 0.980_763, max_relative = 1e-5);
        let s = super::hondros_centre_stress(1000.0, 0.1, 0.01, 0.006);
        approx::assert_relative_eq!(s, 636_619.772 * factor, max_relative = 1e-9);
        // Point loads: the strip's factor tends to 1.
        let point = super::hondros_centre_stress(1000.0, 0.1, 0.01, 1e-7);
        approx::assert_relative_eq!(point, 636_619.772, max_relative = 1e-6);
    }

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
