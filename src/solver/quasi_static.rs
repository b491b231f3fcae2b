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
//! exactly for the contacts that changed most ([`super::low_rank`]), and
//! with conjugate gradients for the rest ([`super::pcg`]). The factorisation
//! updates ([`Reuse::updates`]) correct for every changed contact and
//! refactorise when there are too many: the solve after a cycle's ruptures
//! and resets is then an update.

use std::time::{Duration, Instant};

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_lower_triangular_transpose_in_place,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

use super::low_rank::{Column, LowRank};
use super::ordering::nested_dissection;
use super::pcg;
use super::projection::{Projection, Reach, SimplicialView, SupernodalView, Supernodes};
use super::substructure::{HalfReaches, Halves, NotPositive};
use crate::lattice::ids::ParticleId;
use crate::lattice::Lattice;
use crate::laws::contact::{dof_indices, ContactFrame, ContactLaw};
use crate::model::boundary::{DofMap, Slot};

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The stiffness matrix is not positive definite: part of the lattice
    /// lost every stiff path to the supports.
    #[error("the stiffness matrix is singular (pivot {pivot} of {size}): part of the lattice has no stiff path to the supports")]
    Singular {
        /// Failing pivot.
        pivot: usize,
        /// Size of the system.
        size: usize,
    },
    /// The symbolic analysis failed (out of memory).
    #[error("sparse Cholesky analysis failed: {0}")]
    Analysis(String),
}

/// Wall time spent in each phase, for benchmarks.
#[derive(Copy, Clone, Debug, Default)]
pub struct SolveTimings {
    /// Assembly of K and the right-hand side.
    pub assembly: Duration,
    /// Numeric factorisation.
    pub factorisation: Duration,
    /// Triangular solves.
    pub solve: Duration,
    /// Conjugate-gradient iterations with an older factorisation.
    pub iterations: Duration,
}

/// Reuse of an older factorisation: each solve first runs preconditioned
/// conjugate gradients with the last factor, and refactorises only when
/// that fails or has become slow.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Reuse {
    /// Relative residual `‖f - K u‖ / ‖f‖` a solve must reach.
    pub tolerance: f64,
    /// A solve that needed more iterations than this marks the factor
    /// stale: the next solve refactorises.
    pub refactor_after: usize,
    /// Iterations after which a solve gives up and refactorises at once.
    pub max_iterations: usize,
    /// A contact whose stiffness factor moved from its value at the
    /// factorisation by more than this fraction of its present value enters
    /// the exact low-rank correction of the factor ([`LowRank`]); the
    /// smaller changes of the others are left to the iterations. Infinite:
    /// no correction.
    pub track: f64,
    /// Most columns of the correction (two a contact); fewer where they
    /// would cost more than half a factorisation
    /// ([`QuasiStatic::update_budget`]). A solve that needs more
    /// refactorises.
    pub max_columns: usize,
}

impl Reuse {
    /// Factorisation updates: a solve whose K differs from the factorised
    /// one in few contacts (the contacts a cycle's events ruptured or
    /// reset) is done with the exact low-rank correction of the factor;
    /// any other refactorises. The conjugate gradients only confirm the
    /// corrected solve (no iteration, or one where rounding left the
    /// residual above the tolerance).
    pub fn updates() -> Self {
        Self {
            track: 0.0,
            refactor_after: 2,
            max_iterations: 10,
            ..Self::default()
        }
    }
}

impl Default for Reuse {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            refactor_after: 10,
            max_iterations: 40,
            track: 0.05,
            max_columns: 2048,
        }
    }
}

/// The factorisation in use, for checkpoints: the stiffness factors it was
/// built from, whether it is due for renewal, and the ground springs it
/// included (anchors always match: anchoring renews the factor).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Preconditioner {
    /// Stiffness factor of each contact at the factorisation.
    pub factors: Vec<f64>,
    /// The next solve refactorises.
    pub stale: bool,
    /// Ground springs at the factorisation, N/m.
    pub ground: f64,
    /// The contacts of the low-rank correction, in the groups they were
    /// added in (one group a solve: the groups decide the rounding).
    #[serde(default)]
    pub tracked: Vec<Vec<u32>>,
}

