//! The explicit step on the hexagonal grid of a lattice: where every
//! contact joins a disc to its right, upper-left or upper-right neighbour
//! on the rows of the packing (the lattices of [`Lattice`]'s rectangles and
//! outlines, with any discs or contacts removed), the step runs over
//! padded rows of slots, where each of the three orientations reaches its
//! neighbour at a constant offset. The contact loop then reads contiguous
//! arrays and no indices, and the compiler turns it into vector
//! instructions ([`crate::simd`]).
//!
//! It computes what [`super::integrator`]'s general step computes, bit for
//! bit: each contact's state by the same operations, and each disc's force
//! summed in the order of its contacts (below-left, below-right, left,
//! right, upper-left, upper-right: the lattice's contact order, which
//! [`GridLayout::of`] checks). A slot without a contact has stiffness
//! factor 0 and adds a zero, which leaves every sum unchanged (a sum that
//! starts at +0 stays +0 or is unchanged by zeros), so the missing
//! contacts change no bit either.
//!
//! The work items are bands of rows. Each holds its rows' displacements
//! and velocities from step to step, with copies of the row below and the
//! row above it, which [`GridStep::exchange`] refreshes after each step;
//! the motion's vectors are filled from the items only when read.

use std::ops::Range;

use crate::lattice::ids::ParticleId;
use crate::lattice::Lattice;
use crate::laws::contact::ContactField;

use super::integrator::prescribed_motion;

/// No contact in a slot.
const NONE: u32 = u32::MAX;

/// The three orientations of a contact from its first disc: right,
/// upper-left, upper-right.
const ORIENTATIONS: usize = 3;

/// The grid of a lattice: `m` slots a row (the longest row and padding),
/// one padding row below the first and two above the last.
#[derive(Clone, Debug)]
pub(super) struct GridLayout {
    /// Slots a row.
    m: usize,
    /// Rows of the lattice.
    rows: usize,
    /// Slot of each particle.
    slot: Vec<u32>,
    /// Each orientation's contact in each slot (its first disc's), or
    /// [`NONE`].
    contact: [Vec<u32>; ORIENTATIONS],
    /// Each orientation's contact normal in each slot (0 without one).
    nx: [Vec<f64>; ORIENTATIONS],
    ny: [Vec<f64>; ORIENTATIONS],
    /// First contact of each row (and the total last).
    row_contacts: Vec<usize>,
    /// The particles in runs of consecutive slots, and the first run of
    /// each row (and the count last).
    particle_runs: Runs,
    /// Each orientation's contacts in runs of consecutive slots.
    contact_runs: [Runs; ORIENTATIONS],
}

/// Consecutive slots `slot..slot + len` that hold the particles or
/// contacts `first, first + stride, ...`.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
struct Run {
    first: usize,
    slot: usize,
    len: usize,
    stride: usize,
}

/// Runs in the order of the slots, with the first run of each row.
#[derive(Clone, Debug, Default)]
struct Runs {
    runs: Vec<Run>,
    row_start: Vec<usize>,
}

impl Runs {
    /// Of the slots `items(s)` (None: empty), row by row of `m` slots from
    /// `base(0)`.
    fn of(layout: &GridLayout, item: impl Fn(usize) -> Option<usize>) -> Self {
        let mut out = Self::default();
        for r in 0..layout.rows {
            out.row_start.push(out.runs.len());
            let base = layout.base(r as isize);
            let mut open: Option<Run> = None;
            for s in base..base + layout.m {
                let next = item(s);
                let joins = match (&open, next) {
                    (Some(run), Some(x)) => {
                        let last = run.first + (run.len - 1) * run.stride;
                        x > last && (run.len == 1 || x - last == run.stride)
                    }
                    _ => false,
                };
                if joins {
                    let run = open.as_mut().expect("an open run");
                    let last = run.first + (run.len - 1) * run.stride;
                    run.stride = next.expect("an item") - last;
                    run.len += 1;
                } else {
                    out.runs.extend(open.take());
                    open = next.map(|first| Run {
                        first,
                        slot: s,
                        len: 1,
                        stride: 1,
                    });
                }
            }
            out.runs.extend(open);
        }
        out.row_start.push(out.runs.len());
        out
    }

    /// The runs of rows `rows`.
    fn of_rows(&self, rows: Range<usize>) -> &[Run] {
        &self.runs[self.row_start[rows.start]..self.row_start[rows.end]]
    }
}

