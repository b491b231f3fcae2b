//! Solves of the centre-cracked plate (80 x 120 mm, a0 = 5 mm) at the
//! diameter given in mm: lattice counts, symbolic and numeric factorisation
//! times, nnz(L), then the factorisation updates: column budget and the
//! cost of updates with 1, 2, 4 and 8 contacts changed. Run under
//! `/usr/bin/time -v` for the peak memory.
//!
//! `cargo run --release --example scale_probe -- 0.5 [auto|whole|halves]`
use std::time::Instant;

fn main() {
    let d: f64 = std::env::args()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .expect("usage: scale_probe DIAMETER_MM [auto|whole|halves]");
    let split = match std::env::args().nth(2).as_deref() {
        None | Some("auto") => demfat::solver::quasi_static::Split::Auto,
        Some("whole") => demfat::solver::quasi_static::Split::Whole,
        Some("halves") => demfat::solver::quasi_static::Split::Halves,
        Some(other) => panic!("unknown split {other}"),
    };
    let case = demfat::validate::centre_cracked_plate(0.005, d * 1e-3);
    let t = Instant::now();
    let model = demfat::model::Model::from_case(&case).expect("lattice");
    let t_model = t.elapsed();
    let t = Instant::now();
    let mut solver = demfat::solver::quasi_static::QuasiStatic::with_split(
        &model.lattice,
        model.dofs(&case),
        split,
    )
    .expect("analysis");
    let t_symbolic = t.elapsed();
    let state = model.initial_state();
    let t = Instant::now();
    let peak = model.evaluate(&mut solver, &state).expect("solve");
    let t_eval = t.elapsed();
    // Two more solves of the same state: the steady cost of one.
    let t = Instant::now();
    for _ in 0..2 {
        model.evaluate(&mut solver, &state).expect("solve");
    }
    let t_again = t.elapsed() / 2;
    let tm = solver.timings;
    // Factorisation updates: a solve of the same K (it factorises), then
    // solves with 1, 2, 4 and 8 contacts changed (the low-rank correction).
    solver.set_reuse(Some(demfat::solver::quasi_static::Reuse::updates()));
    let mut factors = state.stiffness_factors();
    let t = Instant::now();
    solver
        .solve(&model.lattice, &model.law, &factors)
        .expect("solve");
    let t_factor = t.elapsed();
    let mut t_updates = Vec::new();
    for k in [1, 2, 4, 8] {
        let before = solver.factorisations;
        for c in 0..k {
            let n = factors.len();
            factors[(c * 7919) % n] = 0.5;
        }
        let t = Instant::now();
        solver
            .solve(&model.lattice, &model.law, &factors)
            .expect("solve");
        t_updates.push(format!(
            "{k}: {:.3} s{}",
            t.elapsed().as_secs_f64(),
            if solver.factorisations > before {
                " (refactorised)"
            } else {
                ""
            }
        ));
        factors = state.stiffness_factors();
        solver
            .solve(&model.lattice, &model.law, &factors)
            .expect("solve");
    }
    println!(
        "solve that factorises {:.3} s; column budget {}; updated solves with contacts changed {}",
        t_factor.as_secs_f64(),
        solver.column_budget(),
        t_updates.join(", ")
    );
    println!(
        "d = {d} mm: particles {}, contacts {}, DOF {}, nnz(K) {}, nnz(L) {}, flops {:.3e}, lattice+model {:.2} s, symbolic {:.2} s, assembly {:.3} s, numeric {:.3} s, solve {:.3} s, whole evaluation {:.3} s (again {:.3} s), split {}, platen u {:.4e}",
        model.lattice.particles.len(),
        model.lattice.contacts.len(),
        solver.size(),
        solver.nnz(),
        solver.factor_nnz(),
        solver.factor_flops(),
        t_model.as_secs_f64(),
        t_symbolic.as_secs_f64(),
        tm.assembly.as_secs_f64(),
        tm.factorisation.as_secs_f64(),
        tm.solve.as_secs_f64(),
        t_eval.as_secs_f64(),
        t_again.as_secs_f64(),
        solver.is_split(),
        peak.response
    );
}
