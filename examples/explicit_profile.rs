//! Times the explicit passes separately on the article's plate (d = 2 mm)
//! for 200 steps on one thread: motion (contact forces + integration), and
//! the damage evaluation of the steps (pair ε̄⁺, contact means, Y and D);
//! then the whole pair field of the peaks. The steps start from rest, so in
//! this first rise the contacts' anchors move often and Y and D cost more
//! than later in a run.
//!
//! `cargo run --release --example explicit_profile`
use std::time::{Duration, Instant};

use demfat::drive::explicit::integrator::{Damping, Dynamics, LoadHistory};
use demfat::laws::pairs::{peak_equivalent_strains_into, ContactStrains, PairField};

fn main() {
    let case = demfat::studies::validate::strain_plate();
    let model = demfat::model::Model::from_case(&case).unwrap();
    let mut qs =
        demfat::solver::quasi_static::QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let state = model.initial_state();
    let peak = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
    let dt = 0.8 * demfat::drive::explicit::critical_step(&model, 2400.0);
    let load = LoadHistory {
        mean: 0.0,
        amplitude: 1.0,
        omega: std::f64::consts::TAU * 25.0,
        turning: None,
    };
    let damping = Damping {
        normal: 0.0295,
        tangential: 0.0295,
    };
    let mut d = Dynamics::new(
        &model.lattice,
        qs.dofs(),
        &peak.u,
        2400.0,
        model.thickness,
        load,
        damping,
        dt,
    );
    let factors = state.stiffness_factors();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let (mut t_motion, mut t_pairs, mut t_avg, mut t_y) =
            (Duration::ZERO, Duration::ZERO, Duration::ZERO, Duration::ZERO);
        let mut plus = Vec::new();
        let mut means = vec![0.0; factors.len()];
        let mut y = vec![0.0; factors.len()];
        let mut prev = vec![0.0; factors.len()];
        let mut dmg = vec![0.0; factors.len()];
        // D as the steps get it: from each contact's anchor (closed form
        // only when the anchor moves).
        let near = model.l2r.near_anchor();
        let mut anchors = vec![demfat::laws::damage::Anchor::default(); factors.len()];
        for _ in 0..200 {
            let t = Instant::now();
            d.step(&model.lattice, &model.law, &factors);
            t_motion += t.elapsed();
            // The steps' damage evaluation: ε̄⁺ of the pairs, their means
            // on the contacts, then Y and D.
            let t = Instant::now();
            peak_equivalent_strains_into(model.pair_inputs(&state, d.field()), &mut plus);
            t_pairs += t.elapsed();
            let t = Instant::now();
            for (c, m) in means.iter_mut().enumerate() {
                *m = model.pair_geometry.mean_of_existing(c, &plus);
            }
            t_avg += t.elapsed();
            let t = Instant::now();
            for c in 0..y.len() {
                let e = model.l2r.strain_power(means[c]);
                if e > prev[c] {
                    y[c] += model.l2r.rise_of_powers(prev[c], e);
                    dmg[c] = anchors[c].damage_at(&near, &model.l2r, y[c]);
                }
                prev[c] = e;
            }
            t_y += t.elapsed();
        }
        // At the peaks: the whole pair field (strains, stresses, both
        // equivalent strains) and its averages on the contacts.
        let (mut pairs, mut strains) = (PairField::default(), ContactStrains::default());
        let t = Instant::now();
        for _ in 0..200 {
            pairs.evaluate_into(model.pair_inputs(&state, d.field()));
            strains.average_into(&model.lattice, &pairs);
        }
        let t_full = t.elapsed();
        std::hint::black_box(&strains);
        // D(Y) of every contact by the closed form, and from an anchor at
        // Y = 1e-3 (the steps' way).
        let t = Instant::now();
        let mut sum = 0.0;
        for k in 0..200 {
            for c in 0..factors.len() {
                sum += model.l2r.damage(1e-3 * (1.0 + (c + k) as f64 * 1e-6));
            }
        }
        let t_pow = t.elapsed();
        std::hint::black_box(sum);
        let anchor = demfat::laws::damage::Anchor::at(&model.l2r, 1e-3);
        let t = Instant::now();
        let mut sum = 0.0;
        for k in 0..200 {
            for c in 0..factors.len() {
                sum += near
                    .damage(&anchor, 1e-3 * (1.0 + (c + k) as f64 * 1e-7))
                    .unwrap_or(0.0);
            }
        }
        let t_series = t.elapsed();
        std::hint::black_box(sum);
        std::hint::black_box(&dmg);
        let per = |x: Duration| x.as_secs_f64() / 200.0 * 1e6;
        println!(
            "per step, 1 thread: motion {:.0} µs; damage: pair ε̄⁺ {:.0} µs, contact means {:.0} µs, Y and D {:.0} µs",
            per(t_motion),
            per(t_pairs),
            per(t_avg),
            per(t_y)
        );
        println!(
            "at a peak: the whole pair field and its contact averages {:.0} µs; D(Y) of every contact {:.0} µs closed form, {:.0} µs from an anchor",
            per(t_full),
            per(t_pow),
            per(t_series)
        );
    });
}
