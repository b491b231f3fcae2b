//! Explicit time stepping of the lattice (SPEC §6): leapfrog (velocity
//! Verlet with the velocities at half steps), linear dashpots on the
//! relative velocities, the sinusoidal boundary motion, parallel over
//! contacts (forces) and over particles (gathering and integration), with
//! no shared writes: every result is computed by one work item from inputs
//! it only reads, so a run is bit-identical for any thread count.

use rayon::prelude::*;

use crate::lattice::ids::ParticleId;
use crate::lattice::Lattice;
use crate::laws::contact::{ContactField, ContactLaw, Dashpots};
use crate::model::boundary::{DofMap, Slot};

/// How one DOF moves.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Motion {
    /// Integrated from its force.
    Free,
    /// Prescribed: `u = λ(t) · peak`, m.
    Prescribed(f64),
    /// Tied to the rigid platen (the top row's uy under imposed stress).
    Platen,
}

/// The load factor `λ(t) = (1+R)/2 + (1-R)/2 sin ωt`: 1 at the peaks,
/// R at the troughs; under a load history, the same sine between the
/// turning points of the running cycles.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LoadHistory {
    /// Mean load factor (1+R)/2.
    pub mean: f64,
    /// Load factor amplitude (1-R)/2.
    pub amplitude: f64,
    /// Angular frequency ω, rad/s.
    pub omega: f64,
    /// Under a load history: the turning points around the peak the motion
    /// is heading for.
    pub turning: Option<Turning>,
}

/// The turning points of a load history around the peak of cycle `cycle`
/// (load factors, relative to the reference peak): the load falls from the
/// previous cycle's peak to its valley, then rises to this cycle's peak.
/// Each half is a half sine (zero slope at the turning points), so a change
/// of block is smooth.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Turning {
    /// The cycle whose peak comes next (1, 2, ...).
    pub cycle: u64,
    /// Peak and valley of the cycle before it (for cycle 1: its own, so
    /// that the motion starts at its mean).
    pub earlier: [f64; 2],
    /// Peak of this cycle.
    pub peak: f64,
}

impl LoadHistory {
    /// Mean and amplitude of the half sine that runs at `t`.
    fn half_sine(&self, t: f64) -> (f64, f64) {
        match self.turning {
            None => (self.mean, self.amplitude),
            Some(tp) => {
                let x = t * self.omega / std::f64::consts::TAU;
                let [p, v] = tp.earlier;
                let p = if x < tp.cycle as f64 - 1.25 {
                    p
                } else {
                    tp.peak
                };
                (0.5 * (v + p), 0.5 * (p - v))
            }
        }
    }

    /// The load factor at `t`.
    pub fn factor(&self, t: f64) -> f64 {
        let (mean, amplitude) = self.half_sine(t);
        mean + amplitude * (self.omega * t).sin()
    }

    /// Its rate at `t`, 1/s.
    pub fn rate(&self, t: f64) -> f64 {
        let (_, amplitude) = self.half_sine(t);
        amplitude * self.omega * (self.omega * t).cos()
    }

    /// Time of the peak of cycle `n` (1, 2, ...): a quarter period into it, s.
    pub fn peak_time(&self, n: u64) -> f64 {
        let period = std::f64::consts::TAU / self.omega;
        (n as f64 - 0.75) * period
    }
}

/// The rigid loading head under imposed force (the plate's platen): one DOF
/// along its axis carrying its discs.
#[derive(Clone, Debug)]
struct Platen {
    /// The head's particles.
    particles: Vec<ParticleId>,
    /// The axis it moves along (0: x, 1: y).
    axis: usize,
    /// The top row's mass, kg.
    mass: f64,
    /// Force at the peak, `σ W_c t`, N.
    peak_force: f64,
    /// Displacement (m) and velocity (m/s, at the half step).
    u: f64,
    v: f64,
}

/// Dashpot coefficients, N·s/m.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Damping {
    /// On the relative normal velocity.
    pub normal: f64,
    /// On the relative tangential velocity.
    pub tangential: f64,
}

/// The part of [`Dynamics`] that changes from step to step.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct MotionState {
    u: Vec<f64>,
    v: Vec<f64>,
    field: ContactField,
    time: f64,
    steps: u64,
    platen: Option<(f64, f64)>,
}

/// The dynamic state of the lattice.
#[derive(Clone, Debug)]
pub struct Dynamics {
    /// Displacements at the current time (3 per particle), m and rad.
    pub u: Vec<f64>,
    /// Velocities half a step back, m/s and rad/s.
    pub v: Vec<f64>,
    /// Contact field of the current displacements (forces with dashpots).
    pub field: ContactField,
    /// Current time, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// Steps done.
    pub steps: u64,
    inverse_mass: Vec<f64>,
    mass: Vec<f64>,
    motion: Vec<Motion>,
    /// Particles whose three DOF are all [`Motion::Free`].
    free: Vec<bool>,
    platen: Option<Platen>,
    load: LoadHistory,
    damping: Damping,
    incidence: Incidence,
}

