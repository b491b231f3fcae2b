//! The scatter of lives over the seeds of a sweep (`--vary
//! mesostructure.seed=...`): for every combination of the other varied
//! keys, the number of members and of lives, the mean life, the standard
//! deviation of ln N and the 5, 50 and 95 % quantiles, in `lives.csv`.

use std::path::Path;

use crate::studies::sweep::{Member, Outcome, Vary};

/// The varied key of the seeds.
pub const SEED_KEY: &str = "mesostructure.seed";

/// The lives of one combination of the other varied keys.
#[derive(Clone, Debug, PartialEq)]
pub struct LifeStats {
    /// The values of the varied keys other than the seed, as written.
    pub values: Vec<String>,
    /// Members (seeds) in the group.
    pub members: usize,
    /// The lives of those that reached the life stiffness ratio, cycles.
    pub lives: Vec<f64>,
}

impl LifeStats {
    /// Mean life, cycles.
    pub fn mean(&self) -> f64 {
        self.lives.iter().sum::<f64>() / self.lives.len() as f64
    }

    /// Sample standard deviation of ln N (n - 1 in the denominator).
    pub fn std_ln(&self) -> f64 {
        let ln: Vec<f64> = self.lives.iter().map(|n| n.ln()).collect();
        let k = ln.len() as f64;
        let m = ln.iter().sum::<f64>() / k;
        (ln.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
    }

    /// The `p` quantile of the lives (linear between order statistics:
    /// position `p (n - 1)`).
    pub fn quantile(&self, p: f64) -> f64 {
        let mut v = self.lives.clone();
        v.sort_by(f64::total_cmp);
        let x = p * (v.len() - 1) as f64;
        let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
        v[lo] + (x - lo as f64) * (v[hi] - v[lo])
    }
}

/// The groups of `members` by the values of the varied keys other than
/// the seed, in the order they first come.
pub fn lives(members: &[Member], vary: &[Vary], outcomes: &[Outcome]) -> Vec<LifeStats> {
    let others: Vec<usize> = (0..vary.len())
        .filter(|&k| vary[k].key != SEED_KEY)
        .collect();
    let mut groups: Vec<LifeStats> = Vec::new();
    for (m, o) in members.iter().zip(outcomes) {
        let values: Vec<String> = others.iter().map(|&k| m.values[k].clone()).collect();
        let at = match groups.iter().position(|g| g.values == values) {
            Some(at) => at,
            None => {
                groups.push(LifeStats {
                    values,
                    members: 0,
                    lives: Vec::new(),
                });
                groups.len() - 1
            }
        };
        groups[at].members += 1;
        if let Some(n) = o.life {
            groups[at].lives.push(n);
        }
    }
    groups
}

/// Writes `lives.csv`: the other varied keys, `members`, `lives`,
/// `mean_life`, `std_ln_life`, `life_q05`, `life_q50`, `life_q95`
/// (cycles; empty where fewer than two lives).
pub fn write_lives(path: &Path, vary: &[Vary], groups: &[LifeStats]) -> std::io::Result<()> {
    let tmp = path.with_extension("csv.tmp");
    {
        let mut w = csv::Writer::from_path(&tmp)?;
        let mut header: Vec<String> = vary
            .iter()
            .filter(|v| v.key != SEED_KEY)
            .map(|v| v.key.clone())
            .collect();
        header.extend(
            [
                "members",
                "lives",
                "mean_life",
                "std_ln_life",
                "life_q05",
                "life_q50",
                "life_q95",
            ]
            .map(String::from),
        );
        w.write_record(&header)?;
        for g in groups {
            let mut row = g.values.clone();
            row.extend([g.members.to_string(), g.lives.len().to_string()]);
            if g.lives.len() >= 2 {
                row.extend([
                    g.mean().to_string(),
                    g.std_ln().to_string(),
                    g.quantile(0.05).to_string(),
                    g.quantile(0.5).to_string(),
                    g.quantile(0.95).to_string(),
                ]);
            } else {
                row.extend(std::iter::repeat_n(String::new(), 5));
            }
            w.write_record(&row)?;
        }
        w.flush()?;
    }
    std::fs::rename(tmp, path)
}

/// A sweep over seeds and over `loading.amplitude` (other keys at one
/// value each) gets the S-N-P figure.
pub fn is_snp_sweep(vary: &[Vary]) -> bool {
    let many = |key: &str| vary.iter().any(|v| v.key == key && v.values.len() > 1);
    many(SEED_KEY)
        && many("loading.amplitude")
        && vary
            .iter()
            .all(|v| v.key == SEED_KEY || v.key == "loading.amplitude" || v.values.len() == 1)
}

/// Writes `snp.png`/`snp.svg`: every member's life against its amplitude,
/// and the 5, 50 and 95 % quantiles of the lives at each amplitude (the
/// S-N curves of failure probability 5, 50 and 95 %).
pub fn write_snp(
    dir: &Path,
    members: &[Member],
    vary: &[Vary],
    outcomes: &[Outcome],
) -> std::io::Result<()> {
    use crate::io::plot::chart::{Chart, Legend, Mark, Series};
    let lives_at: Vec<(f64, f64)> = members
        .iter()
        .zip(outcomes)
        .filter_map(|(m, o)| o.life.map(|n| (n, m.case.loading.amplitude)))
        .collect();
    let at = vary
        .iter()
        .filter(|v| v.key != SEED_KEY)
        .position(|v| v.key == "loading.amplitude");
    let groups = lives(members, vary, outcomes);
    let mut quantiles: [Vec<(f64, f64)>; 3] = Default::default();
    for g in groups.iter().filter(|g| g.lives.len() >= 2) {
        let Some(s) = at.and_then(|k| g.values[k].parse::<f64>().ok()) else {
            continue;
        };
        for (q, p) in quantiles.iter_mut().zip([0.05, 0.5, 0.95]) {
            q.push((g.quantile(p), s));
        }
    }
    let [q05, q50, q95] = quantiles;
    Chart {
        title: "S-N-P: lives over seeds at each amplitude".into(),
        x_label: "cycles to the life stiffness ratio N".into(),
        y_label: crate::studies::sweep::amplitude_label(members[0].case.loading.control).into(),
        series: vec![
            Series {
                name: "members".into(),
                points: lives_at,
                mark: Mark::Points,
                colour: 5,
            },
            Series {
                name: "5 % quantile".into(),
                points: q05,
                mark: Mark::Dashed,
                colour: 1,
            },
            Series {
                name: "median".into(),
                points: q50,
                mark: Mark::Line,
                colour: 0,
            },
            Series {
                name: "95 % quantile".into(),
                points: q95,
                mark: Mark::Dashed,
                colour: 2,
            },
        ],
        log: (true, true),
        legend: Legend::UpperRight,
    }
    .write(&dir.join("snp"))
    .map(|_| ())
}

/// The statistics of a factor field over `seeds` seeds (0, 1, ...) on a
/// 16 × 16 grid of points `ℓ/4` apart: the mean, the coefficient of
/// variation (around that mean, all points and seeds pooled) and the
/// correlation length fitted to the factors' correlation at the lags
/// `j ℓ/4` along x, j = 1 … 6, by least squares of `ln ρ = -r²/ℓ²` over the
/// lags with ρ > 0.1.
pub fn field_statistics(
    marginal: crate::mesostructure::field::Marginal,
    length: f64,
    seeds: u64,
) -> (f64, f64, f64) {
    let h = length / 4.0;
    let n = 16;
    let points: Vec<[f64; 2]> = (0..n * n)
        .map(|k| [h * (k % n) as f64, h * (k / n) as f64])
        .collect();
    let fields: Vec<Vec<f64>> = (0..seeds)
        .map(|seed| {
            crate::mesostructure::field::gaussian_field(seed, 0, length, &points)
                .into_iter()
                .map(|g| marginal.factor(g))
                .collect()
        })
        .collect();
    let count = (n * n) as f64 * seeds as f64;
    let mean = fields.iter().flatten().sum::<f64>() / count;
    let var = fields
        .iter()
        .flatten()
        .map(|x| (x - mean).powi(2))
        .sum::<f64>()
        / count;
    let (mut num, mut den) = (0.0, 0.0);
    for j in 1..=6usize {
        let (mut sum, mut pairs) = (0.0, 0usize);
        for f in &fields {
            for row in 0..n {
                for i in 0..n - j {
                    sum += (f[row * n + i] - mean) * (f[row * n + i + j] - mean);
                    pairs += 1;
                }
            }
        }
        let rho = sum / pairs as f64 / var;
        let r = j as f64 * h;
        if rho > 0.1 {
            num -= r * r * rho.ln();
            den += r.powi(4);
        }
    }
    (mean, var.sqrt() / mean, (den / num).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_lives_by_hand() {
        // Lives e^1, e^2, e^3: std of ln N = 1; quantiles on positions
        // p (n - 1): q50 = e^2, q05 = e^1 + 0.1 (e^2 - e^1).
        let e = std::f64::consts::E;
        let g = LifeStats {
            values: vec![],
            members: 3,
            lives: vec![e.powi(3), e, e * e],
        };
        assert!((g.std_ln() - 1.0).abs() < 1e-12);
        assert!((g.quantile(0.5) - e * e).abs() < 1e-12);
        assert!((g.quantile(0.05) - (e + 0.1 * (e * e - e))).abs() < 1e-12);
        assert!((g.mean() - (e + e * e + e.powi(3)) / 3.0).abs() < 1e-12);
    }
}
