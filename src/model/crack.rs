//! The initial centre crack (SPEC §5) and the crack length of a state
//! (SPEC §8).
//!
//! The crack runs along the row gap that holds the lattice's mid-height (the
//! gap above it when the mid-height falls on a row). The contacts that cross
//! that gap with `|x_mid - W/2| < a0` start broken. The crack length of a
//! state is the largest `|x_mid - W/2|` of the broken contacts on that gap
//! plus d/4 (half the spacing of their midpoints), so that it starts at a0;
//! 0 when none is broken.

use crate::lattice::ids::ContactId;
use crate::lattice::union_find::UnionFind;
use crate::lattice::Lattice;

/// The row gap a centre crack runs along, and its centre.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CrackLine {
    /// The gap between row `lower` and row `lower + 1`.
    pub lower: u32,
    /// x of the crack centre (W/2), m.
    pub centre_x: f64,
}

impl CrackLine {
    /// The mid-height gap of `lattice`, centred at `width / 2`.
    pub fn centre(lattice: &Lattice, width: f64) -> Self {
        // Rows 0..rows-1; the mid-height is at row (rows-1)/2.
        let lower = ((lattice.rows() - 1) / 2) as u32;
        Self {
            lower,
            centre_x: 0.5 * width,
        }
    }

    /// y of the gap: midway between its two rows, m.
    pub fn y(&self, lattice: &Lattice) -> f64 {
        let y = |row: u32| lattice.particles.y[lattice.row(row as usize)[0].idx()];
        0.5 * (y(self.lower) + y(self.lower + 1))
    }

    /// Whether contact `c` crosses this gap.
    pub fn crosses(&self, lattice: &Lattice, c: ContactId) -> bool {
        let rows = &lattice.particles.row;
        let (ri, rj) = (
            rows[lattice.contacts.i[c.idx()].idx()],
            rows[lattice.contacts.j[c.idx()].idx()],
        );
        ri.min(rj) == self.lower && ri.max(rj) == self.lower + 1
    }

    /// Contacts crossing the gap with `|x_mid - W/2| < half_length`.
    pub fn initial_crack(&self, lattice: &Lattice, half_length: f64) -> Vec<ContactId> {
        (0..lattice.contacts.len())
            .map(ContactId::from_usize)
            .filter(|&c| {
                self.crosses(lattice, c)
                    && (lattice.midpoint(c)[0] - self.centre_x).abs() < half_length
            })
            .collect()
    }

    /// Crack length of a state: the largest `|x_mid - W/2|` of the broken
    /// contacts on the gap plus d/4; 0 when none is broken, m.
    pub fn length(&self, lattice: &Lattice, broken: &[bool]) -> f64 {
        (0..lattice.contacts.len())
            .map(ContactId::from_usize)
            .filter(|&c| broken[c.idx()] && self.crosses(lattice, c))
            .map(|c| (lattice.midpoint(c)[0] - self.centre_x).abs() + 0.25 * lattice.diameter)
            .fold(0.0, f64::max)
    }
}

