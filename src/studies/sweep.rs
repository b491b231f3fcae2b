//! Families of cases: `demfat sweep CASE.toml --vary KEY=V1,V2,... --out DIR`
//! runs the product of the varied values in parallel, one sub-folder per
//! case, and writes `DIR/sweep.csv` (one column per varied key, then
//! `cycles,stop_reason,life,final_crack_length,solves`) and, for a sweep of
//! `loading.amplitude` (other keys at one value each), the S-N curve
//! `sn.png`/`sn.svg` with the fitted log-log slope and the L2R theory.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::case::Case;
use crate::io::plot::chart::{Chart, Legend, Mark, Series};
use crate::runner::DEFAULT_LIFE_RATIO;
use crate::studies::plan;

/// Most values one range `A..B` of `--vary` may stand for.
pub const MAX_RANGE: i64 = 100_000;

/// One `--vary KEY=V1,V2,...`.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// Dotted key, e.g. `loading.amplitude`.
    pub key: String,
    /// Its values as written (TOML literals).
    pub values: Vec<String>,
}

impl Vary {
    /// Parses `KEY=V1,V2,...`; a value `A..B` (integers) stands for every
    /// integer from A to B, both included (`mesostructure.seed=1..200`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (key, values) = text
            .split_once('=')
            .ok_or_else(|| format!("--vary '{text}': expected KEY=V1,V2,..."))?;
        let key = key.trim().to_string();
        let mut expanded = Vec::new();
        for v in values.split(',').map(str::trim).filter(|v| !v.is_empty()) {
            match v.split_once("..") {
                Some((a, b)) => {
                    let bad = || {
                        format!(
                            "--vary '{text}': '{v}' is not a range A..B of integers with A <= B"
                        )
                    };
                    let (a, b): (i64, i64) = (
                        a.trim().parse().map_err(|_| bad())?,
                        b.trim().parse().map_err(|_| bad())?,
                    );
                    if a > b || b - a >= MAX_RANGE {
                        return Err(if a > b {
                            bad()
                        } else {
                            format!("--vary '{text}': '{v}' holds more than {MAX_RANGE} values")
                        });
                    }
                    expanded.extend((a..=b).map(|k| k.to_string()));
                }
                None => expanded.push(v.to_string()),
            }
        }
        let values = expanded;
        if key.is_empty() || values.is_empty() {
            return Err(format!("--vary '{text}': expected KEY=V1,V2,..."));
        }
        Ok(Self { key, values })
    }
}

/// Sets the dotted `key` of the TOML document `doc` to the literal `value`
/// (a number, boolean or quoted string), creating tables on the way.
fn set_key(doc: &mut toml::Table, key: &str, value: &str) -> Result<(), String> {
    let parsed: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .ok_or_else(|| format!("--vary {key}: '{value}' is not a TOML value"))?;
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts
        .pop()
        .ok_or_else(|| format!("--vary: empty key '{key}'"))?;
    let mut table = doc;
    for p in parts {
        table = table
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("--vary {key}: '{p}' is not a table"))?;
    }
    table.insert(last.to_string(), parsed);
    Ok(())
}

/// One case of the sweep: its values (one per `Vary`), its validated case
/// and its folder name.
#[derive(Clone, Debug)]
pub struct Member {
    /// The value of each varied key, as written.
    pub values: Vec<String>,
    /// The case.
    pub case: Case,
    /// Its case file's text.
    pub text: String,
    /// Sub-folder name.
    pub folder: String,
}

/// The varied keys and the members of a sweep of the case file text `text`
/// with the `--vary` arguments `vary`: the base case validated first, then
/// every member (the error is one line naming the key or the member).
pub fn plan(text: &str, vary: &[String]) -> Result<(Vec<Vary>, Vec<Member>), String> {
    let vary: Vec<Vary> = vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<_, _>>()?;
    Case::from_toml(text).map_err(|e| e.to_string())?;
    let members = members(text, &vary)?;
    Ok((vary, members))
}

