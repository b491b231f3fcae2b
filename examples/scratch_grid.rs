// Probe: the step on a padded hex grid (constant offsets per row parity).
use std::time::Instant;

struct Grid {
    m: usize,
    rows: usize,
    // per orientation (0 right, 1 up-left, 2 up-right): factor per slot, normal
    factor: [Vec<f64>; 3],
    normal: [[f64; 2]; 3],
    im: [Vec<f64>; 3],
}

#[inline(always)]
fn off(o: usize, r: usize, m: usize) -> usize {
    let odd = r % 2;
    match o {
        0 => 1,
        1 => m - 1 + odd,
        _ => m + odd,
    }
}

#[allow(clippy::too_many_arguments)]
fn pass_row(
    g: &Grid,
    r: usize,
    u: &[Vec<f64>; 3],
    v: &[Vec<f64>; 3],
    kn: f64,
    kt: f64,
    cn: f64,
    ct: f64,
    rad: f64,
    fld: &mut [Vec<f64>; 12],
    frc: &mut [Vec<f64>; 9],
) {
    let m = g.m;
    let base = r * m;
    for o in 0..3 {
        let d = off(o, r, m);
        let [nx, ny] = g.normal[o];
        let a = base..base + m;
        let b = base + d..base + d + m;
        let (uxa, uya, tha) = (&u[0][a.clone()], &u[1][a.clone()], &u[2][a.clone()]);
        let (uxb, uyb, thb) = (&u[0][b.clone()], &u[1][b.clone()], &u[2][b.clone()]);
        let (vxa, vya, vta) = (&v[0][a.clone()], &v[1][a.clone()], &v[2][a.clone()]);
        let (vxb, vyb, vtb) = (&v[0][b.clone()], &v[1][b.clone()], &v[2][b.clone()]);
        let f = &g.factor[o][a.clone()];
        let [dn_, dt_, nn_, tt_, ..] = &mut fld[4 * o..4 * o + 4] else {
            unreachable!()
        };
        let (dn_, dt_, nn_, tt_) = (
            &mut dn_[a.clone()],
            &mut dt_[a.clone()],
            &mut nn_[a.clone()],
            &mut tt_[a.clone()],
        );
        let [fx_, fy_, fm_] = &mut frc[3 * o..3 * o + 3] else {
            unreachable!()
        };
        let (fx_, fy_, fm_) = (
            &mut fx_[a.clone()],
            &mut fy_[a.clone()],
            &mut fm_[a.clone()],
        );
        for k in 0..m {
            let (dx, dy) = (uxb[k] - uxa[k], uyb[k] - uya[k]);
            let dn = dx * nx + dy * ny;
            let dt = -dx * ny + dy * nx - rad * (tha[k] + thb[k]);
            let (wx, wy) = (vxb[k] - vxa[k], vyb[k] - vya[k]);
            let vn = wx * nx + wy * ny;
            let vt = -wx * ny + wy * nx - rad * (vta[k] + vtb[k]);
            let s = 1.0 - (1.0 - f[k]);
            let on = if f[k] > 0.0 { 1.0 } else { 0.0 };
            let n = s * kn * dn + on * (cn * vn);
            let t = s * kt * dt + on * (ct * vt);
            dn_[k] = dn;
            dt_[k] = dt;
            nn_[k] = n;
            tt_[k] = t;
            fx_[k] = n * nx - t * ny;
            fy_[k] = n * ny + t * nx;
            fm_[k] = t * rad;
        }
    }
}

