use demfat::case::Case;
use demfat::model::Model;
use demfat::contact::{ContactFrame, gather};
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let case = Case::from_file(std::path::Path::new(&path)).unwrap();
    let model = Model::from_case(&case).unwrap();
    let l = &model.lattice;
    let nu = model.law.springs.lattice_elastic(model.thickness).poisson;
    let e = 1.25e-4;
    let np = l.particles.len();
    let mut u = vec![0.0; 3*np];
    for p in 0..np { u[3*p] = -nu*e*(l.particles.x[p]-0.001); u[3*p+1] = e*(l.particles.y[p]-0.001); }
    let mut g = vec![0.0; 3*np];
    for c in 0..l.contacts.len() {
        let f = ContactFrame{ n: l.contacts.normal(demfat::ids::ContactId(c as u32)), radius: l.radius() };
        let (i,j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
        let gr = model.law.gradient(&f, 0.0, &gather(&u, i, j));
        for k in 0..3 { g[3*i+k] += gr[k]; g[3*j+k] += gr[3+k]; }
    }
    let rows = l.rows() as u32;
    let scale = model.law.springs.kn * l.diameter * e;
    let mut classes = std::collections::BTreeMap::new();
    for p in 0..np {
        let row = l.particles.row[p];
        let x = l.particles.x[p];
        let edge = x < 0.0021 || x > 0.0779;
        let class = format!("{}{}", if row == 0 {"bottom"} else if row == rows-1 {"top"} else {"mid"}, if edge {"-edge"} else {""});
        let ent = classes.entry(class).or_insert([0.0f64;3]);
        for k in 0..3 { ent[k] = f64::max(ent[k], g[3*p+k].abs()/scale * if k==2 {1.0/l.radius()} else {1.0}); }
    }
    for (k, v) in classes { println!("{k}: max |gx| {:.3e} |gy| {:.3e} |m/r| {:.3e} (units of kn d eps)", v[0], v[1], v[2]); }
}