/// The reduced DOF of each contact's six DOF (`None` where prescribed).
fn contact_dofs(lattice: &Lattice, dofs: &DofMap, c: usize) -> [Option<usize>; 6] {
    let cs = &lattice.contacts;
    let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
    dof_indices(i, j).map(|k| match dofs.slot[k] {
        Slot::Free(r) => Some(r as usize),
        Slot::Fixed => None,
    })
}

/// Compressed-column pattern of one triangle of K (the diagonal included),
/// rows sorted in each column.
fn build_pattern(lattice: &Lattice, dofs: &DofMap, side: Side) -> (Vec<usize>, Vec<usize>) {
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
fn entry_slots(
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
fn node_ordering(lattice: &Lattice, dofs: &DofMap) -> (Vec<u32>, Option<[usize; 2]>) {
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

/// Systems from this many reduced DOF up are factorised in two halves
/// ([`Split::Auto`]).
pub const SPLIT_FROM_DOF: usize = 20_000;

/// How the stiffness is factorised.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Split {
    /// In two halves from [`SPLIT_FROM_DOF`] unknowns up, whole below.
    Auto,
    /// One sparse Cholesky factor of the whole K.
    Whole,
    /// Two halves factorised in parallel and the separator's Schur
    /// complement ([`Halves`]), when the lattice is large enough to cut.
    Halves,
}

/// One sparse Cholesky factorisation of the whole K.
struct Whole {
    symbolic: SymbolicCholesky<usize>,
    /// The triangle of K the factorisation reads.
    side: Side,
    factor: Vec<f64>,
    mem: MemBuffer,
}

impl Whole {
    /// Analyses K (size `n`, upper triangle `(col_ptr, row_idx)`), in the
    /// order it is numbered.
    fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Result<Self, String> {
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| format!("{e:?}"))?;
        // The supernodal factorisation reads the lower triangle, the
        // simplicial one the upper.
        let side = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(_) => Side::Lower,
            SymbolicCholeskyRaw::Simplicial(_) => Side::Upper,
        };
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let mem = MemBuffer::try_new(req).map_err(|e| format!("{e:?}"))?;
        Ok(Self {
            factor: vec![0.0; symbolic.len_val()],
            symbolic,
            side,
            mem,
        })
    }

    fn factorize(
        &mut self,
        col_ptr: &[usize],
        row_idx: &[usize],
        values: &[f64],
    ) -> Result<(), NotPositive> {
        let n = col_ptr.len() - 1;
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                SparseColMatRef::new(pattern, values),
                self.side,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|LltError::NonPositivePivot { index }| NotPositive(index))
    }
}

impl Whole {
    /// L as supernodes (a simplicial factor: one column each), for `f`.
    fn with_supernodes<R>(&self, f: impl FnOnce(&dyn Supernodes) -> R) -> R {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => {
                f(&SupernodalView::new(SupernodalLltRef::new(s, &self.factor)))
            }
            SymbolicCholeskyRaw::Simplicial(s) => f(&SimplicialView {
                col_ptr: s.col_ptr(),
                row_idx: s.row_idx(),
                values: &self.factor,
            }),
        }
    }

    /// `x ← K⁻¹ x` with `between` applied between the forward and the
    /// back substitution (to `L⁻¹ x`).
    fn solve_with(&mut self, x: &mut [f64], between: impl FnOnce(&mut [&mut [f64]])) {
        let n = x.len();
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => {
                let llt = SupernodalLltRef::new(s, &self.factor);
                let stack = MemStack::new(&mut self.mem);
                llt.l_solve_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(x, n, 1),
                    Par::Seq,
                    stack,
                );
                between(&mut [&mut *x]);
                llt.l_transpose_solve_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(x, n, 1),
                    Par::Seq,
                    MemStack::new(&mut self.mem),
                );
            }
            SymbolicCholeskyRaw::Simplicial(s) => {
                let l = SparseColMatRef::new(s.factor(), &self.factor);
                solve_lower_triangular_in_place(
                    l,
                    Conj::No,
                    MatMut::from_column_major_slice_mut(x, n, 1),
                    Par::Seq,
                );
                between(&mut [&mut *x]);
                solve_lower_triangular_transpose_in_place(
                    l,
                    Conj::No,
                    MatMut::from_column_major_slice_mut(x, n, 1),
                    Par::Seq,
                );
            }
        }
    }
}

/// The factorisation in use.
enum Factor {
    Whole(Box<Whole>),
    Halves(Box<Halves>),
}

