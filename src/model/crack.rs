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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::PlateSpec;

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
