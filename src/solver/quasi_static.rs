//! Assembly of the stiffness `K(D)` into a fixed sparsity pattern and its
//! sparse Cholesky factorisation (faer).
//!
//! The pattern (upper triangle, compressed columns) and its symbolic
//! analysis with a nested-dissection ordering are built once per topology; each solve
//! refills the values and refactorises numerically into the same buffer.
//! Broken contacts keep their slots with zero values, so the pattern and the
//! symbolic factorisation never change.
//!
//! With [`Reuse`] a solve may use an older factorisation instead: corrected
//! exactly for the contacts that changed most (`super::low_rank`), and
//! with conjugate gradients for the rest (`super::pcg`). The factorisation
//! updates ([`Reuse::updates`]) correct for every changed contact and
//! refactorise when there are too many: the solve after a cycle's ruptures
//! and resets is then an update.

use std::time::Instant;

use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
use faer::Side;

pub use super::error::{SolveError, SolveTimings};
use super::factor::{Factor, Whole};
pub use super::factor::{Split, SPLIT_FROM_DOF};
use super::low_rank::LowRank;
pub use super::pattern::factor_flops;
use super::pattern::{build_pattern, entry_slots, node_ordering, symmetric_multiply, SKIP};
pub use super::reuse::{Preconditioner, Reuse};
use super::substructure::{Halves, NotPositive};
use crate::lattice::Lattice;
use crate::laws::contact::{dof_indices, ContactFrame, ContactLaw};
use crate::model::boundary::{DofMap, Slot};

/// Quasi-static solver: fixed pattern, symbolic factorisation, reusable
/// numeric buffers.
pub struct QuasiStatic {
    pub(super) dofs: DofMap,
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    /// For each contact, the value slot of each of its 36 local entries (row-major).
    pub(super) entry_slot: Vec<[u32; 36]>,
    /// The contacts with a DOF prescribed at a non-zero value, in order:
    /// the only ones that move a term to the right-hand side.
    pub(super) loaded_contacts: Vec<u32>,
    pub(super) values: Vec<f64>,
    pub(super) factor: Factor,
    pub(super) rhs: Vec<f64>,
    /// Value slots of the diagonal of anchored rows (fragments), and the
    /// stiffness added there, N/m.
    pub(super) anchors: Vec<u32>,
    pub(super) anchor_stiffness: f64,
    /// Value slot of every diagonal entry but the platen's, and the ground
    /// spring added there once the run hits a mechanism (0: none).
    pub(super) diagonal: Vec<(u32, bool)>,
    pub(super) ground: f64,
    /// Factorisation reuse (None: every solve refactorises).
    pub(super) reuse: Option<Reuse>,
    /// With reuse: the factorisation in use (None before the first).
    pub(super) current: Option<Preconditioner>,
    /// With reuse: the factorisation as it was before the last solve.
    pub(super) before_last: Option<Preconditioner>,
    /// With reuse: the correction of the factor for the tracked contacts,
    /// and which contacts those are.
    pub(super) low_rank: LowRank,
    pub(super) tracked: Vec<bool>,
    /// Multiply-adds an update may cost: half a factorisation's.
    pub(super) update_budget: f64,
    /// Cumulative timings of all solves.
    pub timings: SolveTimings,
    /// Number of completed solves.
    pub solves: u64,
    /// Numeric factorisations done.
    pub factorisations: u64,
    /// Conjugate-gradient iterations done (factorisation reuse).
    pub iterations: u64,
}

impl QuasiStatic {
    /// Builds the pattern for `lattice` under the boundary conditions
    /// `dofs`, orders it and analyses it symbolically.
    ///
    /// The fill-reducing ordering is nested dissection of the particle graph, each
    /// particle's DOF kept together (blocks of 3 make dense supernodes), and
    /// the reduced system is renumbered in that order once, so that each
    /// numeric factorisation reads the values without permuting them.
    pub fn new(lattice: &Lattice, dofs: DofMap) -> Result<Self, SolveError> {
        Self::with_split(lattice, dofs, Split::Auto)
    }