impl GridLayout {
    /// First slot of `row` (-1 is the padding row below the first).
    #[inline]
    fn base(&self, row: isize) -> usize {
        ((row + 1) as usize) * self.m + 1
    }

    /// Slots in all.
    fn len(&self) -> usize {
        (self.rows + 4) * self.m + 2
    }

    /// The slot offsets back from a disc of `row` to its lower-left and
    /// lower-right neighbours, whose upper-right and upper-left contacts
    /// reach it (below the first row: the padding row's zeros).
    #[inline]
    fn below(&self, row: usize) -> (usize, usize) {
        if row == 0 {
            (self.m, self.m)
        } else {
            (self.offset(2, row - 1), self.offset(1, row - 1))
        }
    }

    /// The slot offset from a disc of `row` to its neighbour of
    /// orientation `o`.
    #[inline]
    fn offset(&self, o: usize, row: usize) -> usize {
        let odd = row % 2;
        match o {
            0 => 1,
            1 => self.m - 1 + odd,
            _ => self.m + odd,
        }
    }

    /// The grid of `lattice`, or None where one of its contacts is not
    /// between grid neighbours from its first disc, its particles or
    /// contacts are not in the order of the rows, or a disc's contacts are
    /// not in the order of the grid's force sums.
    pub(super) fn of(lattice: &Lattice) -> Option<Self> {
        let (ps, cs) = (&lattice.particles, &lattice.contacts);
        let (np, nc, rows) = (ps.len(), cs.len(), lattice.rows());
        if np == 0 || nc == 0 || rows == 0 || u32::try_from(nc).is_err() {
            return None;
        }
        let d = lattice.diameter;
        let shift = |p: usize| {
            if ps.row[p] % 2 == 1 {
                0.5 * d
            } else {
                0.0
            }
        };
        let reference = (0..np).map(|p| ps.x[p] - shift(p)).fold(f64::MAX, f64::min);
        let mut col = Vec::with_capacity(np);
        for p in 0..np {
            let k = (ps.x[p] - shift(p) - reference) / d;
            let c = k.round();
            if (k - c).abs() > 1e-6 || !(0.0..1e9).contains(&c) {
                return None;
            }
            col.push(c as usize);
        }
        let m = col.iter().max()? + 3;
        let mut out = Self {
            m,
            rows,
            slot: Vec::with_capacity(np),
            contact: std::array::from_fn(|_| Vec::new()),
            nx: std::array::from_fn(|_| Vec::new()),
            ny: std::array::from_fn(|_| Vec::new()),
            row_contacts: Vec::new(),
            particle_runs: Runs::default(),
            contact_runs: std::array::from_fn(|_| Runs::default()),
        };
        let len = out.len();
        out.contact = std::array::from_fn(|_| vec![NONE; len]);
        out.nx = std::array::from_fn(|_| vec![0.0; len]);
        out.ny = std::array::from_fn(|_| vec![0.0; len]);
        let row_of = |p: usize| ps.row[p] as usize;
        for p in 0..np {
            if p > 0 && row_of(p) < row_of(p - 1) {
                return None;
            }
            out.slot
                .push((out.base(row_of(p) as isize) + col[p]) as u32);
        }
        let mut position = vec![[usize::MAX; 2]; nc];
        for c in 0..nc {
            let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
            if c > 0 && row_of(i) < row_of(cs.i[c - 1].idx()) {
                return None;
            }
            let (si, sj) = (out.slot[i] as usize, out.slot[j] as usize);
            let o = (0..ORIENTATIONS).find(|&o| {
                si + out.offset(o, row_of(i)) == sj && row_of(j) == row_of(i) + usize::from(o > 0)
            })?;
            if out.contact[o][si] != NONE {
                return None;
            }
            out.contact[o][si] = c as u32;
            out.nx[o][si] = cs.nx[c];
            out.ny[o][si] = cs.ny[c];
            // The position of the contact in each disc's sum: on its first
            // disc 3 (right), 4, 5; on its second 2 (left), 1, 0.
            position[c] = [3 + o, [2, 1, 0][o]];
        }
        for p in 0..np {
            let mut last = None;
            for &c in lattice.contacts_of(ParticleId::from_usize(p)) {
                let c = c.idx();
                let at = position[c][usize::from(cs.i[c].idx() != p)];
                if last.is_some_and(|l| l >= at) {
                    return None;
                }
                last = Some(at);
            }
        }
        let contact_rows: Vec<usize> = (0..nc).map(|c| row_of(cs.i[c].idx())).collect();
        out.row_contacts = (0..=rows)
            .map(|r| contact_rows.partition_point(|&row| row < r))
            .collect();
        let mut particle_at = vec![None; len];
        for (p, &s) in out.slot.iter().enumerate() {
            particle_at[s as usize] = Some(p);
        }
        out.particle_runs = Runs::of(&out, |s| particle_at[s]);
        out.contact_runs = std::array::from_fn(|o| {
            Runs::of(&out, |s| {
                Some(out.contact[o][s])
                    .filter(|&c| c != NONE)
                    .map(|c| c as usize)
            })
        });
        Some(out)
    }
}

