//! Hexagonal close packing of equal discs (SPEC §1) and its topology:
//! particles, contacts and contact pairs as struct-of-arrays with typed indices.
//!
//! Rows are horizontal with spacing `sqrt(3)/2 d`. Even rows (row 0 at the
//! bottom) hold `n = round(width/d)` discs at `x = r + k d`; odd rows hold
//! `n - 1`, shifted by `r`. Row `i` lies at `y = r + i sqrt(3)/2 d`. The
//! number of rows is `round(height / (sqrt(3)/2 d)) + 1`.
//!
//! The topology is built once. An initial crack is a set of contacts that
//! start broken (see [`crate::model::crack`]), so the sparsity pattern never
//! changes.
//!
//! ```
//! use demfat::lattice::{Lattice, PlateSpec};
//! let plate = PlateSpec { width: 0.080, height: 0.1178, diameter: 0.002 };
//! let lattice = Lattice::rectangle(&plate).unwrap();
//! assert_eq!(lattice.rows(), 69);
//! assert_eq!(lattice.particles.len(), 2726);
//! assert_eq!(lattice.contacts.len(), 7961);
//! ```

pub mod ids;
pub mod outline;
pub mod tensor;
pub mod union_find;

use std::collections::HashMap;

use crate::lattice::ids::{ContactId, PairId, ParticleId};
use crate::lattice::outline::Outline;

/// Outer dimensions of a rectangular plate and the disc diameter, all in m.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PlateSpec {
    /// Plate width along x, m.
    pub width: f64,
    /// Plate height along y, m.
    pub height: f64,
    /// Disc diameter d, m.
    pub diameter: f64,
}

impl PlateSpec {
    /// Number of discs in an even (full) row: `round(width/d)`.
    pub fn full_row_len(&self) -> usize {
        (self.width / self.diameter).round() as usize
    }

    /// Number of rows: `round(height / (sqrt(3)/2 d)) + 1`.
    pub fn row_count(&self) -> usize {
        (self.height / row_spacing(self.diameter)).round() as usize + 1
    }
}

/// Vertical distance between two rows, `sqrt(3)/2 d`, m.
pub fn row_spacing(diameter: f64) -> f64 {
    0.5 * 3f64.sqrt() * diameter
}

/// Why a lattice could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LatticeError {
    /// Fewer than two discs per row or fewer than two rows.
    #[error("the plate holds {rows} rows of {per_row} discs; at least 2 rows of 2 discs are needed (diameter too large for the plate)")]
    TooSmall {
        /// Rows that fit.
        rows: usize,
        /// Discs in a full row.
        per_row: usize,
    },
    /// An outline that holds too few connected discs.
    #[error("the outline holds {discs} connected discs of diameter {diameter} m; at least 3 are needed (diameter too large for the specimen)")]
    Empty {
        /// Discs kept.
        discs: usize,
        /// Disc diameter, m.
        diameter: f64,
    },
}

/// Particle positions (struct-of-arrays), m.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Centre x, m.
    pub x: Vec<f64>,
    /// Centre y, m.
    pub y: Vec<f64>,
    /// Lattice row of the particle (0 at the bottom).
    pub row: Vec<u32>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there is no particle.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Contacts (struct-of-arrays): the two particles and the unit normal from
/// `i` to `j`. The tangent is `t = (-n_y, n_x)`.
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    /// First particle.
    pub i: Vec<ParticleId>,
    /// Second particle.
    pub j: Vec<ParticleId>,
    /// Unit normal from i to j, x component.
    pub nx: Vec<f64>,
    /// Unit normal from i to j, y component.
    pub ny: Vec<f64>,
}

impl Contacts {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when there is no contact.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Unit normal of contact `c`, from `i` to `j`.
    #[inline]
    pub fn normal(&self, c: ContactId) -> [f64; 2] {
        [self.nx[c.idx()], self.ny[c.idx()]]
    }
}

/// Contact pairs (struct-of-arrays): apex particle `k` and its two contacts
/// `k-i`, `k-j` of one lattice triangle (SPEC §2). Each triangle has three,
/// stored one after the other: for the triangle `(a, b, c)` with contacts
/// `ab`, `bc`, `ca`, the pairs `[ab, ca]` (apex a), `[ab, bc]` (b) and
/// `[bc, ca]` (c).
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    /// Apex particle.
    pub apex: Vec<ParticleId>,
    /// The two contacts of the pair, both touching the apex.
    pub contacts: Vec<[ContactId; 2]>,
}

impl Pairs {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.apex.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.apex.is_empty()
    }
}