/// The crack length of a general specimen (SPEC §9), m.
///
/// - With cuts (`tips` their tips: a cut's `to`, and its `from` when that
///   lies inside the specimen): the contacts broken since the start
///   (`broken` but not `initial`) that a path of broken contacts joins to a
///   cut; the largest distance from the nearest tip to their midpoints,
///   plus d/4 (half the spacing of the midpoints, as for the centre crack);
///   0 before the first rupture.
/// - Without (nucleation in intact material): the extent of the largest
///   piece of connected broken contacts, the largest distance between two
///   of their midpoints plus d/2; 0 when none is broken.
pub fn grown_length(
    lattice: &Lattice,
    broken: &[bool],
    initial: &[bool],
    tips: &[[f64; 2]],
) -> f64 {
    let np = lattice.particles.len();
    let cs = &lattice.contacts;
    // Pieces of broken contacts.
    let mut sets = UnionFind::new(np);
    let broken_ids: Vec<usize> = (0..cs.len()).filter(|&c| broken[c]).collect();
    for &c in &broken_ids {
        sets.union(cs.i[c].0, cs.j[c].0);
    }
    let d = lattice.diameter;
    let mid = |c: usize| lattice.midpoint(ContactId::from_usize(c));
    if tips.is_empty() {
        let mut pieces: std::collections::BTreeMap<u32, Vec<[f64; 2]>> = Default::default();
        for &c in &broken_ids {
            let root = sets.find(cs.i[c].0);
            pieces.entry(root).or_default().push(mid(c));
        }
        return pieces
            .values()
            .map(|m| {
                let mut extent = 0.0f64;
                for (k, a) in m.iter().enumerate() {
                    for b in &m[k + 1..] {
                        extent = extent.max((a[0] - b[0]).hypot(a[1] - b[1]));
                    }
                }
                extent + 0.5 * d
            })
            .fold(0.0, f64::max);
    }
    let mut cut_pieces = std::collections::BTreeSet::new();
    for &c in broken_ids.iter().filter(|&&c| initial[c]) {
        cut_pieces.insert(sets.find(cs.i[c].0));
    }
    broken_ids
        .iter()
        .filter(|&&c| !initial[c])
        .filter(|&&c| cut_pieces.contains(&sets.find(cs.i[c].0)))
        .map(|&c| {
            let m = mid(c);
            tips.iter()
                .map(|t| (m[0] - t[0]).hypot(m[1] - t[1]))
                .fold(f64::INFINITY, f64::min)
                + 0.25 * d
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::PlateSpec;

    #[test]
    fn grown_length_from_a_tip_and_of_a_nucleated_piece() {
        let l = Lattice::rectangle(&PlateSpec {
            width: 0.02,
            height: 0.02,
            diameter: 0.002,
        })
        .unwrap();
        let n = l.contacts.len();
        let mut broken = vec![false; n];
        let initial = vec![false; n];
        assert_eq!(grown_length(&l, &broken, &initial, &[]), 0.0);
        // One broken contact: extent d/2.
        broken[0] = true;
        assert!((grown_length(&l, &broken, &initial, &[]) - 0.001).abs() < 1e-15);
        // The first two contacts of the bottom row (midpoints 2 and 4 mm):
        // extent 2 mm + d/2.
        broken[1] = true;
        assert!((grown_length(&l, &broken, &initial, &[]) - 0.003).abs() < 1e-12);
        // Contact 0 as the cut, its tip at x = 3 mm: contact 1's midpoint is
        // 1 mm from the tip, plus d/4.
        let mut initial = vec![false; n];
        initial[0] = true;
        let len = grown_length(&l, &broken, &initial, &[[0.003, 0.001]]);
        assert!((len - 0.0015).abs() < 1e-12, "{len}");
        // A broken contact not joined to the cut does not count.
        let mut far = broken.clone();
        far[1] = false;
        far[n - 1] = true;
        assert_eq!(grown_length(&l, &far, &initial, &[[0.003, 0.001]]), 0.0);
    }

    #[test]
    fn article_crack_starts_at_a0() {
        // 80 x 120 mm, d = 2 mm: 70 rows, the crack in the gap between rows 34
        // and 35; a0 = 10 mm cuts the 20 crossing contacts with midpoints
        // 0.5 .. 9.5 mm from the centre on both sides, and the length reads a0.
        let l = Lattice::rectangle(&PlateSpec {
            width: 0.08,
            height: 0.12,
            diameter: 0.002,
        })
        .unwrap();
        assert_eq!(l.rows(), 70);
        let line = CrackLine::centre(&l, 0.08);
        assert_eq!(line.lower, 34);
        let cut = line.initial_crack(&l, 0.01);
        assert_eq!(cut.len(), 20);
        let mut broken = vec![false; l.contacts.len()];
        for c in &cut {
            broken[c.idx()] = true;
        }
        assert!((line.length(&l, &broken) - 0.01).abs() < 1e-12);
        assert_eq!(line.length(&l, &vec![false; l.contacts.len()]), 0.0);
    }
}