/// What a grid step watches: whether one of a run of contacts
/// (`first, first + stride, ...`, at `dn`, `dt`) is due, with `scratch`
/// to work in.
pub(super) trait RowWatch: Sync {
    fn any_due(
        &self,
        first: usize,
        stride: usize,
        dn: &[f64],
        dt: &[f64],
        scratch: &mut [Vec<f64>; 2],
    ) -> bool;
}

/// A watch of one contact at a time, `f(c, δn, δt)`.
pub(super) struct EachContact<F>(pub F);

impl<F: Fn(usize, f64, f64) -> bool + Sync> RowWatch for EachContact<F> {
    #[inline]
    fn any_due(
        &self,
        first: usize,
        stride: usize,
        dn: &[f64],
        dt: &[f64],
        _: &mut [Vec<f64>; 2],
    ) -> bool {
        let mut due = false;
        for (l, (&n, &t)) in dn.iter().zip(dt).enumerate() {
            due |= (self.0)(first + l * stride, n, t);
        }
        due
    }
}

/// The step's constants: the springs, the dashpots, the disc radius and the
/// time step.
#[derive(Copy, Clone, Debug)]
pub(super) struct GridConstants {
    pub kn: f64,
    pub kt: f64,
    pub cn: f64,
    pub ct: f64,
    pub radius: f64,
    pub dt: f64,
}

/// One work item of the grid step: a range of rows, with its own copy of
/// the slots it reads and writes. It holds the state of its rows from step
/// to step, and copies of the rows next to them (the row below, whose
/// upward contacts reach its first row, and the row above), which
/// [`GridStep::exchange`] brings up to date after each step.
#[derive(Clone, Debug)]
struct GridItem {
    rows: Range<usize>,
    /// First global slot of its arrays.
    lo: usize,
    /// Displacements and velocities of the slots (x, y, θ).
    u: [Vec<f64>; 3],
    v: [Vec<f64>; 3],
    /// `1/m` of each slot's DOF.
    inverse_mass: [Vec<f64>; 3],
    /// Each orientation's stiffness factor, state and force on its first
    /// disc, by slot.
    factor: [Vec<f64>; ORIENTATIONS],
    state: [[Vec<f64>; 4]; ORIENTATIONS],
    force: [[Vec<f64>; 3]; ORIENTATIONS],
    /// Its prescribed DOF: axis, local slot and peak (`u = λ(t) · peak`).
    prescribed: Vec<(usize, usize, f64)>,
    /// The watch's scratch.
    scratch: [Vec<f64>; 2],
}

impl GridItem {
    /// The rows it reads: its own and the rows next to them.
    fn read(&self, layout: &GridLayout) -> Range<usize> {
        self.rows.start.saturating_sub(1)..(self.rows.end + 1).min(layout.rows)
    }

    /// Its local slots of `row`.
    fn row(&self, layout: &GridLayout, row: usize) -> Range<usize> {
        let base = layout.base(row as isize) - self.lo;
        base..base + layout.m
    }
}

/// The grid step for a number of work items, which holds the motion's
/// state between steps: the displacements and velocities of every disc and
/// the contact states of the last step.
#[derive(Clone, Debug)]
pub(super) struct GridStep {
    pub(super) layout: GridLayout,
    items: Vec<GridItem>,
    /// Work item and local slot of each particle.
    at: Vec<(u32, u32)>,
}

