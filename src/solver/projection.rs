//! Forward substitution of a few sparse columns through a Cholesky factor,
//! `V = L⁻¹ U`, on the rows it reaches only.
//!
//! The solution of `L v = u` is zero outside the elimination-tree
//! ancestors of the rows where u is not zero: a contact's columns reach the
//! supernodes on the path from its particles to the root of the nested
//! dissection, a few percent of the factor. The low-rank correction
//! ([`super::low_rank`]) is built from these projections alone:
//! `Uᵀ K₀⁻¹ U = VᵀV`, and a corrected solve subtracts `V y` between the
//! forward and the back substitution, so no dense `K₀⁻¹ U` is ever formed.
//!
//! A projection lives in one *coordinate space*: the vector between the
//! forward and the back substitution of one factor (the whole factor, or
//! one half or the separator of the split factor).

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// A lower-triangular factor as supernodes: runs of consecutive columns,
/// each stored as one dense block (the diagonal block on top of the rows
/// below it). A simplicial factor is supernodes of one column.
pub trait Supernodes {
    /// Number of supernodes.
    fn count(&self) -> usize;
    /// The supernode holding column `col`.
    fn of(&self, col: usize) -> usize;
    /// First column of supernode `s`, its rows below the diagonal block,
    /// and its values (`width + rows` × `width`).
    fn node(&self, s: usize) -> (usize, &[usize], MatRef<'_, f64>);
}

/// faer's supernodal factor.
pub struct SupernodalView<'a> {
    llt: SupernodalLltRef<'a, usize, f64>,
}

impl<'a> SupernodalView<'a> {
    /// The supernodes of `llt`.
    pub fn new(llt: SupernodalLltRef<'a, usize, f64>) -> Self {
        Self { llt }
    }
}

impl Supernodes for SupernodalView<'_> {
    fn count(&self) -> usize {
        self.llt.symbolic().n_supernodes()
    }
    fn of(&self, col: usize) -> usize {
        self.llt
            .symbolic()
            .supernode_begin()
            .partition_point(|&b| b <= col)
            - 1
    }
    fn node(&self, s: usize) -> (usize, &[usize], MatRef<'_, f64>) {
        let node = self.llt.supernode(s);
        (node.start(), node.pattern(), node.val())
    }
}

/// faer's simplicial factor (compressed columns, the diagonal first in
/// each column): supernodes of one column.
pub struct SimplicialView<'a> {
    /// Column pointers, row indices and values of L.
    pub col_ptr: &'a [usize],
    /// Row indices of L.
    pub row_idx: &'a [usize],
    /// Values of L.
    pub values: &'a [f64],
}

impl Supernodes for SimplicialView<'_> {
    fn count(&self) -> usize {
        self.col_ptr.len() - 1
    }
    fn of(&self, col: usize) -> usize {
        col
    }
    fn node(&self, s: usize) -> (usize, &[usize], MatRef<'_, f64>) {
        let range = self.col_ptr[s]..self.col_ptr[s + 1];
        let values = &self.values[range.clone()];
        (
            s,
            &self.row_idx[range.start + 1..range.end],
            MatRef::from_column_major_slice(values, values.len(), 1),
        )
    }
}

/// Columns of `L⁻¹ U` on the rows they reach, in one coordinate space:
/// blocks of consecutive rows (one a supernode), stacked in `data`.
#[derive(Clone, Debug)]
pub struct Projection {
    /// The coordinate space (see the module documentation).
    pub space: usize,
    /// (first row, rows, first row in `data`) of each block, by first row.
    blocks: Vec<(usize, usize, usize)>,
    /// `Σ rows × columns`, column-major.
    data: Mat<f64>,
}

/// The supernodes that `L⁻¹` of some columns reaches, in increasing order
/// (children before parents), and their rows in the stacked result.
pub struct Reach {
    nodes: Vec<usize>,
    /// Stacked position of each reached supernode's first row
    /// (`usize::MAX` where not reached).
    offset: Vec<usize>,
    rows: usize,
    /// Multiply-adds of the substitution, per column.
    work: f64,
    /// The substitution stops at this column.
    limit: usize,
}

