//! Load histories in blocks (SPEC §10): `[[loading.block]]` tables of
//! cycles at an amplitude and a load ratio, run in order `loading.repeat`
//! times (or for ever), an amplitude of 0 a rest.
//!
//! The lattice is linear at fixed damage, so a block at amplitude `A` loads
//! every contact with the strains of the reference amplitude `A_ref`
//! (`loading.amplitude`, at which every peak is solved and every history row
//! is measured) times `A / A_ref`: a block changes the damage rates only,
//! `dY/dN = C/(β+1) (s ε̄)^(β+1) g(R)` with `s = A / A_ref`.

use serde::Serialize;

use crate::laws::damage::LoadRatio;

/// The load of a cycle relative to the reference peak.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Load {
    /// Peak load over the reference amplitude, -.
    pub scale: f64,
    /// Load ratio R of the cycle.
    pub ratio: LoadRatio,
    /// The fraction of a cycle each cycle of the block is: 0.5 for the half
    /// cycles of a rainflow count, 1 otherwise.
    #[serde(default = "one")]
    pub weight: f64,
}

fn one() -> f64 {
    1.0
}

impl Load {
    /// ΔK of a cycle of this load over ΔK at the reference load of ratio
    /// `reference`: the field scales with the load, and only the tensile
    /// part of a cycle counts (`crate::laws::paris::range_fraction`).
    pub fn range_scale(&self, reference: LoadRatio) -> f64 {
        use crate::laws::paris::range_fraction;
        self.scale * range_fraction(self.ratio) / range_fraction(reference)
    }

    /// The reference cycles that one cycle of this load is worth to the
    /// Paris law `da/dN = c ΔK^m`: `weight (ΔK / ΔK_ref)^m`.
    pub fn paris_cycles(&self, m: f64, reference: LoadRatio) -> f64 {
        if self.scale == 0.0 {
            return 0.0;
        }
        self.weight * self.range_scale(reference).powf(m)
    }
}

/// One block of a load history.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Block {
    /// Cycles in the block.
    pub cycles: u64,
    /// Peak amplitude, in the control's unit (0: a rest).
    pub amplitude: f64,
    /// Load ratio R.
    pub ratio: LoadRatio,
    /// The fraction of a full cycle each of its cycles is (0.5: a half
    /// cycle of a rainflow count).
    pub weight: f64,
    /// The constant-amplitude life at the block's load that the user gave
    /// (`[[loading.block]] life`, cycles), for the Miner sum.
    pub life: Option<f64>,
}

impl Block {
    /// The load of each of its cycles relative to the reference amplitude
    /// `reference`.
    pub fn load(&self, reference: f64) -> Load {
        Load {
            scale: self.amplitude / reference,
            ratio: self.ratio,
            weight: self.weight,
        }
    }
}

/// The cycles a history spent at one of its distinct loads.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCycles {
    /// Peak amplitude, in the control's unit.
    pub amplitude: f64,
    /// Load ratio R.
    pub ratio: LoadRatio,
    /// Cycles at it (half cycles count half), n_i.
    pub cycles: f64,
    /// Its constant-amplitude life N_i, where a block gave it.
    pub life: Option<f64>,
}

/// Blocks run in order, `repeat` times (None: until a stop).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Schedule {
    /// The blocks.
    pub blocks: Vec<Block>,
    /// How many times the list runs (None: for ever).
    pub repeat: Option<u64>,
    /// The reference amplitude the peaks are solved at.
    pub reference: f64,
}

impl Schedule {
    /// The blocks of a load history's turning points counted by rainflow
    /// (ASTM E1049), in counted order. Two half cycles in a row over the
    /// same range and mean are one cycle; each cycle (weight 1) or half
    /// cycle left (weight 0.5) is a cycle at the peak of its range and the
    /// ratio valley / peak (a rest when the peak is not above 0:
    /// compression only); equal cycles in a row are one block.
    pub fn from_history(points: &[f64], reference: f64) -> Self {
        let counted = crate::spectrum::rainflow::count(points);
        let mut cycles: Vec<(f64, f64, f64)> = Vec::new(); // (peak, valley, weight)
        let mut k = 0;
        while k < counted.len() {
            let c = counted[k];
            let pairs_next = counted.get(k + 1).is_some_and(|n| {
                c.count == 0.5 && n.count == 0.5 && n.range == c.range && n.mean == c.mean
            });
            if pairs_next {
                cycles.push((c.peak(), c.valley(), 1.0));
                k += 2;
            } else {
                cycles.push((c.peak(), c.valley(), c.count));
                k += 1;
            }
        }
        let mut blocks: Vec<Block> = Vec::new();
        for (peak, valley, weight) in cycles {
            let (amplitude, ratio) = if peak > 0.0 {
                (peak, valley / peak)
            } else {
                (0.0, 0.0)
            };
            let ratio =
                LoadRatio::new(ratio).unwrap_or_else(|| unreachable!("valley < peak gives R < 1"));
            match blocks.last_mut() {
                Some(b) if b.amplitude == amplitude && b.ratio == ratio && b.weight == weight => {
                    b.cycles += 1;
                }
                _ => blocks.push(Block {
                    cycles: 1,
                    amplitude,
                    ratio,
                    weight,
                    life: None,
                }),
            }
        }
        Self {
            blocks,
            repeat: Some(1),
            reference,
        }
    }

