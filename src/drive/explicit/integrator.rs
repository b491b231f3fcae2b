//! Explicit time stepping of the lattice (SPEC §6): leapfrog (velocity
//! Verlet with the velocities at half steps), linear dashpots on the
//! relative velocities, the sinusoidal boundary motion. A step is one
//! parallel region over work items with no shared writes: every result is
//! computed by one work item from inputs it only reads, so a run is
//! bit-identical for any thread count. On a lattice of hexagonal rows
//! (a rectangle, polygon or disc of the packing) the items are bands of
//! rows that hold the motion from step to step in vectorised loops (the
//! module `grid`); on any other, they are ranges of contacts that also
//! advance their own ranges of particles (`StepItems`). Both give the same
//! bits.

use std::sync::OnceLock;

use crate::lattice::ids::ParticleId;
use crate::lattice::Lattice;
use crate::laws::contact::{
    force_on_disc, ContactField, ContactFrame, ContactLaw, ContactPass, ContactState, Dashpots,
};
use crate::model::boundary::{DofMap, Slot};

use super::grid::{EachContact, GridConstants, GridLayout, GridStep, RowWatch};
use super::schedule::Watch;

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

impl Platen {
    /// One leapfrog step under the contacts' `internal` force on its discs
    /// along its axis and the load at factor `l0`.
    fn advance(&mut self, internal: f64, l0: f64, dt: f64) {
        let force = self.peak_force * l0 + internal;
        leapfrog(&mut self.u, &mut self.v, dt * force / self.mass, dt);
    }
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
    /// Displacements at the current time (3 per particle), m and rad
    /// ([`Self::u`]). While the grid step holds the motion, this and the
    /// next two are empty after each step and filled from the grid when
    /// read.
    u: OnceLock<Vec<f64>>,
    /// Velocities half a step back, m/s and rad/s ([`Self::v`]).
    v: OnceLock<Vec<f64>>,
    /// Contact field of the current displacements, forces with dashpots
    /// ([`Self::field`]).
    field: OnceLock<ContactField>,
    /// Current time, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// Steps done.
    pub steps: u64,
    /// `1/m` of each [`Motion::Free`] DOF, 0 for the others.
    inverse_mass: Vec<f64>,
    mass: Vec<f64>,
    /// The [`Motion::Prescribed`] DOF and their peaks.
    prescribed: Vec<(usize, f64)>,
    platen: Option<Platen>,
    load: LoadHistory,
    damping: Damping,
    incidence: Incidence,
    items: StepItems,
    /// The step on the lattice's hexagonal grid, where it has one (None:
    /// the general step of `items`).
    grid: Option<GridStep>,
    /// Whether the grid holds the current displacements and velocities
    /// (false: `u` and `v` are newer, after [`Self::new`], a restore or a
    /// set).
    grid_current: bool,
    /// The next step's displacements and velocities, as the general step
    /// writes them (empty until it runs).
    u_next: Vec<f64>,
    v_next: Vec<f64>,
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
        let prescribed: Vec<(usize, f64)> = motion
            .iter()
            .enumerate()
            .filter_map(|(k, m)| match m {
                Motion::Prescribed(peak) => Some((k, *peak)),
                _ => None,
            })
            .collect();
        let inverse_mass: Vec<f64> = mass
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
        let grid = GridLayout::of(lattice)
            .map(|layout| GridStep::new(layout, 1, &inverse_mass, &prescribed));
        Self {
            u: OnceLock::from(u_peak.iter().map(|x| f0 * x).collect::<Vec<_>>()),
            v: OnceLock::from(u_peak.iter().map(|x| r0 * x).collect::<Vec<_>>()),
            field: OnceLock::from(ContactField::default()),
            time: 0.0,
            dt,
            steps: 0,
            inverse_mass,
            mass,
            prescribed,
            platen,
            load,
            damping,
            incidence: Incidence::new(lattice),
            items: StepItems::default(),
            grid,
            grid_current: false,
            u_next: Vec::new(),
            v_next: Vec::new(),
        }
    }

    /// Steps with the general pass over the contacts in their own order,
    /// which takes any lattice, instead of the grid step: the same bits,
    /// for cross-checks.
    pub fn with_general_step(mut self) -> Self {
        self.hold_in_vectors();
        self.grid = None;
        self
    }

    /// Whether it steps on the lattice's hexagonal grid: a lattice of rows
    /// whose every contact joins grid neighbours (the vectorised step of
    /// the module `grid`).
    pub fn steps_on_grid(&self) -> bool {
        self.grid.is_some()
    }

    /// Displacements at the current time (3 per particle), m and rad.
    pub fn u(&self) -> &[f64] {
        self.u.get_or_init(|| self.holding_grid().motion(false))
    }

    /// Velocities half a step back, m/s and rad/s.
    pub fn v(&self) -> &[f64] {
        self.v.get_or_init(|| self.holding_grid().motion(true))
    }

    /// Contact field of the current displacements (forces with dashpots).
    pub fn field(&self) -> &ContactField {
        self.field.get_or_init(|| self.holding_grid().field())
    }

    /// The grid that holds the state where a cell is empty.
    fn holding_grid(&self) -> &GridStep {
        match (&self.grid, self.grid_current) {
            (Some(grid), true) => grid,
            _ => unreachable!("the motion's state is in its vectors unless the grid holds it"),
        }
    }

    /// Sets the velocities (3 per particle), m/s and rad/s.
    pub fn set_velocities(&mut self, v: Vec<f64>) {
        self.hold_in_vectors();
        self.v = OnceLock::from(v);
    }

    /// Sets the contact field to that of the current displacements without
    /// the dashpots (the field at the motion's start).
    pub fn set_static_field(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
    ) {
        let mut field = ContactField::default();
        field.evaluate_into(lattice, law, stiffness_factor, self.u(), None);
        self.field = OnceLock::from(field);
    }

    /// Fills `u`, `v` and `field` from the grid, which then no longer
    /// holds the state.
    fn hold_in_vectors(&mut self) {
        let _ = (self.u(), self.v(), self.field());
        self.grid_current = false;
    }

    /// What changes from step to step, for checkpoints.
    pub fn save(&self) -> MotionState {
        MotionState {
            u: self.u().to_vec(),
            v: self.v().to_vec(),
            field: self.field().clone(),
            time: self.time,
            steps: self.steps,
            platen: self.platen.as_ref().map(|p| (p.u, p.v)),
        }
    }

    /// Back to a [`Self::save`]d state of the same lattice and settings.
    pub fn restore(&mut self, saved: MotionState) {
        self.u = OnceLock::from(saved.u);
        self.v = OnceLock::from(saved.v);
        self.field = OnceLock::from(saved.field);
        self.grid_current = false;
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
        self.step_with(lattice, law, stiffness_factor, &EachContact(&watch), &watch)
    }

    /// [`Self::step`], and whether the damage schedule's `watch` finds a
    /// contact of the step's field due: [`Self::step_watching`] with
    /// [`Watch::is_due`], the same answer, in loops over the grid's rows
    /// where it steps on the grid.
    pub fn step_watching_schedule(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        watch: &Watch,
    ) -> bool {
        let each = |c: usize, n: f64, t: f64| watch.is_due(c, n, t);
        self.step_with(lattice, law, stiffness_factor, watch, each)
    }

    /// A step watched by `rows` on the grid and by `each` in the general
    /// step, which must give the same answers.
    fn step_with<R, W>(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        rows: &R,
        each: W,
    ) -> bool
    where
        R: RowWatch,
        W: Fn(usize, f64, f64) -> bool + Sync,
    {
        let chunk = crate::parallel::share_one_each(lattice.contacts.len(), 1024);
        let dt = self.dt;
        let (t0, t1) = (self.time, self.time + dt);
        let (l0, l1) = (self.load.factor(t0), self.load.factor(t1));
        let seen = if self.grid.is_some() {
            self.grid_step(lattice, law, stiffness_factor, rows, chunk, [l0, l1])
        } else {
            self.general_step(lattice, law, stiffness_factor, each, chunk, [l0, l1])
        };
        self.time = t1;
        self.steps += 1;
        seen
    }

    /// The grid step (see [`super::grid`]) on the state it holds, then the
    /// prescribed DOF set at the load factors `l` of the step's start and
    /// end.
    fn grid_step<R: RowWatch>(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        watch: &R,
        chunk: usize,
        [l0, l1]: [f64; 2],
    ) -> bool {
        let count = lattice.contacts.len().div_ceil(chunk);
        if self.grid.as_ref().is_some_and(|g| g.count() != count) {
            // Another thread count: new bands, loaded from the vectors.
            self.hold_in_vectors();
        }
        let Some(grid) = self.grid.as_mut() else {
            unreachable!("a grid step needs the grid")
        };
        if !self.grid_current {
            if grid.count() != count {
                let layout = grid.layout.clone();
                *grid = GridStep::new(layout, count, &self.inverse_mass, &self.prescribed);
            }
            let (u, v) = (self.u.take(), self.v.take());
            grid.load(
                u.as_deref().expect("the displacements"),
                v.as_deref().expect("the velocities"),
            );
            self.grid_current = true;
        }
        let seen = grid.step(
            stiffness_factor,
            GridConstants {
                kn: law.springs.kn,
                kt: law.springs.kt,
                cn: self.damping.normal,
                ct: self.damping.tangential,
                radius: lattice.radius(),
                dt: self.dt,
            },
            watch,
            [l0, l1],
        );
        if let Some(platen) = self.platen.as_mut() {
            let axis = platen.axis;
            let internal: f64 = platen
                .particles
                .iter()
                .map(|p| grid.force(3 * p.idx() + axis))
                .sum();
            platen.advance(internal, l0, self.dt);
            for p in &platen.particles {
                grid.set(3 * p.idx() + axis, platen.u, platen.v);
            }
        }
        grid.exchange();
        self.u.take();
        self.v.take();
        self.field.take();
        seen
    }

    /// The general step (see [`StepItems`]), then the prescribed DOF and
    /// the platen set at the load factors `l` of the step's start and end.
    fn general_step<W>(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        watch: W,
        chunk: usize,
        [l0, l1]: [f64; 2],
    ) -> bool
    where
        W: Fn(usize, f64, f64) -> bool + Sync,
    {
        if self.items.chunk != chunk {
            self.items = StepItems::new(lattice, chunk);
        }
        let (Some(u), Some(v), Some(field)) =
            (self.u.get_mut(), self.v.get_mut(), self.field.get_mut())
        else {
            unreachable!("without a grid the state is in its vectors")
        };
        self.u_next.resize(u.len(), 0.0);
        self.v_next.resize(v.len(), 0.0);
        let pass = ContactPass {
            lattice,
            law,
            stiffness_factor,
            u,
            dashpots: Some(Dashpots {
                velocity: v,
                normal: self.damping.normal,
                tangential: self.damping.tangential,
            }),
            chunk,
        };
        let dt = self.dt;
        let advance = Advance {
            u,
            v,
            inverse_mass: &self.inverse_mass,
            dt,
        };
        let seen = self.items.step(
            field,
            pass,
            watch,
            advance,
            [&mut self.u_next, &mut self.v_next],
        );
        std::mem::swap(u, &mut self.u_next);
        std::mem::swap(v, &mut self.v_next);
        for &(k, peak) in &self.prescribed {
            [u[k], v[k]] = prescribed_motion(peak, [l0, l1], dt);
        }
        let incidence = &self.incidence;
        if let Some(platen) = self.platen.as_mut() {
            let internal: f64 = platen
                .particles
                .iter()
                .map(|p| incidence.force(field, p.idx())[platen.axis])
                .sum();
            platen.advance(internal, l0, dt);
            for p in &platen.particles {
                u[3 * p.idx() + platen.axis] = platen.u;
                v[3 * p.idx() + platen.axis] = platen.v;
            }
        }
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

/// A prescribed DOF of peak `peak` at the end of a step of `dt` over which
/// the load factor goes from `l[0]` to `l[1]`: its displacement `peak · l1`
/// and its velocity over the step.
#[inline]
pub(super) fn prescribed_motion(peak: f64, [l0, l1]: [f64; 2], dt: f64) -> [f64; 2] {
    [peak * l1, peak * (l1 - l0) / dt]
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
        for (&c, &normal) in self.contact[range.clone()]
            .iter()
            .zip(&self.signed_normal[range])
        {
            let c = c as usize;
            let g = force_on_disc(normal, self.radius, field.normal[c], field.shear[c]);
            for a in 0..3 {
                f[a] += g[a];
            }
        }
        f
    }
}