impl GridStep {
    /// On `layout`, in `count` work items of whole rows, for DOF of
    /// `inverse_mass` (`1/m`, 3 a particle) and the `prescribed` DOF with
    /// their peaks, at rest.
    pub(super) fn new(
        layout: GridLayout,
        count: usize,
        inverse_mass: &[f64],
        prescribed: &[(usize, f64)],
    ) -> Self {
        let rows = layout.rows;
        let count = count.clamp(1, rows);
        let bounds = band_bounds(rows, count);
        let items: Vec<GridItem> = (0..count)
            .map(|k| {
                let r = bounds[k]..bounds[k + 1];
                let lo = layout.base(r.start as isize - 1) - 1;
                let hi = (layout.base(r.end as isize + 1) + layout.m).min(layout.len());
                let n = hi - lo;
                let zeros = || vec![0.0; n];
                GridItem {
                    rows: r,
                    lo,
                    u: std::array::from_fn(|_| zeros()),
                    v: std::array::from_fn(|_| zeros()),
                    inverse_mass: std::array::from_fn(|_| zeros()),
                    factor: std::array::from_fn(|_| zeros()),
                    state: std::array::from_fn(|_| std::array::from_fn(|_| zeros())),
                    force: std::array::from_fn(|_| std::array::from_fn(|_| zeros())),
                    prescribed: Vec::new(),
                    scratch: [Vec::new(), Vec::new()],
                }
            })
            .collect();
        let mut at = vec![(0, 0); layout.slot.len()];
        for (k, item) in items.iter().enumerate() {
            for run in layout.particle_runs.of_rows(item.rows.clone()) {
                for l in 0..run.len {
                    at[run.first + l] = (k as u32, (run.slot + l - item.lo) as u32);
                }
            }
        }
        let mut out = Self { layout, items, at };
        for &(dof, peak) in prescribed {
            let (k, s) = out.at[dof / 3];
            out.items[k as usize]
                .prescribed
                .push((dof % 3, s as usize, peak));
        }
        out.for_each_read_slot(|item, s, p| {
            for a in 0..3 {
                item.inverse_mass[a][s] = inverse_mass[3 * p + a];
            }
        });
        out
    }

    /// Work items.
    pub(super) fn count(&self) -> usize {
        self.items.len()
    }

    /// `f(item, local slot, particle)` for every slot that an item reads.
    fn for_each_read_slot(&mut self, mut f: impl FnMut(&mut GridItem, usize, usize)) {
        for item in &mut self.items {
            let read = item.read(&self.layout);
            for run in self.layout.particle_runs.of_rows(read) {
                for l in 0..run.len {
                    let s = run.slot + l - item.lo;
                    f(item, s, run.first + l);
                }
            }
        }
    }

    /// Sets the displacements and velocities of every DOF (3 a particle).
    pub(super) fn load(&mut self, u: &[f64], v: &[f64]) {
        self.for_each_read_slot(|item, s, p| {
            for a in 0..3 {
                item.u[a][s] = u[3 * p + a];
                item.v[a][s] = v[3 * p + a];
            }
        });
    }

    /// Sets DOF `dof` (3 a particle) in its disc's own item; the copies in
    /// the other items follow at the next [`Self::exchange`].
    pub(super) fn set(&mut self, dof: usize, u: f64, v: f64) {
        let (k, s) = self.at[dof / 3];
        let item = &mut self.items[k as usize];
        item.u[dof % 3][s as usize] = u;
        item.v[dof % 3][s as usize] = v;
    }

    /// The force (N) or moment (N·m) of the last step's contacts on DOF
    /// `dof` (3 a particle), summed as the step sums it.
    pub(super) fn force(&self, dof: usize) -> f64 {
        let layout = &self.layout;
        let (k, s) = self.at[dof / 3];
        let (item, s, a) = (&self.items[k as usize], s as usize, dof % 3);
        let row = (s + item.lo - 1) / layout.m - 1;
        let (below_left, below_right) = layout.below(row);
        let sign = if a == 2 { 1.0 } else { -1.0 };
        let f = |o: usize, slot: usize| item.force[o][a][slot];
        disc_force(
            sign,
            [
                f(2, s - below_left),
                f(1, s - below_right),
                f(0, s - 1),
                f(0, s),
                f(1, s),
                f(2, s),
            ],
        )
    }

    /// The displacements (`velocities`: the velocities) of every DOF.
    pub(super) fn motion(&self, velocities: bool) -> Vec<f64> {
        let mut out = vec![0.0; 3 * self.at.len()];
        for (p, &(k, s)) in self.at.iter().enumerate() {
            let item = &self.items[k as usize];
            let x = if velocities { &item.v } else { &item.u };
            for a in 0..3 {
                out[3 * p + a] = x[a][s as usize];
            }
        }
        out
    }

