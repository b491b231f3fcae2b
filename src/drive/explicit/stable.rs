//! The stable time step of the explicit scheme (SPEC §6): `Δt_crit = 2/ω_max`
//! with ω_max² the largest eigenvalue of `M^-1/2 K M^-1/2`, found by the
//! Lanczos iteration on the undamaged lattice (all DOF free: the supports
//! lower ω_max only slightly). K is applied matrix-free by the same contact
//! kernel as the time stepping.

use super::integrator::{disc_mass, Incidence};
use crate::lattice::Lattice;
use crate::laws::contact::{ContactField, ContactLaw};

/// Largest angular frequency ω_max of the undamaged lattice, rad/s.
pub fn max_frequency(lattice: &Lattice, law: &ContactLaw, density: f64, thickness: f64) -> f64 {
    let n = 3 * lattice.particles.len();
    let (m, inertia) = disc_mass(density, lattice.radius(), thickness);
    let scale: Vec<f64> = (0..n)
        .map(|k| 1.0 / if k % 3 == 2 { inertia } else { m }.sqrt())
        .collect();
    let factors = vec![1.0; lattice.contacts.len()];
    let mut field = ContactField::default();
    let incidence = Incidence::new(lattice);
    // y = M^-1/2 K M^-1/2 x, with K u = -f(u).
    let mut apply = |x: &[f64]| -> Vec<f64> {
        let u: Vec<f64> = x.iter().zip(&scale).map(|(x, s)| x * s).collect();
        field.evaluate_into(lattice, law, &factors, &u, None);
        let mut y = vec![0.0; n];
        for p in 0..lattice.particles.len() {
            let f = incidence.force(&field, p);
            for a in 0..3 {
                y[3 * p + a] = -f[a] * scale[3 * p + a];
            }
        }
        y
    };
    largest_eigenvalue(n, &mut apply).sqrt()
}

/// Largest eigenvalue of a symmetric operator of size `n` by Lanczos with
/// full reorthogonalisation, iterated until the largest Ritz value settles
/// (relative change < 1e-10) or 300 steps.
fn largest_eigenvalue(n: usize, apply: &mut dyn FnMut(&[f64]) -> Vec<f64>) -> f64 {
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    // Deterministic start vector.
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut q: Vec<f64> = (0..n)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let norm = dot(&q, &q).sqrt();
    q.iter_mut().for_each(|x| *x /= norm);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta) = (Vec::new(), Vec::new());
    let mut last = 0.0;
    let mut settled = 0;
    for _ in 0..300.min(n) {
        let mut w = apply(&q);
        let a = dot(&w, &q);
        alpha.push(a);
        basis.push(q.clone());
        for b in &basis {
            let h = dot(&w, b);
            w.iter_mut().zip(b).for_each(|(x, y)| *x -= h * y);
        }
        let theta = tridiagonal_max(&alpha, &beta);
        settled = if (theta - last).abs() <= 1e-10 * theta {
            settled + 1
        } else {
            0
        };
        last = theta;
        let b = dot(&w, &w).sqrt();
        if settled >= 3 || b <= 1e-14 * theta {
            break;
        }
        beta.push(b);
        q = w.iter().map(|x| x / b).collect();
    }
    last
}

/// Largest eigenvalue of the symmetric tridiagonal matrix with diagonal
/// `a` and off-diagonal `b` (`b.len() >= a.len() - 1`), by bisection on the
/// Sturm sequence count.
fn tridiagonal_max(a: &[f64], b: &[f64]) -> f64 {
    let k = a.len();
    let radius = |i: usize| {
        (if i > 0 { b[i - 1].abs() } else { 0.0 }) + if i + 1 < k { b[i].abs() } else { 0.0 }
    };
    let hi0 = (0..k).map(|i| a[i] + radius(i)).fold(f64::MIN, f64::max);
    let lo0 = (0..k).map(|i| a[i] - radius(i)).fold(f64::MAX, f64::min);
    // Eigenvalues of the leading block below x.
    let below = |x: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for i in 0..k {
            let off = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
            d = a[i] - x - if i > 0 { off / d } else { 0.0 };
            if d == 0.0 {
                d = f64::EPSILON * (x.abs() + 1.0);
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    let (mut lo, mut hi) = (lo0, hi0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if below(mid) < k {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi.abs() {
            break;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tridiagonal_hand_derived() {
        // [[2, 1], [1, 2]]: eigenvalues 1 and 3.
        assert!((tridiagonal_max(&[2.0, 2.0], &[1.0]) - 3.0).abs() < 1e-12);
        // [[2,-1,0],[-1,2,-1],[0,-1,2]]: largest 2 + sqrt 2.
        let x = tridiagonal_max(&[2.0; 3], &[-1.0, -1.0]);
        assert!((x - (2.0 + 2f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn lanczos_finds_the_largest_eigenvalue_of_a_chain() {
        // The free-free spring chain's Laplacian of size n has eigenvalues
        // 2 - 2 cos(k π / n); the largest is 2 - 2 cos((n-1) π / n).
        let n = 50;
        let mut apply = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let l = if i > 0 { x[i] - x[i - 1] } else { 0.0 };
                    let r = if i + 1 < n { x[i] - x[i + 1] } else { 0.0 };
                    l + r
                })
                .collect()
        };
        let exact = 2.0 - 2.0 * ((n - 1) as f64 * std::f64::consts::PI / n as f64).cos();
        let got = largest_eigenvalue(n, &mut apply);
        assert!((got - exact).abs() < 1e-9 * exact, "{got} vs {exact}");
    }
}
