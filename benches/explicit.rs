//! Benchmarks of the explicit dynamic mode on the article's plate
//! (d = 2 mm, 2726 discs, 7961 contacts, 15 690 pairs): one time step with
//! the damage evaluated (forces, gathering, integration, pair stresses,
//! equivalent strains, Y increments), on 1 and 2 threads; the motion alone
//! (on the lattice's grid, and by the general step that takes any
//! lattice), and with the damage schedule's look at the forces.
//!
//! `cargo bench --bench explicit`. Steps per second = 100 / the time shown.

use criterion::{criterion_group, criterion_main, Criterion};
use demfat::drive::explicit::integrator::{Damping, Dynamics, LoadHistory};
use demfat::drive::explicit::DamageTracker;
use demfat::model::Model;
use demfat::solver::quasi_static::QuasiStatic;
use demfat::studies::validate::strain_plate;

fn steps(c: &mut Criterion) {
    let case = strain_plate();
    let model = Model::from_case(&case).unwrap();
    let mut qs = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let mut state = model.initial_state();
    let peak = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
    let dt = demfat::drive::explicit::DEFAULT_SAFETY
        * demfat::drive::explicit::critical_step(&model, 2400.0);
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
    let mut g = c.benchmark_group("explicit d=2mm, 100 steps");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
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
        let mut tracker = DamageTracker::new(&model, &state);
        g.bench_function(format!("{threads} thread(s), damage every step"), |b| {
            b.iter(|| {
                pool.install(|| {
                    for _ in 0..100 {
                        d.step(&model.lattice, &model.law, tracker.factors());
                        tracker.update(&model, &mut state, &d, true, false);
                    }
                })
            })
        });
        // Mid-run: every contact at D = 0.25 (about the article plate's mean
        // after its first cycle), so that a step raises Y by a small fraction
        // of itself, as in every cycle after the first.
        let mut damaged = model.initial_state();
        for c in 0..damaged.y.len() {
            damaged.set_y(&model.l2r, c, model.l2r.y_of_damage(0.25));
        }
        let mut mid = DamageTracker::new(&model, &damaged);
        g.bench_function(
            format!("{threads} thread(s), damage every step, D = 0.25"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        for _ in 0..100 {
                            d.step(&model.lattice, &model.law, mid.factors());
                            mid.update(&model, &mut damaged, &d, true, false);
                        }
                    })
                })
            },
        );
        let mut schedule =
            demfat::drive::explicit::schedule::DamageSchedule::new(&model, &peak.field, 0.003);
        // A field to watch from (the benches before may have been skipped).
        d.step(&model.lattice, &model.law, tracker.factors());
        schedule.evaluated(d.field());
        g.bench_function(
            format!("{threads} thread(s), motion and the schedule's look"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        let mut due = 0;
                        for _ in 0..100 {
                            let watch = schedule.watching(&model).expect("evaluated once");
                            let f = tracker.factors();
                            due += usize::from(d.step_watching_schedule(
                                &model.lattice,
                                &model.law,
                                f,
                                &watch,
                            ));
                        }
                        due
                    })
                })
            },
        );
        g.bench_function(format!("{threads} thread(s), motion only"), |b| {
            b.iter(|| {
                pool.install(|| {
                    for _ in 0..100 {
                        d.step(&model.lattice, &model.law, tracker.factors());
                    }
                })
            })
        });
        // The same motion by the step that takes any lattice.
        let mut general = d.clone().with_general_step();
        g.bench_function(
            format!("{threads} thread(s), motion only, general step"),
            |b| {
                b.iter(|| {
                    pool.install(|| {
                        for _ in 0..100 {
                            general.step(&model.lattice, &model.law, tracker.factors());
                        }
                    })
                })
            },
        );
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts this project does
    // not assume (it panics without them once a baseline exists).
    config = Criterion::default().without_plots();
    targets = steps
}
criterion_main!(benches);
