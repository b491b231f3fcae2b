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
//! and, with `K₀ = L Lᵀ` and `V = L⁻¹ U`,
//!
//! `K⁻¹ = L⁻ᵀ (I - V (I + C G)⁻¹ C Vᵀ) L⁻¹`, `G = Uᵀ K₀⁻¹ U = Vᵀ V`.
//!
//! V and G depend only on K₀ and the chosen contacts, so they are computed
//! once per contact and kept while C changes from solve to solve; only the
//! small `I + C G` is factorised again. V is the forward substitution of
//! the contacts' columns on the rows it reaches ([`super::projection`]), a
//! few percent of the factor, and a corrected solve subtracts `V y` between
//! its forward and back substitutions: it costs one solve. `I + C G` is not
//! symmetric (C may be negative: a contact that lost stiffness), so it is
//! factorised by LU with partial pivoting.

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;

use super::projection::Projection;

/// One column of U: (reduced DOF, value) pairs, a DOF possibly repeated
/// (the entries add).
pub type Column = Vec<(usize, f64)>;

/// The correction `K₀⁻¹ → (K₀ + U C Uᵀ)⁻¹`.
pub struct LowRank {
    /// The projections `V = L⁻¹ U` of each group of columns (one group per
    /// [`Self::extend`], one projection per coordinate space it reaches)
    /// and the group's first column.
    groups: Vec<(usize, Vec<Projection>)>,
    rank: usize,
    /// `G = Vᵀ V`, `rank × rank`.
    g: Mat<f64>,
    /// The diagonal of C.
    weights: Vec<f64>,
    /// LU of `I + C G` (None while C = 0 or rank 0).
    lu: Option<PartialPivLu<f64>>,
}

/// `I + C G` is singular: `K₀ + U C Uᵀ` is.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Singular;

impl Default for LowRank {
    fn default() -> Self {
        Self::new()
    }
}

impl LowRank {
    /// No correction.
    pub fn new() -> Self {
        Self {
            groups: Vec::new(),
            rank: 0,
            g: Mat::zeros(0, 0),
            weights: Vec::new(),
            lu: None,
        }
    }

    /// Forgets every column (a new factorisation).
    pub fn clear(&mut self) {
        *self = Self::new();
    }

    /// Number of columns of U.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Entries stored in the projections.
    pub fn stored(&self) -> usize {
        self.groups
            .iter()
            .flat_map(|(_, parts)| parts.iter().map(Projection::len))
            .sum()
    }

