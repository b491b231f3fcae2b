//! Stress and strain of contact pairs (SPEC §2, article eqs. 7-11) and their
//! average on contacts.
//!
//! A pair is an apex `k` and two contacts `k-i`, `k-j` of one lattice
//! triangle. Its strain solves `Δu_b = d (ε + ω) n_b` for the two contacts'
//! relative displacement vectors `Δu_b = dn n_b + dt t_b` (exact for affine
//! fields). Its stress is the traction the two contacts carry across a cut of
//! length `d` through them (n points from the cut to the apex):
//! `σ_nn = -Σ f_b·n / (d t)`, `σ_nt = -Σ f_b·t / (d t)` with `f_b` the force
//! of contact b on the apex, and `σ_tt = E/(1-ν) tr ε - σ_nn` with
//! `E = E0 (1 - D_pair)`, `D_pair` the mean damage of the two contacts.

use crate::lattice::ids::ContactId;
use crate::lattice::tensor::Sym2;
use crate::lattice::Lattice;
use crate::laws::contact::ContactField;
use crate::laws::material::Elastic;
use crate::parallel::share;
use crate::simd;

/// Fixed geometry of every pair, computed once per lattice.
#[derive(Clone, Debug)]
pub struct PairGeometry {
    /// Inverse of the matrix whose columns are the two contacts' unit
    /// normals, divided by d: `G = [Δu_1 Δu_2] · inv`.
    inv: Vec<[[f64; 2]; 2]>,
    /// Unit normal of the cut, pointing to the apex.
    cut_normal: Vec<[f64; 2]>,
    /// The two contacts' unit normals `(n1x, n1y, n2x, n2y)`.
    normals: Vec<[f64; 4]>,
    /// The pair's stress and strain trace as linear forms of its contacts'
    /// values, folded from the rows above once per lattice:
    /// `σ_nn·A = -w[0]·(N1, T1, N2, T2)`, `σ_nt·A = -w[1]·(N1, T1, N2, T2)`
    /// (A = d t the cut's area) and `tr ε = w[2]·(dn1, dt1, dn2, dt2)`.
    weights: Vec<[[f64; 4]; 3]>,
    /// Each contact's pairs, for [`Self::mean_of_existing`].
    slots: Vec<PairSlots>,
}

/// A contact's pairs, at most four, in the order of [`Lattice::pairs_of`],
/// padded with its first, and how many there are.
#[derive(Copy, Clone, Debug, Default)]
struct PairSlots {
    pairs: [u32; 4],
    count: u32,
}