/// The step's work items. Item `k` evaluates the contacts of its range
/// (`chunk` of them) into the field and advances the particles whose
/// contacts all lie in its range or before it (a range of particles), so
/// one parallel region makes the whole step. It sums each of its
/// particles' forces in a buffer of its own, in the order of the particle's
/// contacts: first its *ghosts*, the contacts of earlier items that touch
/// its particles (evaluated again, not written to the field), then its own
/// contacts. That is the order of [`Incidence::force`], so the forces are
/// the same bit for bit whatever the split.
#[derive(Clone, Debug, Default)]
struct StepItems {
    /// Contacts a work item (0: not built).
    chunk: usize,
    items: Vec<StepItem>,
    /// Force and moment on each particle of each item's span, N and N·m.
    force: Vec<[f64; 3]>,
}

/// One work item of [`StepItems`].
#[derive(Clone, Debug, Default)]
struct StepItem {
    /// The contacts of earlier items that touch its particles, in order.
    ghosts: Vec<u32>,
    /// The particles it advances.
    particles: std::ops::Range<usize>,
    /// First particle of its span of [`StepItems::force`] (every particle
    /// its contacts and ghosts touch).
    first: usize,
    /// How many particles its span holds.
    span: usize,
}

/// What advancing a particle reads: the displacements and the half-step
/// velocities of the step's start, `1/m` of each DOF and the time step.
#[derive(Copy, Clone)]
struct Advance<'a> {
    u: &'a [f64],
    v: &'a [f64],
    inverse_mass: &'a [f64],
    dt: f64,
}

