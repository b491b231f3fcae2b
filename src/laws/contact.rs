//! The contact law (SPEC §1): kinematics, forces, energy and stiffness of one
//! contact between discs `i` and `j`.
//!
//! With the unit normal `n` from i to j and tangent `t = (-n_y, n_x)`:
//! `dn = (u_j - u_i)·n`, `dt = (u_j - u_i)·t - r (θ_i + θ_j)`.
//! The potential is `½ kn (1-D) dn² + ½ kt (1-D) dt²`; the normal force is
//! `N = kn (1-D) dn` (tension positive) and the shear force `T = kt (1-D) dt`.
//! Both are linear in the six DOF `q = (ux_i, uy_i, θ_i, ux_j, uy_j, θ_j)`:
//! `dn = Bn·q`, `dt = Bt·q`, so the gradient of the potential is
//! `N Bn + T Bt` and its Hessian `(1-D)(kn Bn Bnᵀ + kt Bt Btᵀ)`.

use crate::laws::material::Springs;

/// Six DOF of a contact: `(ux_i, uy_i, θ_i, ux_j, uy_j, θ_j)`, m and rad.
pub type ContactDofs = [f64; 6];

/// Geometry of one contact: its unit normal (i→j) and the disc radius, m.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ContactFrame {
    /// Unit normal from i to j.
    pub n: [f64; 2],
    /// Disc radius r, m.
    pub radius: f64,
}

impl ContactFrame {
    /// The frame of contact `c` of `lattice`.
    #[inline]
    pub fn of(lattice: &crate::lattice::Lattice, c: usize) -> Self {
        let cs = &lattice.contacts;
        Self {
            n: [cs.nx[c], cs.ny[c]],
            radius: lattice.radius(),
        }
    }

    /// Tangent `t = (-n_y, n_x)`.
    #[inline]
    pub fn tangent(&self) -> [f64; 2] {
        [-self.n[1], self.n[0]]
    }

    /// `Bn` with `dn = Bn·q`.
    #[inline]
    pub fn b_normal(&self) -> ContactDofs {
        let [nx, ny] = self.n;
        [-nx, -ny, 0.0, nx, ny, 0.0]
    }

    /// `Bt` with `dt = Bt·q`.
    #[inline]
    pub fn b_tangent(&self) -> ContactDofs {
        let [tx, ty] = self.tangent();
        let r = self.radius;
        [-tx, -ty, -r, tx, ty, -r]
    }

    /// Relative displacements `(dn, dt)`, m.
    #[inline]
    pub fn relative_displacement(&self, q: &ContactDofs) -> (f64, f64) {
        let [nx, ny] = self.n;
        let (dx, dy) = (q[3] - q[0], q[4] - q[1]);
        let dn = dx * nx + dy * ny;
        let dt = -dx * ny + dy * nx - self.radius * (q[2] + q[5]);
        (dn, dt)
    }
}

/// The linear spring law of a contact with damage `D`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ContactLaw {
    /// Undamaged springs.
    pub springs: Springs,
}

impl ContactLaw {
    /// Normal and shear force `(N, T)`, N: `N = kn (1-D) dn`, `T = kt (1-D) dt`.
    #[inline]
    pub fn forces(&self, damage: f64, dn: f64, dt: f64) -> (f64, f64) {
        let s = 1.0 - damage;
        (s * self.springs.kn * dn, s * self.springs.kt * dt)
    }

    /// Potential energy `½ kn (1-D) dn² + ½ kt (1-D) dt²`, J.
    #[inline]
    pub fn energy(&self, damage: f64, dn: f64, dt: f64) -> f64 {
        0.5 * (1.0 - damage) * (self.springs.kn * dn * dn + self.springs.kt * dt * dt)
    }

    /// Gradient of the potential with respect to `q`, `N Bn + T Bt`
    /// (N and N·m). The forces the contact exerts on its discs are its negative.
    #[inline]
    pub fn gradient(&self, frame: &ContactFrame, damage: f64, q: &ContactDofs) -> ContactDofs {
        let (dn, dt) = frame.relative_displacement(q);
        let (n, t) = self.forces(damage, dn, dt);
        let (bn, bt) = (frame.b_normal(), frame.b_tangent());
        std::array::from_fn(|a| n * bn[a] + t * bt[a])
    }