impl PairGeometry {
    /// Geometry of all pairs of `lattice`.
    pub fn new(lattice: &Lattice) -> Self {
        let d = lattice.diameter;
        let pairs = &lattice.pairs;
        let cs = &lattice.contacts;
        let p = &lattice.particles;
        let mut out = Self {
            inv: Vec::with_capacity(pairs.len()),
            cut_normal: Vec::with_capacity(pairs.len()),
            normals: Vec::with_capacity(pairs.len()),
            weights: Vec::with_capacity(pairs.len()),
            slots: Vec::with_capacity(cs.len()),
        };
        assert!(
            pairs.contacts.len().is_multiple_of(3)
                && pairs.contacts.chunks_exact(3).all(|t| {
                    let [ab, ca] = t[0];
                    t[1][0] == ab && t[1][1] == t[2][0] && t[2][1] == ca
                }),
            "the lattice's pairs come in threes, one triangle each"
        );
        for c in 0..cs.len() {
            let of = lattice.pairs_of(ContactId::from_usize(c));
            assert!(of.len() <= 4, "a contact lies in at most four pairs");
            let mut slot = PairSlots {
                pairs: [of.first().map_or(0, |p| p.idx() as u32); 4],
                count: of.len() as u32,
            };
            for (k, p) in of.iter().enumerate() {
                slot.pairs[k] = p.idx() as u32;
            }
            out.slots.push(slot);
        }
        for (k, [c1, c2]) in pairs.apex.iter().zip(&pairs.contacts) {
            let (n1, n2) = (cs.normal(*c1), cs.normal(*c2));
            out.normals.push([n1[0], n1[1], n2[0], n2[1]]);
            let det = n1[0] * n2[1] - n2[0] * n1[1];
            out.inv.push([
                [n2[1] / (det * d), -n2[0] / (det * d)],
                [-n1[1] / (det * d), n1[0] / (det * d)],
            ]);
            let (m1, m2) = (lattice.midpoint(*c1), lattice.midpoint(*c2));
            let len = ((m2[0] - m1[0]).powi(2) + (m2[1] - m1[1]).powi(2)).sqrt();
            let t = [(m2[0] - m1[0]) / len, (m2[1] - m1[1]) / len];
            let mut n = [-t[1], t[0]];
            let to_apex = [p.x[k.idx()] - m1[0], p.y[k.idx()] - m1[1]];
            if n[0] * to_apex[0] + n[1] * to_apex[1] < 0.0 {
                n = [-n[0], -n[1]];
            }
            out.cut_normal.push(n);
            let sign = |c: ContactId| if cs.i[c.idx()] == *k { 1.0 } else { -1.0 };
            let inv = out.inv[out.inv.len() - 1];
            let cut_t = [-n[1], n[0]];
            let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
            let mut w = [[0.0; 4]; 3];
            for (b, (c, nb)) in [(*c1, n1), (*c2, n2)].into_iter().enumerate() {
                // Contact b's force on the apex is sign (N n_b + T t_b), the
                // sign +1 when the apex is the contact's i, -1 when it is j;
                // its Δu is dn n_b + dt t_b, entering tr G through row b of inv.
                let tb = [-nb[1], nb[0]];
                w[0][2 * b] = sign(c) * dot(nb, n);
                w[0][2 * b + 1] = sign(c) * dot(tb, n);
                w[1][2 * b] = sign(c) * dot(nb, cut_t);
                w[1][2 * b + 1] = sign(c) * dot(tb, cut_t);
                w[2][2 * b] = dot(nb, inv[b]);
                w[2][2 * b + 1] = dot(tb, inv[b]);
            }
            out.weights.push(w);
        }
        out
    }

    /// The mean of the values `value[p] >= 0` over the pairs `p` of contact
    /// `c` (0 when there is none): [`mean_over_pairs`] with `Some` where the
    /// value is not negative, bit for bit, reading the pairs' four slots
    /// without a branch (a skipped pair adds +0, which leaves the sum of
    /// values ≥ 0 as it is).
    #[inline]
    pub fn mean_of_existing(&self, c: usize, value: &[f64]) -> f64 {
        let PairSlots { pairs, count } = self.slots[c];
        let (mut sum, mut n) = (0.0, 0u32);
        for (k, &p) in pairs.iter().enumerate() {
            let v = value[p as usize];
            let counted = (k as u32) < count && v >= 0.0;
            sum += if counted { v } else { 0.0 };
            n += u32::from(counted);
        }
        if n > 0 {
            sum / f64::from(n)
        } else {
            0.0
        }
    }
}

/// What the pair strains and stresses are computed from.
#[derive(Copy, Clone, Debug)]
pub struct PairInputs<'a> {
    /// The lattice.
    pub lattice: &'a Lattice,
    /// Its pair geometry.
    pub geometry: &'a PairGeometry,
    /// The undamaged constants (E0, ν).
    pub elastic: Elastic,
    /// Plate thickness, m.
    pub thickness: f64,
    /// D of every contact.
    pub damage: &'a [f64],
    /// Broken contacts.
    pub broken: &'a [bool],
    /// The contact field (displacements and forces).
    pub field: &'a ContactField,
}

/// Strain and stress of every pair for one solved state.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct PairField {
    /// Symmetric strain ε of each pair.
    pub strain: Vec<Sym2>,
    /// Stress of each pair, Pa.
    pub stress: Vec<Sym2>,
    /// Mean damage of the pair's two contacts.
    pub damage: Vec<f64>,
    /// False when one of the pair's contacts is broken.
    pub exists: Vec<bool>,
    /// Equivalent strains `[ε̄⁺, ε̄⁻]` of each pair (eq. 11; 0 where the
    /// pair does not exist).
    pub equivalent: Vec<[f64; 2]>,
}

