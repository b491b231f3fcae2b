//! The stiffness factorisation split in two halves that are factorised at
//! the same time (one per core), joined by the dense Schur complement of
//! the separator between them.
//!
//! The nested dissection ([`super::ordering`]) numbers the reduced DOF as
//! `[H1, H2, S]`: two halves of the plate with no stiffness between them
//! and the separator row `S`. With `K_h` the principal submatrix of K on
//! `H_h ∪ S` (the half with the separator, the other half held fixed), its
//! Cholesky factor is `[L_h 0; B_h L_Sh]` with `L_Sh L_Shᵀ = K_SS - K_Sh
//! K_hh⁻¹ K_hS`, so the Schur complement of the separator in the whole
//! plate is
//!
//! `Σ = L_S1 L_S1ᵀ + L_S2 L_S2ᵀ - K_SS`,
//!
//! factorised densely (S is one row of particles: ~1000 DOF at d = 0.25 mm
//! on the 80 mm plate). A solve runs the two halves' forward substitutions
//! (`[f_h; 0] → [y_h; s_h]`, `K_Sh K_hh⁻¹ f_h = -L_Sh s_h`), the separator
//! `Σ x_S = f_S - Σ_h K_Sh K_hh⁻¹ f_h`, and the two back substitutions of
//! `[y_h; L_Shᵀ x_S]`, which return `[x_h; x_S]`. Each half is computed
//! sequentially, so results do not depend on the thread count.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

use faer::sparse::FaerError;

use super::low_rank::Column;
use super::projection::{Projection, Reach, SupernodalView};

/// A non-positive pivot at this reduced DOF.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct NotPositive(pub usize);

/// One half with the separator: `K_h` and its factor.
struct Half {
    /// First reduced DOF of the half and their count.
    start: usize,
    len: usize,
    /// Lower triangle of `K_h` (local numbering: the half, then S).
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Value slot in the whole K of each stored entry.
    from: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    /// Scratch of the factorisation and of one right-hand side's solves.
    mem: MemBuffer,
    /// The separator block `L_Sh` of the factor (lower triangular).
    l_s: Mat<f64>,
}

/// The factorisation of K in two halves and a separator.
pub struct Halves {
    /// First reduced DOF of the separator; it runs to the end.
    separator: usize,
    size: usize,
    halves: [Half; 2],
    /// Lower entries of `K_SS`: (row, column) in S and the value slot in K.
    separator_entries: Vec<(usize, usize, usize)>,
    /// Cholesky factor of the separator's Schur complement Σ (lower).
    schur: Mat<f64>,
}

impl Half {
    /// `K_h` of the reduced DOF `start..start + len` and `separator..size`
    /// from the stored triangle `(col_ptr, row_idx)` of K.
    fn new(
        start: usize,
        len: usize,
        separator: usize,
        size: usize,
        col_ptr: &[usize],
        row_idx: &[usize],
    ) -> Result<Self, FaerError> {
        let local = |g: usize| {
            if (start..start + len).contains(&g) {
                Some(g - start)
            } else if g >= separator {
                Some(len + g - separator)
            } else {
                None
            }
        };
        let m = size - separator;
        let n = len + m;
        // (column, row, slot) of the lower triangle; the numbering is
        // monotone, so each stored entry stays on the side it was.
        let mut entries = Vec::new();
        for col in 0..size {
            let Some(c) = local(col) else { continue };
            for slot in col_ptr[col]..col_ptr[col + 1] {
                if let Some(r) = local(row_idx[slot]) {
                    entries.push((c.min(r), c.max(r), slot));
                }
            }
        }
        entries.sort_unstable();
        let mut col_ptr = vec![0usize; n + 1];
        for &(c, _, _) in &entries {
            col_ptr[c + 1] += 1;
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let row_idx: Vec<usize> = entries.iter().map(|e| e.1).collect();
        let from: Vec<usize> = entries.iter().map(|e| e.2).collect();
        // The analysis reads the upper triangle (the transpose).
        let mut upper: Vec<(usize, usize)> = entries.iter().map(|e| (e.1, e.0)).collect();
        upper.sort_unstable();
        let mut upper_ptr = vec![0usize; n + 1];
        for &(c, _) in &upper {
            upper_ptr[c + 1] += 1;
        }
        for c in 0..n {
            upper_ptr[c + 1] += upper_ptr[c];
        }
        let upper_rows: Vec<usize> = upper.iter().map(|e| e.1).collect();
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &upper_ptr, None, &upper_rows);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let mem = MemBuffer::try_new(req)?;
        Ok(Self {
            start,
            len,
            values: vec![0.0; from.len()],
            factor: vec![0.0; symbolic.len_val()],
            col_ptr,
            row_idx,
            from,
            symbolic,
            mem,
            l_s: Mat::zeros(m, m),
        })
    }

