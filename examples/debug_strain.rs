use demfat::case::Case;
use demfat::model::Model;
use demfat::solver::quasi_static::QuasiStatic;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let case = Case::from_file(std::path::Path::new(&path)).unwrap();
    let model = Model::from_case(&case).unwrap();
    let mut solver = QuasiStatic::new(&model.lattice, model.dofs(&case)).unwrap();
    let st = model.initial_state();
    let peak = model.evaluate(&mut solver, &st).unwrap();
    let e0 = case.loading.amplitude;
    let l = &model.lattice;
    // pairs near the centre
    for (p, apex) in l.pairs.apex.iter().enumerate() {
        let (x, y) = (l.particles.x[apex.idx()], l.particles.y[apex.idx()]);
        if (x - 0.04).abs() < 0.0021 && (y - 0.059).abs() < 0.0018 {
            let s = peak.pairs.stress[p]; let e = peak.pairs.strain[p];
            println!("apex ({x:.4},{y:.4}) sxx {:.4e} syy {:.4e} sxy {:.3e} | exx {:.5e} eyy {:.5e} exy {:.2e} eq {:.5}", s.xx, s.yy, s.xy, e.xx/e0, e.yy/e0, e.xy/e0, peak.pairs.equivalent_strains(p, 30e9).0/e0);
        }
    }
    // row profile of eq strain along the mid row
    let mut row: Vec<(f64,f64)> = (0..l.contacts.len()).filter_map(|c| { let m = l.midpoint(demfat::ids::ContactId(c as u32)); ((m[1]-0.0595).abs()<0.0008).then(|| (m[0], peak.strains.plus[c]/e0)) }).collect();
    row.sort_by(|a,b| a.0.partial_cmp(&b.0).unwrap());
    for (x, e) in row.iter().step_by(4) { print!("{:.1}:{:.4} ", x*1000.0, e); }
    println!();
    let col: Vec<(f64,f64)> = { let mut v: Vec<(f64,f64)> = (0..l.contacts.len()).filter_map(|c| { let m = l.midpoint(demfat::ids::ContactId(c as u32)); ((m[0]-0.04).abs()<0.0006).then(|| (m[1], peak.strains.plus[c]/e0)) }).collect(); v.sort_by(|a,b| a.0.partial_cmp(&b.0).unwrap()); v };
    for (y, e) in col.iter().step_by(6) { print!("{:.1}:{:.4} ", y*1000.0, e); }
    println!();
}