/// Mass `ρ π r² t` of one disc, kg, and its moment of inertia `m r²/2`, kg·m².
pub fn disc_mass(density: f64, radius: f64, thickness: f64) -> (f64, f64) {
    let m = density * std::f64::consts::PI * radius * radius * thickness;
    (m, 0.5 * m * radius * radius)
}

impl Dynamics {
    /// Starts from the quasi-static solution: `u = λ(0) u_peak`,
    /// `v(-dt/2) = λ'(-dt/2) u_peak`, so the motion starts without a shock.
    /// `u_peak` is the quasi-static displacement at the peak load (full
    /// vector), `dofs` the boundary conditions at the peak.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        lattice: &Lattice,
        dofs: &DofMap,
        u_peak: &[f64],
        density: f64,
        thickness: f64,
        load: LoadHistory,
        damping: Damping,
        dt: f64,
    ) -> Self {
        let np = lattice.particles.len();
        let (m, inertia) = disc_mass(density, lattice.radius(), thickness);
        let mass: Vec<f64> = (0..3 * np)
            .map(|k| if k % 3 == 2 { inertia } else { m })
            .collect();
        let motion: Vec<Motion> = (0..3 * np)
            .map(|k| match dofs.slot[k] {
                Slot::Fixed => Motion::Prescribed(dofs.prescribed[k]),
                Slot::Free(r) if dofs.platen == Some(r) => Motion::Platen,
                Slot::Free(_) => Motion::Free,
            })
            .collect();
        let free = motion
            .chunks(3)
            .map(|m| m.iter().all(|k| *k == Motion::Free))
            .collect();
        let inverse_mass = mass
            .iter()
            .zip(&motion)
            .map(|(m, k)| if *k == Motion::Free { 1.0 / m } else { 0.0 })
            .collect();
        let platen = dofs.platen.map(|row| {
            let (particles, axis) = (dofs.head.particles.clone(), dofs.head.axis);
            let u0 = u_peak[3 * particles[0].idx() + axis];
            Platen {
                axis,
                mass: m * particles.len() as f64,
                peak_force: dofs.load[row as usize],
                u: load.factor(0.0) * u0,
                v: load.rate(-0.5 * dt) * u0,
                particles,
            }
        });
        let (f0, r0) = (load.factor(0.0), load.rate(-0.5 * dt));
        Self {
            u: u_peak.iter().map(|x| f0 * x).collect(),
            v: u_peak.iter().map(|x| r0 * x).collect(),
            field: ContactField::default(),
            time: 0.0,
            dt,
            steps: 0,
            inverse_mass,
            mass,
            motion,
            free,
            platen,
            load,
            damping,
            incidence: Incidence::new(lattice),
        }
    }

    /// What changes from step to step, for checkpoints.
    pub fn save(&self) -> MotionState {
        MotionState {
            u: self.u.clone(),
            v: self.v.clone(),
            field: self.field.clone(),
            time: self.time,
            steps: self.steps,
            platen: self.platen.as_ref().map(|p| (p.u, p.v)),
        }
    }

    /// Back to a [`Self::save`]d state of the same lattice and settings.
    pub fn restore(&mut self, saved: MotionState) {
        self.u = saved.u;
        self.v = saved.v;
        self.field = saved.field;
        self.time = saved.time;
        self.steps = saved.steps;
        if let (Some(p), Some((u, v))) = (self.platen.as_mut(), saved.platen) {
            p.u = u;
            p.v = v;
        }
    }

    /// The turning points of a load history around the next peak.
    pub fn set_turning(&mut self, turning: Turning) {
        self.load.turning = Some(turning);
    }

    /// The load factor λ at the current time.
    pub fn load_factor(&self) -> f64 {
        self.load.factor(self.time)
    }

    /// The head's displacement along its axis, m (imposed stress or force
    /// only).
    pub fn platen_displacement(&self) -> Option<f64> {
        self.platen.as_ref().map(|p| p.u)
    }

    /// One step: the contact field at the current displacements (with the
    /// dashpots on the half-step velocities), then every DOF advanced:
    /// `v += dt f/m`, `u += dt v`; prescribed DOF follow `λ(t)`, the platen
    /// its own equation of motion.
    pub fn step(&mut self, lattice: &Lattice, law: &ContactLaw, stiffness_factor: &[f64]) {
        self.step_watching(lattice, law, stiffness_factor, |_, _, _| false);
    }

    /// [`Self::step`], and whether `watch(c, δn, δt)` holds for some
    /// contact of the step's field (in the same pass over the contacts).
    pub fn step_watching<W>(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        watch: W,
    ) -> bool
    where
        W: Fn(usize, f64, f64) -> bool + Sync,
    {
        let seen = self.field.evaluate_watching(
            lattice,
            law,
            stiffness_factor,
            &self.u,
            Some(Dashpots {
                velocity: &self.v,
                normal: self.damping.normal,
                tangential: self.damping.tangential,
            }),
            watch,
        );
        let dt = self.dt;
        let (t0, t1) = (self.time, self.time + dt);
        let (l0, l1) = (self.load.factor(t0), self.load.factor(t1));
        let field = &self.field;
        let (inverse_mass, motion, free) = (&self.inverse_mass, &self.motion, &self.free);
        let incidence = &self.incidence;
        let chunk = crate::parallel::share(self.u.len() / 3, 256);
        self.u
            .par_chunks_mut(3 * chunk)
            .zip(self.v.par_chunks_mut(3 * chunk))
            .enumerate()
            .for_each(|(k, (u, v))| {
                for l in 0..u.len() / 3 {
                    let p = k * chunk + l;
                    let f = incidence.force(field, p);
                    if free[p] {
                        for a in 0..3 {
                            let (g, local) = (3 * p + a, 3 * l + a);
                            leapfrog(
                                &mut u[local],
                                &mut v[local],
                                dt * f[a] * inverse_mass[g],
                                dt,
                            );
                        }
                        continue;
                    }
                    for a in 0..3 {
                        let (g, local) = (3 * p + a, 3 * l + a);
                        match motion[g] {
                            Motion::Free => {
                                leapfrog(
                                    &mut u[local],
                                    &mut v[local],
                                    dt * f[a] * inverse_mass[g],
                                    dt,
                                );
                            }
                            Motion::Prescribed(peak) => {
                                v[local] = peak * (l1 - l0) / dt;
                                u[local] = peak * l1;
                            }
                            Motion::Platen => {}
                        }
                    }
                }
            });
        if let Some(platen) = self.platen.as_mut() {
            let internal: f64 = platen
                .particles
                .iter()
                .map(|p| incidence.force(field, p.idx())[platen.axis])
                .sum();
            let force = platen.peak_force * l0 + internal;
            leapfrog(&mut platen.u, &mut platen.v, dt * force / platen.mass, dt);
            for p in &platen.particles {
                self.u[3 * p.idx() + platen.axis] = platen.u;
                self.v[3 * p.idx() + platen.axis] = platen.v;
            }
        }
        self.time = t1;
        self.steps += 1;
        seen
    }

    /// Mass of each DOF (kg; kg·m² for the rotations).
    pub fn mass_per_dof(&self) -> &[f64] {
        &self.mass
    }

    /// Kinetic energy `½ Σ m v²` of the velocities `v`, J.
    pub fn kinetic_energy(&self, v: &[f64]) -> f64 {
        0.5 * v
            .iter()
            .zip(&self.mass)
            .map(|(v, m)| m * v * v)
            .sum::<f64>()
    }
}