    /// Hessian of the potential, `(1-D)(kn Bn Bnᵀ + kt Bt Btᵀ)`, N/m (row-major 6×6).
    #[inline]
    pub fn stiffness(&self, frame: &ContactFrame, damage: f64) -> [[f64; 6]; 6] {
        let s = 1.0 - damage;
        let (kn, kt) = (s * self.springs.kn, s * self.springs.kt);
        let (bn, bt) = (frame.b_normal(), frame.b_tangent());
        std::array::from_fn(|a| std::array::from_fn(|b| kn * bn[a] * bn[b] + kt * bt[a] * bt[b]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> (ContactLaw, ContactFrame, ContactDofs) {
        let law = ContactLaw {
            springs: Springs {
                kn: 5.2e7,
                kt: 1.3e7,
            },
        };
        let a = 0.7_f64;
        let frame = ContactFrame {
            n: [a.cos(), a.sin()],
            radius: 0.001,
        };
        let q = [1.1e-6, -0.4e-6, 2.0e-4, -0.3e-6, 0.9e-6, -1.5e-4];
        (law, frame, q)
    }

    #[test]
    fn hand_derived_relative_displacement() {
        // Horizontal contact, j moved right by 1 um and up by 2 um, θ_i = θ_j = 1e-3:
        // dn = 1e-6, dt = 2e-6 - r (2e-3) = 2e-6 - 2e-6 = 0 for r = 1 mm.
        let f = ContactFrame {
            n: [1.0, 0.0],
            radius: 1e-3,
        };
        let (dn, dt) = f.relative_displacement(&[0.0, 0.0, 1e-3, 1e-6, 2e-6, 1e-3]);
        assert_relative_eq!(dn, 1e-6, max_relative = 1e-12);
        assert!(dt.abs() < 1e-18);
    }

    #[test]
    fn forces_are_minus_gradient_of_potential() {
        let (law, frame, q) = sample();
        let damage = 0.3;
        let g = law.gradient(&frame, damage, &q);
        let energy = |q: &ContactDofs| {
            let (dn, dt) = frame.relative_displacement(q);
            law.energy(damage, dn, dt)
        };
        for a in 0..6 {
            let h = if a == 2 || a == 5 { 1e-7 } else { 1e-10 };
            let (mut qp, mut qm) = (q, q);
            qp[a] += h;
            qm[a] -= h;
            let fd = (energy(&qp) - energy(&qm)) / (2.0 * h);
            assert_relative_eq!(g[a], fd, max_relative = 1e-6, epsilon = 1e-9);
        }
    }

    #[test]
    fn stiffness_is_derivative_of_gradient() {
        let (law, frame, q) = sample();
        let k = law.stiffness(&frame, 0.2);
        for b in 0..6 {
            let h = if b == 2 || b == 5 { 1e-6 } else { 1e-9 };
            let (mut qp, mut qm) = (q, q);
            qp[b] += h;
            qm[b] -= h;
            let (gp, gm) = (
                law.gradient(&frame, 0.2, &qp),
                law.gradient(&frame, 0.2, &qm),
            );
            for a in 0..6 {
                let fd = (gp[a] - gm[a]) / (2.0 * h);
                assert_relative_eq!(k[a][b], fd, max_relative = 1e-6, epsilon = 1e-3);
            }
        }
    }

    #[test]
    fn rigid_motion_is_free() {
        // Translation and rigid rotation (u = ω × x, θ = ω) produce no force.
        let (law, frame, _) = sample();
        let w = 1e-4;
        let d = 2.0 * frame.radius;
        let [nx, ny] = frame.n;
        // i at the origin, j at d n: u_j = ω (-y_j, x_j).
        let q = [3e-6, -2e-6, w, 3e-6 - w * d * ny, -2e-6 + w * d * nx, w];
        let (dn, dt) = frame.relative_displacement(&q);
        assert!(dn.abs() < 1e-18 && dt.abs() < 1e-18);
        assert_eq!(law.energy(0.0, 0.0, 0.0), 0.0);
    }
}

/// Displacements and forces of every contact for one displacement field.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactField {
    /// Normal relative displacement dn, m.
    pub dn: Vec<f64>,
    /// Tangential relative displacement dt, m.
    pub dt: Vec<f64>,
    /// Normal force N (tension positive), N.
    pub normal: Vec<f64>,
    /// Shear force T, N.
    pub shear: Vec<f64>,
}

/// Dashpots on the relative normal and tangential velocity of each contact
/// (explicit dynamics): `N += c_n v_n`, `T += c_t v_t`.
#[derive(Copy, Clone, Debug)]
pub struct Dashpots<'a> {
    /// Full velocity vector (3 per particle: vx, vy, ω), m/s and rad/s.
    pub velocity: &'a [f64],
    /// Normal coefficient c_n, N·s/m.
    pub normal: f64,
    /// Tangential coefficient c_t, N·s/m.
    pub tangential: f64,
}

impl ContactField {
    /// Evaluates the contact law on the full displacement vector `u`
    /// (3 DOF per particle: ux, uy, θ). `stiffness_factor[c]` is `1 - D`
    /// (0 for a broken contact).
    pub fn evaluate(
        lattice: &crate::lattice::Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        u: &[f64],
    ) -> Self {
        let mut out = Self::default();
        out.evaluate_into(lattice, law, stiffness_factor, u, None);
        out
    }