/// One work item's share of a step, as its pass writes it.
struct ItemSink<'a> {
    item: &'a StepItem,
    force: &'a mut [[f64; 3]],
    /// Its particles' next displacements and velocities.
    u: &'a mut [f64],
    v: &'a mut [f64],
}

impl ItemSink<'_> {
    #[inline]
    fn add(&mut self, p: usize, f: [f64; 3]) {
        let slot = &mut self.force[p - self.item.first];
        for a in 0..3 {
            slot[a] += f[a];
        }
    }

    /// Adds a contact's forces on its two discs.
    #[inline]
    fn add_contact(&mut self, [i, j]: [usize; 2], frame: &ContactFrame, s: &ContactState) {
        let [fx, fy, m] = force_on_disc(frame.n, frame.radius, s.normal, s.shear);
        self.add(i, [fx, fy, m]);
        self.add(j, [-fx, -fy, m]);
    }

    /// Advances its particles, every DOF as if free (the others have
    /// `1/m = 0` and are set after the step).
    fn advance(&mut self, at: &Advance) {
        let (range, dt) = (&self.item.particles, at.dt);
        if range.is_empty() {
            return;
        }
        let dofs = 3 * range.start..3 * range.end;
        let (u0, v0) = (&at.u[dofs.clone()], &at.v[dofs.clone()]);
        let im = &at.inverse_mass[dofs];
        let forces = &self.force[range.start - self.item.first..range.end - self.item.first];
        let next = self.u.chunks_exact_mut(3).zip(self.v.chunks_exact_mut(3));
        let start = u0
            .chunks_exact(3)
            .zip(v0.chunks_exact(3))
            .zip(im.chunks_exact(3));
        for (((u, v), ((u0, v0), im)), f) in next.zip(start).zip(forces) {
            for a in 0..3 {
                (u[a], v[a]) = (u0[a], v0[a]);
                leapfrog(&mut u[a], &mut v[a], dt * f[a] * im[a], dt);
            }
        }
    }
}