impl Reach {
    /// The supernodes of `l` reached from the rows listed in `rows`, for
    /// a substitution through the columns before `limit` only (the rows
    /// from `limit` on then hold `-L[limit.., ..limit] v`; `usize::MAX`:
    /// the whole factor).
    pub fn new(
        l: &(impl Supernodes + ?Sized),
        rows: impl IntoIterator<Item = usize>,
        limit: usize,
    ) -> Self {
        let mut offset = vec![usize::MAX; l.count()];
        let mut nodes = Vec::new();
        for row in rows {
            let mut s = l.of(row);
            // `offset` marks the visited supernodes until they are numbered.
            while offset[s] == usize::MAX {
                offset[s] = 0;
                nodes.push(s);
                match l.node(s).1.iter().min() {
                    Some(&up) => s = l.of(up),
                    None => break,
                }
            }
        }
        nodes.sort_unstable();
        let (mut total, mut work) = (0, 0.0);
        for &s in &nodes {
            let (first, below, block) = l.node(s);
            offset[s] = total;
            let width = block.ncols();
            total += width;
            let done = width.min(limit.saturating_sub(first)) as f64;
            let rest = (width + below.len()) as f64 - done;
            work += done * (done / 2.0 + rest);
        }
        Self {
            nodes,
            offset,
            rows: total,
            work,
            limit,
        }
    }

    /// Multiply-adds of the substitution of one column.
    pub fn work(&self) -> f64 {
        self.work
    }

    /// Rows of the result.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `L⁻¹ U` for the columns of U given as (row, value) lists (a row may
    /// repeat: the values add); every row must have been in [`Self::new`].
    pub fn solve(
        &self,
        l: &(impl Supernodes + ?Sized),
        columns: &[&[(usize, f64)]],
        space: usize,
    ) -> Projection {
        let k = columns.len();
        let position = |row: usize| {
            let s = l.of(row);
            self.offset[s] + row - l.node(s).0
        };
        let mut data = Mat::<f64>::zeros(self.rows, k);
        for (j, col) in columns.iter().enumerate() {
            for &(row, v) in *col {
                data[(position(row), j)] += v;
            }
        }
        let mut blocks = Vec::with_capacity(self.nodes.len());
        for &s in &self.nodes {
            let (first, below, block) = l.node(s);
            let width = block.ncols();
            let at = self.offset[s];
            blocks.push((first, width, at));
            // The columns of this supernode before the limit.
            let done = width.min(self.limit.saturating_sub(first));
            if done == 0 {
                continue;
            }
            let top = block.submatrix(0, 0, done, done);
            let bottom = block.submatrix(done, 0, block.nrows() - done, done);
            solve_lower_triangular_in_place(top, data.as_mut().subrows_mut(at, done), Par::Seq);
            if bottom.nrows() == 0 {
                continue;
            }
            let mut update = Mat::<f64>::zeros(bottom.nrows(), k);
            matmul(
                update.as_mut(),
                Accum::Replace,
                bottom,
                data.as_ref().subrows(at, done),
                1.0,
                Par::Seq,
            );
            // The supernode's own rows after `done`, then the rows below.
            let own = (done..width).map(|i| at + i);
            let targets = own.chain(below.iter().map(|&row| position(row)));
            for (i, p) in targets.enumerate() {
                for j in 0..k {
                    data[(p, j)] -= update[(i, j)];
                }
            }
        }
        Projection {
            space,
            blocks,
            data,
        }
    }
}

impl Projection {
    /// A dense projection: all `data.nrows()` rows of the space from row 0.
    pub fn dense(space: usize, data: Mat<f64>) -> Self {
        Self {
            space,
            blocks: vec![(0, data.nrows(), 0)],
            data,
        }
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.data.ncols()
    }

