//! The figures a run writes with `[output] plots = true` (PNG and SVG):
//! stiffness and damage against N with the L2R theory for uncracked plates,
//! and for cracked ones the crack length against N with the Paris law
//! integrated with Tada's K, and ΔK from the damage path against a with
//! Tada's curve. Damage maps: [`map`].

pub mod chart;
pub mod map;

use std::path::{Path, PathBuf};

use crate::case::Case;
use crate::drive::history::HistoryRow;
use crate::fracture::growth::Rupture;
use crate::model::boundary::Control;
use crate::theory;
use chart::{Chart, Legend, Mark, Series};

/// Points of the homogeneous L2R prediction `1 - D(N)` (stiffness ratio)
/// over `0..=n_max`, for an uncracked case.
fn l2r_curve(case: &Case, n_max: f64) -> Option<Vec<(f64, f64)>> {
    let l = &case.loading;
    if !case.specimen.is_plate() {
        return None;
    }
    (0..=200)
        .map(|k| {
            let n = n_max * k as f64 / 200.0;
            let d = match l.control {
                Control::Strain => {
                    theory::strain_damage_after(&case.damage, l.amplitude, l.ratio, n)
                }
                Control::Stress => theory::stress_damage_after(
                    &case.damage,
                    l.amplitude,
                    case.material.young,
                    l.ratio,
                    n,
                ),
                Control::Force | Control::Displacement => return None,
            };
            Some((n, d))
        })
        .collect()
}

/// ΔK of the load range from Tada's K: `K(σ_max)` for R ≤ 0 (G_min = 0),
/// `(1 - R) K(σ_max)` for R > 0, Pa·√m.
fn tada_range(case: &Case, a: f64) -> f64 {
    let k = theory::tada(case.loading.amplitude, a, case.geometry.width);
    let r = case.loading.ratio.value();
    if r > 0.0 {
        (1.0 - r) * k
    } else {
        k
    }
}