    /// Cycles in one pass of the block list.
    fn pass(&self) -> u64 {
        self.blocks.iter().map(|b| b.cycles).sum()
    }

    /// Cycles in the whole history (None: for ever).
    pub fn total(&self) -> Option<u64> {
        self.repeat.map(|r| r * self.pass())
    }

    /// The block (its index in the list) that runs cycle `n` (1-based; the
    /// last block for a cycle past the end).
    pub fn block_of(&self, n: u64) -> usize {
        let pass = self.pass();
        let n = match self.total() {
            Some(total) if n > total => total,
            _ => n,
        };
        let mut within = (n.max(1) - 1) % pass;
        for (k, b) in self.blocks.iter().enumerate() {
            if within < b.cycles {
                return k;
            }
            within -= b.cycles;
        }
        self.blocks.len() - 1
    }

    /// The load of cycle `n` (1-based).
    pub fn load_of(&self, n: u64) -> Load {
        self.blocks[self.block_of(n)].load(self.reference)
    }

    /// The cycles each block has run in the first `end` cycles of the
    /// history (the last one fractional; capped at the history's end).
    fn cycles_in_blocks(&self, end: f64) -> Vec<f64> {
        let end = match self.total() {
            Some(total) => end.min(total as f64),
            None => end,
        }
        .max(0.0);
        let pass = self.pass() as f64;
        let passes = (end / pass).floor();
        let mut within = end - passes * pass;
        self.blocks
            .iter()
            .map(|b| {
                let partial = within.min(b.cycles as f64);
                within -= partial;
                passes * b.cycles as f64 + partial
            })
            .collect()
    }

    /// The cycles spent at each distinct load (in the order they first
    /// run; rests left out) in the first `end` cycles of the history (the
    /// last one fractional).
    pub fn cycles_at_loads(&self, end: f64) -> Vec<LoadCycles> {
        let mut out: Vec<LoadCycles> = Vec::new();
        for (b, n) in self.blocks.iter().zip(self.cycles_in_blocks(end)) {
            if b.amplitude == 0.0 {
                continue;
            }
            let n = n * b.weight;
            match out
                .iter_mut()
                .find(|l| l.amplitude == b.amplitude && l.ratio == b.ratio)
            {
                Some(l) => {
                    l.cycles += n;
                    l.life = l.life.or(b.life);
                }
                None => out.push(LoadCycles {
                    amplitude: b.amplitude,
                    ratio: b.ratio,
                    cycles: n,
                    life: b.life,
                }),
            }
        }
        out
    }

    /// The Paris clock at time `at` (cycles, fractional inside a cycle): the
    /// reference cycles that the history's cycles up to `at` are worth to
    /// `da/dN = c ΔK^m` ([`Load::paris_cycles`]); a crack tip's Paris time
    /// is counted on it, so that a tip breaks after `Δa / (c ΔK_ref^m)` of
    /// it whatever the blocks between.
    pub fn paris_clock(&self, at: f64, m: f64, reference: LoadRatio) -> f64 {
        self.blocks
            .iter()
            .zip(self.cycles_in_blocks(at))
            .map(|(b, n)| n * b.load(self.reference).paris_cycles(m, reference))
            .sum()
    }