    /// Stored entries.
    pub fn len(&self) -> usize {
        self.data.nrows() * self.data.ncols()
    }

    /// Moves the rows from `from` on out of the projection: returns them
    /// as a dense `(end - from) × columns` matrix (rows `from..end` of the
    /// space) and leaves zeros (the split factor's separator rows, which
    /// the half's own projection must not hold).
    pub fn take_rows_from(&mut self, from: usize, end: usize) -> Mat<f64> {
        let k = self.ncols();
        let mut taken = Mat::<f64>::zeros(end - from, k);
        for &(first, rows, at) in &self.blocks {
            for i in 0..rows {
                let row = first + i;
                if row < from {
                    continue;
                }
                for j in 0..k {
                    taken[(row - from, j)] = self.data[(at + i, j)];
                    self.data[(at + i, j)] = 0.0;
                }
            }
        }
        self.blocks.retain(|&(first, _, _)| first < from);
        taken
    }

    /// `selfᵀ self` into `out` (added).
    pub fn add_self_gram(&self, out: MatMut<'_, f64>) {
        matmul(
            out,
            Accum::Add,
            self.data.transpose(),
            self.data.as_ref(),
            1.0,
            Par::Seq,
        );
    }

    /// `selfᵀ other` (columns × other's columns): zero unless both live in
    /// the same space; there, the sum over the blocks they share.
    pub fn gram(&self, other: &Self, mut out: MatMut<'_, f64>) {
        out.fill(0.0);
        if self.space != other.space {
            return;
        }
        let (mut a, mut b) = (0, 0);
        while a < self.blocks.len() && b < other.blocks.len() {
            let (fa, ra, at_a) = self.blocks[a];
            let (fb, rb, at_b) = other.blocks[b];
            if fa < fb {
                a += 1;
            } else if fb < fa {
                b += 1;
            } else {
                debug_assert_eq!(ra, rb, "blocks of the same supernode");
                matmul(
                    out.as_mut(),
                    Accum::Add,
                    self.data.as_ref().subrows(at_a, ra).transpose(),
                    other.data.as_ref().subrows(at_b, rb),
                    1.0,
                    Par::Seq,
                );
                a += 1;
                b += 1;
            }
        }
    }

    /// `t += Vᵀ x` for the vector x of this projection's space.
    pub fn transpose_apply(&self, x: &[f64], t: &mut [f64]) {
        for &(first, rows, at) in &self.blocks {
            let x = &x[first..first + rows];
            for (j, t) in t.iter_mut().enumerate() {
                let col = &self.data.col_as_slice(j)[at..at + rows];
                *t += col.iter().zip(x).map(|(v, x)| v * x).sum::<f64>();
            }
        }
    }

    /// `x -= V y` for the vector x of this projection's space.
    pub fn subtract(&self, y: &[f64], x: &mut [f64]) {
        for &(first, rows, at) in &self.blocks {
            let x = &mut x[first..first + rows];
            for (j, &y) in y.iter().enumerate() {
                if y == 0.0 {
                    continue;
                }
                let col = &self.data.col_as_slice(j)[at..at + rows];
                for (x, v) in x.iter_mut().zip(col) {
                    *x -= v * y;
                }
            }
        }
    }
}

/// A dense lower-triangular factor as supernodes of one column each (for
/// tests and small systems).
#[cfg(test)]
pub struct DenseLower {
    columns: Vec<(Vec<usize>, Mat<f64>)>,
}

#[cfg(test)]
impl DenseLower {
    /// The factor `l` (lower triangular; zeros below the diagonal are not
    /// stored).
    pub fn new(l: MatRef<'_, f64>) -> Self {
        let n = l.nrows();
        let columns = (0..n)
            .map(|j| {
                let below: Vec<usize> = (j + 1..n).filter(|&i| l[(i, j)] != 0.0).collect();
                let values = Mat::from_fn(below.len() + 1, 1, |i, _| {
                    if i == 0 {
                        l[(j, j)]
                    } else {
                        l[(below[i - 1], j)]
                    }
                });
                (below, values)
            })
            .collect();
        Self { columns }
    }
}