    /// [`Self::evaluate`] into this field's buffers, in parallel over
    /// contacts; with `dashpots`, the forces include the viscous part.
    pub fn evaluate_into(
        &mut self,
        lattice: &crate::lattice::Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        u: &[f64],
        dashpots: Option<Dashpots>,
    ) {
        self.evaluate_watching(lattice, law, stiffness_factor, u, dashpots, |_, _, _| false);
    }

    /// [`Self::evaluate_into`], and whether `watch(c, δn, δt)` holds for
    /// some contact `c` of the new field (every contact is evaluated and
    /// watched whatever the answer, so it does not depend on the split).
    pub fn evaluate_watching<W>(
        &mut self,
        lattice: &crate::lattice::Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
        u: &[f64],
        dashpots: Option<Dashpots>,
        watch: W,
    ) -> bool
    where
        W: Fn(usize, f64, f64) -> bool + Sync,
    {
        let chunk = crate::parallel::share(lattice.contacts.len(), 1024);
        let mut sinks = vec![(); lattice.contacts.len().div_ceil(chunk)];
        let pass = ContactPass {
            lattice,
            law,
            stiffness_factor,
            u,
            dashpots,
            chunk,
        };
        self.evaluate_each(
            pass,
            &mut sinks,
            |_| {},
            |_, c, _, _, s| watch(c, s.dn, s.dt),
            |_| {},
        )
    }

    /// The contact pass under everything else: every contact's
    /// [`ContactState`] into this field, in parallel over work items of
    /// `pass.chunk` contacts, work item `k` with `sinks[k]` (one a work
    /// item: `begin` on it first, then `each(sink, c, [i, j], frame, state)`
    /// for its contacts `c` between particles `i` and `j`, in order, then
    /// `end` on it). Whether `each` returned true for some contact.
    pub fn evaluate_each<T, B, E, F>(
        &mut self,
        pass: ContactPass,
        sinks: &mut [T],
        begin: B,
        each: E,
        end: F,
    ) -> bool
    where
        T: Send,
        B: Fn(&mut T) + Sync,
        E: Fn(&mut T, usize, [usize; 2], &ContactFrame, &ContactState) -> bool + Sync,
        F: Fn(&mut T) + Sync,
    {
        use rayon::prelude::*;
        let lattice = pass.lattice;
        let nc = lattice.contacts.len();
        for a in [
            &mut self.dn,
            &mut self.dt,
            &mut self.normal,
            &mut self.shear,
        ] {
            a.resize(nc, 0.0);
        }
        assert_eq!(sinks.len(), nc.div_ceil(pass.chunk), "one sink a work item");
        let chunk = pass.chunk;
        let kernel = Kernel::of(&pass);
        self.dn
            .par_chunks_mut(chunk)
            .zip(self.dt.par_chunks_mut(chunk))
            .zip(self.normal.par_chunks_mut(chunk))
            .zip(self.shear.par_chunks_mut(chunk))
            .zip(sinks.par_iter_mut())
            .enumerate()
            .map(|(k, ((((dn, dt), normal), shear), sink))| {
                begin(sink);
                let mut seen = false;
                // The work item's inputs and outputs as slices of one length,
                // so that the loop indexes them without bounds checks.
                let (lo, n) = (k * chunk, dn.len());
                let (ci, cj) = (&kernel.i[lo..lo + n], &kernel.j[lo..lo + n]);
                let (nx, ny) = (&kernel.nx[lo..lo + n], &kernel.ny[lo..lo + n]);
                let factor = &kernel.stiffness_factor[lo..lo + n];
                let (dt, normal, shear) = (&mut dt[..n], &mut normal[..n], &mut shear[..n]);
                for l in 0..n {
                    let ends = [ci[l].idx(), cj[l].idx()];
                    let frame = ContactFrame {
                        n: [nx[l], ny[l]],
                        radius: kernel.radius,
                    };
                    let s = kernel.state(&frame, factor[l], ends);
                    dn[l] = s.dn;
                    dt[l] = s.dt;
                    normal[l] = s.normal;
                    shear[l] = s.shear;
                    seen |= each(sink, lo + l, ends, &frame, &s);
                }
                end(sink);
                seen
            })
            .reduce(|| false, |a, b| a || b)
    }
}

/// What a contact pass reads: the lattice, the law, `1 - D` of each
/// contact, the displacements (3 DOF a particle) and the dashpots, and how
/// many contacts a work item takes.
#[derive(Copy, Clone)]
pub struct ContactPass<'a> {
    /// The lattice.
    pub lattice: &'a crate::lattice::Lattice,
    /// The spring law.
    pub law: &'a ContactLaw,
    /// `1 - D` of each contact (0 when broken).
    pub stiffness_factor: &'a [f64],
    /// Full displacement vector, m and rad.
    pub u: &'a [f64],
    /// Dashpots (explicit dynamics).
    pub dashpots: Option<Dashpots<'a>>,
    /// Contacts a work item.
    pub chunk: usize,
}