/// The lattice: geometry, topology and the contact→pairs adjacency.
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Disc diameter d, m.
    pub diameter: f64,
    /// Particle positions.
    pub particles: Particles,
    /// Contacts.
    pub contacts: Contacts,
    /// Contact pairs.
    pub pairs: Pairs,
    /// CSR offsets of the pairs that contain each contact (at most 4 each).
    contact_pair_ptr: Vec<u32>,
    contact_pair_idx: Vec<PairId>,
    /// Particles of each row, bottom to top.
    row_members: Vec<Vec<ParticleId>>,
    /// CSR offsets of the contacts of each particle (at most 6 each).
    particle_contact_ptr: Vec<u32>,
    particle_contact_idx: Vec<ContactId>,
}

impl Lattice {
    /// The hexagonal packing of the full rectangular plate of SPEC §1.
    pub fn rectangle(spec: &PlateSpec) -> Result<Self, LatticeError> {
        let n = spec.full_row_len();
        let rows = spec.row_count();
        if n < 2 || rows < 2 {
            return Err(LatticeError::TooSmall { rows, per_row: n });
        }
        Ok(Self::grid(spec.diameter, [0.0, 0.0], n, rows, |_, _| true))
    }

    /// The lattice of a specimen outline ([`outline`]): the grid of its
    /// bounding box, the discs whose centres lie inside it, without the
    /// discs left with fewer than two contacts and the pieces not
    /// connected to the largest one. A [`Outline::Rectangle`] gives
    /// [`Self::rectangle`].
    pub fn fill(outline: &Outline, diameter: f64) -> Result<Self, LatticeError> {
        if let Outline::Rectangle { width, height } = outline {
            return Self::rectangle(&PlateSpec {
                width: *width,
                height: *height,
                diameter,
            });
        }
        let (lo, hi) = outline.bounding_box();
        let n = ((hi[0] - lo[0]) / diameter).floor() as usize + 1;
        let rows = ((hi[1] - lo[1]) / row_spacing(diameter)).floor() as usize + 1;
        let eps = 1e-9 * diameter;
        let full = Self::grid(diameter, lo, n, rows, |x, y| outline.contains([x, y], eps));
        let keep = full.connected_core();
        let kept = keep.iter().filter(|k| **k).count();
        if kept < 3 {
            return Err(LatticeError::Empty {
                discs: kept,
                diameter,
            });
        }
        if kept == full.particles.len() {
            return Ok(full);
        }
        // The grid asks for the inside discs in the order `full` holds them.
        let mut next = 0;
        Ok(Self::grid(diameter, lo, n, rows, |x, y| {
            if !outline.contains([x, y], eps) {
                return false;
            }
            next += 1;
            keep[next - 1]
        }))
    }

    /// The discs of the largest connected piece once the discs with fewer
    /// than two contacts are dropped (repeatedly); the first piece among
    /// equals.
    fn connected_core(&self) -> Vec<bool> {
        let np = self.particles.len();
        let peeled = self.peel(&|_| true, &|_| 2);
        let cs = &self.contacts;
        let mut sets = union_find::UnionFind::new(np);
        for c in 0..cs.len() {
            let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
            if !peeled[i] && !peeled[j] {
                sets.union(cs.i[c].0, cs.j[c].0);
            }
        }
        let mut size = vec![0usize; np];
        for p in (0..np).filter(|&p| !peeled[p]) {
            size[sets.find(p as u32) as usize] += 1;
        }
        let best = (0..np).fold(0, |b, r| if size[r] > size[b] { r } else { b });
        (0..np)
            .map(|p| !peeled[p] && sets.find(p as u32) as usize == best)
            .collect()
    }

    /// The discs peeled off when every disc `p` with fewer than `min(p)`
    /// contacts for which `joins` holds (among the discs left) is dropped,
    /// repeatedly: a disc held by one contact can roll about it.
    pub fn peel(&self, joins: &dyn Fn(usize) -> bool, min: &dyn Fn(usize) -> u32) -> Vec<bool> {
        let np = self.particles.len();
        let cs = &self.contacts;
        let mut degree = vec![0u32; np];
        for c in (0..cs.len()).filter(|&c| joins(c)) {
            degree[cs.i[c].idx()] += 1;
            degree[cs.j[c].idx()] += 1;
        }
        let mut peeled = vec![false; np];
        let mut queue: Vec<usize> = (0..np).filter(|&p| degree[p] < min(p)).collect();
        while let Some(p) = queue.pop() {
            if peeled[p] {
                continue;
            }
            peeled[p] = true;
            for c in self.contacts_of(ParticleId::from_usize(p)) {
                let c = c.idx();
                if !joins(c) {
                    continue;
                }
                let other = if cs.i[c].idx() == p {
                    cs.j[c].idx()
                } else {
                    cs.i[c].idx()
                };
                if !peeled[other] {
                    degree[other] -= 1;
                    if degree[other] < min(other) {
                        queue.push(other);
                    }
                }
            }
        }
        peeled
    }