/// Writes the history figures of a run into `dir`; returns the files.
pub fn run_plots(
    dir: &Path,
    case: &Case,
    history: &[HistoryRow],
    ruptures: &[Rupture],
) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let n_max = history.last().map_or(1.0, |r| r.cycle.max(1) as f64);
    let cracked = case.geometry.crack_half_length.is_some();
    let lattice = |f: fn(&HistoryRow) -> f64| -> Vec<(f64, f64)> {
        history.iter().map(|r| (r.cycle as f64, f(r))).collect()
    };
    // The homogeneous theory is of constant amplitude and one material.
    let theory_curve = if cracked || case.loading.schedule.is_some() || case.mesostructure.is_some()
    {
        None
    } else {
        l2r_curve(case, n_max)
    };
    let mut stiffness = vec![Series {
        name: "lattice".into(),
        points: lattice(|r| r.stiffness_ratio),
        mark: Mark::Line,
        colour: 0,
    }];
    // A load history: the rows that end a block (steps land on them).
    let ends: Vec<(f64, f64)> = history
        .windows(2)
        .filter(|w| w[0].block.is_some() && w[0].block != w[1].block)
        .map(|w| (w[0].cycle as f64, w[0].stiffness_ratio))
        .collect();
    if !ends.is_empty() {
        stiffness.push(Series {
            name: "end of a block".into(),
            points: ends,
            mark: Mark::Points,
            colour: 3,
        });
    }
    let mut damage = vec![
        Series {
            name: "lattice, mean of intact contacts".into(),
            points: lattice(|r| r.damage_mean),
            mark: Mark::Line,
            colour: 0,
        },
        Series {
            name: "lattice, largest".into(),
            points: lattice(|r| r.damage_max),
            mark: Mark::Line,
            colour: 2,
        },
    ];
    if let Some(curve) = &theory_curve {
        stiffness.push(Series {
            name: "L2R theory, homogeneous: 1 - D(N)".into(),
            points: curve.iter().map(|(n, d)| (*n, 1.0 - d)).collect(),
            mark: Mark::Dashed,
            colour: 1,
        });
        damage.push(Series {
            name: "L2R theory, homogeneous D(N)".into(),
            points: curve.clone(),
            mark: Mark::Dashed,
            colour: 1,
        });
    }
    let what = match case.loading.control {
        Control::Strain => "imposed strain",
        Control::Stress => "imposed stress",
        Control::Force => "imposed force",
        Control::Displacement => "imposed displacement",
    };
    files.extend(
        Chart {
            title: format!("Stiffness, {what}"),
            x_label: "cycles N".into(),
            y_label: "stiffness ratio E/E0 (-)".into(),
            series: stiffness,
            log: (false, false),
            legend: Legend::UpperRight,
        }
        .write(&dir.join("stiffness"))?,
    );
    files.extend(
        Chart {
            title: format!("Damage, {what}"),
            x_label: "cycles N".into(),
            y_label: "damage D (-)".into(),
            series: damage,
            log: (false, false),
            legend: Legend::LowerRight,
        }
        .write(&dir.join("damage"))?,
    );
    if let (Some(a0), Some(paris)) = (case.geometry.crack_half_length, case.paris) {
        let a_end = history.last().map_or(a0, |r| r.crack_length).max(a0);
        let a_top = (a_end + 0.002).min(0.45 * case.geometry.width);
        let paris_curve: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let a = a0 + (a_top - a0) * k as f64 / 100.0;
                let n = theory::paris_cycles(
                    paris.c,
                    paris.m,
                    case.loading.amplitude,
                    case.geometry.width,
                    a0,
                    a,
                );
                (n, a * 1e3)
            })
            .collect();
        files.extend(
            Chart {
                title: "Crack length".into(),
                x_label: "cycles N".into(),
                y_label: "crack half-length a (mm)".into(),
                series: vec![
                    Series {
                        name: "lattice".into(),
                        points: lattice(|r| r.crack_length * 1e3),
                        mark: Mark::Line,
                        colour: 0,
                    },
                    Series {
                        name: "Paris law with Tada's K".into(),
                        points: paris_curve,
                        mark: Mark::Dashed,
                        colour: 1,
                    },
                ],
                log: (false, false),
                legend: Legend::LowerRight,
            }
            .write(&dir.join("crack_length"))?,
        );
        let d = case.geometry.diameter;
        let xc = 0.5 * case.geometry.width;
        let points: Vec<(f64, f64)> = ruptures
            .iter()
            .map(|e| {
                let a = (e.x - xc).abs() - 0.25 * d;
                (a * 1e3, e.delta_k * 1e-6)
            })
            .collect();
        let tada: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let a = a0 + (a_top - a0) * k as f64 / 100.0;
                (a * 1e3, tada_range(case, a) * 1e-6)
            })
            .collect();
        files.extend(
            Chart {
                title: "Stress intensity range at each rupture".into(),
                x_label: "crack half-length a before the rupture (mm)".into(),
                y_label: "ΔK (MPa·√m)".into(),
                series: vec![
                    Series {
                        name: "lattice, from the damage path".into(),
                        points,
                        mark: Mark::Points,
                        colour: 0,
                    },
                    Series {
                        name: "Tada's centre crack".into(),
                        points: tada,
                        mark: Mark::Dashed,
                        colour: 1,
                    },
                ],
                log: (false, false),
                legend: Legend::UpperLeft,
            }
            .write(&dir.join("delta_k"))?,
        );
    }
    if !case.specimen.is_plate() && case.paris.is_some() {
        files.extend(
            Chart {
                title: "Crack growth from the cuts (or a nucleated crack)".into(),
                x_label: "cycles N".into(),
                y_label: "crack length (mm)".into(),
                series: vec![Series {
                    name: "lattice".into(),
                    points: lattice(|r| r.crack_length * 1e3),
                    mark: Mark::Line,
                    colour: 0,
                }],
                log: (false, false),
                legend: Legend::UpperLeft,
            }
            .write(&dir.join("crack_length"))?,
        );
    }
    // One figure per probe: its value at each row's peak.
    for (k, probe) in case.specimen.probes.iter().enumerate() {
        let (scale, unit) = match probe.kind {
            crate::case::specimen::ProbeKind::Stress { .. } => (1e-6, "MPa"),
            _ => (1e3, "mm"),
        };
        files.extend(
            Chart {
                title: format!("Probe {}", probe.name),
                x_label: "cycles N".into(),
                y_label: format!("{} ({unit})", probe.name),
                series: vec![Series {
                    name: "lattice".into(),
                    points: history
                        .iter()
                        .filter_map(|r| r.probes.get(k).map(|v| (r.cycle as f64, v * scale)))
                        .collect(),
                    mark: Mark::Line,
                    colour: 0,
                }],
                log: (false, false),
                legend: Legend::UpperLeft,
            }
            .write(&dir.join(format!("probe_{}", probe.name)))?,
        );
    }
    Ok(files)
}
