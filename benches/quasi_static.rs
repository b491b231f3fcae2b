//! Benchmarks of the quasi-static core on the article's plate (d = 2 mm):
//! assembly, numeric factorisation, one cycle, and whole runs.
//!
//! `cargo bench --bench quasi_static` (criterion; results in target/criterion).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use demfat::case::Case;
use demfat::model::Model;
use demfat::solver::quasi_static::{QuasiStatic, Reuse};
use demfat::studies::validate::{simulate, strain_plate, stress_plate};

fn setup(case: &Case) -> (Model, QuasiStatic) {
    let model = Model::from_case(case).unwrap();
    let solver = QuasiStatic::new(&model.lattice, model.dofs(case)).unwrap();
    (model, solver)
}

fn kernels(c: &mut Criterion) {
    let case = strain_plate();
    let (model, mut solver) = setup(&case);
    let state = model.initial_state();
    let factors = state.stiffness_factors();
    let mut g = c.benchmark_group("d=2mm");
    g.bench_function("symbolic analysis (ordering + pattern)", |b| {
        b.iter(|| QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap())
    });
    g.bench_function("assembly", |b| {
        b.iter(|| solver.assemble(&model.lattice, &model.law, black_box(&factors)))
    });
    solver.assemble(&model.lattice, &model.law, &factors);
    g.bench_function("numeric factorisation", |b| {
        b.iter(|| solver.factorize().unwrap())
    });
    g.bench_function("triangular solves", |b| b.iter(|| solver.back_substitute()));
    g.bench_function("one cycle (solve, pairs, damage rates)", |b| {
        b.iter(|| {
            demfat::drive::quasi_static::solve_peak(&model, &mut solver, black_box(&state)).unwrap()
        })
    });
    g.bench_function(
        "solve that factorises (assembly, factorisation, solves)",
        |b| b.iter(|| solver.solve(&model.lattice, &model.law, black_box(&factors))),
    );
    // Factorisation updates: after one factorisation, solves alternate
    // between two stiffnesses that differ from it in two contacts (rank 4
    // correction, every solve an update).
    let mut updating = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    updating.set_reuse(Some(Reuse::updates()));
    updating
        .solve(&model.lattice, &model.law, &factors)
        .unwrap();
    let mut changed = factors.clone();
    let n = changed.len();
    changed[n / 2] = 0.0;
    changed[n / 3] = 0.5;
    let mut toggle = false;
    g.bench_function(
        "solve by a factorisation update (2 contacts changed)",
        |b| {
            b.iter(|| {
                toggle = !toggle;
                let f = if toggle { &changed } else { &factors };
                updating.solve(&model.lattice, &model.law, black_box(f))
            })
        },
    );
    assert_eq!(
        updating.factorisations, 1,
        "every bench solve was an update"
    );
    g.finish();
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("article plate d=2mm");
    g.sample_size(10);
    let mut strain = strain_plate();
    g.bench_function("imposed strain to E/E0=0.5, jumps", |b| {
        b.iter(|| simulate(&strain))
    });
    strain.solver.jump = None;
    g.bench_function("imposed strain to E/E0=0.5, cycle by cycle", |b| {
        b.iter(|| simulate(&strain))
    });
    let mut stress = stress_plate();
    stress.stop.max_cycles = 350;
    g.bench_function("imposed stress, 350 cycles, jumps", |b| {
        b.iter(|| simulate(&stress))
    });
    stress.solver.jump = None;
    g.bench_function("imposed stress, 350 cycles, cycle by cycle", |b| {
        b.iter(|| simulate(&stress))
    });
    g.finish();
}

fn crack_growth(c: &mut Criterion) {
    let mut g = c.benchmark_group("centre-cracked plate d=2mm");
    g.sample_size(10);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/centre_crack_a0_5mm.toml"
    );
    let case = Case::from_file(std::path::Path::new(path)).unwrap();
    g.bench_function("a0 = 5 mm to a = 30 mm, jumps", |b| {
        b.iter(|| simulate(&case))
    });
    g.finish();
}

fn histories(c: &mut Criterion) {
    let mut g = c.benchmark_group("load history d=2mm");
    g.sample_size(10);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/block_programme_plate.toml"
    );
    let case = Case::from_file(std::path::Path::new(path)).unwrap();
    g.bench_function("1000 blocks, 10^6 cycles, jumps", |b| {
        b.iter(|| simulate(&case))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts this project does
    // not assume (it panics without them once a baseline exists).
    config = Criterion::default().without_plots();
    targets = kernels, runs, crack_growth, histories
}
criterion_main!(benches);