    /// The first block boundary after `completed` cycles: the number of
    /// completed cycles at which the running block ends (None past the end).
    pub fn next_boundary(&self, completed: u64) -> Option<u64> {
        let pass = self.pass();
        if self.total().is_some_and(|t| completed >= t) {
            return None;
        }
        let base = completed / pass * pass;
        let mut end = base;
        for b in &self.blocks {
            end += b.cycles;
            if end > completed {
                return Some(end);
            }
        }
        Some(base + pass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schedule(repeat: Option<u64>) -> Schedule {
        let r = LoadRatio::new(-1.0).unwrap();
        Schedule {
            blocks: vec![
                Block {
                    cycles: 3,
                    amplitude: 2.0,
                    ratio: r,
                    weight: 1.0,
                    life: None,
                },
                Block {
                    cycles: 2,
                    amplitude: 0.0,
                    ratio: r,
                    weight: 1.0,
                    life: None,
                },
            ],
            repeat,
            reference: 4.0,
        }
    }

    #[test]
    fn a_constant_history_is_one_block_and_e1049_gives_its_blocks() {
        // 0, 2, -2, 2, ..., -2: the first half cycle (0 to 2), then full
        // cycles of ±2 at R = -1 (two halves each), merged into one block.
        let mut points = vec![0.0];
        for _ in 0..4 {
            points.extend([2.0, -2.0]);
        }
        let s = Schedule::from_history(&points, 2.0);
        assert_eq!(s.blocks.len(), 3, "{:?}", s.blocks);
        assert_eq!((s.blocks[0].amplitude, s.blocks[0].weight), (2.0, 0.5));
        assert_eq!(s.blocks[0].ratio.value(), 0.0);
        // E1049 counts 2 to -2 as a half cycle here, then pairs of halves.
        let full: u64 = s
            .blocks
            .iter()
            .filter(|b| b.weight == 1.0)
            .map(|b| b.cycles)
            .sum();
        let half: u64 = s
            .blocks
            .iter()
            .filter(|b| b.weight == 0.5)
            .map(|b| b.cycles)
            .sum();
        assert_eq!(2 * full + half, 8, "{:?}", s.blocks);
        // The worked example: ranges 3 (½), 4 (½ + 1), 8 (½), 9 (½), 8 (½), 6 (½).
        let e = Schedule::from_history(&[-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0], 1.0);
        let weights: f64 = e.blocks.iter().map(|b| b.weight * b.cycles as f64).sum();
        assert_eq!(weights, 4.0);
        // -1 to 3 (one cycle): peak 3, R = -1/3.
        assert!(e
            .blocks
            .iter()
            .any(|b| b.amplitude == 3.0 && b.weight == 1.0));
    }

    #[test]
    fn the_cycles_at_each_load_add_up_over_passes() {
        // 3 loaded cycles a pass of 5: 10.5 cycles are two passes and half
        // a loaded cycle; the rest is left out.
        let s = schedule(Some(3));
        let loads = s.cycles_at_loads(10.5);
        assert_eq!(loads.len(), 1);
        assert_eq!((loads[0].amplitude, loads[0].cycles), (2.0, 6.5));
        assert_eq!(s.cycles_at_loads(100.0)[0].cycles, 9.0);
    }

    #[test]
    fn the_paris_clock_counts_reference_cycles() {
        // Blocks of 3 cycles at half the reference and 2 of rest, twice:
        // each loaded cycle is worth 0.5^m reference cycles, a rest none.
        let s = schedule(Some(2));
        let r = LoadRatio::new(-1.0).unwrap();
        let m = 3.0;
        assert_eq!(s.paris_clock(0.0, m, r), 0.0);
        assert_eq!(s.paris_clock(2.0, m, r), 0.25);
        assert_eq!(s.paris_clock(4.5, m, r), 0.375);
        assert_eq!(s.paris_clock(6.5, m, r), 0.375 + 0.1875);
        // Past the end of the history the clock stops.
        assert_eq!(s.paris_clock(50.0, m, r), 0.75);
        // R = 0.5 halves the range against a reference at R = -1 (2^-m),
        // and a half cycle counts half.
        let half = Load {
            scale: 1.0,
            ratio: LoadRatio::new(0.5).unwrap(),
            weight: 0.5,
        };
        assert_eq!(half.paris_cycles(m, r), 0.0625);
        assert_eq!(half.range_scale(LoadRatio::new(0.5).unwrap()), 1.0);
    }

    #[test]
    fn blocks_follow_each_other_and_repeat() {
        let s = schedule(Some(2));
        let blocks: Vec<usize> = (1..=10).map(|n| s.block_of(n)).collect();
        assert_eq!(blocks, vec![0, 0, 0, 1, 1, 0, 0, 0, 1, 1]);
        assert_eq!(s.total(), Some(10));
        assert_eq!(s.load_of(1).scale, 0.5);
        assert_eq!(s.load_of(4).scale, 0.0);
        // Boundaries after 0, 3, 4 and 5 completed cycles.
        assert_eq!(s.next_boundary(0), Some(3));
        assert_eq!(s.next_boundary(3), Some(5));
        assert_eq!(s.next_boundary(4), Some(5));
        assert_eq!(s.next_boundary(5), Some(8));
        assert_eq!(s.next_boundary(10), None);
        let forever = schedule(None);
        assert_eq!(forever.next_boundary(10), Some(13));
        assert_eq!(forever.block_of(104), 1);
    }
}