    /// The contact field of the last step (the field of its start).
    pub(super) fn field(&self) -> ContactField {
        use rayon::prelude::*;
        let layout = &self.layout;
        let nc = layout.row_contacts[layout.rows];
        let mut field = ContactField {
            dn: vec![0.0; nc],
            dt: vec![0.0; nc],
            normal: vec![0.0; nc],
            shear: vec![0.0; nc],
        };
        // Each item's contacts are those of its rows: a range of the field.
        let mut shares = Vec::with_capacity(self.items.len());
        let mut rest = [
            field.dn.as_mut_slice(),
            field.dt.as_mut_slice(),
            field.normal.as_mut_slice(),
            field.shear.as_mut_slice(),
        ];
        for item in &self.items {
            let (c0, c1) = (
                layout.row_contacts[item.rows.start],
                layout.row_contacts[item.rows.end],
            );
            shares.push(rest.each_mut().map(|x| {
                let (mine, later) = std::mem::take(x).split_at_mut(c1 - c0);
                *x = later;
                mine
            }));
        }
        self.items
            .par_iter()
            .zip(shares)
            .for_each(|(item, mut share)| {
                let c0 = layout.row_contacts[item.rows.start];
                for o in 0..ORIENTATIONS {
                    for run in layout.contact_runs[o].of_rows(item.rows.clone()) {
                        let s = run.slot - item.lo;
                        for (x, from) in share.iter_mut().zip(&item.state[o]) {
                            for l in 0..run.len {
                                x[run.first + l * run.stride - c0] = from[s + l];
                            }
                        }
                    }
                }
            });
        field
    }

    /// Brings each item's copies of its neighbours' rows up to date.
    pub(super) fn exchange(&mut self) {
        let layout = &self.layout;
        for k in 1..self.items.len() {
            let (done, rest) = self.items.split_at_mut(k);
            let (below, item) = (&mut done[k - 1], &mut rest[0]);
            // The row under `item` is `below`'s last; the row over `below`
            // is `item`'s first.
            let row = item.rows.start;
            copy_row(layout, below, item, row - 1);
            copy_row(layout, item, below, row);
        }
    }

    /// One step: every contact's state and every DOF advanced in place,
    /// the free ones by their forces, the prescribed ones to the load
    /// factor `l1` at the step's end (from `l0` at its start); whether
    /// `watch(c, δn, δt)` held for some contact. [`Self::exchange`] must
    /// follow before the next.
    pub(super) fn step<W: RowWatch>(
        &mut self,
        stiffness_factor: &[f64],
        constants: GridConstants,
        watch: &W,
        l: [f64; 2],
    ) -> bool {
        use rayon::prelude::*;
        let layout = &self.layout;
        self.items
            .par_iter_mut()
            .map(|item| item.step(layout, stiffness_factor, constants, watch, l))
            .reduce(|| false, |a, b| a || b)
    }
}

/// The first row of each of `count` bands of `rows` rows, and `rows` last:
/// bands of equal work, where every band but the first also evaluates the
/// contacts of the row below it (so it has a row fewer), each at least one
/// row.
fn band_bounds(rows: usize, count: usize) -> Vec<usize> {
    let work = rows + count - 1;
    let mut bounds = vec![0];
    for k in 1..count {
        let b = (k * work / count + 1).saturating_sub(k);
        let lowest = bounds[k - 1] + 1;
        bounds.push(b.clamp(lowest, rows - (count - k)));
    }
    bounds.push(rows);
    bounds
}

/// Copies the displacements and velocities of `row` from `from` to `to`.
fn copy_row(layout: &GridLayout, from: &GridItem, to: &mut GridItem, row: usize) {
    let (a, b) = (from.row(layout, row), to.row(layout, row));
    for x in 0..3 {
        to.u[x][b.clone()].copy_from_slice(&from.u[x][a.clone()]);
        to.v[x][b.clone()].copy_from_slice(&from.v[x][a.clone()]);
    }
}