impl PairField {
    /// Pair strains and stresses from the contact field of a solution.
    pub fn evaluate(inputs: PairInputs) -> Self {
        let mut out = Self::default();
        out.evaluate_into(inputs);
        out
    }

    /// [`Self::evaluate`] into this field's buffers, in parallel over pairs.
    pub fn evaluate_into(&mut self, inputs: PairInputs) {
        let PairInputs {
            lattice,
            geometry,
            elastic,
            broken,
            field,
            ..
        } = inputs;
        use rayon::prelude::*;
        let np = lattice.pairs.len();
        self.strain.resize(np, Sym2::default());
        self.stress.resize(np, Sym2::default());
        self.damage.resize(np, 0.0);
        self.exists.resize(np, false);
        self.equivalent.resize(np, [0.0; 2]);
        let constants = PairConstants::of(&inputs);
        let chunk = share(np, 1024);
        self.strain
            .par_chunks_mut(chunk)
            .zip(self.stress.par_chunks_mut(chunk))
            .zip(self.damage.par_chunks_mut(chunk))
            .zip(self.exists.par_chunks_mut(chunk))
            .zip(self.equivalent.par_chunks_mut(chunk))
            .enumerate()
            .for_each(
                |(k, ((((strain_out, stress_out), damage_out), exists_out), eq_out))| {
                    for l in 0..strain_out.len() {
                        let p = k * chunk + l;
                        let pair = &lattice.pairs.contacts[p];
                        let (local, d_pair) = pair_stress(&inputs, constants, p);
                        let exists = !broken[pair[0].idx()] && !broken[pair[1].idx()];
                        let n = geometry.cut_normal[p];
                        let t = [-n[1], n[0]];
                        strain_out[l] = pair_strain(lattice, geometry, field, p);
                        stress_out[l] = Sym2::from_frame(n, t, local.xx, local.yy, local.xy);
                        damage_out[l] = d_pair;
                        exists_out[l] = exists;
                        eq_out[l] = if exists {
                            equivalent_strains(&local, d_pair, elastic.young)
                        } else {
                            [0.0; 2]
                        };
                    }
                },
            );
    }

    /// Equivalent strains `(ε̄⁺, ε̄⁻)` of pair `p`, see [`equivalent_strains`].
    pub fn equivalent_strains(&self, p: usize, young: f64) -> (f64, f64) {
        let [a, b] = equivalent_strains(&self.stress[p], self.damage[p], young);
        (a, b)
    }
}

/// The factors of [`pair_stress`] that are the same for every pair: the
/// cut's area `d t` (m²) and `E0/(1-ν)` (Pa), computed once per pass.
#[derive(Copy, Clone, Debug)]
struct PairConstants {
    area: f64,
    bulk: f64,
}

impl PairConstants {
    fn of(inputs: &PairInputs) -> Self {
        Self {
            area: inputs.lattice.diameter * inputs.thickness,
            bulk: inputs.elastic.young / (1.0 - inputs.elastic.poisson),
        }
    }
}

/// Stress (Pa) of pair `p` in its cut frame — a [`Sym2`] with `xx = σ_nn`,
/// `yy = σ_tt`, `xy = σ_nt` — and its mean damage, for the contact field
/// `field` (eqs. 7-10): the one formula of the pair stresses, in two parts
/// ([`linear_forms`], [`finish_stress`]).
#[inline]
fn pair_stress(inputs: &PairInputs, constants: PairConstants, p: usize) -> (Sym2, f64) {
    let pair = inputs.lattice.pairs.contacts[p];
    let forms = ContactValues::of(inputs).linear_forms(pair, &inputs.geometry.weights[p]);
    (finish_stress(constants, forms), forms[3])
}

