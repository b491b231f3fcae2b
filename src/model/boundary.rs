//! Boundary conditions and the measured stiffness (SPEC §7).
//!
//! - Bottom row: `uy = 0` at every particle; its first particle also
//!   `ux = 0`; rotations free.
//! - Imposed strain: top row `uy = ε h`, `h` the centre distance between the
//!   bottom and top rows. Stiffness ratio = peak reaction / undamaged reaction.
//! - Imposed stress: a rigid platen. The top row's `uy` are one degree of
//!   freedom that carries the total force `σ W_c t`, `W_c = (n-1) d`.
//!   Stiffness ratio = undamaged platen displacement / current one.
//!
//! All values are for the load peak, `λ = 1`; the structure is linear at
//! fixed damage, so any other load level is a multiple of it.

use crate::lattice::Lattice;
use crate::laws::contact::ContactField;

/// What the loading prescribes.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Control {
    /// Imposed strain `ε` (the top row's displacement `ε h`).
    Strain,
    /// Imposed stress `σ`, Pa, through a rigid platen on the top row.
    Stress,
}

/// Where a DOF of the full vector (3 per particle: ux, uy, θ) goes in the
/// reduced system.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Slot {
    /// An unknown: row of the reduced system.
    Free(u32),
    /// Prescribed: its value is in [`DofMap::prescribed`].
    Fixed,
}

/// Mapping of the full DOF vector to the reduced system, the prescribed
/// displacements and the load at the peak.
#[derive(Clone, Debug)]
pub struct DofMap {
    /// Slot of each full DOF.
    pub slot: Vec<Slot>,
    /// Prescribed value of each full DOF at the peak (0 for free ones), m.
    pub prescribed: Vec<f64>,
    /// External load on the reduced system at the peak, N.
    pub load: Vec<f64>,
    /// Reduced row of the platen (imposed stress only).
    pub platen: Option<u32>,
    /// Control of the loading.
    pub control: Control,
}

impl DofMap {
    /// Boundary conditions of SPEC §7 for a peak `amplitude` (strain, - ; or
    /// stress, Pa) on a lattice of thickness `thickness` (m).
    pub fn new(lattice: &Lattice, control: Control, amplitude: f64, thickness: f64) -> Self {
        let np = lattice.particles.len();
        let mut slot = vec![Slot::Free(0); 3 * np];
        let mut prescribed = vec![0.0; 3 * np];
        for p in lattice.bottom_row() {
            slot[3 * p.idx() + 1] = Slot::Fixed;
        }
        slot[3 * lattice.bottom_row()[0].idx()] = Slot::Fixed;
        let top = lattice.top_row();
        let platen_marker = Slot::Free(u32::MAX);
        for p in top {
            match control {
                Control::Strain => {
                    slot[3 * p.idx() + 1] = Slot::Fixed;
                    prescribed[3 * p.idx() + 1] = amplitude * lattice.loaded_height();
                }
                Control::Stress => slot[3 * p.idx() + 1] = platen_marker,
            }
        }
        let mut next = 0u32;
        let mut platen = None;
        for s in slot.iter_mut() {
            match *s {
                Slot::Fixed => {}
                m if m == platen_marker => {
                    let row = *platen.get_or_insert_with(|| {
                        next += 1;
                        next - 1
                    });
                    *s = Slot::Free(row);
                }
                Slot::Free(_) => {
                    *s = Slot::Free(next);
                    next += 1;
                }
            }
        }
        let mut load = vec![0.0; next as usize];
        if let Some(row) = platen {
            load[row as usize] = amplitude * lattice.carrying_width() * thickness;
        }
        Self {
            slot,
            prescribed,
            load,
            platen,
            control,
        }
    }

    /// The same boundary conditions with the reduced rows renumbered:
    /// row `r` becomes `new_index[r]`.
    pub fn renumbered(&self, new_index: &[u32]) -> Self {
        let mut out = self.clone();
        for s in out.slot.iter_mut() {
            if let Slot::Free(r) = s {
                *r = new_index[*r as usize];
            }
        }
        for (r, v) in self.load.iter().enumerate() {
            out.load[new_index[r] as usize] = *v;
        }
        out.platen = self.platen.map(|p| new_index[p as usize]);
        out
    }

    /// Number of unknowns of the reduced system.
    pub fn free_count(&self) -> usize {
        self.load.len()
    }

    /// The full displacement vector from the reduced solution.
    pub fn expand(&self, reduced: &[f64]) -> Vec<f64> {
        self.slot
            .iter()
            .zip(&self.prescribed)
            .map(|(s, v)| match s {
                Slot::Free(r) => reduced[*r as usize],
                Slot::Fixed => *v,
            })
            .collect()
    }

    /// The global response that defines the stiffness: the reaction force on
    /// the top row, N (imposed strain), or the platen displacement, m
    /// (imposed stress).
    pub fn response(&self, lattice: &Lattice, u: &[f64], field: &ContactField) -> f64 {
        match self.control {
            Control::Strain => top_reaction(lattice, field),
            Control::Stress => u[3 * lattice.top_row()[0].idx() + 1],
        }
    }

    /// Stiffness ratio of a response against the undamaged one.
    pub fn stiffness_ratio(&self, response: f64, undamaged: f64) -> f64 {
        match self.control {
            Control::Strain => response / undamaged,
            Control::Stress => undamaged / response,
        }
    }
}

/// Vertical force the boundary applies to the top row: the sum of the
/// potential's gradient over the top row's `uy`, N.
pub fn top_reaction(lattice: &Lattice, field: &ContactField) -> f64 {
    let top_row = (lattice.rows() - 1) as u32;
    let rows = &lattice.particles.row;
    let cs = &lattice.contacts;
    let mut sum = 0.0;
    for c in 0..cs.len() {
        // d(energy)/d(uy_j) = N n_y + T t_y with t_y = n_x; the i side is its negative.
        let g = field.normal[c] * cs.ny[c] + field.shear[c] * cs.nx[c];
        if rows[cs.j[c].idx()] == top_row {
            sum += g;
        }
        if rows[cs.i[c].idx()] == top_row {
            sum -= g;
        }
    }
    sum
}
