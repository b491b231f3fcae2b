//! The crack paths of the centre-cracked plate among aggregates over seeds
//! (a0 = 10 mm, d = 2 mm, 1.25 MPa, aggregates of 4-12 mm at 30 %: the
//! `demfat validate --full` case): every rupture's midpoint, run to
//! a = 20 mm (the homogeneous plate's all lie on the row gap, y = 0, and
//! are printed, not drawn). Writes
//! `docs/figures/mesostructure/crack_paths.png` and prints, per seed, the
//! cycles to a = 20 mm and the ruptures off the crack's row gap:
//! `cargo run --release --example crack_paths`.
use demfat::io::plot::chart::{Chart, Legend, Mark, Series};
use demfat::model::Model;
use demfat::studies::validate::{mesostructure::cracked_plate_with_aggregates, simulate};

fn main() -> std::io::Result<()> {
    let mut series = Vec::new();
    for (k, seed) in [None, Some(1), Some(2), Some(3), Some(4)]
        .into_iter()
        .enumerate()
    {
        let mut case = cracked_plate_with_aggregates(seed.unwrap_or(1));
        if seed.is_none() {
            case.mesostructure = None;
        }
        case.stop.crack_length = Some(0.020);
        let model = Model::from_case(&case).map_err(std::io::Error::other)?;
        let gap = model.crack.y(&model.lattice);
        let result = simulate(&case);
        let off = result
            .ruptures
            .iter()
            .filter(|r| (r.y - gap).abs() > 1e-9)
            .count();
        let name = seed.map_or("homogeneous".to_string(), |s| format!("seed {s}"));
        println!(
            "{name}: {} cycles to a = 20 mm, {} ruptures, {off} off the row gap",
            result.cycles(),
            result.ruptures.len()
        );
        if seed.is_none() {
            continue;
        }
        series.push(Series {
            name,
            points: result
                .ruptures
                .iter()
                .map(|r| (r.x * 1e3, (r.y - gap) * 1e3))
                .collect(),
            mark: Mark::Points,
            colour: k,
        });
    }
    let stem = std::path::Path::new("docs/figures/mesostructure/crack_paths");
    Chart {
        title: "Ruptures to a = 20 mm among aggregates (30 %, 4-12 mm), d = 2 mm".into(),
        x_label: "x (mm)".into(),
        y_label: "y from the crack's row gap (mm)".into(),
        series,
        log: (false, false),
        legend: Legend::UpperRight,
    }
    .write(stem)?;
    let _ = std::fs::remove_file(stem.with_extension("svg"));
    println!("wrote {}", stem.with_extension("png").display());
    Ok(())
}