impl GridItem {
    /// This item's part of [`GridStep::step`].
    fn step<W: RowWatch>(
        &mut self,
        layout: &GridLayout,
        stiffness_factor: &[f64],
        k: GridConstants,
        watch: &W,
        [l0, l1]: [f64; 2],
    ) -> bool {
        let lo = self.lo;
        let (first, end) = (self.rows.start, self.rows.end);
        // The contacts it evaluates: its rows' and the row below's (whose
        // upward contacts reach its first row).
        let from = first.saturating_sub(1);
        let (m, arch) = (layout.m, pulp::Arch::new());
        for o in 0..ORIENTATIONS {
            for run in layout.contact_runs[o].of_rows(from..end) {
                let factor = &mut self.factor[o][run.slot - lo..run.slot - lo + run.len];
                for (l, f) in factor.iter_mut().enumerate() {
                    *f = stiffness_factor[run.first + l * run.stride];
                }
            }
        }
        for r in from..end {
            let base = layout.base(r as isize);
            for o in 0..ORIENTATIONS {
                let off = layout.offset(o, r);
                let (a, b) = (base - lo, base - lo + off);
                let [dn, dt, normal, shear] = &mut self.state[o];
                let [fx, fy, fm] = &mut self.force[o];
                let pass = ContactRow {
                    k,
                    nx: &layout.nx[o][base..base + m],
                    ny: &layout.ny[o][base..base + m],
                    factor: &self.factor[o][a..a + m],
                    u: [&self.u[0], &self.u[1], &self.u[2]].map(|x| [&x[a..a + m], &x[b..b + m]]),
                    v: [&self.v[0], &self.v[1], &self.v[2]].map(|x| [&x[a..a + m], &x[b..b + m]]),
                    state: [
                        &mut dn[a..a + m],
                        &mut dt[a..a + m],
                        &mut normal[a..a + m],
                        &mut shear[a..a + m],
                    ],
                    force: [&mut fx[a..a + m], &mut fy[a..a + m], &mut fm[a..a + m]],
                };
                crate::simd::run(arch, pass);
            }
        }
        // The watch on its own rows' contacts.
        let mut seen = false;
        for o in 0..ORIENTATIONS {
            let [dn, dt, ..] = &self.state[o];
            for run in layout.contact_runs[o].of_rows(first..end) {
                let s = run.slot - lo;
                let (dn, dt) = (&dn[s..s + run.len], &dt[s..s + run.len]);
                seen |= watch.any_due(run.first, run.stride, dn, dt, &mut self.scratch);
            }
        }
        // Each disc's force in the order of its contacts, and the leapfrog.
        for r in first..end {
            let base = layout.base(r as isize);
            let a = base - lo;
            let (below_left, below_right) = layout.below(r);
            let (bl, br) = (a - below_left, a - below_right);
            for dof in 0..3 {
                let sign = if dof == 2 { 1.0 } else { -1.0 };
                let [f0, f1, f2] = [
                    &self.force[0][dof],
                    &self.force[1][dof],
                    &self.force[2][dof],
                ];
                let sums = DiscRow {
                    sign,
                    dt: k.dt,
                    below_left: &f2[bl..bl + m],
                    below_right: &f1[br..br + m],
                    left: &f0[a - 1..a - 1 + m],
                    right: &f0[a..a + m],
                    up_left: &f1[a..a + m],
                    up_right: &f2[a..a + m],
                    inverse_mass: &self.inverse_mass[dof][a..a + m],
                    u: &mut self.u[dof][a..a + m],
                    v: &mut self.v[dof][a..a + m],
                };
                crate::simd::run(arch, sums);
            }
        }
        for &(a, s, peak) in &self.prescribed {
            [self.u[a][s], self.v[a][s]] = prescribed_motion(peak, [l0, l1], k.dt);
        }
        seen
    }
}