#[cfg(test)]
impl Supernodes for DenseLower {
    fn count(&self) -> usize {
        self.columns.len()
    }
    fn of(&self, col: usize) -> usize {
        col
    }
    fn node(&self, s: usize) -> (usize, &[usize], MatRef<'_, f64>) {
        (s, &self.columns[s].0, self.columns[s].1.as_ref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// L of a path 0-1-2-3 with a branch 4 → 3: the etree is 0→1→2→3 and
    /// 4→3.
    fn tree() -> Mat<f64> {
        let mut l = Mat::<f64>::zeros(5, 5);
        for (i, d) in [2.0, 1.0, 4.0, 0.5, 1.0].iter().enumerate() {
            l[(i, i)] = *d;
        }
        l[(1, 0)] = 1.0;
        l[(2, 1)] = -2.0;
        l[(3, 2)] = 1.0;
        l[(4, 4)] = 2.0;
        l
    }

    #[test]
    fn the_reach_is_the_path_to_the_root() {
        // Hand: rows 1 and 2 reach 1, 2, 3 (and column 4's row 3 is never
        // below 4, so 4 is not an ancestor of anything).
        let l = DenseLower::new(tree().as_ref());
        let reach = Reach::new(&l, [2, 1], usize::MAX);
        assert_eq!(reach.nodes, vec![1, 2, 3]);
        assert_eq!(reach.rows(), 3);
    }

    #[test]
    fn the_projection_solves_the_forward_substitution() {
        // u = e1 + 3 e2: v1 = 1, v2 = (3 + 2·1)/4 = 1.25,
        // v3 = (0 - 1·1.25)/0.5 = -2.5, v0 = v4 = 0.
        let l = DenseLower::new(tree().as_ref());
        let column = [(1, 1.0), (2, 3.0)];
        let reach = Reach::new(&l, column.iter().map(|e| e.0), usize::MAX);
        let p = reach.solve(&l, &[&column], 0);
        let mut x = vec![0.0; 5];
        p.subtract(&[-1.0], &mut x);
        for (x, v) in x.iter().zip([0.0, 1.0, 1.25, -2.5, 0.0]) {
            assert_relative_eq!(*x, v, max_relative = 1e-15);
        }
        // vᵀv = 1 + 1.5625 + 6.25.
        let mut g = Mat::<f64>::zeros(1, 1);
        p.gram(&p, g.as_mut());
        assert_relative_eq!(g[(0, 0)], 8.8125, max_relative = 1e-15);
        let mut t = [0.0];
        p.transpose_apply(&[9.0, 1.0, 1.0, 1.0, 9.0], &mut t);
        assert_relative_eq!(t[0], 1.0 + 1.25 - 2.5, max_relative = 1e-15);
    }

    #[test]
    fn a_limited_substitution_leaves_the_products_below_the_limit() {
        // Through columns 0..3 only: rows 3.. hold -L[3.., ..3] v =
        // (-1·1.25, 0) and the rows after are taken out, leaving zeros.
        let l = DenseLower::new(tree().as_ref());
        let column = [(1, 1.0), (2, 3.0)];
        let reach = Reach::new(&l, column.iter().map(|e| e.0), 3);
        assert_relative_eq!(reach.work(), 0.5 + 1.0 + 0.5 + 1.0);
        let mut p = reach.solve(&l, &[&column], 0);
        let taken = p.take_rows_from(3, 5);
        assert_relative_eq!(taken[(0, 0)], -1.25);
        assert_eq!(taken[(1, 0)], 0.0);
        let mut g = Mat::<f64>::zeros(1, 1);
        p.gram(&p, g.as_mut());
        assert_relative_eq!(g[(0, 0)], 2.5625, max_relative = 1e-15);
    }
}