    fn supernodal(&self) -> SupernodalLltRef<'_, usize, f64> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => SupernodalLltRef::new(s, &self.factor),
            SymbolicCholeskyRaw::Simplicial(_) => unreachable!("forced supernodal"),
        }
    }

    /// Factorises `K_h` from the values of K and reads `L_Sh`; the error
    /// names the local pivot.
    fn factorize(&mut self, values: &[f64]) -> Result<(), usize> {
        for (v, &k) in self.values.iter_mut().zip(&self.from) {
            *v = values[k];
        }
        let n = self.col_ptr.len() - 1;
        let pattern =
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                SparseColMatRef::new(pattern, &self.values),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .map_err(|LltError::NonPositivePivot { index }| index)?;
        let len = self.len;
        let mut l_s = Mat::zeros(n - len, n - len);
        let llt = self.supernodal();
        for s in 0..llt.symbolic().n_supernodes() {
            let node = llt.supernode(s);
            let (first, block) = (node.start(), node.val());
            let width = block.ncols();
            if first + width <= len {
                continue;
            }
            for j in 0..width {
                let col = first + j;
                if col < len {
                    continue;
                }
                for i in j..width {
                    l_s[(first + i - len, col - len)] = block[(i, j)];
                }
                for (p, &row) in node.pattern().iter().enumerate() {
                    l_s[(row - len, col - len)] = block[(width + p, j)];
                }
            }
        }
        self.l_s = l_s;
        Ok(())
    }

    /// The solve scratch, taken out for a substitution (one right-hand
    /// side); [`Self::return_scratch`] puts it back.
    fn solve_scratch(&mut self) -> MemBuffer {
        std::mem::replace(&mut self.mem, MemBuffer::new(StackReq::EMPTY))
    }

    /// Gives back the buffer of [`Self::solve_scratch`].
    fn return_scratch(&mut self, mem: MemBuffer) {
        self.mem = mem;
    }

    /// Forward substitution of the half's rows of the columns of `x`:
    /// returns `[y_h; s_h]` and `K_Sh K_hh⁻¹ f_h = -L_Sh s_h`.
    fn forward(&mut self, x: MatRef<'_, f64>) -> (Mat<f64>, Mat<f64>) {
        let (m, k) = (self.l_s.nrows(), x.ncols());
        let mut w = Mat::<f64>::zeros(self.len + m, k);
        w.as_mut()
            .subrows_mut(0, self.len)
            .copy_from(x.subrows(self.start, self.len));
        let mut mem = self.solve_scratch();
        self.supernodal().l_solve_with_conj(
            Conj::No,
            w.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        self.return_scratch(mem);
        let mut g = Mat::<f64>::zeros(m, k);
        matmul(
            g.as_mut(),
            Accum::Replace,
            self.l_s.as_ref(),
            w.as_ref().subrows(self.len, m),
            -1.0,
            Par::Seq,
        );
        (w, g)
    }

    /// Back substitution of `[y_h; L_Shᵀ x_S]`: the half's rows of the
    /// solution.
    fn backward(&mut self, mut w: Mat<f64>, x_s: MatRef<'_, f64>) -> Mat<f64> {
        let (m, k) = (self.l_s.nrows(), x_s.ncols());
        matmul(
            w.as_mut().subrows_mut(self.len, m),
            Accum::Replace,
            self.l_s.transpose(),
            x_s,
            1.0,
            Par::Seq,
        );
        let mut mem = self.solve_scratch();
        self.supernodal().l_transpose_solve_with_conj(
            Conj::No,
            w.as_mut(),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        self.return_scratch(mem);
        w.truncate(self.len, k);
        w
    }

    fn flops(&self) -> f64 {
        super::pattern::factor_flops(&self.symbolic)
    }

    /// A column's rows in the half, in the half's numbering (the separator
    /// rows left out: the half's forward substitution is of `[u_h; 0]`).
    fn local(&self, column: &[(usize, f64)]) -> Column {
        let own = self.start..self.start + self.len;
        column
            .iter()
            .filter(|(row, _)| own.contains(row))
            .map(|&(row, v)| (row - self.start, v))
            .collect()
    }
}

/// Columns of U prepared for [`Halves::project`]: their rows in each half
/// and what the halves' forward substitutions reach from them, and their
/// separator rows.
pub struct HalfReaches {
    halves: [(Reach, Vec<Column>); 2],
    separator: Mat<f64>,
}

impl HalfReaches {
    /// Multiply-adds of the projection: the halves' sparse substitutions
    /// and the separator's dense one.
    pub fn work(&self) -> f64 {
        let (m, k) = (self.separator.nrows() as f64, self.separator.ncols() as f64);
        let halves: f64 = self.halves.iter().map(|(r, _)| r.work()).sum();
        (halves + 0.5 * m * m) * k
    }

    /// Rows of the projection.
    pub fn rows(&self) -> usize {
        self.halves.iter().map(|(r, _)| r.rows()).sum::<usize>() + self.separator.nrows()
    }
}

impl Halves {
    /// The factorisation of the K of size `size` whose stored triangle is
    /// `(col_ptr, row_idx)`, with halves of `lens[0]` and `lens[1]` reduced
    /// DOF followed by the separator.
    pub fn new(
        lens: [usize; 2],
        size: usize,
        col_ptr: &[usize],
        row_idx: &[usize],
    ) -> Result<Self, FaerError> {
        let separator = lens[0] + lens[1];
        let halves = [
            Half::new(0, lens[0], separator, size, col_ptr, row_idx)?,
            Half::new(lens[0], lens[1], separator, size, col_ptr, row_idx)?,
        ];
        let mut separator_entries = Vec::new();
        for col in separator..size {
            for slot in col_ptr[col]..col_ptr[col + 1] {
                let row = row_idx[slot];
                if row >= separator {
                    let (r, c) = (row.max(col), row.min(col));
                    separator_entries.push((r - separator, c - separator, slot));
                }
            }
        }
        let m = size - separator;
        Ok(Self {
            separator,
            size,
            halves,
            separator_entries,
            schur: Mat::zeros(m, m),
        })
    }

    /// Reduced DOF in the separator.
    pub fn separator_len(&self) -> usize {
        self.size - self.separator
    }

    /// Factorises K from its stored values (the halves in parallel).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), NotPositive> {
        let [a, b] = &mut self.halves;
        let (ra, rb) = rayon::join(|| a.factorize(values), || b.factorize(values));
        let global = |h: &Half, local: usize| {
            if local < h.len {
                h.start + local
            } else {
                self.separator + local - h.len
            }
        };
        ra.map_err(|p| NotPositive(global(&self.halves[0], p)))?;
        rb.map_err(|p| NotPositive(global(&self.halves[1], p)))?;
        let m = self.separator_len();
        // Σ = L_S1 L_S1ᵀ + L_S2 L_S2ᵀ - K_SS (lower triangle).
        let mut sigma = Mat::<f64>::zeros(m, m);
        for &(r, c, slot) in &self.separator_entries {
            sigma[(r, c)] -= values[slot];
        }
        for h in &self.halves {
            faer::linalg::matmul::triangular::matmul(
                sigma.as_mut(),
                faer::linalg::matmul::triangular::BlockStructure::TriangularLower,
                faer::Accum::Add,
                h.l_s.as_ref(),
                faer::linalg::matmul::triangular::BlockStructure::TriangularLower,
                h.l_s.transpose(),
                faer::linalg::matmul::triangular::BlockStructure::TriangularUpper,
                1.0,
                Par::Seq,
            );
        }
        let mut mem = MemBuffer::new(
            faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
                m,
                Par::Seq,
                Default::default(),
            ),
        );
        faer::linalg::cholesky::llt::factor::cholesky_in_place(
            sigma.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|LltError::NonPositivePivot { index }| NotPositive(self.separator + index))?;
        self.schur = sigma;
        Ok(())
    }

    /// Solves `K x = f` in place (f on entry).
    pub fn solve_in_place(&mut self, x: &mut [f64]) {
        self.solve_with(x, |_| {});
    }

    /// The columns of U (reduced DOF) split into the halves and the
    /// separator, and what they reach in the halves' factors.
    pub fn reach(&self, columns: &[Column]) -> HalfReaches {
        let m = self.separator_len();
        let halves = std::array::from_fn(|h| {
            let half = &self.halves[h];
            let local: Vec<Column> = columns.iter().map(|c| half.local(c)).collect();
            let reach = Reach::new(
                &SupernodalView::new(half.supernodal()),
                local.iter().flatten().map(|e| e.0),
                half.len,
            );
            (reach, local)
        });
        let mut separator = Mat::<f64>::zeros(m, columns.len());
        for (j, column) in columns.iter().enumerate() {
            for &(row, v) in column {
                if row >= self.separator {
                    separator[(row - self.separator, j)] += v;
                }
            }
        }
        HalfReaches { halves, separator }
    }

    /// `V = L⁻¹ U` for the factor `L = [L_1 0 0; 0 L_2 0; B_1 B_2 L_Σ]`
    /// (`L_Σ L_Σᵀ = Σ`) of K in the order `[H1, H2, S]`: the halves' sparse
    /// forward substitutions `v_h = L_h⁻¹ u_h` through the half's own
    /// columns (coordinate spaces 0 and 1: the halves' numbering), which
    /// leave `-B_h v_h` on the separator rows, and the separator's dense
    /// `v_S = L_Σ⁻¹ (u_S - B_1 v_1 - B_2 v_2)` (space 2).
    pub fn project(&self, reaches: &HalfReaches) -> Vec<Projection> {
        let m = self.separator_len();
        // Each half on its own core; the separator rows add in a fixed order.
        let half = |h: usize| {
            let (reach, local) = &reaches.halves[h];
            let half = &self.halves[h];
            (reach.rows() > 0).then(|| {
                let local: Vec<&[(usize, f64)]> = local.iter().map(Vec::as_slice).collect();
                let mut part = reach.solve(&SupernodalView::new(half.supernodal()), &local, h);
                let below = part.take_rows_from(half.len, half.len + m);
                (part, below)
            })
        };
        let (a, b) = rayon::join(|| half(0), || half(1));
        let mut v_s = reaches.separator.clone();
        let mut parts = Vec::with_capacity(3);
        for (part, below) in [a, b].into_iter().flatten() {
            v_s += below;
            parts.push(part);
        }
        solve_lower_triangular_in_place(self.schur.as_ref(), v_s.as_mut(), Par::Seq);
        parts.push(Projection::dense(2, v_s));
        parts
    }

    /// [`Self::solve_in_place`] with `between` applied to the vector
    /// between the forward and the back substitution: the halves' `[y_h; s_h]` (spaces 0 and 1, of which the rows
    /// of `y_h` belong to `L⁻¹ f`) and the separator's `L_Σ⁻¹ (..)` (space
    /// 2), the coordinates of [`Self::project`].
    pub fn solve_with(&mut self, x: &mut [f64], between: impl FnOnce(&mut [&mut [f64]])) {
        let n = x.len();
        let mut x = MatMut::from_column_major_slice_mut(x, n, 1);
        let [a, b] = &mut self.halves;
        let xr = x.as_ref();
        let ((mut wa, ga), (mut wb, gb)) = rayon::join(|| a.forward(xr), || b.forward(xr));
        let m = self.separator_len();
        let mut x_s = Mat::<f64>::zeros(m, x.ncols());
        x_s.copy_from(x.as_ref().subrows(self.separator, m));
        x_s -= &ga;
        x_s -= &gb;
        // Σ = L Lᵀ: forward, then backward.
        solve_lower_triangular_in_place(self.schur.as_ref(), x_s.as_mut(), Par::Seq);
        between(&mut [
            wa.col_as_slice_mut(0),
            wb.col_as_slice_mut(0),
            x_s.col_as_slice_mut(0),
        ]);
        solve_upper_triangular_in_place(self.schur.transpose(), x_s.as_mut(), Par::Seq);
        let [a, b] = &mut self.halves;
        let xs = x_s.as_ref();
        let (xa, xb) = rayon::join(|| a.backward(wa, xs), || b.backward(wb, xs));
        x.as_mut().subrows_mut(a.start, a.len).copy_from(&xa);
        x.as_mut().subrows_mut(b.start, b.len).copy_from(&xb);
        x.subrows_mut(self.separator, m).copy_from(&x_s);
    }

    /// Flops of one factorisation (the halves' sparse factors and the
    /// separator's dense one).
    pub fn flops(&self) -> f64 {
        let m = self.separator_len() as f64;
        self.halves.iter().map(Half::flops).sum::<f64>() + m * m * m / 3.0
    }

    /// Entries of the two halves' factors.
    pub fn nnz(&self) -> usize {
        self.halves.iter().map(|h| h.factor.len()).sum()
    }
}