/// One row of one orientation's contacts: each contact's state from its
/// discs' displacements and velocities (`u[a] = [first, second]` discs'
/// DOF `a`), as [`crate::laws::contact`]'s kernel computes it, and its
/// force on its first disc.
struct ContactRow<'a> {
    k: GridConstants,
    nx: &'a [f64],
    ny: &'a [f64],
    factor: &'a [f64],
    u: [[&'a [f64]; 2]; 3],
    v: [[&'a [f64]; 2]; 3],
    state: [&'a mut [f64]; 4],
    force: [&'a mut [f64]; 3],
}

impl pulp::WithSimd for ContactRow<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let [[ux0, ux1], [uy0, uy1], [ut0, ut1]] = self.u;
        let [[vx0, vx1], [vy0, vy1], [vt0, vt1]] = self.v;
        let [dn, dt, normal, shear] = self.state;
        let [fx, fy, fm] = self.force;
        contact_row(
            self.k,
            [self.nx, self.ny, self.factor],
            [ux0, ux1, uy0, uy1, ut0, ut1],
            [vx0, vx1, vy0, vy1, vt0, vt1],
            [dn, dt, normal, shear, fx, fy, fm],
        );
    }
}

/// [`ContactRow`]'s loop: each slice its own argument, so that the
/// compiler knows the outputs apart from the inputs and vectorizes.
#[inline(always)]
fn contact_row(
    k: GridConstants,
    [nx, ny, factor]: [&[f64]; 3],
    [ux0, ux1, uy0, uy1, ut0, ut1]: [&[f64]; 6],
    [vx0, vx1, vy0, vy1, vt0, vt1]: [&[f64]; 6],
    [a, b, c, d, e, f, g]: [&mut [f64]; 7],
) {
    contact_loop(
        k, nx, ny, factor, ux0, ux1, uy0, uy1, ut0, ut1, vx0, vx1, vy0, vy1, vt0, vt1, a, b, c, d,
        e, f, g,
    );
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn contact_loop(
    k: GridConstants,
    nx: &[f64],
    ny: &[f64],
    factor: &[f64],
    ux0: &[f64],
    ux1: &[f64],
    uy0: &[f64],
    uy1: &[f64],
    ut0: &[f64],
    ut1: &[f64],
    vx0: &[f64],
    vx1: &[f64],
    vy0: &[f64],
    vy1: &[f64],
    vt0: &[f64],
    vt1: &[f64],
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
    d: &mut [f64],
    e: &mut [f64],
    f: &mut [f64],
    g: &mut [f64],
) {
    let n = factor.len();
    let (nx, ny) = (&nx[..n], &ny[..n]);
    let (ux0, ux1, uy0, uy1, ut0, ut1) = (
        &ux0[..n],
        &ux1[..n],
        &uy0[..n],
        &uy1[..n],
        &ut0[..n],
        &ut1[..n],
    );
    let (vx0, vx1, vy0, vy1, vt0, vt1) = (
        &vx0[..n],
        &vx1[..n],
        &vy0[..n],
        &vy1[..n],
        &vt0[..n],
        &vt1[..n],
    );
    let (a, b, c, d) = (&mut a[..n], &mut b[..n], &mut c[..n], &mut d[..n]);
    let (e, f, g) = (&mut e[..n], &mut f[..n], &mut g[..n]);
    for l in 0..n {
        let x = contact(
            k,
            [nx[l], ny[l], factor[l]],
            [ux0[l], ux1[l], uy0[l], uy1[l], ut0[l], ut1[l]],
            [vx0[l], vx1[l], vy0[l], vy1[l], vt0[l], vt1[l]],
        );
        a[l] = x[0];
        b[l] = x[1];
        c[l] = x[2];
        d[l] = x[3];
        e[l] = x[4];
        f[l] = x[5];
        g[l] = x[6];
    }
}

/// One contact of [`contact_row`]: from its normal, stiffness factor and
/// its discs' DOF (`[x first, x second, y first, y second, θ first,
/// θ second]`), its `δn, δt, N, T` and its force and moment on its first
/// disc.
#[inline(always)]
fn contact(k: GridConstants, [nx, ny, factor]: [f64; 3], u: [f64; 6], v: [f64; 6]) -> [f64; 7] {
    let GridConstants {
        kn,
        kt,
        cn,
        ct,
        radius,
        ..
    } = k;
    let (dx, dy) = (u[1] - u[0], u[3] - u[2]);
    let dn = dx * nx + dy * ny;
    let dt = -dx * ny + dy * nx - radius * (u[4] + u[5]);
    let s = 1.0 - (1.0 - factor);
    let (normal, shear) = (s * kn * dn, s * kt * dt);
    let (wx, wy) = (v[1] - v[0], v[3] - v[2]);
    let vn = wx * nx + wy * ny;
    let vt = -wx * ny + wy * nx - radius * (v[4] + v[5]);
    // The dashpots of an intact contact: a select, not a branch.
    let intact = factor > 0.0;
    let (damped_n, damped_t) = (normal + cn * vn, shear + ct * vt);
    let normal = if intact { damped_n } else { normal };
    let shear = if intact { damped_t } else { shear };
    [
        dn,
        dt,
        normal,
        shear,
        normal * nx - shear * ny,
        normal * ny + shear * nx,
        shear * radius,
    ]
}

/// One DOF's force (or moment) on a disc from its six contacts' forces on
/// their first discs, in the order of the disc's contacts (below-left,
/// below-right, left, right, upper-left, upper-right), `sign` on the three
/// where it is the second disc.
#[inline(always)]
fn disc_force(sign: f64, [bl, br, left, right, ul, ur]: [f64; 6]) -> f64 {
    let mut f = 0.0;
    f += sign * bl;
    f += sign * br;
    f += sign * left;
    f += right;
    f += ul;
    f += ur;
    f
}

/// One row of discs, one DOF: the force from its six neighbours' contacts
/// (`sign` on those where it is the second disc: -1 for the forces, +1 for
/// the moment), then the leapfrog of `u` and `v` in place.
struct DiscRow<'a> {
    sign: f64,
    dt: f64,
    below_left: &'a [f64],
    below_right: &'a [f64],
    left: &'a [f64],
    right: &'a [f64],
    up_left: &'a [f64],
    up_right: &'a [f64],
    inverse_mass: &'a [f64],
    u: &'a mut [f64],
    v: &'a mut [f64],
}

impl pulp::WithSimd for DiscRow<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        let n = self.u.len();
        let (bl, br, left) = (
            &self.below_left[..n],
            &self.below_right[..n],
            &self.left[..n],
        );
        let (right, ul, ur) = (&self.right[..n], &self.up_left[..n], &self.up_right[..n]);
        let (im, u, v) = (&self.inverse_mass[..n], &mut self.u[..n], &mut self.v[..n]);
        let (sign, dt) = (self.sign, self.dt);
        for l in 0..n {
            let f = disc_force(sign, [bl[l], br[l], left[l], right[l], ul[l], ur[l]]);
            v[l] += dt * f * im[l];
            u[l] += dt * v[l];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::PlateSpec;

    fn plate() -> Lattice {
        Lattice::rectangle(&PlateSpec {
            width: 0.02,
            height: 0.016,
            diameter: 0.002,
        })
        .unwrap()
    }

    #[test]
    fn every_contact_reaches_its_second_disc_at_its_orientations_offset() {
        let l = plate();
        let g = GridLayout::of(&l).expect("a plate is on the grid");
        let mut seen = 0;
        for o in 0..ORIENTATIONS {
            for (s, &c) in g.contact[o].iter().enumerate() {
                if c == NONE {
                    continue;
                }
                let c = c as usize;
                let (i, j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
                let row = l.particles.row[i] as usize;
                assert_eq!(g.slot[i] as usize, s);
                assert_eq!(g.slot[j] as usize, s + g.offset(o, row));
                assert_eq!(
                    (g.nx[o][s], g.ny[o][s]),
                    (l.contacts.nx[c], l.contacts.ny[c])
                );
                seen += 1;
            }
        }
        assert_eq!(seen, l.contacts.len());
        // The runs cover every contact and particle once.
        let covered: usize = g
            .contact_runs
            .iter()
            .map(|r| r.runs.iter().map(|x| x.len).sum::<usize>())
            .sum();
        assert_eq!(covered, l.contacts.len());
        let particles: usize = g.particle_runs.runs.iter().map(|x| x.len).sum();
        assert_eq!(particles, l.particles.len());
    }

    #[test]
    fn bands_share_the_contact_rows_evenly() {
        // 63 rows in two: 32 and 31 (the second also evaluates the row
        // below it), 32 contact rows each.
        assert_eq!(band_bounds(63, 2), vec![0, 32, 63]);
        assert_eq!(band_bounds(64, 2), vec![0, 32, 64]);
        assert_eq!(band_bounds(10, 3), vec![0, 4, 7, 10]);
        assert_eq!(band_bounds(5, 1), vec![0, 5]);
        // As many bands as rows: one row each.
        assert_eq!(band_bounds(3, 3), vec![0, 1, 2, 3]);
    }

    #[test]
    fn a_lattice_off_the_grid_or_out_of_its_order_has_no_layout() {
        // A disc moved off its site.
        let mut l = plate();
        l.particles.x[5] += 0.3 * l.diameter;
        assert!(GridLayout::of(&l).is_none());
        // Two contacts of one disc in the other order.
        let mut l = plate();
        l.contacts.i.swap(0, 1);
        l.contacts.j.swap(0, 1);
        l.contacts.nx.swap(0, 1);
        l.contacts.ny.swap(0, 1);
        assert!(GridLayout::of(&l).is_none());
        // A contact between discs that are not neighbours.
        let mut l = plate();
        l.contacts.j[0] = l.contacts.j[l.contacts.len() - 1];
        assert!(GridLayout::of(&l).is_none());
    }
}