/// Columns of U prepared for [`Factor::project`], with what their forward
/// substitution reaches.
enum Reaches {
    Whole(Reach, Vec<Column>),
    Halves(HalfReaches),
}

impl Reaches {
    /// Multiply-adds of the projection.
    fn work(&self) -> f64 {
        match self {
            Reaches::Whole(r, c) => r.work() * c.len() as f64,
            Reaches::Halves(h) => h.work(),
        }
    }

    /// Rows of the projection.
    fn rows(&self) -> usize {
        match self {
            Reaches::Whole(r, _) => r.rows(),
            Reaches::Halves(h) => h.rows(),
        }
    }
}

impl Factor {
    /// `x ← K⁻¹ x` with the last factorisation.
    fn solve_in_place(&mut self, x: &mut [f64]) {
        let n = x.len();
        let x = MatMut::from_column_major_slice_mut(x, n, 1);
        match self {
            Factor::Whole(w) => LltRef::new(&w.symbolic, &w.factor).solve_in_place_with_conj(
                Conj::No,
                x,
                Par::Seq,
                MemStack::new(&mut w.mem),
            ),
            Factor::Halves(h) => h.solve_in_place(x),
        }
    }

    /// `x ← (K₀ + U C Uᵀ)⁻¹ x`: the last factorisation corrected by
    /// `low_rank` between its forward and back substitutions.
    fn solve_corrected(&mut self, x: &mut [f64], low_rank: &LowRank) {
        if !low_rank.is_active() {
            return self.solve_in_place(x);
        }
        let correct = |z: &mut [&mut [f64]]| low_rank.correct(z);
        match self {
            Factor::Whole(w) => w.solve_with(x, correct),
            Factor::Halves(h) => {
                let n = x.len();
                h.solve_with(MatMut::from_column_major_slice_mut(x, n, 1), correct);
            }
        }
    }

    /// What the forward substitution of `columns` reaches.
    fn reach(&self, columns: Vec<Column>) -> Reaches {
        match self {
            Factor::Whole(w) => {
                let reach = w.with_supernodes(|l| {
                    Reach::new(l, columns.iter().flatten().map(|e| e.0), usize::MAX)
                });
                Reaches::Whole(reach, columns)
            }
            Factor::Halves(h) => Reaches::Halves(h.reach(&columns)),
        }
    }

    /// `V = L⁻¹ U` of the columns of `reaches`, one projection per
    /// coordinate space (those of [`Self::solve_corrected`]).
    fn project(&self, reaches: &Reaches) -> Vec<Projection> {
        match (self, reaches) {
            (Factor::Whole(w), Reaches::Whole(reach, columns)) => {
                let columns: Vec<&[(usize, f64)]> = columns.iter().map(Vec::as_slice).collect();
                vec![w.with_supernodes(|l| reach.solve(l, &columns, 0))]
            }
            (Factor::Halves(h), Reaches::Halves(r)) => h.project(r),
            _ => unreachable!("reaches of this factor"),
        }
    }
}

/// Position of an entry in the value array, or `SKIP`.
const SKIP: u32 = u32::MAX;

