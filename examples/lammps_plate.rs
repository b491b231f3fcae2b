//! Writes the article's plate (d = 2 mm, the explicit bench's lattice) as a
//! LAMMPS data file: one atom per disc (its mass), one harmonic bond per
//! contact (`K = kn / 2`, LAMMPS' `E = K (r - r0)²`, r0 = d), for the
//! side-by-side benchmark `benches/side_by_side.sh`.
//!
//! `cargo run --release --example lammps_plate -- OUT.data`

use std::fmt::Write as _;

use demfat::drive::explicit::integrator::disc_mass;

fn main() {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: lammps_plate OUT.data");
        std::process::exit(2);
    };
    let case = demfat::studies::validate::strain_plate();
    let model = demfat::model::Model::from_case(&case).expect("the bundled plate");
    let l = &model.lattice;
    let (np, nc) = (l.particles.x.len(), l.contacts.len());
    let (mass, _) = disc_mass(2400.0, l.radius(), model.thickness);
    let (x0, x1) = bounds(&l.particles.x, l.diameter);
    let (y0, y1) = bounds(&l.particles.y, l.diameter);
    let mut s = String::new();
    writeln!(
        s,
        "demfat article plate: {np} discs, {nc} contacts (SI units)"
    )
    .unwrap();
    writeln!(s, "\n{np} atoms\n{nc} bonds\n1 atom types\n1 bond types\n").unwrap();
    writeln!(
        s,
        "{x0} {x1} xlo xhi\n{y0} {y1} ylo yhi\n-0.001 0.001 zlo zhi"
    )
    .unwrap();
    writeln!(s, "\nMasses\n\n1 {mass}").unwrap();
    writeln!(
        s,
        "\nBond Coeffs\n\n1 {} {}",
        0.5 * model.law.springs.kn,
        l.diameter
    )
    .unwrap();
    writeln!(s, "\nAtoms # bond\n").unwrap();
    for p in 0..np {
        writeln!(
            s,
            "{} 1 1 {} {} 0",
            p + 1,
            l.particles.x[p],
            l.particles.y[p]
        )
        .unwrap();
    }
    writeln!(s, "\nBonds\n").unwrap();
    for c in 0..nc {
        let (i, j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
        writeln!(s, "{} 1 {} {}", c + 1, i + 1, j + 1).unwrap();
    }
    if let Err(e) = std::fs::write(&out, s) {
        eprintln!("error: cannot write {out}: {e}");
        std::process::exit(1);
    }
    println!(
        "{out}: {np} atoms, {nc} bonds, mass {mass:.4e} kg, K {:.4e} N/m",
        0.5 * model.law.springs.kn
    );
}

/// The box along one axis: the centres' range and a diameter's margin.
fn bounds(v: &[f64], d: f64) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo - d, hi + d)
}