    /// [`Self::new`] with the choice of a whole or a split factorisation.
    pub fn with_split(lattice: &Lattice, dofs: DofMap, split: Split) -> Result<Self, SolveError> {
        let (order, halves) = node_ordering(lattice, &dofs);
        let dofs = dofs.renumbered(&order);
        let n = dofs.free_count();
        let halves = match split {
            Split::Whole => None,
            Split::Auto if n < SPLIT_FROM_DOF => None,
            Split::Auto | Split::Halves => halves,
        };
        // The pattern the analysis read; rebuilt only when the numeric
        // factorisation reads the other triangle.
        let (side, factor, (col_ptr, row_idx)) = if let Some(lens) = halves {
            let pattern = build_pattern(lattice, &dofs, Side::Lower);
            let h = Halves::new(lens, n, &pattern.0, &pattern.1)?;
            (Side::Lower, Factor::Halves(Box::new(h)), pattern)
        } else {
            let pattern = build_pattern(lattice, &dofs, Side::Upper);
            let w = Whole::new(n, &pattern.0, &pattern.1)?;
            let side = w.side;
            let pattern = match side {
                Side::Upper => pattern,
                Side::Lower => build_pattern(lattice, &dofs, Side::Lower),
            };
            (side, Factor::Whole(Box::new(w)), pattern)
        };
        let entry_slot = entry_slots(lattice, &dofs, &col_ptr, &row_idx, side);
        let loaded_contacts = loaded_contacts(lattice, &dofs);
        let nnz = row_idx.len();
        let mut solver = Self {
            factor,
            values: vec![0.0; nnz],
            rhs: vec![0.0; n],
            dofs,
            col_ptr,
            row_idx,
            entry_slot,
            loaded_contacts,
            anchors: Vec::new(),
            anchor_stiffness: 0.0,
            diagonal: Vec::new(),
            ground: 0.0,
            reuse: None,
            current: None,
            before_last: None,
            low_rank: LowRank::new(),
            tracked: vec![false; lattice.contacts.len()],
            update_budget: 0.0,
            timings: SolveTimings::default(),
            solves: 0,
            factorisations: 0,
            iterations: 0,
        };
        // `factor_flops` counts twice the multiply-adds.
        solver.update_budget = solver.factor_flops() / 4.0;
        Ok(solver)
    }

