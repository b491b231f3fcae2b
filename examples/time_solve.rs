use demfat::case::Case;
use demfat::model::Model;
use demfat::solver::quasi_static::QuasiStatic;
use std::time::Instant;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let case = Case::from_file(std::path::Path::new(&path)).unwrap();
    let model = Model::from_case(&case).unwrap();
    let t = Instant::now();
    let mut solver = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    println!("setup {:?}", t.elapsed());
    let f = model.initial_state().stiffness_factors();
    for _ in 0..3 {
        let t = Instant::now(); for _ in 0..20 { solver.assemble(&model.lattice, &model.law, &f); } let a = t.elapsed()/20;
        let t = Instant::now(); for _ in 0..20 { solver.factorize().unwrap(); } let b = t.elapsed()/20;
        let t = Instant::now(); for _ in 0..20 { solver.back_substitute(); } let c = t.elapsed()/20;
        let t = Instant::now(); for _ in 0..20 { model.evaluate(&mut solver, &model.initial_state()).unwrap(); } let e = t.elapsed()/20;
        println!("assemble {a:?} factor {b:?} solve {c:?} evaluate {e:?}");
    }
}
