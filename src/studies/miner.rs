//! Miner's rule for a load history (SPEC §10): each distinct load of the
//! history run alone at constant amplitude gives its life N_i; the history
//! run to its own failure gives the cycles n_i spent at each load; the
//! damage-only prediction is `Σ n_i / N_i = 1` (exact for the lattice
//! without crack growth up to the integration in cycles, docs/model.md).

use crate::case::Case;
use crate::laws::damage::LoadRatio;
use crate::studies::fixtures::simulate;

/// One distinct load of the history.
#[derive(Clone, Debug, PartialEq)]
pub struct MinerRow {
    /// Peak amplitude (the control's unit).
    pub amplitude: f64,
    /// Load ratio R.
    pub ratio: LoadRatio,
    /// Cycles the history ran at it up to its failure (half cycles count
    /// half), n_i.
    pub cycles: f64,
    /// Its constant-amplitude life N_i (None: no failure within
    /// `stop.max_cycles`).
    pub life: Option<f64>,
}

/// The Miner sum of a history.
#[derive(Clone, Debug, PartialEq)]
pub struct Miner {
    /// The history's own life at the stiffness stop (None: it did not fail).
    pub history_life: Option<f64>,
    /// The distinct loads, in the order they first run.
    pub rows: Vec<MinerRow>,
}

impl Miner {
    /// `Σ n_i / N_i` over the loads with a life.
    pub fn sum(&self) -> f64 {
        self.rows
            .iter()
            .filter_map(|r| r.life.map(|n| r.cycles / n))
            .sum()
    }
}

/// Runs the history of `case` and each of its loads alone.
pub fn miner(case: &Case) -> Result<Miner, String> {
    let Some(schedule) = case.loading.schedule.clone() else {
        return Err(
            "the case has no load history: miner needs [[loading.block]] or loading.history".into(),
        );
    };
    let life_of = |c: &Case| -> Result<(Option<f64>, u64), String> {
        let r = simulate(c).map_err(|e| e.to_string())?;
        let life = r.cycles_to_stiffness(
            c.stop
                .stiffness_ratio
                .unwrap_or(crate::runner::DEFAULT_LIFE_RATIO),
            c.stop.reference_cycle,
        );
        Ok((life, r.cycles()))
    };
    let (history_life, ran) = life_of(case)?;
    let end = history_life.unwrap_or(ran as f64);
    // The cycles at each distinct load up to the history's end.
    let mut rows: Vec<MinerRow> = schedule
        .cycles_at_loads(end)
        .into_iter()
        .map(|l| MinerRow {
            amplitude: l.amplitude,
            ratio: l.ratio,
            cycles: l.cycles,
            life: None,
        })
        .collect();
    for row in &mut rows {
        let mut alone = case.clone();
        alone.loading.schedule = None;
        alone.loading.amplitude = row.amplitude;
        alone.loading.ratio = row.ratio;
        row.life = life_of(&alone)?.0;
    }
    Ok(Miner { history_life, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::schedule::{Block, Schedule};

    #[test]
    fn two_blocks_of_the_strain_plate_sum_to_one() {
        let mut case = crate::studies::fixtures::strain_plate();
        case.stop.max_cycles = 100_000;
        let ratio = case.loading.ratio;
        let block = |cycles, amplitude| Block {
            cycles,
            amplitude,
            ratio,
            weight: 1.0,
            life: None,
        };
        case.loading.schedule = Some(Schedule {
            blocks: vec![block(52, 1.25e-4), block(1_000_000, 1.5e-4)],
            repeat: Some(1),
            reference: case.loading.amplitude,
        });
        let m = miner(&case).unwrap();
        assert_eq!(m.rows.len(), 2);
        assert_eq!(m.rows[0].cycles, 52.0);
        assert!((m.sum() - 1.0).abs() < 0.01, "{}", m.sum());
    }
}