/// Strain of pair `p`: `sym(G)` with `G = [Δu_1 Δu_2] inv`, the contacts'
/// relative displacement vectors `Δu_b = dn n_b + dt t_b`.
fn pair_strain(lattice: &Lattice, geometry: &PairGeometry, field: &ContactField, p: usize) -> Sym2 {
    let pair = &lattice.pairs.contacts[p];
    let normals = geometry.normals[p];
    let du = [0, 1].map(|b| {
        let c = pair[b].idx();
        let (nx, ny) = (normals[2 * b], normals[2 * b + 1]);
        [
            field.dn[c] * nx - field.dt[c] * ny,
            field.dn[c] * ny + field.dt[c] * nx,
        ]
    });
    let inv = geometry.inv[p];
    let g = |r: usize, col: usize| du[0][r] * inv[0][col] + du[1][r] * inv[1][col];
    Sym2::new(g(0, 0), g(1, 1), 0.5 * (g(0, 1) + g(1, 0)))
}

/// `ε̄⁺` of every pair into `out`, in parallel over pairs, -1 where the pair
/// does not exist: what the explicit steps need of [`PairField::evaluate`]
/// (the same values, bit for bit), without storing strains and stresses.
///
/// Each block of 126 pairs (whole triangles) runs in two loops: the first
/// reads each triangle's three contacts once and forms its three pairs'
/// linear forms of their forces and moves; the second finishes the stresses
/// and [`equivalent_plus`] on those contiguous values, a loop without
/// gathers or branches that the compiler turns into vector instructions
/// (the same operations in the same order, so the same bits as one pair at
/// a time).
pub fn peak_equivalent_strains_into(inputs: PairInputs, out: &mut Vec<f64>) {
    use rayon::prelude::*;
    out.resize(inputs.lattice.pairs.len(), 0.0);
    let constants = PairConstants::of(&inputs);
    // Work items of whole blocks, so that every block but the last holds
    // whole triangles.
    let size = share(out.len(), 1024).next_multiple_of(BLOCK);
    out.par_chunks_mut(size).enumerate().for_each(|(k, chunk)| {
        let mut forms = PairForms::new();
        for (b, block) in chunk.chunks_mut(BLOCK).enumerate() {
            forms.gather(&inputs, k * size + b * BLOCK, block.len());
            simd::dispatch(|| forms.peak_equivalent_into(constants, inputs.elastic.young, block));
        }
    });
}

/// Pairs a block of [`peak_equivalent_strains_into`] (whole triangles).
const BLOCK: usize = 126;

/// A block of pairs' linear forms of their contacts' values (see
/// [`PairGeometry::weights`]): `Σ w_nn·(N, T)`, `Σ w_nt·(N, T)`,
/// `tr ε = Σ w_tr·(δn, δt)`, the mean damage, and whether the pair exists.
struct PairForms {
    len: usize,
    normal: [f64; BLOCK],
    shear: [f64; BLOCK],
    trace: [f64; BLOCK],
    damage: [f64; BLOCK],
    exists: [bool; BLOCK],
}

impl PairForms {
    /// Empty buffers, filled by [`Self::gather`].
    fn new() -> Self {
        Self {
            len: 0,
            normal: [0.0; BLOCK],
            shear: [0.0; BLOCK],
            trace: [0.0; BLOCK],
            damage: [0.0; BLOCK],
            exists: [false; BLOCK],
        }
    }

    /// The forms of the `len` pairs from `first`, whole triangles.
    #[inline(always)]
    fn gather(&mut self, inputs: &PairInputs, first: usize, len: usize) {
        self.len = len;
        let out = self;
        let pairs = &inputs.lattice.pairs.contacts[first..first + len];
        let weights = &inputs.geometry.weights[first..first + len];
        let values = ContactValues::of(inputs);
        let mut put = |l: usize, f: [f64; 4], exists: bool| {
            out.normal[l] = f[0];
            out.shear[l] = f[1];
            out.trace[l] = f[2];
            out.damage[l] = f[3];
            out.exists[l] = exists;
        };
        // Each contact of a triangle read once for its three pairs.
        debug_assert!(
            first.is_multiple_of(3) && len.is_multiple_of(3),
            "blocks of whole triangles"
        );
        let triangles = pairs.chunks_exact(3).zip(weights.chunks_exact(3));
        for (t, (tri, w)) in triangles.enumerate() {
            let (ab, ab_broken) = values.record(tri[0][0]);
            let (bc, bc_broken) = values.record(tri[1][1]);
            let (ca, ca_broken) = values.record(tri[0][1]);
            put(
                3 * t,
                linear_forms(&ab, &ca, &w[0]),
                !ab_broken && !ca_broken,
            );
            put(
                3 * t + 1,
                linear_forms(&ab, &bc, &w[1]),
                !ab_broken && !bc_broken,
            );
            put(
                3 * t + 2,
                linear_forms(&bc, &ca, &w[2]),
                !bc_broken && !ca_broken,
            );
        }
    }