impl ContactPass<'_> {
    /// `f([i, j], frame, state)` for each of `contacts`, between particles
    /// `i` and `j`, as the pass evaluates them.
    pub fn each_of<F>(&self, contacts: &[u32], mut f: F)
    where
        F: FnMut([usize; 2], &ContactFrame, &ContactState),
    {
        let kernel = Kernel::of(self);
        for &c in contacts {
            let c = c as usize;
            let ends = [kernel.i[c].idx(), kernel.j[c].idx()];
            let frame = ContactFrame {
                n: [kernel.nx[c], kernel.ny[c]],
                radius: kernel.radius,
            };
            f(
                ends,
                &frame,
                &kernel.state(&frame, kernel.stiffness_factor[c], ends),
            );
        }
    }
}

/// One contact's relative displacements (m) and forces (N), dashpots
/// included.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ContactState {
    /// Normal relative displacement dn.
    pub dn: f64,
    /// Tangential relative displacement dt.
    pub dt: f64,
    /// Normal force N.
    pub normal: f64,
    /// Shear force T.
    pub shear: f64,
}

/// A [`ContactPass`]'s inputs as plain slices and values, so that the
/// pass's loop reads them without going through the lattice.
struct Kernel<'a> {
    i: &'a [crate::lattice::ids::ParticleId],
    j: &'a [crate::lattice::ids::ParticleId],
    nx: &'a [f64],
    ny: &'a [f64],
    radius: f64,
    law: ContactLaw,
    stiffness_factor: &'a [f64],
    /// The displacements, three a particle.
    u: &'a [[f64; 3]],
    /// The velocities, three a particle, and the dashpots' `c_n`, `c_t`.
    dashpots: Option<(&'a [[f64; 3]], f64, f64)>,
}

impl<'a> Kernel<'a> {
    fn of(pass: &ContactPass<'a>) -> Self {
        let cs = &pass.lattice.contacts;
        Self {
            i: &cs.i,
            j: &cs.j,
            nx: &cs.nx,
            ny: &cs.ny,
            radius: pass.lattice.radius(),
            law: *pass.law,
            stiffness_factor: pass.stiffness_factor,
            u: pass.u.as_chunks().0,
            dashpots: pass
                .dashpots
                .map(|d| (d.velocity.as_chunks().0, d.normal, d.tangential)),
        }
    }

    /// The contact between particles `i` and `j` in its `frame`, with
    /// stiffness factor `factor`.
    #[inline(always)]
    fn state(&self, frame: &ContactFrame, factor: f64, [i, j]: [usize; 2]) -> ContactState {
        let (n, t) = frame.relative_displacement(&gather(self.u, i, j));
        let (mut fn_, mut ft) = self.law.forces(1.0 - factor, n, t);
        if let Some((velocity, normal, tangential)) = self.dashpots {
            if factor > 0.0 {
                let (vn, vt) = frame.relative_displacement(&gather(velocity, i, j));
                fn_ += normal * vn;
                ft += tangential * vt;
            }
        }
        ContactState {
            dn: n,
            dt: t,
            normal: fn_,
            shear: ft,
        }
    }
}

/// Force and moment (N, N·m) that a contact with normal force `normal` and
/// shear force `shear` exerts on one of its discs: `-(N Bn + T Bt)` over
/// the disc's three DOF, `(N n_x - T n_y, N n_y + T n_x, T r)` with
/// `n = signed_normal` the contact's normal for its disc `i` and minus it
/// for `j` (the moment has no sign). The force on `j` is minus the force
/// on `i` bit for bit (rounding to nearest is symmetric), so a pass may
/// negate the one for `i`.
#[inline]
pub fn force_on_disc(signed_normal: [f64; 2], radius: f64, normal: f64, shear: f64) -> [f64; 3] {
    let [nx, ny] = signed_normal;
    [
        normal * nx - shear * ny,
        normal * ny + shear * nx,
        shear * radius,
    ]
}

/// Indices in the full DOF vector (3 per particle: ux, uy, θ) of the six
/// DOF of the contact between particles `i` and `j`.
#[inline]
pub fn dof_indices(i: usize, j: usize) -> [usize; 6] {
    [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2]
}

/// The six DOF of the contact between particles `i` and `j` from the
/// displacements of every particle (one bounds check a particle).
#[inline]
pub fn gather(u: &[[f64; 3]], i: usize, j: usize) -> ContactDofs {
    let ([a, b, c], [d, e, f]) = (u[i], u[j]);
    [a, b, c, d, e, f]
}
