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
//! - A general specimen (SPEC §9): `[[support]]` regions fix x, y or both
//!   of their discs; the `[[load]]` regions are one rigid loading head whose
//!   discs share one displacement along its axis (free across it), under
//!   imposed force (the head's DOF carries F) or imposed displacement (the
//!   head's discs prescribed). Stiffness ratio = (F/u) / (F0/u0).
//!   The plate is the special case: the bottom row's y and one x fixed, the
//!   top row the head along +y.
//!
//! All values are for the load peak, `λ = 1`; the structure is linear at
//! fixed damage, so any other load level is a multiple of it.

use crate::lattice::ids::ParticleId;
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
    /// Imposed force F, N, on the loading head.
    Force,
    /// Imposed displacement u, m, of the loading head.
    Displacement,
}

impl Control {
    /// Whether the head's displacement is prescribed (strain,
    /// displacement) rather than its force (stress, force).
    pub fn prescribes_displacement(self) -> bool {
        matches!(self, Control::Strain | Control::Displacement)
    }

    /// The history column of the peak response and its unit: the head's
    /// reaction under a prescribed displacement, its displacement under a
    /// prescribed force.
    pub fn response_column(self) -> (&'static str, &'static str) {
        match self {
            Control::Strain => ("reaction_n", "N"),
            Control::Stress => ("platen_displacement_m", "m"),
            Control::Force => ("head_displacement_m", "m"),
            Control::Displacement => ("head_force_n", "N"),
        }
    }
}

/// The rigid loading head: discs that move together along one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Head {
    /// The head's discs.
    pub particles: Vec<ParticleId>,
    /// The axis it moves along: 0 for x, 1 for y.
    pub axis: usize,
    /// +1 when it loads along +axis, -1 along -axis.
    pub sign: f64,
}

/// Which of a disc's translations a support fixes.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Fix {
    /// ux = 0.
    pub x: bool,
    /// uy = 0.
    pub y: bool,
}

/// The supports and the loading head of a specimen.
#[derive(Clone, Debug, PartialEq)]
pub struct Boundary {
    /// Supported discs and what each fixes, in the order given.
    pub supports: Vec<(ParticleId, Fix)>,
    /// The loading head.
    pub head: Head,
    /// What the loading prescribes.
    pub control: Control,
    /// The factors that turn the amplitude into the head's peak force (N)
    /// or displacement (m), applied in order: `[h]` for the plate's strain,
    /// `[W_c, t]` for its stress, none for a force or a displacement.
    pub per_amplitude: Vec<f64>,
}

impl Boundary {
    /// The plate's boundary conditions (SPEC §7) under strain or stress on
    /// a lattice of thickness `thickness`.
    pub fn plate(lattice: &Lattice, control: Control, thickness: f64) -> Self {
        let bottom = lattice.bottom_row();
        let mut supports: Vec<(ParticleId, Fix)> = bottom
            .iter()
            .map(|&p| (p, Fix { x: false, y: true }))
            .collect();
        supports[0].1.x = true;
        let per_amplitude = match control {
            Control::Strain => vec![lattice.loaded_height()],
            Control::Stress => vec![lattice.carrying_width(), thickness],
            Control::Force | Control::Displacement => Vec::new(),
        };
        Self {
            supports,
            head: Head {
                particles: lattice.top_row().to_vec(),
                axis: 1,
                sign: 1.0,
            },
            control,
            per_amplitude,
        }
    }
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
#[derive(Clone, Debug, PartialEq)]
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
    /// The loading head.
    pub head: Head,
}

impl DofMap {
    /// The reduced system of `boundary` for a peak `amplitude` (strain, -;
    /// stress, Pa; force, N; displacement, m).
    pub fn new(lattice: &Lattice, boundary: &Boundary, amplitude: f64) -> Self {
        let np = lattice.particles.len();
        let mut slot = vec![Slot::Free(0); 3 * np];
        let mut prescribed = vec![0.0; 3 * np];
        for &(p, fix) in &boundary.supports {
            if fix.y {
                slot[3 * p.idx() + 1] = Slot::Fixed;
            }
            if fix.x {
                slot[3 * p.idx()] = Slot::Fixed;
            }
        }
        let head = &boundary.head;
        let peak = boundary.per_amplitude.iter().fold(amplitude, |a, f| a * f);
        let platen_marker = Slot::Free(u32::MAX);
        for p in &head.particles {
            let k = 3 * p.idx() + head.axis;
            if boundary.control.prescribes_displacement() {
                slot[k] = Slot::Fixed;
                prescribed[k] = head.sign * peak;
            } else {
                slot[k] = platen_marker;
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
            load[row as usize] = head.sign * peak;
        }
        Self {
            slot,
            prescribed,
            load,
            platen,
            control: boundary.control,
            head: head.clone(),
        }
    }

    /// The plate's reduced system ([`Boundary::plate`]) for a peak
    /// `amplitude` (strain or stress) on a lattice of thickness `thickness`.
    pub fn plate(lattice: &Lattice, control: Control, amplitude: f64, thickness: f64) -> Self {
        Self::new(
            lattice,
            &Boundary::plate(lattice, control, thickness),
            amplitude,
        )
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

    /// The global response that defines the stiffness: the head's reaction
    /// along its direction, N (prescribed displacement), or its
    /// displacement along it, m (prescribed force).
    pub fn response(&self, lattice: &Lattice, u: &[f64], field: &ContactField) -> f64 {
        if self.control.prescribes_displacement() {
            head_reaction(lattice, field, &self.head)
        } else {
            self.head_displacement(u)
        }
    }

    /// The head's displacement along its direction, m, in the full
    /// displacement vector `u`.
    pub fn head_displacement(&self, u: &[f64]) -> f64 {
        let h = &self.head;
        h.sign * u[3 * h.particles[0].idx() + h.axis]
    }

    /// Stiffness ratio of a response against the undamaged one.
    pub fn stiffness_ratio(&self, response: f64, undamaged: f64) -> f64 {
        if self.control.prescribes_displacement() {
            response / undamaged
        } else {
            undamaged / response
        }
    }
}

/// Force the boundary applies to the head's discs along its direction: the
/// sum of the potential's gradient over their displacement along the axis,
/// N.
pub fn head_reaction(lattice: &Lattice, field: &ContactField, head: &Head) -> f64 {
    let mut on_head = vec![false; lattice.particles.len()];
    for p in &head.particles {
        on_head[p.idx()] = true;
    }
    let cs = &lattice.contacts;
    let mut sum = 0.0;
    for c in 0..cs.len() {
        // d(energy)/d(u_j) = N n + T t with t = (-n_y, n_x); the i side is
        // its negative.
        let g = if head.axis == 1 {
            field.normal[c] * cs.ny[c] + field.shear[c] * cs.nx[c]
        } else {
            field.normal[c] * cs.nx[c] - field.shear[c] * cs.ny[c]
        };
        if on_head[cs.j[c].idx()] {
            sum += g;
        }
        if on_head[cs.i[c].idx()] {
            sum -= g;
        }
    }
    head.sign * sum
}