impl StepItems {
    /// For work items of `chunk` contacts of `lattice`.
    fn new(lattice: &Lattice, chunk: usize) -> Self {
        let (cs, np) = (&lattice.contacts, lattice.particles.len());
        let count = cs.len().div_ceil(chunk).max(1);
        // Each particle goes to the item of its last contact, or a later
        // one, so that the items' particles are ranges.
        let mut item_of = vec![0; np];
        for p in 0..np {
            let last = lattice.contacts_of(ParticleId::from_usize(p)).last();
            let own = last.map_or(0, |c| c.idx() / chunk);
            item_of[p] = own.max(if p > 0 { item_of[p - 1] } else { 0 });
        }
        let mut items: Vec<StepItem> = (0..count)
            .map(|k| {
                let lo = item_of.partition_point(|&i| i < k);
                let hi = item_of.partition_point(|&i| i <= k);
                StepItem {
                    particles: lo..hi,
                    ..StepItem::default()
                }
            })
            .collect();
        let mut len = 0;
        for (k, item) in items.iter_mut().enumerate() {
            let own = k * chunk..((k + 1) * chunk).min(cs.len());
            let mut ghosts: Vec<u32> = item
                .particles
                .clone()
                .flat_map(|p| lattice.contacts_of(ParticleId::from_usize(p)))
                .map(|c| c.idx())
                .filter(|&c| c < own.start)
                .map(|c| c as u32)
                .collect();
            ghosts.sort_unstable();
            ghosts.dedup();
            let touched = own
                .clone()
                .chain(ghosts.iter().map(|&c| c as usize))
                .flat_map(|c| [cs.i[c].idx(), cs.j[c].idx()])
                .chain(item.particles.clone());
            let (first, last) = touched.fold((usize::MAX, 0), |(a, b), p| (a.min(p), b.max(p)));
            if first <= last {
                (item.first, item.span) = (first, last + 1 - first);
                len += item.span;
            }
            item.ghosts = ghosts;
        }
        Self {
            chunk,
            items,
            force: vec![[0.0; 3]; len],
        }
    }

