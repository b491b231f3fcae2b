//! Low-rank correction of an older factorisation (the Sherman-Morrison-
//! Woodbury identity), for the factorisation reuse of the quasi-static
//! solver.
//!
//! A contact's stiffness is `s (kn b_n b_nᵀ + kt b_t b_tᵀ)`, linear in its
//! factor `s = 1 - D`, so when a few contacts' factors moved from `s₀` (at
//! the factorisation of `K₀`) to `s`, the stiffness is
//!
//! `K = K₀ + U C Uᵀ`, with the columns of U the contacts' `b_n`, `b_t`
//! (reduced DOF) and `C = diag((s - s₀) kn, (s - s₀) kt)`,
//!
//! and
//!
//! `K⁻¹ = K₀⁻¹ - W (I + C G)⁻¹ C Wᵀ`, `W = K₀⁻¹ U`, `G = Uᵀ W`.
//!
//! W and G depend only on K₀ and the chosen contacts, so they are computed
//! once per contact (one solve with several right-hand sides) and kept
//! while C changes from solve to solve; only the small `I + C G` is
//! factorised again. `I + C G` is not symmetric (C may be negative: a
//! contact that lost stiffness), so it is factorised by LU with partial
//! pivoting.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// One column of U: (reduced DOF, value) pairs, a DOF possibly repeated
/// (the entries add).
pub type Column = Vec<(usize, f64)>;

/// The correction `K₀⁻¹ → (K₀ + U C Uᵀ)⁻¹`.
pub struct LowRank {
    size: usize,
    columns: Vec<Column>,
    /// `W = K₀⁻¹ U`, `size × rank`, column-major (grown in place).
    w: Vec<f64>,
    /// `G = Uᵀ W`, `rank × rank`.
    g: Mat<f64>,
    /// The diagonal of C.
    weights: Vec<f64>,
    /// LU of `I + C G` (None while C = 0 or rank 0).
    lu: Option<PartialPivLu<f64>>,
}

/// `I + C G` is singular: `K₀ + U C Uᵀ` is.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Singular;

impl LowRank {
    /// No correction, for systems of `size` unknowns.
    pub fn new(size: usize) -> Self {
        Self {
            size,
            columns: Vec::new(),
            w: Vec::new(),
            g: Mat::zeros(0, 0),
            weights: Vec::new(),
            lu: None,
        }
    }

    /// Forgets every column (a new factorisation); the storage of W is
    /// kept for the next columns.
    pub fn clear(&mut self) {
        self.columns.clear();
        self.w.clear();
        self.g = Mat::zeros(0, 0);
        self.weights.clear();
        self.lu = None;
    }

    /// Number of columns of U.
    pub fn rank(&self) -> usize {
        self.columns.len()
    }

