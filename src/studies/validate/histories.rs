//! Load histories (SPEC §10): Miner's rule, exact without crack growth, and
//! crack growth in two blocks against the Paris law integrated block by
//! block.

use super::{simulate, Check};
use crate::case::Case;
use crate::model::schedule::{Block, Schedule};
use crate::studies::fixtures::{centre_cracked_plate, strain_plate, ARTICLE_PARIS};
use crate::studies::miner::miner;
use crate::theory;

/// Two blocks of `case` at the scales `first` and `then` of its reference
/// amplitude: `n1` cycles, then `then` until a stop.
fn two_blocks(case: &Case, first: f64, n1: u64, then: f64) -> Case {
    let mut c = case.clone();
    let ratio = c.loading.ratio;
    let block = |cycles, scale: f64| Block {
        cycles,
        amplitude: scale * case.loading.amplitude,
        ratio,
        weight: 1.0,
        life: None,
    };
    c.loading.schedule = Some(Schedule {
        blocks: vec![block(n1, first), block(u64::MAX / 4, then)],
        repeat: Some(1),
        reference: case.loading.amplitude,
    });
    c
}

/// Miner's rule on the uncracked plate under imposed strain: half the life
/// at one amplitude, then the other to E/E0 = 0.5, in both orders
/// (`demfat miner`'s sum), with jumps. Exact for the damage-only lattice up
/// to the integration in cycles; gated at 1 %.
pub fn miner_two_levels() -> Vec<Check> {
    let mut plate = strain_plate();
    plate.stop.max_cycles = 100_000;
    let mut checks = Vec::new();
    // N = 104.88 at 1.25e-4 and 42.18 at 1.2 × (docs/model.md): half of each.
    for (first, n1, then, label) in [(1.0, 52, 1.2, "low-high"), (1.2, 21, 1.0, "high-low")] {
        let case = two_blocks(&plate, first, n1, then);
        let m = miner(&case).unwrap_or_else(|e| unreachable!("the plate's history runs: {e}"));
        checks.push(Check::relative(
            format!("Miner's rule, uncracked plate, strain, {label}: Σ n_i/N_i"),
            m.sum(),
            1.0,
            0.01,
            format!("{n1} cycles at {first} × 1.25e-4, then {then} × to E/E0 = 0.5; jumps"),
        ));
    }
    checks
}

/// Cycles to the first history row with a crack at least `a` long.
fn cycles_to(result: &crate::drive::run_loop::RunResult, a: f64) -> f64 {
    result
        .history
        .iter()
        .find(|r| r.crack_length >= a - 1e-9)
        .map_or(f64::NAN, |r| r.cycle as f64)
}

/// The centre-cracked plate (a0, d) under two stress levels `high` and
/// `low` (scales of 1.25 MPa), each alone and in two blocks in both orders
/// (half the first level's Paris life, then the other to `until`): cycles
/// to `until` against the Paris law with Tada's K integrated block by block
/// (`N_eq = Σ n_i s_i^m` reference cycles; no sequence effect). The coupled
/// model's sequence effect is the ratio of the two orders. Info rows: the
/// lattice's growth at one level departs from Paris by its own amount
/// (damage-limited below the reference, docs/model.md).
pub fn crack_growth_blocks(a0: f64, d: f64, until: f64, (high, low): (f64, f64)) -> Vec<Check> {
    let p = ARTICLE_PARIS;
    let mut plate = centre_cracked_plate(a0, d);
    plate.paris = Some(p);
    plate.stop.crack_length = Some(until + 0.0005);
    plate.stop.stiffness_ratio = None;
    plate.stop.max_cycles = 2000;
    let sigma = plate.loading.amplitude;
    let width = plate.geometry.width;
    let reference = theory::paris_cycles(p.c, p.m, sigma, width, a0, until);
    let label = format!(
        "crack growth in blocks, a0 = {} mm, d = {} mm",
        a0 * 1e3,
        d * 1e3
    );
    let mut checks = Vec::new();
    let mut level = |scale: f64| -> f64 {
        let mut alone = plate.clone();
        alone.loading.amplitude = scale * sigma;
        let got = cycles_to(&simulate(&alone), until);
        let paris = reference / scale.powf(p.m);
        checks.push(Check::info(
            format!(
                "{label}: {scale} × 1.25 MPa alone, cycles to a = {} mm (theory: Paris-Tada)",
                until * 1e3
            ),
            got,
            paris,
            format!("{:.3} x Paris", got / paris),
        ));
        got
    };
    level(high);
    level(low);
    let mut orders = Vec::new();
    for (first, then, name) in [(high, low, "high-low"), (low, high, "low-high")] {
        let n1 = (0.5 * reference / first.powf(p.m)).round();
        let paris = n1 + (reference - n1 * first.powf(p.m)) / then.powf(p.m);
        let got = cycles_to(
            &simulate(&two_blocks(&plate, first, n1 as u64, then)),
            until,
        );
        checks.push(Check::info(
            format!(
                "{label}: {name} ({n1} cycles at {first} ×, then {then} ×), cycles to a = {} mm (theory: Paris-Tada block by block)",
                until * 1e3
            ),
            got,
            paris,
            format!("{:.3} x Paris", got / paris),
        ));
        orders.push((got, paris));
    }
    checks.push(Check::info(
        format!("{label}: sequence effect, cycles high-low / low-high (Paris alone: ratio of its totals)"),
        orders[0].0 / orders[1].0,
        orders[0].1 / orders[1].1,
        "the damage ahead of the tip grows as s^(β+1), Paris as s^m",
    ));
    checks
}