    /// The step's contact pass of `pass` into `field` and its particles
    /// advanced from `at` into `next` (displacements and velocities);
    /// whether `watch(c, δn, δt)` held for some contact.
    fn step<W>(
        &mut self,
        field: &mut ContactField,
        pass: ContactPass,
        watch: W,
        at: Advance,
        [u_next, v_next]: [&mut Vec<f64>; 2],
    ) -> bool
    where
        W: Fn(usize, f64, f64) -> bool + Sync,
    {
        let mut sinks = Vec::with_capacity(self.items.len());
        let (mut force, mut u, mut v) = (
            self.force.as_mut_slice(),
            u_next.as_mut_slice(),
            v_next.as_mut_slice(),
        );
        for item in &self.items {
            let (mine, rest) = std::mem::take(&mut force).split_at_mut(item.span);
            force = rest;
            let n = 3 * item.particles.len();
            let (u_mine, u_rest) = std::mem::take(&mut u).split_at_mut(n);
            let (v_mine, v_rest) = std::mem::take(&mut v).split_at_mut(n);
            (u, v) = (u_rest, v_rest);
            sinks.push(ItemSink {
                item,
                force: mine,
                u: u_mine,
                v: v_mine,
            });
        }
        field.evaluate_each(
            pass,
            &mut sinks,
            |sink| {
                sink.force.fill([0.0; 3]);
                let item = sink.item;
                pass.each_of(&item.ghosts, |ends, frame, s| {
                    sink.add_contact(ends, frame, s)
                });
            },
            |sink, c, ends, frame, s| {
                sink.add_contact(ends, frame, s);
                watch(c, s.dn, s.dt)
            },
            |sink| sink.advance(&at),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::material::Springs;

    /// A plate's step with random displacements, velocities and damage,
    /// in work items of `chunk` contacts: the lattice, the field, the items
    /// and the displacements it advanced to.
    fn stepped(chunk: usize) -> (Lattice, ContactField, StepItems, Vec<f64>) {
        let lattice = Lattice::rectangle(&crate::lattice::PlateSpec {
            width: 0.03,
            height: 0.02,
            diameter: 0.002,
        })
        .unwrap();
        let law = ContactLaw {
            springs: Springs {
                kn: 5.2e7,
                kt: 1.3e7,
            },
        };
        // A fixed pseudo-random sequence (Weyl): values in [-1, 1).
        let noise = |k: usize| ((k as f64 * 0.618_033_988_749_894_9).fract() - 0.5) * 2.0;
        let n = 3 * lattice.particles.len();
        let u: Vec<f64> = (0..n).map(|k| 1e-6 * noise(k)).collect();
        let v: Vec<f64> = (0..n).map(|k| 1e-3 * noise(k + n)).collect();
        let inverse_mass: Vec<f64> = (0..n).map(|k| 1e4 * (1.5 + noise(k + 2 * n))).collect();
        let factor: Vec<f64> = (0..lattice.contacts.len())
            .map(|c| {
                if c % 7 == 0 {
                    0.0
                } else {
                    0.5 + 0.5 * noise(c).abs()
                }
            })
            .collect();
        let mut items = StepItems::new(&lattice, chunk);
        let mut field = ContactField::default();
        let pass = ContactPass {
            lattice: &lattice,
            law: &law,
            stiffness_factor: &factor,
            u: &u,
            dashpots: Some(Dashpots {
                velocity: &v,
                normal: 0.03,
                tangential: 0.02,
            }),
            chunk,
        };
        let at = Advance {
            u: &u,
            v: &v,
            inverse_mass: &inverse_mass,
            dt: 1e-7,
        };
        let (mut u_next, mut v_next) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        items.step(
            &mut field,
            pass,
            |_, _, _| false,
            at,
            [&mut u_next, &mut v_next],
        );
        // Every DOF advanced by one leapfrog step of the gathered force.
        let incidence = Incidence::new(&lattice);
        let dt = at.dt;
        for p in 0..lattice.particles.len() {
            let f = incidence.force(&field, p);
            for a in 0..3 {
                let k = 3 * p + a;
                let (mut uk, mut vk) = (u[k], v[k]);
                leapfrog(&mut uk, &mut vk, dt * f[a] * inverse_mass[k], dt);
                assert_eq!(uk.to_bits(), u_next[k].to_bits(), "chunk {chunk}, DOF {k}");
                assert_eq!(vk.to_bits(), v_next[k].to_bits(), "chunk {chunk}, DOF {k}");
            }
        }
        (lattice, field, items, u_next)
    }

    #[test]
    fn the_steps_forces_are_the_gathered_ones_bit_for_bit_for_any_split() {
        let (lattice, whole, _, u_whole) = stepped(usize::MAX / 2);
        for chunk in [7, 100, 1000] {
            let (_, field, items, u) = stepped(chunk);
            assert_eq!(field.normal, whole.normal, "chunk {chunk}");
            assert_eq!(u, u_whole, "chunk {chunk}");
            // The items' particles are consecutive ranges that cover the
            // lattice.
            let count = lattice.contacts.len().div_ceil(chunk);
            assert_eq!(items.items.len(), count);
            assert_eq!(items.items[0].particles.start, 0);
            for w in items.items.windows(2) {
                assert_eq!(w[0].particles.end, w[1].particles.start);
            }
            assert_eq!(
                items.items[count - 1].particles.end,
                lattice.particles.len()
            );
            // The contacts run row by row, so that an item's ghosts are
            // few: at most the three earlier contacts of each disc of a row.
            let rows = lattice
                .particles
                .row
                .iter()
                .max()
                .map_or(0, |r| *r as usize + 1);
            let row = lattice.particles.len().div_ceil(rows);
            for (k, item) in items.items.iter().enumerate() {
                let ghosts = item.ghosts.len();
                assert!(
                    ghosts <= 3 * row,
                    "chunk {chunk}, item {k}: {ghosts} ghosts"
                );
            }
        }
    }

    #[test]
    fn the_gathered_force_is_minus_the_gradient_of_the_potential() {
        // One contact along x between particles 0 and 1 with N = 2 N,
        // T = 3 N, r = 1 mm: on i (n = (1, 0)): (N, T, T r) = (2, 3, 0.003);
        // on j: (-2, -3, 0.003).
        assert_eq!(force_on_disc([1.0, 0.0], 1e-3, 2.0, 3.0), [2.0, 3.0, 0.003]);
        assert_eq!(
            force_on_disc([-1.0, 0.0], 1e-3, 2.0, 3.0),
            [-2.0, -3.0, 0.003]
        );
        // Against the law's gradient: the force is minus N Bn + T Bt.
        let frame = crate::laws::contact::ContactFrame {
            n: [0.6, 0.8],
            radius: 1e-3,
        };
        let (bn, bt) = (frame.b_normal(), frame.b_tangent());
        let (n, t) = (2.0, 3.0);
        let on_i = force_on_disc(frame.n, 1e-3, n, t);
        let on_j = force_on_disc([-0.6, -0.8], 1e-3, n, t);
        for a in 0..3 {
            approx::assert_relative_eq!(on_i[a], -(n * bn[a] + t * bt[a]), epsilon = 1e-15);
            approx::assert_relative_eq!(on_j[a], -(n * bn[3 + a] + t * bt[3 + a]), epsilon = 1e-15);
        }
    }
}