/// The product of the varied values applied to the case file text `text`,
/// each validated (the error names the member and the key).
pub fn members(text: &str, vary: &[Vary]) -> Result<Vec<Member>, String> {
    let base: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let mut combos: Vec<Vec<String>> = vec![Vec::new()];
    for v in vary {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                v.values.iter().map(move |x| {
                    let mut c = c.clone();
                    c.push(x.clone());
                    c
                })
            })
            .collect();
    }
    combos
        .into_iter()
        .enumerate()
        .map(|(k, values)| {
            let mut doc = base.clone();
            for (v, x) in vary.iter().zip(&values) {
                set_key(&mut doc, &v.key, x)?;
            }
            let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
            let label: Vec<String> = vary
                .iter()
                .zip(&values)
                .map(|(v, x)| format!("{}={x}", v.key))
                .collect();
            let case = Case::from_toml(&text).map_err(|e| format!("{}: {e}", label.join(" ")))?;
            let folder = format!(
                "{k:03}_{}",
                label
                    .join("_")
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() || "=.-+_".contains(c) {
                        c
                    } else {
                        '_'
                    })
                    .collect::<String>()
            );
            Ok(Member {
                values,
                case,
                text,
                folder,
            })
        })
        .collect()
}

/// The outcome of one member.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Completed cycles.
    pub cycles: u64,
    /// Why it stopped (or the failure).
    pub stop: String,
    /// Cycles to the life stiffness ratio (`stop.stiffness_ratio` or 0.5).
    pub life: Option<f64>,
    /// Final crack length, m.
    pub crack_length: f64,
    /// Solves.
    pub solves: u64,
}

/// Writes the plan of the sweep of the base case text `text` into `dir`
/// ([`crate::studies::plan`]), runs every member into `dir/<folder>` on
/// `jobs` threads (None: one per core) and writes the sweep's tables and
/// figures ([`write_outputs`]). Returns the outcomes in member order.
pub fn run(
    text: &str,
    members: &[Member],
    vary: &[Vary],
    dir: &Path,
    jobs: Option<usize>,
    interrupt: &AtomicBool,
) -> std::io::Result<Vec<Outcome>> {
    let manifest = plan::write(dir, text, vary, members)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = jobs {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().map_err(std::io::Error::other)?;
    let outcomes: Vec<Outcome> = pool.install(|| {
        manifest
            .members
            .par_iter()
            .map(|m| match plan::run_member(dir, m, false, interrupt) {
                Ok(run) => run.outcome().clone(),
                Err(e) => Outcome::failed(format!("failed: {e}")),
            })
            .collect()
    });
    write_outputs(dir, &manifest, members, vary, &outcomes)?;
    Ok(outcomes)
}

/// Writes `dir/sweep.csv` and `sweep.json`, and as the varied keys ask,
/// `lives.csv` and the S-N-P plot (seeds) and the S-N plot (amplitudes).
pub fn write_outputs(
    dir: &Path,
    manifest: &plan::Manifest,
    members: &[Member],
    vary: &[Vary],
    outcomes: &[Outcome],
) -> std::io::Result<()> {
    write_csv(&dir.join("sweep.csv"), members, vary, outcomes)?;
    plan::write_provenance(dir, manifest)?;
    if vary
        .iter()
        .any(|v| v.key == crate::studies::scatter::SEED_KEY)
    {
        let groups = crate::studies::scatter::lives(members, vary, outcomes);
        crate::studies::scatter::write_lives(&dir.join("lives.csv"), vary, &groups)?;
        if crate::studies::scatter::is_snp_sweep(vary) {
            crate::studies::scatter::write_snp(dir, members, vary, outcomes)?;
        }
    }
    if is_amplitude_sweep(vary) {
        write_sn(dir, members, outcomes)?;
    }
    Ok(())
}

/// A sweep of `loading.amplitude` whose other varied keys take one value:
/// it gets the S-N plot.
pub fn is_amplitude_sweep(vary: &[Vary]) -> bool {
    vary.iter()
        .any(|v| v.key == "loading.amplitude" && v.values.len() > 1)
        && vary
            .iter()
            .all(|v| v.key == "loading.amplitude" || v.values.len() == 1)
}

impl Outcome {
    /// The outcome of a member that did not run to a stop (`stop` says why).
    pub fn failed(stop: String) -> Self {
        Self {
            cycles: 0,
            stop,
            life: None,
            crack_length: 0.0,
            solves: 0,
        }
    }
}

fn write_csv(
    path: &Path,
    members: &[Member],
    vary: &[Vary],
    outcomes: &[Outcome],
) -> std::io::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp)?;
        let mut header: Vec<String> = vary.iter().map(|v| v.key.clone()).collect();
        header.extend(
            [
                "cycles",
                "stop_reason",
                "life",
                "final_crack_length",
                "solves",
            ]
            .map(String::from),
        );
        w.write_record(&header)?;
        for (m, o) in members.iter().zip(outcomes) {
            let mut row = m.values.clone();
            row.extend([
                o.cycles.to_string(),
                o.stop.clone(),
                o.life.map_or(String::new(), |n| n.to_string()),
                o.crack_length.to_string(),
                o.solves.to_string(),
            ]);
            w.write_record(&row)?;
        }
        w.flush()?;
    }
    std::fs::rename(tmp, path)
}