    /// `ε̄⁺` of each pair into `out` (-1 where it does not exist).
    #[inline(always)]
    fn peak_equivalent_into(&self, constants: PairConstants, young: f64, out: &mut [f64]) {
        let n = self.len;
        let (normal, shear) = (&self.normal[..n], &self.shear[..n]);
        let (trace, damage, exists) = (&self.trace[..n], &self.damage[..n], &self.exists[..n]);
        for l in 0..n {
            let stress = finish_stress(constants, [normal[l], shear[l], trace[l], damage[l]]);
            let e = equivalent_plus(&stress, damage[l], young);
            out[l] = if exists[l] { e } else { -1.0 };
        }
    }
}

/// The contacts' values the pair stresses read, as slices of one length
/// (so that an index is checked once for all of them).
#[derive(Copy, Clone)]
struct ContactValues<'a> {
    normal: &'a [f64],
    shear: &'a [f64],
    dn: &'a [f64],
    dt: &'a [f64],
    damage: &'a [f64],
    broken: &'a [bool],
}

impl<'a> ContactValues<'a> {
    #[inline(always)]
    fn of(inputs: &PairInputs<'a>) -> Self {
        let PairInputs {
            damage,
            broken,
            field,
            ..
        } = *inputs;
        let n = field.normal.len();
        Self {
            normal: &field.normal[..n],
            shear: &field.shear[..n],
            dn: &field.dn[..n],
            dt: &field.dt[..n],
            damage: &damage[..n],
            broken: &broken[..n],
        }
    }

    /// Contact `c`'s `(N, T, δn, δt, D)` and whether it is broken.
    #[inline(always)]
    fn record(&self, c: ContactId) -> (ContactRecord, bool) {
        let c = c.idx();
        (
            [
                self.normal[c],
                self.shear[c],
                self.dn[c],
                self.dt[c],
                self.damage[c],
            ],
            self.broken[c],
        )
    }

    /// The pair `[c1, c2]`'s [`linear_forms`].
    #[inline(always)]
    fn linear_forms(&self, pair: [ContactId; 2], weights: &[[f64; 4]; 3]) -> [f64; 4] {
        linear_forms(&self.record(pair[0]).0, &self.record(pair[1]).0, weights)
    }
}

/// A contact's `(N, T, δn, δt, D)`.
type ContactRecord = [f64; 5];

/// The linear forms of a pair whose contacts have the records `r1`, `r2`
/// by its `weights`, and its mean damage: `[Σ w_nn·(N, T), Σ w_nt·(N, T),
/// Σ w_tr·(δn, δt), D_pair]`.
#[inline(always)]
fn linear_forms(r1: &ContactRecord, r2: &ContactRecord, weights: &[[f64; 4]; 3]) -> [f64; 4] {
    let [wn, wt, wtr] = weights;
    let forces = [r1[0], r1[1], r2[0], r2[1]];
    let moves = [r1[2], r1[3], r2[2], r2[3]];
    let form = |w: &[f64; 4], x: &[f64; 4]| w[0] * x[0] + w[1] * x[1] + w[2] * x[2] + w[3] * x[3];
    [
        form(wn, &forces),
        form(wt, &forces),
        form(wtr, &moves),
        0.5 * (r1[4] + r2[4]),
    ]
}

/// The stress (cut frame, Pa) of a pair from its [`linear_forms`].
#[inline(always)]
fn finish_stress(constants: PairConstants, [normal, shear, trace, d_pair]: [f64; 4]) -> Sym2 {
    let PairConstants { area, bulk } = constants;
    let s_nn = -normal / area;
    let s_nt = -shear / area;
    let s_tt = bulk * (1.0 - d_pair) * trace - s_nn;
    Sym2::new(s_nn, s_tt, s_nt)
}