/// Quasi-static solver: fixed pattern, symbolic factorisation, reusable
/// numeric buffers.
pub struct QuasiStatic {
    dofs: DofMap,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each contact, the value slot of each of its 36 local entries (row-major).
    entry_slot: Vec<[u32; 36]>,
    values: Vec<f64>,
    factor: Factor,
    rhs: Vec<f64>,
    /// Value slots of the diagonal of anchored rows (fragments), and the
    /// stiffness added there, N/m.
    anchors: Vec<u32>,
    anchor_stiffness: f64,
    /// Value slot of every diagonal entry but the platen's, and the ground
    /// spring added there once the run hits a mechanism (0: none).
    diagonal: Vec<(u32, bool)>,
    ground: f64,
    /// Factorisation reuse (None: every solve refactorises).
    reuse: Option<Reuse>,
    /// With reuse: the factorisation in use (None before the first).
    current: Option<Preconditioner>,
    /// With reuse: the factorisation as it was before the last solve.
    before_last: Option<Preconditioner>,
    /// With reuse: the correction of the factor for the tracked contacts,
    /// and which contacts those are.
    low_rank: LowRank,
    tracked: Vec<bool>,
    /// Multiply-adds an update may cost: half a factorisation's.
    update_budget: f64,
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
        let analysis = |e: String| SolveError::Analysis(e);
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
            let h = Halves::new(lens, n, &pattern.0, &pattern.1).map_err(analysis)?;
            (Side::Lower, Factor::Halves(Box::new(h)), pattern)
        } else {
            let pattern = build_pattern(lattice, &dofs, Side::Upper);
            let w = Whole::new(n, &pattern.0, &pattern.1).map_err(analysis)?;
            let side = w.side;
            let pattern = match side {
                Side::Upper => pattern,
                Side::Lower => build_pattern(lattice, &dofs, Side::Lower),
            };
            (side, Factor::Whole(Box::new(w)), pattern)
        };
        let entry_slot = entry_slots(lattice, &dofs, &col_ptr, &row_idx, side);
        let nnz = row_idx.len();
        let mut solver = Self {
            factor,
            values: vec![0.0; nnz],
            rhs: vec![0.0; n],
            dofs,
            col_ptr,
            row_idx,
            entry_slot,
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

    /// Multiply-adds that the update of a solve may cost (half a
    /// factorisation's): the forward substitutions of the new columns
    /// ([`super::projection`]), their products with the older ones, and the
    /// LU of `I + C G`. A solve whose update would cost more refactorises.
    /// Deterministic (it depends on the factor's structure and on where
    /// the changed contacts are only), so the choice between an update and
    /// a refactorisation does not depend on the machine.
    pub fn update_budget(&self) -> f64 {
        self.update_budget
    }

    /// Whether the factor is stored as supernodes (dense blocks of
    /// columns; the halves always are), not column by column.
    pub fn is_supernodal(&self) -> bool {
        match &self.factor {
            Factor::Whole(w) => matches!(w.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
            Factor::Halves(_) => true,
        }
    }

    /// Whether the factorisation is split in two halves ([`Halves`]).
    pub fn is_split(&self) -> bool {
        matches!(self.factor, Factor::Halves(_))
    }

    /// Turns factorisation reuse on (`Some`) or off.
    pub fn set_reuse(&mut self, reuse: Option<Reuse>) {
        self.reuse = reuse;
        self.current = None;
        self.before_last = None;
    }

    /// With reuse: the factorisation as it was before the last solve, so
    /// that a resumed run repeats that solve bit for bit.
    pub fn preconditioner_before_last_solve(&self) -> Option<&Preconditioner> {
        self.before_last.as_ref()
    }

    /// Back to a [`Self::preconditioner_before_last_solve`] of a checkpoint
    /// (after the anchors and ground springs are restored): its matrix is
    /// factorised again (not a solve); None forgets the factorisation in
    /// use, as before a run's first solve.
    ///
    /// # Errors
    /// When that matrix is singular (it was not when it was saved).
    pub fn resume_preconditioner(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        saved: Option<&Preconditioner>,
    ) -> Result<(), SolveError> {
        let Some(saved) = saved else {
            self.current = None;
            return Ok(());
        };
        if self.reuse.is_none() {
            return Ok(());
        }
        self.assemble(lattice, law, &saved.factors);
        self.factorize()?;
        self.forget_tracked();
        for group in &saved.tracked {
            self.track(lattice, group, true);
        }
        self.current = Some(Preconditioner {
            stale: saved.stale || saved.ground != self.ground,
            ..saved.clone()
        });
        Ok(())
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
        let r = lattice.radius();
        for c in 0..cs.len() {
            let factor = stiffness_factor[c];
            if factor == 0.0 {
                continue;
            }
            let frame = ContactFrame {
                n: [cs.nx[c], cs.ny[c]],
                radius: r,
            };
            let k = law.stiffness(&frame, 1.0 - factor);
            let slots = &self.entry_slot[c];
            for (e, &s) in slots.iter().enumerate() {
                if s != SKIP {
                    self.values[s as usize] += k[e / 6][e % 6];
                }
            }
            // Prescribed displacements move to the right-hand side.
            let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
            let g = dof_indices(i, j);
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
    fn mark_stale(&mut self) {
        if let Some(p) = self.current.as_mut() {
            p.stale = true;
        }
    }

    fn diagonal_slot(&self, r: usize) -> u32 {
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

    /// Empties the low-rank correction (a new factorisation).
    fn forget_tracked(&mut self) {
        self.low_rank.clear();
        self.tracked.iter_mut().for_each(|t| *t = false);
    }

    /// Adds `contacts` to the low-rank correction: the forward
    /// substitution of their `b_n`, `b_t` on the reduced DOF. Unless
    /// `forced` (a checkpoint's replay), false and nothing added when that
    /// would cost more than [`Self::update_budget`] or store more than the
    /// factor.
    fn track(&mut self, lattice: &Lattice, contacts: &[u32], forced: bool) -> bool {
        let cs = &lattice.contacts;
        let r = lattice.radius();
        let mut columns = Vec::with_capacity(2 * contacts.len());
        for &c in contacts {
            let c = c as usize;
            let frame = ContactFrame {
                n: [cs.nx[c], cs.ny[c]],
                radius: r,
            };
            let g = contact_dofs(lattice, &self.dofs, c);
            for b in [frame.b_normal(), frame.b_tangent()] {
                let column: Column = g
                    .iter()
                    .zip(b)
                    .filter_map(|(row, v)| row.map(|row| (row, v)))
                    .filter(|&(_, v)| v != 0.0)
                    .collect();
                columns.push(column);
            }
        }
        let start = Instant::now();
        let k = columns.len();
        let reaches = self.factor.reach(columns);
        let rank = (self.low_rank.rank() + k) as f64;
        let cost =
            reaches.work() + (k * reaches.rows()) as f64 * rank + 2.0 / 3.0 * rank * rank * rank;
        let stored = self.low_rank.stored() + k * reaches.rows();
        if !forced && (cost > self.update_budget || stored > self.factor_nnz()) {
            self.timings.solve += start.elapsed();
            return false;
        }
        let parts = self.factor.project(&reaches);
        self.low_rank.extend(k, parts);
        for &c in contacts {
            self.tracked[c as usize] = true;
        }
        self.timings.solve += start.elapsed();
        true
    }

    /// Conjugate gradients on the assembled system preconditioned by the
    /// current factorisation, corrected exactly for the contacts whose
    /// stiffness moved most since ([`Reuse::track`]); None when reuse is
    /// off, the factor is stale, the correction would grow past its size,
    /// or the iteration failed (the factor is then stale).
    fn iterate(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
    ) -> Option<Vec<f64>> {
        let reuse = self.reuse?;
        let current = self.current.as_mut().filter(|p| !p.stale)?;
        let new: Vec<u32> = (0..stiffness_factor.len())
            .filter(|&c| {
                let (s, s0) = (stiffness_factor[c], current.factors[c]);
                !self.tracked[c] && (s - s0).abs() > reuse.track * s
            })
            .map(|c| c as u32)
            .collect();
        if self.low_rank.rank() + 2 * new.len() > reuse.max_columns {
            current.stale = true;
            return None;
        }
        if !new.is_empty() {
            if !self.track(lattice, &new, false) {
                self.mark_stale();
                return None;
            }
            self.current.as_mut()?.tracked.push(new);
        }
        let current = self.current.as_mut()?;
        let (kn, kt) = (law.springs.kn, law.springs.kt);
        let weights: Vec<f64> = current
            .tracked
            .iter()
            .flatten()
            .flat_map(|&c| {
                let ds = stiffness_factor[c as usize] - current.factors[c as usize];
                [ds * kn, ds * kt]
            })
            .collect();
        if self.low_rank.set_weights(&weights).is_err() {
            current.stale = true;
            return None;
        }
        let start = Instant::now();
        let (factor, low_rank) = (&mut self.factor, &self.low_rank);
        let (col_ptr, row_idx, values) = (&self.col_ptr, &self.row_idx, &self.values);
        let result = pcg::solve(
            &self.rhs,
            |x, y| symmetric_multiply(col_ptr, row_idx, values, x, y),
            |r| factor.solve_corrected(r, low_rank),
            reuse.tolerance,
            reuse.max_iterations,
        );
        self.timings.iterations += start.elapsed();
        match result {
            Ok(solution) => {
                self.iterations += solution.iterations as u64;
                current.stale = solution.iterations > reuse.refactor_after;
                Some(solution.x)
            }
            Err(_) => {
                self.iterations += reuse.max_iterations as u64;
                current.stale = true;
                None
            }
        }
    }
}

/// `y = A x` for a symmetric matrix stored as one triangle in compressed
/// columns.
fn symmetric_multiply(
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
