//! Aggregates (SPEC §11): circular inclusions of a second phase, sized by
//! a Fuller grading and placed at random without overlap (take-and-place),
//! each disc of the lattice taking the phase of its centre.
//!
//! Sizes: the aggregate area `fraction × A` (A the specimen's area) is split
//! over 8 sieve intervals between `min_size` and `max_size`, equal in
//! log(size), in proportion to the 2D Fuller curve `P(D) = sqrt(D/D_max)`
//! (the share of the aggregate area below D, scaled to the range); each
//! interval is filled with diameters drawn uniformly in it until its share
//! is reached (the last one completing it). Placement: largest first, each
//! at uniform random points of the bounding box until its circle lies inside
//! the specimen (centre at least a radius from the boundary) and apart from
//! every circle placed, up to [`ATTEMPTS`] tries. Random numbers: ChaCha8
//! seeded by the case's seed on stream [`STREAM`].

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::lattice::outline::{Outline, Point};

/// The random stream of the aggregates (the fields use streams 0, 1, ...).
pub const STREAM: u64 = 1 << 32;

/// Tries to place one aggregate before the placement gives up.
pub const ATTEMPTS: usize = 20_000;

/// Sieve intervals of the grading.
pub const SIEVES: usize = 8;

/// `[mesostructure.aggregates]`, with the aggregate phase's parameters as
/// factors of the matrix's, and `[mesostructure.itz]`.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct AggregateSpec {
    /// Target area fraction of the aggregates.
    pub fraction: f64,
    /// Smallest diameter, m.
    pub min_size: f64,
    /// Largest diameter, m.
    pub max_size: f64,
    /// The aggregates' factors on Young's modulus, damage C and Paris c.
    pub phase: PhaseFactors,
    /// The aggregate phase's own L2R α and β (None: the matrix's), for the
    /// contacts joining two aggregate discs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// See `alpha`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The factors of the contacts joining an aggregate disc to a matrix
    /// disc (the interfacial transition zone), relative to the matrix.
    pub itz: PhaseFactors,
}

/// Factors on the contact parameters.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct PhaseFactors {
    /// Young's modulus.
    pub young: f64,
    /// Damage C.
    pub damage_c: f64,
    /// Paris c.
    pub paris_c: f64,
}

/// One placed aggregate.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Aggregate {
    /// Centre, m.
    pub centre: Point,
    /// Radius, m.
    pub radius: f64,
}

/// The diameters of the grading for an aggregate area `area` (m²), largest
/// first: the sieves from the largest down, each filled until the area so
/// far reaches the Fuller share of the sieves done (so the last aggregate
/// of a sieve that overshoots is made up for by the next), the total
/// exceeding `area` by less than one aggregate of the smallest sieve.
pub fn sizes(rng: &mut ChaCha8Rng, area: f64, min: f64, max: f64) -> Vec<f64> {
    let disc = |d: f64| 0.25 * std::f64::consts::PI * d * d;
    let mut out = Vec::new();
    let mut filled = 0.0;
    if max <= min {
        while filled < area {
            filled += disc(min);
            out.push(min);
        }
        return out;
    }
    let passing = |d: f64| (d / max).sqrt();
    let edge = |k: usize| min * (max / min).powf(k as f64 / SIEVES as f64);
    let span = passing(max) - passing(min);
    for k in (0..SIEVES).rev() {
        let (lo, hi) = (edge(k), edge(k + 1));
        // The share of the sieves from k up.
        let target = area * (passing(max) - passing(lo)) / span;
        while filled < target {
            let d = rng.random_range(lo..hi);
            filled += disc(d);
            out.push(d);
        }
    }
    out.sort_by(|a, b| b.total_cmp(a));
    out
}

