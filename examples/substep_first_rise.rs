//! Quasi-static sub-stepping of the first load rise of a case: the load
//! factor goes 0 -> 1 in N steps, each solved with the damage so far, and
//! every contact adds the Y of its rise of ε̄ (the continuous L2R law, as the
//! explicit mode integrates it). Cycle by cycle, the quasi-static mode holds
//! D over the whole cycle instead; at a crack tip, where ε̄ grows as D grows,
//! the two differ in the first cycles.
//!
//! `cargo run --release --example substep_first_rise -- CASE.toml N`
use demfat::case::Case;
use demfat::model::Model;
use demfat::solver::quasi_static::QuasiStatic;
fn main() {
    let usage = "usage: substep_first_rise CASE.toml SUBSTEPS";
    let case =
        Case::from_file(std::path::Path::new(&std::env::args().nth(1).expect(usage))).unwrap();
    let substeps: usize = std::env::args()
        .nth(2)
        .and_then(|n| n.parse().ok())
        .expect(usage);
    let model = Model::from_case(&case).unwrap();
    let mut qs = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let mut state = model.initial_state();
    let first = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
    let mut prev = vec![0.0; state.y.len()];
    for k in 1..=substeps {
        let lam = k as f64 / substeps as f64;
        let p = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
        for c in 0..state.y.len() {
            if state.broken[c] || state.damage[c] >= 1.0 {
                continue;
            }
            let e = lam * p.strains.plus[c];
            if e > prev[c] {
                let y = state.y[c] + model.l2r.rise(prev[c], e);
                state.set_y(&model.l2r, c, y);
            }
            prev[c] = e;
        }
        let (c, dm) = state
            .damage
            .iter()
            .enumerate()
            .filter(|(c, _)| !state.broken[*c])
            .fold((0, 0.0f64), |a, (c, x)| if *x > a.1 { (c, *x) } else { a });
        let r = demfat::drive::quasi_static::solve_peak(&model, &mut qs, &state).unwrap();
        println!(
            "lam {:.3} Dmax {:.4} at {} stiffness {:.4}",
            lam,
            dm,
            c,
            r.response / first.response
        );
    }
}
