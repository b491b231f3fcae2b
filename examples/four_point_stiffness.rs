//! The bundled four-point bending beam reported as AASHTO T 321 does: the
//! flexural stiffness S(N) from the head force and the midspan deflection
//! relative to the supports, S_50, the cycle at S/S_50 = 0.5 and the failure
//! point (the peak of S × N), with their figure:
//! `cargo run --release --example four_point_stiffness -- [DIR]` writes
//! `four_point_stiffness.png` and `.svg` in DIR
//! (default `out/four_point`).
use demfat::io::plot::chart::{Chart, Legend, Mark, Series};
use demfat::studies::flexural::{failure_point, flexural_stiffness, Beam};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/four_point".into());
    let case = demfat::Case::from_file(std::path::Path::new("cases/four_point_bending.toml"))?;
    let result = demfat::studies::fixtures::simulate(&case)?;
    // T 321's beam: span 357 mm, loads at its third points, 63 × 50 mm.
    let beam = Beam {
        span: 0.357,
        a: 0.119,
        width: 0.063,
        height: 0.050,
    };
    let s = flexural_stiffness(
        &case,
        &result.history,
        beam,
        [
            "deflection_mid_m",
            "deflection_left_m",
            "deflection_right_m",
        ],
    )?;
    let initial = s.first().map_or(f64::NAN, |p| p.1);
    let s50 = s
        .iter()
        .take_while(|p| p.0 <= 50.0)
        .last()
        .map_or(f64::NAN, |p| p.1);
    let half = s.windows(2).find(|w| w[1].1 <= 0.5 * s50).map(|w| {
        let f = (0.5 * s50 - w[0].1) / (w[1].1 - w[0].1);
        w[0].0 + f * (w[1].0 - w[0].0)
    });
    let (n_f, peak) = failure_point(&s).ok_or("no cycle after 0")?;
    println!("S at cycle 0: {:.4} GPa", initial / 1e9);
    println!("S_50: {:.4} GPa", s50 / 1e9);
    match half {
        Some(n) => println!("S/S_50 = 0.5 at N = {n:.1}"),
        None => println!("S/S_50 stays above 0.5"),
    }
    println!("failure point (peak of S x N): N = {n_f}, S x N = {peak:.4e} Pa");
    let chart = Chart {
        title: "Four-point bending: flexural stiffness (AASHTO T 321)".into(),
        x_label: "cycles N".into(),
        y_label: "S / S_50 and (S N) / its peak (-)".into(),
        series: vec![
            Series {
                name: "S / S_50".into(),
                points: s.iter().map(|&(n, v)| (n, v / s50)).collect(),
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                name: "S N / peak".into(),
                points: s.iter().map(|&(n, v)| (n, n * v / peak)).collect(),
                mark: Mark::Dashed,
                colour: 1,
            },
            Series {
                name: "failure point (peak of S N)".into(),
                points: vec![(n_f, 1.0)],
                mark: Mark::Points,
                colour: 3,
            },
        ],
        log: (false, false),
        legend: Legend::LowerRight,
    };
    std::fs::create_dir_all(&dir)?;
    for f in chart.write(&std::path::Path::new(&dir).join("four_point_stiffness"))? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