    /// Appends a group of `k` columns to U, given by their projections
    /// `V = L⁻¹ U` (each with `k` columns; at most one per coordinate
    /// space). The weights of the new columns are 0 until
    /// [`Self::set_weights`].
    pub fn extend(&mut self, k: usize, parts: Vec<Projection>) {
        if k == 0 {
            return;
        }
        assert!(parts.iter().all(|p| p.ncols() == k), "k columns a part");
        let r = self.rank;
        let mut g = Mat::<f64>::zeros(r + k, r + k);
        g.as_mut().submatrix_mut(0, 0, r, r).copy_from(&self.g);
        for a in &parts {
            a.add_self_gram(g.as_mut().submatrix_mut(r, r, k, k));
        }
        let mut block = Mat::<f64>::zeros(0, 0);
        for (first, others) in self.groups.iter().map(|(s, p)| (*s, p.as_slice())) {
            let width = others.first().map_or(0, Projection::ncols);
            for a in others {
                for b in &parts {
                    if a.space != b.space {
                        continue;
                    }
                    block.resize_with(width, k, |_, _| 0.0);
                    a.gram(b, block.as_mut());
                    for i in 0..width {
                        for j in 0..k {
                            g[(first + i, r + j)] += block[(i, j)];
                        }
                    }
                }
            }
        }
        for j in r..r + k {
            for i in 0..r {
                g[(j, i)] = g[(i, j)];
            }
        }
        self.g = g;
        self.groups.push((r, parts));
        self.rank = r + k;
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

    /// Whether the correction changes anything (some weight is not 0).
    pub fn is_active(&self) -> bool {
        self.lu.is_some()
    }

    /// `z ← z - V (I + C G)⁻¹ C Vᵀ z` between the forward and the back
    /// substitution: with `z = L⁻¹ f` on entry (one slice per coordinate
    /// space), the back substitution then gives `(K₀ + U C Uᵀ)⁻¹ f`.
    pub fn correct(&self, z: &mut [&mut [f64]]) {
        let Some(lu) = &self.lu else { return };
        let r = self.rank();
        let mut t = vec![0.0; r];
        for (first, parts) in &self.groups {
            for p in parts {
                let k = p.ncols();
                p.transpose_apply(z[p.space], &mut t[*first..first + k]);
            }
        }
        let mut y = Mat::<f64>::from_fn(r, 1, |j, _| self.weights[j] * t[j]);
        lu.solve_in_place(y.as_mut());
        let y = y.col_as_slice(0);
        for (first, parts) in &self.groups {
            for p in parts {
                let k = p.ncols();
                p.subtract(&y[*first..first + k], z[p.space]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// K₀ = diag(1, 2, 4, 8) = L Lᵀ: L is the square roots.
    const K0: [f64; 4] = [1.0, 2.0, 4.0, 8.0];

    /// `L⁻¹ U` for columns U given densely.
    fn project(columns: &[[f64; 4]]) -> Projection {
        let data = Mat::from_fn(4, columns.len(), |i, j| columns[j][i] / K0[i].sqrt());
        Projection::dense(0, data)
    }

    /// `(K₀ + U C Uᵀ)⁻¹ f` by forward, correction, back substitution.
    fn solve(lr: &LowRank, f: [f64; 4]) -> [f64; 4] {
        let mut z: Vec<f64> = f.iter().zip(K0).map(|(f, d)| f / d.sqrt()).collect();
        lr.correct(&mut [&mut z]);
        std::array::from_fn(|i| z[i] / K0[i].sqrt())
    }

    #[test]
    fn corrected_solve_inverts_the_changed_matrix() {
        // u₁ = e₀ + e₁, u₂ = e₂ - e₃, c = (3, -1): K = K₀ + 3 u₁u₁ᵀ - u₂u₂ᵀ =
        // [[4,3,0,0],[3,5,0,0],[0,0,3,1],[0,0,1,7]].
        // For x = (1, -1, 2, 1): f = K x = (1, -2, 7, 9).
        // The two columns come in two groups (the cross terms of G).
        let mut lr = LowRank::new();
        lr.extend(1, vec![project(&[[1.0, 1.0, 0.0, 0.0]])]);
        lr.extend(1, vec![project(&[[0.0, 0.0, 1.0, -1.0]])]);
        lr.set_weights(&[3.0, -1.0]).unwrap();
        for (z, x) in solve(&lr, [1.0, -2.0, 7.0, 9.0])
            .iter()
            .zip([1.0, -1.0, 2.0, 1.0])
        {
            assert_relative_eq!(*z, x, max_relative = 1e-14);
        }
        // G = Uᵀ K₀⁻¹ U: (1 + 1/2, 0; 0, 1/4 + 1/8).
        assert_relative_eq!(lr.g[(0, 0)], 1.5, max_relative = 1e-15);
        assert_relative_eq!(lr.g[(1, 1)], 0.375, max_relative = 1e-15);
        assert_eq!(lr.g[(0, 1)], 0.0);
    }

    #[test]
    fn columns_that_overlap_are_coupled() {
        // u₁ = e₀ + e₁, u₂ = e₁ (one group), c = (1, 2):
        // K = [[2,1,0,0],[1,5,0,0],[0,0,4,0],[0,0,0,8]]; x = (1, 1, 1, 1):
        // f = (3, 6, 4, 8). G₁₂ = 1/2.
        let mut lr = LowRank::new();
        lr.extend(
            2,
            vec![project(&[[1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])],
        );
        assert_relative_eq!(lr.g[(0, 1)], 0.5, max_relative = 1e-15);
        lr.set_weights(&[1.0, 2.0]).unwrap();
        for z in solve(&lr, [3.0, 6.0, 4.0, 8.0]) {
            assert_relative_eq!(z, 1.0, max_relative = 1e-14);
        }
    }

    #[test]
    fn zero_weights_leave_the_old_solve() {
        let mut lr = LowRank::new();
        lr.extend(1, vec![project(&[[1.0, 1.0, 0.0, 0.0]])]);
        lr.set_weights(&[0.0]).unwrap();
        assert!(!lr.is_active());
        for z in solve(&lr, [1.0, 2.0, 4.0, 8.0]) {
            assert_relative_eq!(z, 1.0, max_relative = 1e-15);
        }
    }

    #[test]
    fn removing_the_only_stiffness_of_a_dof_is_singular() {
        // c = -1 on u = e₀ takes K₀'s (0, 0) entry 1 to 0.
        let mut lr = LowRank::new();
        lr.extend(1, vec![project(&[[1.0, 0.0, 0.0, 0.0]])]);
        assert_eq!(lr.set_weights(&[-1.0]), Err(Singular));
    }
}
