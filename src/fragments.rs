//! Fragments (SPEC §5): particles that lose every stiff path to the supports
//! leave the system.
//!
//! Connected components are taken over the contacts that carry load (not
//! broken and `D < 1`). Under imposed stress the top row counts as joined
//! through the rigid platen. The supported component is the one that holds
//! the bottom disc whose `ux` is fixed; every other particle is a fragment.

use crate::boundary::Control;
use crate::lattice::Lattice;
use crate::state::DamageState;

/// Connectivity of a damage state.
#[derive(Clone, Debug, PartialEq)]
pub struct Connectivity {
    /// Particles outside the supported component.
    pub fragment: Vec<bool>,
    /// Whether the supported component reaches the top row (the load path
    /// exists).
    pub loaded: bool,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb) as usize] = ra.min(rb);
    }
}

/// Components of `state` on `lattice` under `control`.
pub fn connectivity(lattice: &Lattice, state: &DamageState, control: Control) -> Connectivity {
    let np = lattice.particles.len();
    let mut parent: Vec<u32> = (0..np as u32).collect();
    let cs = &lattice.contacts;
    for c in 0..cs.len() {
        if !state.broken[c] && state.damage[c] < 1.0 {
            union(&mut parent, cs.i[c].0, cs.j[c].0);
        }
    }
    let top = lattice.top_row();
    if control == Control::Stress {
        for p in &top[1..] {
            union(&mut parent, top[0].0, p.0);
        }
    }
    let root = find(&mut parent, lattice.bottom_row()[0].0);
    let fragment: Vec<bool> = (0..np as u32)
        .map(|p| find(&mut parent, p) != root)
        .collect();
    let loaded = top.iter().any(|p| !fragment[p.idx()]);
    Connectivity { fragment, loaded }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::PlateSpec;

    #[test]
    fn a_disc_cut_loose_is_a_fragment_and_a_cut_row_gap_separates() {
        let l = Lattice::rectangle(&PlateSpec {
            width: 0.02,
            height: 0.02,
            diameter: 0.002,
        })
        .unwrap();
        let mut s = DamageState::undamaged(l.contacts.len());
        let c = connectivity(&l, &s, Control::Stress);
        assert!(c.loaded && c.fragment.iter().all(|f| !f));
        // Cut every contact of one interior disc.
        let p = l.row(5)[3];
        for k in l.contacts_of(p) {
            s.broken[k.idx()] = true;
        }
        let c = connectivity(&l, &s, Control::Stress);
        assert!(c.loaded);
        assert_eq!(c.fragment.iter().filter(|f| **f).count(), 1);
        assert!(c.fragment[p.idx()]);
        // Cut the whole gap between rows 4 and 5: the top part is separated.
        let rows = &l.particles.row;
        for k in 0..l.contacts.len() {
            let (a, b) = (rows[l.contacts.i[k].idx()], rows[l.contacts.j[k].idx()]);
            if a.min(b) == 4 && a.max(b) == 5 {
                s.broken[k] = true;
            }
        }
        assert!(!connectivity(&l, &s, Control::Stress).loaded);
    }
}