    /// The hexagonal grid of `rows` rows from `origin` (even rows `n` discs
    /// at `x = origin_x + r + k d`, odd rows `n - 1` at `origin_x + d + k d`,
    /// row `i` at `y = origin_y + r + i sqrt(3)/2 d`), holding the discs for
    /// which `keep(x, y)` is true (asked in row-major order).
    fn grid(
        d: f64,
        origin: [f64; 2],
        n: usize,
        rows: usize,
        mut keep: impl FnMut(f64, f64) -> bool,
    ) -> Self {
        let r = 0.5 * d;
        let dy = row_spacing(d);
        let row_len = |row: usize| if row.is_multiple_of(2) { n } else { n - 1 };
        let x_of = |row: usize, k: usize| {
            let x = if row.is_multiple_of(2) {
                r + k as f64 * d
            } else {
                d + k as f64 * d
            };
            origin[0] + x
        };

        // Particles, with a (row, k) -> id grid.
        let mut particles = Particles::default();
        let mut grid: Vec<Vec<Option<ParticleId>>> = Vec::with_capacity(rows);
        let mut row_members = vec![Vec::new(); rows];
        for (row, members) in row_members.iter_mut().enumerate() {
            let y = origin[1] + (r + row as f64 * dy);
            let mut line = Vec::with_capacity(row_len(row));
            for k in 0..row_len(row) {
                let x = x_of(row, k);
                if !keep(x, y) {
                    line.push(None);
                    continue;
                }
                let id = ParticleId::from_usize(particles.len());
                particles.x.push(x);
                particles.y.push(y);
                particles.row.push(row as u32);
                members.push(id);
                line.push(Some(id));
            }
            grid.push(line);
        }
        let at = |row: usize, k: usize| grid.get(row).and_then(|l| l.get(k)).copied().flatten();

        // Contacts: along each row, then between each row and the one above.
        // Between rows, odd-row disc k touches even-row discs k and k+1.
        let mut contacts = Contacts::default();
        let mut index: HashMap<(ParticleId, ParticleId), ContactId> = HashMap::new();
        let mut add = |a: Option<ParticleId>, b: Option<ParticleId>, c: &mut Contacts| {
            if let (Some(a), Some(b)) = (a, b) {
                let id = ContactId::from_usize(c.len());
                let (xa, ya) = (particles.x[a.idx()], particles.y[a.idx()]);
                let (xb, yb) = (particles.x[b.idx()], particles.y[b.idx()]);
                let len = ((xb - xa).powi(2) + (yb - ya).powi(2)).sqrt();
                c.i.push(a);
                c.j.push(b);
                c.nx.push((xb - xa) / len);
                c.ny.push((yb - ya) / len);
                index.insert((a.min(b), a.max(b)), id);
            }
        };
        for row in 0..rows {
            for k in 0..row_len(row) - 1 {
                add(at(row, k), at(row, k + 1), &mut contacts);
            }
            if row + 1 < rows {
                let (odd, even) = if row.is_multiple_of(2) {
                    (row + 1, row)
                } else {
                    (row, row + 1)
                };
                for k in 0..n - 1 {
                    for ke in [k, k + 1] {
                        let (lo, hi) = if odd > even {
                            (at(even, ke), at(odd, k))
                        } else {
                            (at(odd, k), at(even, ke))
                        };
                        add(lo, hi, &mut contacts);
                    }
                }
            }
        }
        let contact_of = |a: ParticleId, b: ParticleId| index.get(&(a.min(b), a.max(b))).copied();

        // Triangles in each row gap: (E_k, E_k+1, O_k) and (O_k, O_k+1, E_k+1).
        let mut pairs = Pairs::default();
        for row in 0..rows - 1 {
            let (odd, even) = if row.is_multiple_of(2) {
                (row + 1, row)
            } else {
                (row, row + 1)
            };
            let mut triangles = Vec::new();
            for k in 0..n - 1 {
                triangles.push([at(even, k), at(even, k + 1), at(odd, k)]);
                if k + 1 < n - 1 {
                    triangles.push([at(odd, k), at(odd, k + 1), at(even, k + 1)]);
                }
            }
            for tri in triangles {
                let [Some(a), Some(b), Some(c)] = tri else {
                    continue;
                };
                let (Some(ab), Some(bc), Some(ca)) =
                    (contact_of(a, b), contact_of(b, c), contact_of(c, a))
                else {
                    continue;
                };
                for (apex, pair) in [(a, [ab, ca]), (b, [ab, bc]), (c, [bc, ca])] {
                    pairs.apex.push(apex);
                    pairs.contacts.push(pair);
                }
            }
        }

        // Contact -> pairs adjacency (CSR).
        let mut count = vec![0u32; contacts.len() + 1];
        for pair in &pairs.contacts {
            for c in pair {
                count[c.idx() + 1] += 1;
            }
        }
        for c in 0..contacts.len() {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        let mut contact_pair_idx = vec![PairId(0); pairs.len() * 2];
        for (p, pair) in pairs.contacts.iter().enumerate() {
            for c in pair {
                let slot = &mut fill[c.idx()];
                contact_pair_idx[*slot as usize] = PairId::from_usize(p);
                *slot += 1;
            }
        }

        // Particle -> contacts adjacency (CSR).
        let mut pc_ptr = vec![0u32; particles.len() + 1];
        for c in 0..contacts.len() {
            pc_ptr[contacts.i[c].idx() + 1] += 1;
            pc_ptr[contacts.j[c].idx() + 1] += 1;
        }
        for p in 0..particles.len() {
            pc_ptr[p + 1] += pc_ptr[p];
        }
        let mut fill = pc_ptr.clone();
        let mut pc_idx = vec![ContactId(0); 2 * contacts.len()];
        for c in 0..contacts.len() {
            for p in [contacts.i[c], contacts.j[c]] {
                pc_idx[fill[p.idx()] as usize] = ContactId::from_usize(c);
                fill[p.idx()] += 1;
            }
        }

        Self {
            particle_contact_ptr: pc_ptr,
            particle_contact_idx: pc_idx,
            diameter: d,
            particles,
            contacts,
            pairs,
            contact_pair_ptr: count,
            contact_pair_idx,
            row_members,
        }
    }

    /// Disc radius r = d/2, m.
    pub fn radius(&self) -> f64 {
        0.5 * self.diameter
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.row_members.len()
    }

    /// Particles of row `row` (0 at the bottom), left to right.
    pub fn row(&self, row: usize) -> &[ParticleId] {
        &self.row_members[row]
    }

    /// Particles of the bottom row.
    pub fn bottom_row(&self) -> &[ParticleId] {
        self.row(0)
    }

    /// Particles of the top row.
    pub fn top_row(&self) -> &[ParticleId] {
        self.row(self.rows() - 1)
    }

    /// Centre distance between the bottom and the top rows, `h`, m.
    pub fn loaded_height(&self) -> f64 {
        (self.rows() - 1) as f64 * row_spacing(self.diameter)
    }

    /// Centre-to-centre width of a full row, `W_c = (n-1) d`, m: the width
    /// the free-edged lattice carries (SPEC §7).
    pub fn carrying_width(&self) -> f64 {
        let xs = &self.particles.x;
        let row = self.bottom_row();
        let (lo, hi) = row
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(xs[p.idx()]), hi.max(xs[p.idx()]))
            });
        hi - lo
    }

    /// Pairs that contain contact `c`.
    pub fn pairs_of(&self, c: ContactId) -> &[PairId] {
        let lo = self.contact_pair_ptr[c.idx()] as usize;
        let hi = self.contact_pair_ptr[c.idx() + 1] as usize;
        &self.contact_pair_idx[lo..hi]
    }

    /// Contacts of particle `p`, in increasing contact order (the explicit
    /// steps sum a particle's forces in this order, whatever the split).
    pub fn contacts_of(&self, p: ParticleId) -> &[ContactId] {
        let lo = self.particle_contact_ptr[p.idx()] as usize;
        let hi = self.particle_contact_ptr[p.idx() + 1] as usize;
        &self.particle_contact_idx[lo..hi]
    }

    /// Contacts that share a particle with contact `c` (not `c` itself).
    pub fn neighbours(&self, c: ContactId) -> impl Iterator<Item = ContactId> + '_ {
        let (i, j) = (self.contacts.i[c.idx()], self.contacts.j[c.idx()]);
        self.contacts_of(i)
            .iter()
            .chain(self.contacts_of(j))
            .copied()
            .filter(move |k| *k != c)
    }

    /// Contacts whose midpoints lie within `radius` of contact `c`'s
    /// (`c` included), found by walking the particle graph outwards.
    pub fn contacts_within(&self, c: ContactId, radius: f64) -> Vec<ContactId> {
        let centre = self.midpoint(c);
        let near = |k: ContactId| {
            let m = self.midpoint(k);
            (m[0] - centre[0]).hypot(m[1] - centre[1]) <= radius + 1e-12 * self.diameter
        };
        let mut found = vec![c];
        let mut frontier = vec![c];
        while let Some(k) = frontier.pop() {
            for n in self.neighbours(k) {
                if !found.contains(&n) && near(n) {
                    found.push(n);
                    frontier.push(n);
                }
            }
        }
        found
    }

    /// Midpoint of contact `c`, m.
    pub fn midpoint(&self, c: ContactId) -> [f64; 2] {
        let (i, j) = (
            self.contacts.i[c.idx()].idx(),
            self.contacts.j[c.idx()].idx(),
        );
        let p = &self.particles;
        [0.5 * (p.x[i] + p.x[j]), 0.5 * (p.y[i] + p.y[j])]
    }
}