/// Mean of `value(p)` over the pairs `p` of contact `c` where it is `Some`
/// (0 when there is none): the average of pair strains on a contact.
#[inline]
pub fn mean_over_pairs(
    lattice: &Lattice,
    c: ContactId,
    value: impl Fn(usize) -> Option<f64>,
) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for p in lattice.pairs_of(c) {
        if let Some(v) = value(p.idx()) {
            sum += v;
            n += 1;
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        0.0
    }
}

/// Equivalent strains of a pair (eq. 11) with stress `stress` and damage
/// `d_pair` at the peak (`ε̄⁺`, from the positive principal stresses) and at
/// the opposite load (`ε̄⁻`, from the positive parts of the negated principal
/// stresses): `ε̄ = sqrt(<σ_I>+² + <σ_II>+²) / (E0 (1 - D_pair))`.
#[inline]
pub fn equivalent_strains(stress: &Sym2, d_pair: f64, young: f64) -> [f64; 2] {
    let (first, second) = stress.principal_values();
    let modulus = young * (1.0 - d_pair).max(MIN_STIFFNESS_FACTOR);
    [
        positive_norm(first, second) / modulus,
        positive_norm(-second, -first) / modulus,
    ]
}

/// `ε̄⁺` alone, the first of [`equivalent_strains`] (the same bits).
#[inline]
pub fn equivalent_plus(stress: &Sym2, d_pair: f64, young: f64) -> f64 {
    let (first, second) = stress.principal_values();
    let modulus = young * (1.0 - d_pair).max(MIN_STIFFNESS_FACTOR);
    positive_norm(first, second) / modulus
}

/// `sqrt(<a>+² + <b>+²)`.
#[inline]
fn positive_norm(a: f64, b: f64) -> f64 {
    (a.max(0.0).powi(2) + b.max(0.0).powi(2)).sqrt()
}

/// Smallest `1 - D` used to divide by in the equivalent strain, so that a
/// fully damaged pair gives a finite value.
pub const MIN_STIFFNESS_FACTOR: f64 = 1e-9;

/// Equivalent strains of every contact: the mean of `ε̄⁺` and `ε̄⁻` over the
/// existing pairs that contain it (at most 4). Contacts with no existing
/// pair get 0.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactStrains {
    /// Peak-side equivalent strain ε̄⁺ of each contact.
    pub plus: Vec<f64>,
    /// Opposite-side equivalent strain ε̄⁻ of each contact.
    pub minus: Vec<f64>,
}

impl ContactStrains {
    /// Averages the pairs' equivalent strains on the contacts.
    pub fn average(lattice: &Lattice, pairs: &PairField) -> Self {
        let mut out = Self::default();
        out.average_into(lattice, pairs);
        out
    }

    /// [`Self::average`] into these buffers, in parallel over contacts.
    pub fn average_into(&mut self, lattice: &Lattice, pairs: &PairField) {
        use rayon::prelude::*;
        let nc = lattice.contacts.len();
        self.plus.resize(nc, 0.0);
        self.minus.resize(nc, 0.0);
        self.plus
            .par_iter_mut()
            .zip(self.minus.par_iter_mut())
            .enumerate()
            .with_min_len(share(nc, 512))
            .for_each(|(c, (plus, minus))| {
                let c = ContactId::from_usize(c);
                let exists = |p: usize| pairs.exists[p];
                *plus = mean_over_pairs(lattice, c, |p| exists(p).then(|| pairs.equivalent[p][0]));
                *minus = mean_over_pairs(lattice, c, |p| exists(p).then(|| pairs.equivalent[p][1]));
            });
    }
}

