//! Solves of the centre-cracked plate (80 x 120 mm, a0 = 5 mm) at the
//! diameter given in mm: lattice counts, symbolic and numeric factorisation
//! times, nnz(L), then the factorisation updates: their budget and the
//! cost of updates with 1 to 280 contacts changed near a crack tip. Run under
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
    let case = demfat::studies::validate::centre_cracked_plate(0.005, d * 1e-3);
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
    let peak = demfat::drive::quasi_static::solve_peak(&model, &mut solver, &state).expect("solve");
    let t_eval = t.elapsed();
    // Two more solves of the same state: the steady cost of one.
    let t = Instant::now();
    for _ in 0..2 {
        demfat::drive::quasi_static::solve_peak(&model, &mut solver, &state).expect("solve");
    }
    let t_again = t.elapsed() / 2;
    let tm = solver.timings;
    // Factorisation updates: for k contacts changed, the nearest to the
    // right crack tip (as a cycle's events change them), a solve that
    // factorises the old K, then the solve of the changed K (an update
    // unless over the budget).
    let lattice = &model.lattice;
    let np = lattice.particles.len() as f64;
    let centre = |v: &[f64]| v.iter().sum::<f64>() / np;
    let tip = [
        centre(&lattice.particles.x) + 0.005,
        centre(&lattice.particles.y),
    ];
    let mut near: Vec<(f64, usize)> = (0..lattice.contacts.len())
        .map(|c| {
            let (i, j) = (lattice.contacts.i[c].idx(), lattice.contacts.j[c].idx());
            let x = 0.5 * (lattice.particles.x[i] + lattice.particles.x[j]) - tip[0];
            let y = 0.5 * (lattice.particles.y[i] + lattice.particles.y[j]) - tip[1];
            (x * x + y * y, c)
        })
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut t_factor = 0.0;
    let mut t_updates = Vec::new();
    for k in [1, 8, 70, 140, 280] {
        solver.set_reuse(Some(demfat::solver::quasi_static::Reuse::updates()));
        let mut factors = state.stiffness_factors();
        let t = Instant::now();
        solver.solve(lattice, &model.law, &factors).expect("solve");
        t_factor = t.elapsed().as_secs_f64();
        let before = solver.factorisations;
        for &(_, c) in &near[..k] {
            factors[c] *= 0.5;
        }
        let t = Instant::now();
        solver.solve(lattice, &model.law, &factors).expect("solve");
        t_updates.push(format!(
            "{k}: {:.3} s{}",
            t.elapsed().as_secs_f64(),
            if solver.factorisations > before {
                " (refactorised)"
            } else {
                ""
            }
        ));
    }
    println!(
        "solve that factorises {t_factor:.3} s; update budget {:.2e} multiply-adds; updated solves with contacts changed near a tip {}",
        solver.update_budget(),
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
