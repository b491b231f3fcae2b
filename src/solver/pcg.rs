//! Preconditioned conjugate gradients for `K x = b` with K symmetric
//! positive definite, the preconditioner an older Cholesky factorisation of
//! K (the quasi-static solver's factorisation reuse).
//!
//! Starting from `x0 = M⁻¹ b`, each iteration costs one product with K and
//! one solve with the preconditioner. When K differs from the factorised
//! matrix in a few contacts (an event) or by a little everywhere (damage
//! between cycles), the preconditioned spectrum clusters at 1 and the
//! iteration converges in a handful of steps.

/// Why the iteration stopped without a solution.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum PcgFailure {
    /// The residual was still above the tolerance after the maximum number of
    /// iterations.
    NotConverged,
    /// A search direction had `pᵀ K p ≤ 0` or the preconditioner gave
    /// `rᵀ M⁻¹ r ≤ 0`: K (or the factor) is not positive definite.
    NotPositive,
}

/// A converged solution.
#[derive(Clone, Debug, PartialEq)]
pub struct PcgSolution {
    /// The solution x.
    pub x: Vec<f64>,
    /// Iterations done (0 when `M⁻¹ b` already met the tolerance).
    pub iterations: usize,
}

/// Solves `K x = b` to `‖b - K x‖ ≤ tolerance ‖b‖`: `multiply(x, y)` writes
/// `y = K x`, `precondition(r)` overwrites `r` with `M⁻¹ r`.
///
/// # Errors
/// [`PcgFailure`] when the iteration did not converge within
/// `max_iterations` or met a direction of non-positive curvature.
pub fn solve(
    b: &[f64],
    mut multiply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&mut [f64]),
    tolerance: f64,
    max_iterations: usize,
) -> Result<PcgSolution, PcgFailure> {
    let n = b.len();
    let b_norm = norm(b);
    if b_norm == 0.0 {
        return Ok(PcgSolution {
            x: vec![0.0; n],
            iterations: 0,
        });
    }
    let goal = tolerance * b_norm;
    let mut x = b.to_vec();
    precondition(&mut x);
    let mut kp = vec![0.0; n];
    multiply(&x, &mut kp);
    let mut r: Vec<f64> = b.iter().zip(&kp).map(|(b, k)| b - k).collect();
    if norm(&r) <= goal {
        return Ok(PcgSolution { x, iterations: 0 });
    }
    let mut z = r.clone();
    precondition(&mut z);
    let mut rz = dot(&r, &z);
    let mut p = z.clone();
    for iteration in 1..=max_iterations {
        if !positive(rz) {
            return Err(PcgFailure::NotPositive);
        }
        multiply(&p, &mut kp);
        let curvature = dot(&p, &kp);
        if !positive(curvature) {
            return Err(PcgFailure::NotPositive);
        }
        let step = rz / curvature;
        for k in 0..n {
            x[k] += step * p[k];
            r[k] -= step * kp[k];
        }
        if norm(&r) <= goal {
            return Ok(PcgSolution {
                x,
                iterations: iteration,
            });
        }
        z.copy_from_slice(&r);
        precondition(&mut z);
        let rz_next = dot(&r, &z);
        let beta = rz_next / rz;
        rz = rz_next;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    Err(PcgFailure::NotConverged)
}

/// `v > 0`, false for NaN.
fn positive(v: f64) -> bool {
    v.partial_cmp(&0.0) == Some(std::cmp::Ordering::Greater)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// y = A x for a small dense symmetric matrix.
    fn dense(a: &[[f64; 3]; 3]) -> impl FnMut(&[f64], &mut [f64]) + '_ {
        move |x, y| {
            for i in 0..3 {
                y[i] = (0..3).map(|j| a[i][j] * x[j]).sum();
            }
        }
    }

    #[test]
    fn exact_preconditioner_needs_no_iteration() {
        // A = diag(2, 4, 8): M⁻¹ = A⁻¹ gives the solution at once.
        let a = [[2.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 8.0]];
        let inv = |r: &mut [f64]| {
            r[0] /= 2.0;
            r[1] /= 4.0;
            r[2] /= 8.0;
        };
        let s = solve(&[2.0, 4.0, 8.0], dense(&a), inv, 1e-14, 10).unwrap();
        assert_eq!(s.iterations, 0);
        assert_eq!(s.x, vec![1.0, 1.0, 1.0]);
    }

    #[test]
    fn converges_in_at_most_n_steps_without_preconditioner() {
        // A = [[4,1,0],[1,3,1],[0,1,2]], b = A (1, -2, 3) = (2, -2, 4):
        // unpreconditioned CG is exact after n = 3 steps in exact arithmetic.
        let a = [[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]];
        let s = solve(&[2.0, -2.0, 4.0], dense(&a), |_| {}, 1e-12, 3).unwrap();
        assert!(s.iterations <= 3);
        for (x, e) in s.x.iter().zip([1.0, -2.0, 3.0]) {
            assert_relative_eq!(*x, e, max_relative = 1e-10);
        }
    }

    #[test]
    fn a_rank_one_change_takes_two_steps_with_the_old_factor() {
        // K = A + v vᵀ with v = (1, 1, 0); M = A = diag(1, 2, 3). The
        // preconditioned matrix I + A⁻¹ v vᵀ has two distinct eigenvalues,
        // so PCG (started from M⁻¹ b, a first step of its own) converges in
        // at most two iterations. b = K (1, 1, 1) = (3, 4, 3).
        let k = [[2.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0, 0.0, 3.0]];
        let inv = |r: &mut [f64]| {
            r[1] /= 2.0;
            r[2] /= 3.0;
        };
        let s = solve(&[3.0, 4.0, 3.0], dense(&k), inv, 1e-12, 10).unwrap();
        assert!(s.iterations <= 2, "{} iterations", s.iterations);
        for x in &s.x {
            assert_relative_eq!(*x, 1.0, max_relative = 1e-10);
        }
    }

    #[test]
    fn indefinite_matrix_is_refused() {
        let a = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        let r = solve(&[0.0, 1.0, 0.0], dense(&a), |_| {}, 1e-12, 10);
        assert_eq!(r, Err(PcgFailure::NotPositive));
    }

    #[test]
    fn too_few_iterations_is_reported() {
        let a = [[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]];
        let r = solve(&[2.0, -2.0, 4.0], dense(&a), |_| {}, 1e-14, 1);
        assert_eq!(r, Err(PcgFailure::NotConverged));
    }
}
