//! Times the explicit passes separately on the article's plate (d = 2 mm)
//! for 200 steps on one thread: motion (contact forces + integration), pair
//! stresses, contact averages and Y increments.
//!
//! `cargo run --release --example explicit_profile`
use std::time::{Duration, Instant};

use demfat::drive::explicit::integrator::{Damping, Dynamics, LoadHistory};
use demfat::laws::pairs::{ContactStrains, PairField};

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
        let (mut t_motion, mut t_pairs, mut t_avg, mut t_y) = (Duration::ZERO, Duration::ZERO, Duration::ZERO, Duration::ZERO);
        let mut pairs = PairField::default();
        let mut strains = ContactStrains::default();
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
            let t = Instant::now();
            pairs.evaluate_into(model.pair_inputs(&state, &d.field));
            t_pairs += t.elapsed();
            let t = Instant::now();
            strains.average_into(&model.lattice, &pairs);
            t_avg += t.elapsed();
            let t = Instant::now();
            for c in 0..y.len() {
                let e = model.l2r.strain_power(strains.plus[c]);
                if e > prev[c] {
                    y[c] += model.l2r.rise_of_powers(prev[c], e);
                    dmg[c] = anchors[c].damage_at(&near, &model.l2r, y[c]);
                }
                prev[c] = e;
            }
            t_y += t.elapsed();
        }
        // The equivalent strains alone, from the stored pair stresses (no gathers).
        let t = Instant::now();
        let mut sum = 0.0;
        for _ in 0..200 {
            for p in 0..pairs.stress.len() {
                let [a, b] = demfat::laws::pairs::equivalent_strains(&pairs.stress[p], pairs.damage[p], model.elastic.young);
                sum += a + b;
            }
        }
        let t_eq = t.elapsed();
        std::hint::black_box(sum);
        // The steps' kernel: ε̄⁺ of the pairs alone, then the contact means.
        let mut eq = Vec::new();
        let t = Instant::now();
        for _ in 0..200 {
            demfat::laws::pairs::peak_equivalent_strains_into(model.pair_inputs(&state, &d.field), &mut eq);
        }
        let t_lean = t.elapsed();
        let t = Instant::now();
        let mut sum = 0.0;
        for _ in 0..200 {
            for c in 0..factors.len() {
                sum += demfat::laws::pairs::mean_over_pairs(&model.lattice, demfat::lattice::ids::ContactId::from_usize(c), |p| (eq[p] >= 0.0).then_some(eq[p]));
            }
        }
        let t_means = t.elapsed();
        std::hint::black_box(sum);
        let t = Instant::now();
        let mut sum = 0.0;
        for k in 0..200 {
            for c in 0..factors.len() {
                sum += model.l2r.damage(1e-3 * (1.0 + (c + k) as f64 * 1e-6));
            }
        }
        let t_pow = t.elapsed();
        std::hint::black_box(sum);
        // The same D from an anchor at Y = 1e-3 (the steps' way).
        let anchor = demfat::laws::damage::Anchor::at(&model.l2r, 1e-3);
        let t = Instant::now();
        let mut sum = 0.0;
        for k in 0..200 {
            for c in 0..factors.len() {
                sum += near.damage(&anchor, 1e-3 * (1.0 + (c + k) as f64 * 1e-7)).unwrap_or(0.0);
            }
        }
        let t_series = t.elapsed();
        std::hint::black_box(sum);
        let per = |x: Duration| x.as_secs_f64() / 200.0 * 1e6;
        println!("steps' kernel: pair ε̄⁺ alone {:.0} µs, contact means {:.0} µs; D(Y) of every contact {:.0} µs closed form, {:.0} µs from an anchor", per(t_lean), per(t_means), per(t_pow), per(t_series));
        println!("of the pairs, the equivalent strains alone: {:.0} µs", per(t_eq));
        println!("per step, 1 thread: motion {:.0} µs, pairs {:.0} µs, contact averages {:.0} µs, Y and D {:.0} µs", per(t_motion), per(t_pairs), per(t_avg), per(t_y));
        std::hint::black_box(&dmg);
    });
}
