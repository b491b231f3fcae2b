//! The fixed sparsity pattern of the reduced stiffness: each contact's
//! reduced DOF, the compressed-column pattern of one triangle, the value
//! slot of every local entry, the fill-reducing ordering, and the work of a
//! factorisation with a given symbolic analysis.

use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
use faer::Side;

use super::ordering::nested_dissection;
use crate::lattice::ids::ParticleId;
use crate::lattice::Lattice;
use crate::laws::contact::dof_indices;
use crate::model::boundary::{DofMap, Slot};

/// Position of an entry in the value array, or `SKIP`.
pub(super) const SKIP: u32 = u32::MAX;

/// The reduced DOF of each contact's six DOF (`None` where prescribed).
pub(super) fn contact_dofs(lattice: &Lattice, dofs: &DofMap, c: usize) -> [Option<usize>; 6] {
    let cs = &lattice.contacts;
    let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
    dof_indices(i, j).map(|k| match dofs.slot[k] {
        Slot::Free(r) => Some(r as usize),
        Slot::Fixed => None,
    })
}

/// Compressed-column pattern of one triangle of K (the diagonal included),
/// rows sorted in each column.
pub(super) fn build_pattern(
    lattice: &Lattice,
    dofs: &DofMap,
    side: Side,
) -> (Vec<usize>, Vec<usize>) {
    let n = dofs.free_count();
    let mut cols: Vec<Vec<usize>> = (0..n).map(|r| vec![r]).collect();
    for c in 0..lattice.contacts.len() {
        let g = contact_dofs(lattice, dofs, c);
        for a in g.iter().flatten() {
            for b in g.iter().flatten() {
                match side {
                    Side::Upper if a <= b => cols[*b].push(*a),
                    Side::Lower if a >= b => cols[*b].push(*a),
                    _ => {}
                }
            }
        }
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    col_ptr.push(0);
    for col in cols.iter_mut() {
        col.sort_unstable();
        col.dedup();
        row_idx.extend_from_slice(col);
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx)
}

/// For each contact, where each of its 36 local stiffness entries goes in
/// the value array of the stored triangle (`SKIP` when it goes nowhere).
/// Entries whose two DOF map to the same reduced row (the platen) all add
/// to the diagonal, as they must.
pub(super) fn entry_slots(
    lattice: &Lattice,
    dofs: &DofMap,
    col_ptr: &[usize],
    row_idx: &[usize],
    side: Side,
) -> Vec<[u32; 36]> {
    let slot_of = |row: usize, col: usize| -> u32 {
        let range = col_ptr[col]..col_ptr[col + 1];
        let k = row_idx[range.clone()]
            .binary_search(&row)
            .expect("entry in pattern");
        (range.start + k) as u32
    };
    (0..lattice.contacts.len())
        .map(|c| {
            let g = contact_dofs(lattice, dofs, c);
            std::array::from_fn(|e| match (g[e / 6], g[e % 6]) {
                (Some(a), Some(b)) if side == Side::Upper && a <= b => slot_of(a, b),
                (Some(a), Some(b)) if side == Side::Lower && a >= b => slot_of(a, b),
                _ => SKIP,
            })
        })
        .collect()
}

/// Fill-reducing ordering of the reduced DOF: nested dissection of the
/// particle graph ([`super::ordering`]), each particle's DOF numbered
/// together, and the platen's row (coupled to the whole top row) last, where
/// it adds one dense row to the factor instead of a clique. Returns the new
/// index of each reduced DOF and, when the lattice was cut, the DOF counts
/// of the two halves of the first cut (numbered first, the separator after
/// them).
pub(super) fn node_ordering(lattice: &Lattice, dofs: &DofMap) -> (Vec<u32>, Option<[usize; 2]>) {
    let n = dofs.free_count();
    let np = lattice.particles.len();
    // Node of each reduced DOF: its particle, or `np` for the platen row.
    let mut node_of = vec![usize::MAX; n];
    for (k, s) in dofs.slot.iter().enumerate() {
        if let Slot::Free(r) = s {
            node_of[*r as usize] = if dofs.platen == Some(*r) { np } else { k / 3 };
        }
    }
    let mut ptr = vec![0usize];
    let mut adj = Vec::new();
    for p in 0..np {
        for c in lattice.contacts_of(ParticleId::from_usize(p)) {
            let (i, j) = (lattice.contacts.i[c.idx()], lattice.contacts.j[c.idx()]);
            adj.push(if i.idx() == p { j.idx() } else { i.idx() });
        }
        ptr.push(adj.len());
    }
    let dissection = nested_dissection(&lattice.particles.x, &lattice.particles.y, &ptr, &adj);
    // DOF of each node, in increasing reduced index.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); np + 1];
    for (r, &node) in node_of.iter().enumerate() {
        members[node].push(r);
    }
    // The halves, the separator, then the platen (which may touch both
    // halves: it counts with the separator).
    let mut new_index = vec![0u32; n];
    let mut next = 0u32;
    let mut ends = [0usize; 2];
    let [a, b] = dissection.halves.unwrap_or([0, 0]);
    for (k, node) in dissection
        .order
        .into_iter()
        .chain(std::iter::once(np))
        .enumerate()
    {
        for &r in &members[node] {
            new_index[r] = next;
            next += 1;
        }
        if k + 1 == a {
            ends[0] = next as usize;
        }
        if k + 1 == a + b {
            ends[1] = next as usize;
        }
    }
    let halves = [ends[0], ends[1] - ends[0]];
    (new_index, dissection.halves.map(|_| halves))
}

/// `y = A x` for a symmetric matrix stored as one triangle in compressed
/// columns.
pub(super) fn symmetric_multiply(
    col_ptr: &[usize],
    row_idx: &[usize],
    values: &[f64],
    x: &[f64],
    y: &mut [f64],
) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for col in 0..x.len() {
        let mut sum = 0.0;
        for k in col_ptr[col]..col_ptr[col + 1] {
            let (row, v) = (row_idx[k], values[k]);
            y[row] += v * x[col];
            if row != col {
                sum += v * x[row];
            }
        }
        y[col] += sum;
    }
}

/// Floating-point operations of one numeric factorisation with `symbolic`:
/// `Σ_j c_j²` over the columns of L, `c_j` the entries below the diagonal
/// of column j (the count of the multiply-adds and of the column scalings,
/// to leading order).
pub fn factor_flops(symbolic: &SymbolicCholesky<usize>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end) = (s.supernode_begin(), s.supernode_end());
            let rows = s.col_ptr_for_row_idx();
            (0..s.n_supernodes())
                .map(|k| {
                    let width = end[k] - begin[k];
                    let below = (rows[k + 1] - rows[k]) as f64;
                    (0..width)
                        .map(|j| {
                            let c = (width - j - 1) as f64 + below;
                            c * c
                        })
                        .sum::<f64>()
                })
                .sum()
        }
        SymbolicCholeskyRaw::Simplicial(s) => {
            let ptr = s.col_ptr();
            (0..ptr.len() - 1)
                .map(|j| {
                    let c = (ptr[j + 1] - ptr[j]).saturating_sub(1) as f64;
                    c * c
                })
                .sum()
        }
    }
}