    /// Appends columns to U; `solve` overwrites its argument's columns
    /// with `K₀⁻¹` of them (one call for all the new columns). The weights
    /// of the new columns are 0 until [`Self::set_weights`].
    pub fn extend(&mut self, new: Vec<Column>, solve: impl FnOnce(MatMut<'_, f64>)) {
        let (r, k) = (self.rank(), new.len());
        if k == 0 {
            return;
        }
        // The new columns of U, solved in place as the new columns of W.
        let first = self.w.len();
        self.w.resize(first + self.size * k, 0.0);
        let block = &mut self.w[first..];
        for (j, col) in new.iter().enumerate() {
            for &(row, v) in col {
                block[j * self.size + row] += v;
            }
        }
        solve(MatMut::from_column_major_slice_mut(block, self.size, k));
        self.columns.extend(new);
        let mut g = Mat::<f64>::zeros(r + k, r + k);
        g.as_mut().submatrix_mut(0, 0, r, r).copy_from(&self.g);
        for j in r..r + k {
            for i in 0..=j {
                let v = sparse_dot(&self.columns[i], self.column(j));
                g[(i, j)] = v;
                g[(j, i)] = v;
            }
        }
        self.g = g;
        self.weights.resize(r + k, 0.0);
        self.lu = None;
    }

    /// Sets the diagonal of C (one weight per column, N/m) and factorises
    /// `I + C G`.
    ///
    /// # Errors
    /// [`Singular`] when `I + C G` has a zero pivot or a non-finite entry.
    pub fn set_weights(&mut self, weights: &[f64]) -> Result<(), Singular> {
        assert_eq!(weights.len(), self.rank(), "one weight per column");
        self.weights.copy_from_slice(weights);
        if weights.iter().all(|&c| c == 0.0) {
            self.lu = None;
            return Ok(());
        }
        let r = self.rank();
        let a = Mat::<f64>::from_fn(r, r, |i, j| {
            f64::from(u8::from(i == j)) + weights[i] * self.g[(i, j)]
        });
        let lu = a.partial_piv_lu();
        let u = lu.U();
        let pivots_ok = (0..r).all(|i| u[(i, i)].is_finite() && u[(i, i)] != 0.0);
        if !pivots_ok {
            return Err(Singular);
        }
        self.lu = Some(lu);
        Ok(())
    }

    /// `z ← z - W (I + C G)⁻¹ C Uᵀ z`: with `z = K₀⁻¹ f` on entry,
    /// `(K₀ + U C Uᵀ)⁻¹ f` on exit.
    pub fn correct(&self, z: &mut [f64]) {
        let Some(lu) = &self.lu else { return };
        let r = self.rank();
        let mut y = Mat::<f64>::from_fn(r, 1, |j, _| {
            self.weights[j] * sparse_dot(&self.columns[j], z)
        });
        lu.solve_in_place(y.as_mut());
        let n = z.len();
        matmul(
            MatMut::from_column_major_slice_mut(z, n, 1),
            Accum::Add,
            self.w_ref(),
            y.as_ref(),
            -1.0,
            Par::Seq,
        );
    }

    /// Column j of W.
    fn column(&self, j: usize) -> &[f64] {
        &self.w[j * self.size..(j + 1) * self.size]
    }

    /// `W`.
    pub fn w_ref(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.w, self.size, self.rank())
    }
}

/// `uᵀ x` for a sparse column u.
fn sparse_dot(u: &Column, x: &[f64]) -> f64 {
    u.iter().map(|&(row, v)| v * x[row]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// K₀ = diag(1, 2, 4, 8); its solve divides by the diagonal.
    fn solve_diagonal(mut x: MatMut<'_, f64>) {
        for j in 0..x.ncols() {
            for (i, d) in [1.0, 2.0, 4.0, 8.0].iter().enumerate() {
                x[(i, j)] /= d;
            }
        }
    }

    #[test]
    fn corrected_solve_inverts_the_changed_matrix() {
        // u₁ = e₀ + e₁, u₂ = e₂ - e₃ (entered as two entries on row 3 that
        // add: -0.5 - 0.5), c = (3, -1): K = K₀ + 3 u₁u₁ᵀ - u₂u₂ᵀ =
        // [[4,3,0,0],[3,5,0,0],[0,0,3,1],[0,0,1,7]].
        // For x = (1, -1, 2, 1): f = K x = (1, -2, 7, 9).
        let mut lr = LowRank::new(4);
        lr.extend(
            vec![
                vec![(0, 1.0), (1, 1.0)],
                vec![(2, 1.0), (3, -0.5), (3, -0.5)],
            ],
            solve_diagonal,
        );
        lr.set_weights(&[3.0, -1.0]).unwrap();
        let mut z = [1.0, -2.0, 7.0, 9.0];
        solve_diagonal(MatMut::from_column_major_slice_mut(&mut z, 4, 1));
        lr.correct(&mut z);
        for (z, x) in z.iter().zip([1.0, -1.0, 2.0, 1.0]) {
            assert_relative_eq!(*z, x, max_relative = 1e-14);
        }
    }

    #[test]
    fn zero_weights_leave_the_old_solve() {
        let mut lr = LowRank::new(4);
        lr.extend(vec![vec![(0, 1.0), (1, 1.0)]], solve_diagonal);
        lr.set_weights(&[0.0]).unwrap();
        let mut z = [1.0, 2.0, 3.0, 4.0];
        lr.correct(&mut z);
        assert_eq!(z, [1.0, 2.0, 3.0, 4.0]);
        assert_relative_eq!(lr.w_ref()[(1, 0)], 0.5);
    }

    #[test]
    fn removing_the_only_stiffness_of_a_dof_is_singular() {
        // c = -1 on u = e₀ takes K₀'s (0, 0) entry 1 to 0.
        let mut lr = LowRank::new(4);
        lr.extend(vec![vec![(0, 1.0)]], solve_diagonal);
        assert_eq!(lr.set_weights(&[-1.0]), Err(Singular));
    }
}
