use demfat::drive::explicit::integrator::{Damping, Dynamics, LoadHistory};
use std::time::Instant;
fn main() {
    let threads: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    let scale: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1.0);
    let mut case = demfat::studies::fixtures::strain_plate();
    case.geometry.width *= scale;
    case.geometry.height *= scale;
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
    let nc = model.lattice.contacts.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let steps = (3000.0 * 7961.0 / nc as f64).max(50.0) as usize;
    let best = pool.install(|| {
        for _ in 0..steps {
            d.step(&model.lattice, &model.law, &factors);
        }
        (0..7)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..steps {
                    d.step(&model.lattice, &model.law, &factors);
                }
                t.elapsed().as_secs_f64() / steps as f64
            })
            .fold(f64::MAX, f64::min)
    });
    println!("threads {threads}: motion {:.1} us/step (min of 7)  contacts {nc}  {:.2} ns/contact  checksum {:e}",
        best * 1e6, best * 1e9 / nc as f64, d.u().iter().map(|x| x.abs()).sum::<f64>());
}