/// Places the aggregates of `spec` in `outline` from `seed`.
///
/// # Errors
/// An aggregate that found no free place in [`ATTEMPTS`] tries: the
/// message gives the fraction placed so far.
pub fn place(outline: &Outline, spec: &AggregateSpec, seed: u64) -> Result<Vec<Aggregate>, String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(STREAM);
    let area = outline.area();
    let diameters = sizes(&mut rng, spec.fraction * area, spec.min_size, spec.max_size);
    let (lo, hi) = outline.bounding_box();
    let mut placed: Vec<Aggregate> = Vec::with_capacity(diameters.len());
    let mut covered = 0.0;
    for d in diameters {
        let r = 0.5 * d;
        let mut found = None;
        for _ in 0..ATTEMPTS {
            let c = [
                rng.random_range(lo[0]..hi[0]),
                rng.random_range(lo[1]..hi[1]),
            ];
            if outline.contains(c, 0.0)
                && outline.distance_to_boundary(c) >= r
                && placed.iter().all(|a| {
                    let (dx, dy) = (a.centre[0] - c[0], a.centre[1] - c[1]);
                    dx * dx + dy * dy >= (a.radius + r).powi(2)
                })
            {
                found = Some(c);
                break;
            }
        }
        let Some(centre) = found else {
            return Err(format!(
                "key 'mesostructure.aggregates.fraction' = {}: an aggregate of {:.4} m found no free place after {} placed ({:.3} of the area): lower the fraction or the largest size",
                spec.fraction,
                d,
                placed.len(),
                covered / area
            ));
        };
        covered += std::f64::consts::PI * r * r;
        placed.push(Aggregate { centre, radius: r });
    }
    Ok(placed)
}

/// Whether each point lies in an aggregate.
pub fn inside(points: impl Iterator<Item = Point>, aggregates: &[Aggregate]) -> Vec<bool> {
    points
        .map(|p| {
            aggregates.iter().any(|a| {
                let (dx, dy) = (a.centre[0] - p[0], a.centre[1] - p[1]);
                dx * dx + dy * dy <= a.radius * a.radius
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(fraction: f64) -> AggregateSpec {
        let one = PhaseFactors {
            young: 1.0,
            damage_c: 1.0,
            paris_c: 1.0,
        };
        AggregateSpec {
            fraction,
            min_size: 0.004,
            max_size: 0.016,
            phase: one,
            alpha: None,
            beta: None,
            itz: one,
        }
    }

    #[test]
    fn the_grading_fills_its_area_by_the_fuller_curve() {
        // The sizes cover the target area (the last of each sieve may
        // overshoot by one aggregate) and half the area lies below the
        // size where sqrt(D/D_max) is halfway along the range.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let area = 0.4 * 0.08 * 0.12;
        let d = sizes(&mut rng, area, 0.004, 0.016);
        let a = |d: &f64| 0.25 * std::f64::consts::PI * d * d;
        let total: f64 = d.iter().map(a).sum();
        let smallest_sieve = 0.004 * 4f64.powf(1.0 / 8.0);
        assert!(
            total >= area && total < area + a(&smallest_sieve),
            "{total} against {area}"
        );
        assert!(d.windows(2).all(|w| w[0] >= w[1]));
        assert!(d.iter().all(|d| (0.004..=0.016).contains(d)));
        // P = sqrt(D/0.016) from 0.5 to 1: halfway at 0.75, D = 9 mm.
        let below: f64 = d.iter().filter(|d| **d < 0.009).map(a).sum();
        assert!((below / total - 0.5).abs() < 0.08, "{}", below / total);
    }

    #[test]
    fn aggregates_lie_inside_and_apart() {
        let outline = Outline::Rectangle {
            width: 0.08,
            height: 0.12,
        };
        let placed = place(&outline, &spec(0.4), 3).unwrap();
        for (k, a) in placed.iter().enumerate() {
            assert!(outline.distance_to_boundary(a.centre) >= a.radius);
            for b in &placed[..k] {
                let d = ((a.centre[0] - b.centre[0]).powi(2) + (a.centre[1] - b.centre[1]).powi(2))
                    .sqrt();
                assert!(d >= a.radius + b.radius - 1e-15);
            }
        }
        let covered: f64 = placed
            .iter()
            .map(|a| std::f64::consts::PI * a.radius.powi(2))
            .sum();
        assert!(covered / outline.area() >= 0.4);
        // The same seed places the same aggregates.
        assert_eq!(placed, place(&outline, &spec(0.4), 3).unwrap());
        // Too dense a packing is reported: one size at 0.6, above the
        // 0.547 that random sequential placement of equal discs reaches.
        let mut equal = spec(0.6);
        equal.min_size = 0.008;
        equal.max_size = 0.008;
        let err = place(&outline, &equal, 3).unwrap_err();
        assert!(
            err.starts_with("key 'mesostructure.aggregates.fraction' = 0.6"),
            "{err}"
        );
    }
}
