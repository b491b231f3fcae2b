//! `validation/REPORT.md`: every check of the suite with measured value,
//! theory, tolerance and outcome, and the figures beside it (re-run at
//! d = 2 mm: the uncracked plates against the L2R theory, the K-calibration
//! against Tada, crack growth against the Paris law).

use std::path::Path;

use super::{centre_cracked_plate, simulate, strain_plate, stress_plate, Check, Gate};
use crate::io::plot::chart::{Chart, Legend, Mark, Series};

fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        "-".into()
    }
}

/// The markdown table of `checks`.
pub fn table(checks: &[Check]) -> String {
    let mut s = String::from("| check | measured | theory | error | rule | result | note |\n|---|---|---|---|---|---|---|\n");
    for c in checks {
        let result = match c.gate {
            Gate::Pass(true) => "PASS",
            Gate::Pass(false) => "**FAIL**",
            Gate::Info => "info",
        };
        let err = if c.theory != 0.0 && c.theory.is_finite() && c.measured.is_finite() {
            format!("{:+.2} %", 100.0 * c.error())
        } else {
            "-".into()
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            c.name.replace('|', "/"),
            cell(c.measured),
            cell(c.theory),
            err,
            c.rule,
            result,
            c.note.replace('|', "/")
        ));
    }
    s
}

/// The figures of the report, into `dir`; returns (file name, caption).
pub fn figures(dir: &Path) -> std::io::Result<Vec<(String, String)>> {
    std::fs::create_dir_all(dir)?;
    let mut out = Vec::new();
    // Uncracked plates, d = 2 mm, against the homogeneous L2R law.
    for (stem, mut case, what) in [
        ("strain_plate", strain_plate(), "imposed strain 1.25e-4"),
        ("stress_plate", stress_plate(), "imposed stress 1.25 MPa"),
    ] {
        case.stop.stiffness_ratio = Some(0.5);
        let result = simulate(&case);
        let sub = dir.join(stem);
        std::fs::create_dir_all(&sub)?;
        crate::io::plot::run_plots(&sub, &case, &result.history, &result.ruptures)?;
        out.push((
            format!("figures/{stem}/stiffness.png"),
            format!("Uncracked plate, {what}, d = 2 mm: stiffness ratio against N, lattice and L2R theory"),
        ));
    }
    // K-calibration.
    let case = centre_cracked_plate(0.005, 0.002);
    if let Ok(rows) = crate::studies::kcal::calibrate(&case) {
        Chart {
            title: "Static K-calibration, d = 2 mm".into(),
            x_label: "crack half-length a (mm)".into(),
            y_label: "K (MPa·√m)".into(),
            series: vec![
                Series {
                    name: "lattice, from the released energy".into(),
                    points: rows
                        .iter()
                        .map(|r| (r.a * 1e3, r.k_lattice * 1e-6))
                        .collect(),
                    mark: Mark::Points,
                    colour: 0,
                },
                Series {
                    name: "Tada's centre crack".into(),
                    points: rows.iter().map(|r| (r.a * 1e3, r.k_tada * 1e-6)).collect(),
                    mark: Mark::Dashed,
                    colour: 1,
                },
            ],
            log: (false, false),
            legend: Legend::UpperLeft,
        }
        .write(&dir.join("kcal"))?;
        out.push((
            "figures/kcal.png".into(),
            "K-calibration of the centre-cracked plate (80 × 120 mm, 1.25 MPa), d = 2 mm, against Tada".into(),
        ));
    }
    // Crack growth a0 = 10 mm.
    let mut case = centre_cracked_plate(0.010, 0.002);
    case.paris = Some(crate::studies::fixtures::ARTICLE_PARIS);
    case.stop.crack_length = Some(0.030);
    case.stop.stiffness_ratio = None;
    case.stop.max_cycles = 2000;
    let result = simulate(&case);
    let sub = dir.join("crack_a0_10mm");
    std::fs::create_dir_all(&sub)?;
    crate::io::plot::run_plots(&sub, &case, &result.history, &result.ruptures)?;
    let model = crate::model::Model::from_case(&case).map_err(std::io::Error::other)?;
    crate::io::plot::map::write_damage_map(
        &sub.join("damage_map.png"),
        &model,
        &result.state,
        result.cycles(),
    )?;
    for (file, caption) in [
        (
            "crack_length.png",
            "a(N) against the Paris law integrated with Tada's K",
        ),
        (
            "delta_k.png",
            "ΔK from the damage path at each rupture, against Tada (article Fig. 17)",
        ),
        (
            "damage_map.png",
            "damage map at a = 30 mm (article Fig. 19)",
        ),
    ] {
        out.push((
            format!("figures/crack_a0_10mm/{file}"),
            format!("Centre-cracked plate, a0 = 10 mm, d = 2 mm: {caption}"),
        ));
    }
    Ok(out)
}

/// Writes `path` (REPORT.md) with the table of `checks` and the figures,
/// which go to `figures/` beside it. The file is replaced atomically.
pub fn write(path: &Path, checks: &[Check], full: bool) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let figures = figures(&dir.join("figures"))?;
    let failed = checks.iter().filter(|c| !c.passed).count();
    let gated = checks.iter().filter(|c| c.gate != Gate::Info).count();
    let mut text = format!(
        "# demfat validation report\n\nWritten by `demfat validate{}` (demfat {}). {} gating checks, {} failed; `info` rows are reported, not gated. Theory: `src/theory.rs` (SPEC §3, §5); references and tolerances: `validation/references.toml`.\n\n",
        if full { " --full" } else { "" },
        env!("CARGO_PKG_VERSION"),
        gated,
        failed
    );
    text.push_str(&table(checks));
    text.push_str("\n## Figures\n\n");
    for (file, caption) in figures {
        text.push_str(&format!("![{caption}]({file})\n\n*{caption}*\n\n"));
    }
    crate::io::write_atomic(path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_has_a_row_per_check_and_marks_failures() {
        let checks = vec![
            Check::relative("a", 1.01, 1.0, 0.02, "n"),
            Check::relative("b | c", 1.5, 1.0, 0.02, ""),
            Check::info("d", 2.0, f64::NAN, "x"),
        ];
        let t = table(&checks);
        let rows: Vec<&str> = t.lines().collect();
        assert_eq!(rows.len(), 2 + 3);
        assert!(
            rows[2].starts_with("| a | 1.010000 | 1.000000 | +1.00 % |")
                && rows[2].contains("PASS")
        );
        assert!(rows[3].starts_with("| b / c |") && rows[3].contains("**FAIL**"));
        assert!(rows[4].contains("| - |") && rows[4].contains("info"));
    }
}