fn main() {
    let threads: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let _ = threads;
    let case = demfat::studies::fixtures::strain_plate();
    let model = demfat::model::Model::from_case(&case).unwrap();
    let l = &model.lattice;
    let d = l.diameter;
    let rad = 0.5 * d;
    let rows = l.rows();
    let m = l.row(0).len() + 1; // padding slot
    let slot = |p: usize| {
        let r = l.particles.row[p] as usize;
        let x0 = if r % 2 == 0 { rad } else { d };
        r * m + ((l.particles.x[p] - x0) / d).round() as usize
    };
    let n = (rows + 2) * m;
    let mut g = Grid {
        m,
        rows,
        factor: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        normal: [[1.0, 0.0], [-0.5, 0.75f64.sqrt()], [0.5, 0.75f64.sqrt()]],
        im: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
    };
    let cs = &l.contacts;
    let mut placed = 0;
    for c in 0..cs.len() {
        let (i, j) = (cs.i[c].idx(), cs.j[c].idx());
        let (si, sj) = (slot(i), slot(j));
        let o = (0..3)
            .find(|&o| si + off(o, si / m, m) == sj)
            .expect("grid contact");
        g.factor[o][si] = 1.0;
        placed += 1;
    }
    let (mass, inertia) =
        demfat::drive::explicit::integrator::disc_mass(2400.0, rad, model.thickness);
    for p in 0..l.particles.len() {
        let s = slot(p);
        if l.particles.row[p] as usize > 0 && (l.particles.row[p] as usize) < rows - 1 {
            g.im[0][s] = 1.0 / mass;
            g.im[1][s] = 1.0 / mass;
            g.im[2][s] = 1.0 / inertia;
        }
    }
    let springs = model.law.springs;
    let (kn, kt, cn, ct) = (springs.kn, springs.kt, 0.0295, 0.0295);
    let mut u: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    let mut v: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    // a small imposed strain
    for p in 0..l.particles.len() {
        let s = slot(p);
        u[1][s] = 1e-4 * l.particles.y[p];
        u[0][s] = -3e-5 * l.particles.x[p];
    }
    let mut un: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    let mut vn: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
    let mut fld: [Vec<f64>; 12] = std::array::from_fn(|_| vec![0.0; n]);
    let mut frc: [Vec<f64>; 9] = std::array::from_fn(|_| vec![0.0; n]);
    let dt = 0.8 * demfat::drive::explicit::critical_step(&model, 2400.0);
    let step = |u: &mut [Vec<f64>; 3],
                v: &mut [Vec<f64>; 3],
                un: &mut [Vec<f64>; 3],
                vn: &mut [Vec<f64>; 3],
                fld: &mut [Vec<f64>; 12],
                frc: &mut [Vec<f64>; 9]| {
        for r in 0..g.rows {
            pass_row(&g, r, u, v, kn, kt, cn, ct, rad, fld, frc);
        }
        // per disc: sum and leapfrog, rows 0..rows
        for r in 0..g.rows {
            let base = r * m;
            let a = base..base + m;
            // offsets of the contacts for which row r's discs are j: right from same row (1),
            // up from row r-1 (offsets of row r-1)
            for dof in 0..3 {
                let (f0, f1, f2) = (&frc[3 * 0 + dof], &frc[3 * 1 + dof], &frc[3 * 2 + dof]);
                let sign = if dof == 2 { 1.0 } else { -1.0 };
                let own0 = &f0[a.clone()];
                let own1 = &f1[a.clone()];
                let own2 = &f2[a.clone()];
                let left = &f0[base - 1 + m * (r == 0) as usize..][..m];
                let (dl, dr) = if r > 0 {
                    (off(1, r - 1, m), off(2, r - 1, m))
                } else {
                    (0, 0)
                };
                let below1 = &f1[base + (r == 0) as usize * m - dl..][..m];
                let below2 = &f2[base + (r == 0) as usize * m - dr..][..m];
                let (u0, v0, im) = (
                    &u[dof][a.clone()],
                    &v[dof][a.clone()],
                    &g.im[dof][a.clone()],
                );
                let (u1, v1) = (&mut un[dof][a.clone()], &mut vn[dof][a.clone()]);
                for k in 0..m {
                    let f = own0[k] + own1[k] + own2[k] + sign * (left[k] + below1[k] + below2[k]);
                    let vv = v0[k] + dt * f * im[k];
                    v1[k] = vv;
                    u1[k] = u0[k] + dt * vv;
                }
            }
        }
        std::mem::swap(u, un);
        std::mem::swap(v, vn);
    };
    for _ in 0..2000 {
        step(&mut u, &mut v, &mut un, &mut vn, &mut fld, &mut frc);
    }
    let steps = 3000;
    let best = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..steps {
                step(&mut u, &mut v, &mut un, &mut vn, &mut fld, &mut frc);
            }
            t.elapsed().as_secs_f64() / steps as f64
        })
        .fold(f64::MAX, f64::min);
    println!(
        "grid {rows}x{m} slots {n}, contacts placed {placed}/{}: {:.1} us/step  checksum {:e}",
        cs.len(),
        best * 1e6,
        u[1].iter().map(|x| x.abs()).sum::<f64>()
    );
}