/// One leapfrog step of a free DOF: `v += Δv`, then `u += Δt v`.
#[inline]
fn leapfrog(u: &mut f64, v: &mut f64, dv: f64, dt: f64) {
    *v += dv;
    *u += dt * *v;
}

/// The contacts of every particle with what the force gathering needs of
/// each, stored in the particle's order (the lattice's particle-to-contact
/// lists): contact index and its normal times +1 when the particle is the
/// contact's `i`, -1 when `j` (the sign folded in: multiplying by ±1 is
/// exact, so the sums are those of the signed forces bit for bit).
#[derive(Clone, Debug)]
pub struct Incidence {
    ptr: Vec<u32>,
    contact: Vec<u32>,
    signed_normal: Vec<[f64; 2]>,
    radius: f64,
}

impl Incidence {
    /// Of `lattice`.
    pub fn new(lattice: &Lattice) -> Self {
        let cs = &lattice.contacts;
        let mut out = Self {
            ptr: vec![0],
            contact: Vec::new(),
            signed_normal: Vec::new(),
            radius: lattice.radius(),
        };
        for p in 0..lattice.particles.len() {
            for c in lattice.contacts_of(ParticleId::from_usize(p)) {
                let k = c.idx();
                let sign = if cs.i[k].idx() == p { 1.0 } else { -1.0 };
                out.contact.push(k as u32);
                out.signed_normal.push([sign * cs.nx[k], sign * cs.ny[k]]);
            }
            out.ptr.push(out.contact.len() as u32);
        }
        out
    }

    /// Force and moment the contacts exert on particle `p` (N, N·m): minus
    /// the gradient of their potential, `-(N Bn + T Bt)`, over its three DOF.
    #[inline]
    pub fn force(&self, field: &ContactField, p: usize) -> [f64; 3] {
        let mut f = [0.0; 3];
        let range = self.ptr[p] as usize..self.ptr[p + 1] as usize;
        for (&c, &[nx, ny]) in self.contact[range.clone()]
            .iter()
            .zip(&self.signed_normal[range])
        {
            let (n, t) = (field.normal[c as usize], field.shear[c as usize]);
            // ±(N n + T t) with t = (-n_y, n_x); the moment has no sign.
            f[0] += n * nx - t * ny;
            f[1] += n * ny + t * nx;
            f[2] += t * self.radius;
        }
        f
    }
}