/// Least-squares slope of log10(life) against log10(amplitude) over the
/// members with a life, and the points.
pub fn sn_slope(members: &[Member], outcomes: &[Outcome]) -> Option<(f64, Vec<(f64, f64)>)> {
    let pts: Vec<(f64, f64)> = members
        .iter()
        .zip(outcomes)
        .filter_map(|(m, o)| o.life.map(|n| (n, m.case.loading.amplitude)))
        .filter(|(n, s)| *n > 0.0 && *s > 0.0)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let xy: Vec<(f64, f64)> = pts.iter().map(|(n, s)| (s.log10(), n.log10())).collect();
    let k = xy.len() as f64;
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / k,
        xy.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some((sxy / sxx, pts))
}

/// The axis label of the peak amplitude under `control`, with its unit.
pub fn amplitude_label(control: crate::model::boundary::Control) -> &'static str {
    match control {
        crate::model::boundary::Control::Strain => "peak strain (-)",
        crate::model::boundary::Control::Stress => "peak stress (Pa)",
        crate::model::boundary::Control::Force => "peak force (N)",
        crate::model::boundary::Control::Displacement => "peak displacement (m)",
    }
}

fn write_sn(dir: &Path, members: &[Member], outcomes: &[Outcome]) -> std::io::Result<()> {
    let Some((slope, pts)) = sn_slope(members, outcomes) else {
        return Ok(());
    };
    let unit = amplitude_label(members[0].case.loading.control);
    // The homogeneous L2R life at the same life stiffness ratio.
    let c = &members[0].case;
    let d = 1.0 - c.stop.stiffness_ratio.unwrap_or(DEFAULT_LIFE_RATIO);
    let theory: Vec<(f64, f64)> = pts
        .iter()
        .filter(|_| c.specimen.is_plate() && c.mesostructure.is_none())
        .filter_map(|(_, s)| {
            let n = match c.loading.control {
                crate::model::boundary::Control::Strain => {
                    crate::theory::strain_cycles_to_damage(&c.damage, *s, c.loading.ratio, d)
                }
                crate::model::boundary::Control::Stress => crate::theory::stress_cycles_to_damage(
                    &c.damage,
                    *s,
                    c.material.young,
                    c.loading.ratio,
                    d,
                ),
                crate::model::boundary::Control::Force
                | crate::model::boundary::Control::Displacement => return None,
            };
            Some((n, *s))
        })
        .collect();
    Chart {
        title: format!("S-N curve: log N = {slope:.3} log S + const"),
        x_label: "cycles to the life stiffness ratio N".into(),
        y_label: unit.into(),
        series: vec![
            Series {
                name: format!("lattice (slope of log N on log S: {slope:.3})"),
                points: pts,
                mark: Mark::Points,
                colour: 0,
            },
            Series {
                name: format!(
                    "L2R theory, homogeneous (slope -(1+β) = {:.3})",
                    -(1.0 + c.damage.beta)
                ),
                points: theory,
                mark: Mark::Dashed,
                colour: 1,
            },
        ],
        log: (true, true),
        legend: Legend::UpperRight,
    }
    .write(&dir.join("sn"))
    .map(|_| ())
}