/// Stress tensor of contact `c`: the mean of its existing pairs' stresses, Pa.
pub fn contact_stress(lattice: &Lattice, pairs: &PairField, c: ContactId) -> Option<Sym2> {
    let (mut sum, mut n) = (Sym2::default(), 0usize);
    for p in lattice.pairs_of(c) {
        if pairs.exists[p.idx()] {
            sum = sum + pairs.stress[p.idx()];
            n += 1;
        }
    }
    (n > 0).then(|| sum * (1.0 / n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_steps_peak_strains_are_the_pair_fields_bit_for_bit() {
        // A plate with a fixed pseudo-random field (Weyl sequence, values in
        // [-1, 1)), damage in [0, 1) and every 13th contact broken; more
        // pairs than one block, and a last block that is not full.
        let lattice = Lattice::rectangle(&crate::lattice::PlateSpec {
            width: 0.04,
            height: 0.03,
            diameter: 0.002,
        })
        .unwrap();
        let noise = |k: usize| ((k as f64 * 0.618_033_988_749_894_9).fract() - 0.5) * 2.0;
        let nc = lattice.contacts.len();
        let values = |shift: usize, scale: f64| -> Vec<f64> {
            (0..nc).map(|c| scale * noise(c + shift * nc)).collect()
        };
        let field = ContactField {
            dn: values(0, 1e-6),
            dt: values(1, 1e-6),
            normal: values(2, 50.0),
            shear: values(3, 20.0),
        };
        let damage: Vec<f64> = (0..nc).map(|c| noise(c + 4 * nc).abs()).collect();
        let broken: Vec<bool> = (0..nc).map(|c| c % 13 == 0).collect();
        let geometry = PairGeometry::new(&lattice);
        let inputs = PairInputs {
            lattice: &lattice,
            geometry: &geometry,
            elastic: Elastic {
                young: 30e9,
                poisson: 0.2,
            },
            thickness: 0.05,
            damage: &damage,
            broken: &broken,
            field: &field,
        };
        let np = lattice.pairs.len();
        assert!(np > 2 * BLOCK && !np.is_multiple_of(BLOCK), "{np} pairs");
        let full = PairField::evaluate(inputs);
        let mut plus = Vec::new();
        peak_equivalent_strains_into(inputs, &mut plus);
        assert_eq!(plus.len(), np);
        let (mut existing, mut positive) = (0, 0);
        for p in 0..np {
            if full.exists[p] {
                existing += 1;
                positive += usize::from(plus[p] > 0.0);
                assert_eq!(
                    plus[p].to_bits(),
                    full.equivalent[p][0].to_bits(),
                    "pair {p}"
                );
            } else {
                assert_eq!(plus[p], -1.0, "pair {p}");
            }
        }
        assert!(
            existing < np && positive > np / 4,
            "{existing} {positive} of {np}"
        );
    }

    #[test]
    fn equivalent_strains_by_hand() {
        let (young, d) = (30e9, 0.25);
        let modulus = young * (1.0 - d);
        // Biaxial tension 3 and 1 MPa (principal), rotated by a shear:
        // σ = [[2, 1], [1, 2]] MPa has principal values 3 and 1.
        let both = Sym2::new(2e6, 2e6, 1e6);
        let [plus, minus] = equivalent_strains(&both, d, young);
        assert_relative_eq!(plus, 10f64.sqrt() * 1e6 / modulus, max_relative = 1e-15);
        assert_eq!(minus, 0.0);
        // Tension 3, compression -1: only 3 counts at the peak, only 1 at
        // the opposite load. σ = [[1, 2], [2, 1]] MPa.
        let mixed = Sym2::new(1e6, 1e6, 2e6);
        let [plus, minus] = equivalent_strains(&mixed, d, young);
        assert_relative_eq!(plus, 3e6 / modulus, max_relative = 1e-15);
        assert_relative_eq!(minus, 1e6 / modulus, max_relative = 1e-15);
        // Biaxial compression -2 and -4: nothing at the peak, sqrt(20) opposite.
        let compression = Sym2::new(-3e6, -3e6, 1e6);
        let [plus, minus] = equivalent_strains(&compression, d, young);
        assert_eq!(plus, 0.0);
        assert_relative_eq!(minus, 20f64.sqrt() * 1e6 / modulus, max_relative = 1e-15);
        // The peak side alone is the same bits.
        for s in [both, mixed, compression] {
            assert_eq!(
                equivalent_plus(&s, d, young).to_bits(),
                equivalent_strains(&s, d, young)[0].to_bits()
            );
        }
    }
}