    /// Whether the factor is stored as supernodes (dense blocks of
    /// columns; the halves always are), not column by column.
    pub fn is_supernodal(&self) -> bool {
        match &self.factor {
            Factor::Whole(w) => matches!(w.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
            Factor::Halves(_) => true,
        }
    }

    /// Whether the factorisation is split in two halves (`Halves`).
    pub fn is_split(&self) -> bool {
        matches!(self.factor, Factor::Halves(_))
    }

    /// The boundary conditions.
    pub fn dofs(&self) -> &DofMap {
        &self.dofs
    }

    /// Number of unknowns.
    pub fn size(&self) -> usize {
        self.dofs.free_count()
    }

    /// Stored entries of the upper triangle of K.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Floating-point operations of one numeric factorisation (see
    /// [`factor_flops`]).
    pub fn factor_flops(&self) -> f64 {
        match &self.factor {
            Factor::Whole(w) => factor_flops(&w.symbolic),
            Factor::Halves(h) => h.flops(),
        }
    }

    /// Entries of the Cholesky factor L.
    pub fn factor_nnz(&self) -> usize {
        match &self.factor {
            Factor::Whole(w) => w.factor.len(),
            Factor::Halves(h) => h.nnz(),
        }
    }

    /// Fills K (upper triangle) and the right-hand side `f - K_fp u_p` for
    /// the stiffness factors `1 - D` of each contact (0 for broken ones).
    pub fn assemble(&mut self, lattice: &Lattice, law: &ContactLaw, stiffness_factor: &[f64]) {
        let start = Instant::now();
        self.values.iter_mut().for_each(|v| *v = 0.0);
        self.rhs.copy_from_slice(&self.dofs.load);
        let cs = &lattice.contacts;
        for c in 0..cs.len() {
            let factor = stiffness_factor[c];
            if factor == 0.0 {
                continue;
            }
            let k = law.stiffness(&ContactFrame::of(lattice, c), 1.0 - factor);
            let slots = &self.entry_slot[c];
            for (e, &s) in slots.iter().enumerate() {
                if s != SKIP {
                    self.values[s as usize] += k[e / 6][e % 6];
                }
            }
        }
        // Prescribed displacements move to the right-hand side.
        for &c in &self.loaded_contacts {
            let c = c as usize;
            let factor = stiffness_factor[c];
            if factor == 0.0 {
                continue;
            }
            let k = law.stiffness(&ContactFrame::of(lattice, c), 1.0 - factor);
            let g = dof_indices(cs.i[c].idx(), cs.j[c].idx());
            for b in 0..6 {
                let ub = self.dofs.prescribed[g[b]];
                if ub == 0.0 || self.dofs.slot[g[b]] != Slot::Fixed {
                    continue;
                }
                for a in 0..6 {
                    if let Slot::Free(row) = self.dofs.slot[g[a]] {
                        self.rhs[row as usize] -= k[a][b] * ub;
                    }
                }
            }
        }
        for &a in &self.anchors {
            self.values[a as usize] += self.anchor_stiffness;
        }
        let r = lattice.radius();
        for &(a, rotation) in &self.diagonal {
            self.values[a as usize] += if rotation {
                self.ground * r * r
            } else {
                self.ground
            };
        }
        self.timings.assembly += start.elapsed();
    }

    /// Holds the free DOF of the particles marked in `fragment` with a spring
    /// of `stiffness` (N/m) to ground, so that a fragment that has left the
    /// lattice keeps the matrix positive definite (it carries no load, so it
    /// stays at rest).
    /// The same anchors again leave K and the factorisation in use as they
    /// are.
    pub fn anchor(&mut self, fragment: &[bool], stiffness: f64) {
        let mut anchors = Vec::new();
        for (k, s) in self.dofs.slot.iter().enumerate() {
            if let Slot::Free(r) = s {
                if fragment[k / 3] && self.dofs.platen != Some(*r) {
                    anchors.push(self.diagonal_slot(*r as usize));
                }
            }
        }
        if anchors != self.anchors || stiffness != self.anchor_stiffness {
            self.mark_stale();
            self.anchors = anchors;
            self.anchor_stiffness = stiffness;
        }
    }

    /// Adds a ground spring of `stiffness` (N/m; N·m/rad times r² on the
    /// rotations) to every free DOF but the platen's. A tiny one removes the
    /// mechanisms that damage leaves (a cluster hinged on one contact) while
    /// changing a connected lattice's response by about `stiffness / kn`
    /// per particle; a part that carried load through the mechanism then
    /// moves far and the stiffness ratio collapses.
    pub fn ground_springs(&mut self, stiffness: f64) {
        self.mark_stale();
        self.ground = stiffness;
        self.diagonal.clear();
        for (k, s) in self.dofs.slot.iter().enumerate() {
            if let Slot::Free(r) = s {
                if self.dofs.platen != Some(*r) {
                    self.diagonal
                        .push((self.diagonal_slot(*r as usize), k % 3 == 2));
                }
            }
        }
    }

    /// The ground spring set by [`Self::ground_springs`], N/m (0: none).
    pub fn ground_stiffness(&self) -> f64 {
        self.ground
    }

    /// The matrix changed in a way the reuse must not bridge: the next
    /// solve refactorises.
    pub(super) fn mark_stale(&mut self) {
        if let Some(p) = self.current.as_mut() {
            p.stale = true;
        }
    }

    pub(super) fn diagonal_slot(&self, r: usize) -> u32 {
        let range = self.col_ptr[r]..self.col_ptr[r + 1];
        let at = self.row_idx[range.clone()]
            .binary_search(&r)
            .expect("diagonal in pattern");
        (range.start + at) as u32
    }

    /// `K x` for the assembled K (reduced system), using the symmetric
    /// one-triangle storage.
    pub fn multiply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.size()];
        symmetric_multiply(&self.col_ptr, &self.row_idx, &self.values, x, &mut y);
        y
    }

    /// The assembled right-hand side `f - K_fp u_p`.
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }

    /// Factorises the assembled K numerically.
    pub fn factorize(&mut self) -> Result<(), SolveError> {
        let start = Instant::now();
        let n = self.size();
        let result = match &mut self.factor {
            Factor::Whole(w) => w.factorize(&self.col_ptr, &self.row_idx, &self.values),
            Factor::Halves(h) => h.factorize(&self.values),
        };
        self.timings.factorisation += start.elapsed();
        self.factorisations += 1;
        result.map_err(|NotPositive(pivot)| SolveError::Singular { pivot, size: n })
    }

    /// Solves with the current factorisation and right-hand side and returns
    /// the full displacement vector (3 DOF per particle).
    pub fn back_substitute(&mut self) -> Vec<f64> {
        let start = Instant::now();
        let mut x = self.rhs.clone();
        self.factor.solve_in_place(&mut x);
        self.timings.solve += start.elapsed();
        self.dofs.expand(&x)
    }

    /// Assembles, factorises and solves the peak state for the given
    /// stiffness factors; returns the full displacement vector. With
    /// [`Reuse`], conjugate gradients with the last factorisation come
    /// first and the matrix is refactorised only when they fail or the
    /// factor is stale.
    pub fn solve(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
    ) -> Result<Vec<f64>, SolveError> {
        self.before_last.clone_from(&self.current);
        self.assemble(lattice, law, stiffness_factor);
        if let Some(x) = self.iterate(lattice, law, stiffness_factor) {
            self.solves += 1;
            return Ok(self.dofs.expand(&x));
        }
        self.factorize()?;
        if self.reuse.is_some() {
            self.forget_tracked();
            self.current = Some(Preconditioner {
                factors: stiffness_factor.to_vec(),
                stale: false,
                ground: self.ground,
                tracked: Vec::new(),
            });
        }
        let u = self.back_substitute();
        self.solves += 1;
        Ok(u)
    }
}

/// The contacts with a DOF prescribed at a non-zero value (in order).
fn loaded_contacts(lattice: &Lattice, dofs: &DofMap) -> Vec<u32> {
    let cs = &lattice.contacts;
    (0..cs.len())
        .filter(|&c| {
            dof_indices(cs.i[c].idx(), cs.j[c].idx())
                .iter()
                .any(|&g| dofs.slot[g] == Slot::Fixed && dofs.prescribed[g] != 0.0)
        })
        .map(|c| c as u32)
        .collect()
}
