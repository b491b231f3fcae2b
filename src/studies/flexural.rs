//! The response of a four-point bending fatigue test as AASHTO T 321 /
//! EN 12697-24 annex D report it, from a run's history: the flexural
//! stiffness S of every row from the head force and the midspan deflection
//! relative to the supports (probes), and the failure point, the cycle of
//! the peak of S × N.

use crate::case::Case;
use crate::drive::history::HistoryRow;
use crate::theory::four_point_flexural;

/// The nominal beam of the standard: span, distance of the loads from the
/// supports, width and height, m.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Beam {
    /// Span L between the outer supports, m.
    pub span: f64,
    /// Distance a of each load point from its support, m.
    pub a: f64,
    /// Width b (the lattice's thickness), m.
    pub width: f64,
    /// Height h, m.
    pub height: f64,
}

/// `(N, S)` of every row after cycle 0 with a deflection: S from
/// [`four_point_flexural`] with the force `P` (the response column, N) and
/// `δ = mid - (left + right) / 2` of the probes named `mid`, `left` and
/// `right` (displacements, m).
///
/// # Errors
/// A probe name the case does not have.
pub fn flexural_stiffness(
    case: &Case,
    history: &[HistoryRow],
    beam: Beam,
    [mid, left, right]: [&str; 3],
) -> Result<Vec<(f64, f64)>, String> {
    let index = |name: &str| {
        case.specimen
            .probes
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("the case has no probe named {name:?}"))
    };
    let (m, l, r) = (index(mid)?, index(left)?, index(right)?);
    Ok(history
        .iter()
        .filter_map(|row| {
            let delta = row.probes[m] - 0.5 * (row.probes[l] + row.probes[r]);
            (delta != 0.0).then(|| {
                let (_, _, s) = four_point_flexural(
                    row.response.abs(),
                    delta.abs(),
                    beam.span,
                    beam.a,
                    beam.width,
                    beam.height,
                );
                (row.cycle as f64, s)
            })
        })
        .collect())
}

/// The failure point of T 321: the `(N, S × N)` of the largest `S × N`
/// over the points `(N, S)`; None without a point after cycle 0.
pub fn failure_point(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    points
        .iter()
        .filter(|(n, _)| *n > 0.0)
        .map(|&(n, s)| (n, n * s))
        .fold(None, |best: Option<(f64, f64)>, p| match best {
            Some(b) if b.1 >= p.1 => Some(b),
            _ => Some(p),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_failure_point_is_the_peak_of_s_times_n() {
        // S = 10 - N/10 over N = 10..90: S × N = 10 N - N²/10 peaks at
        // N = 50 (250); the row at cycle 0 is left out.
        let points: Vec<(f64, f64)> = (0..10)
            .map(|k| {
                let n = 10.0 * k as f64;
                (n, 10.0 - n / 10.0)
            })
            .collect();
        assert_eq!(failure_point(&points), Some((50.0, 250.0)));
        assert_eq!(failure_point(&points[..1]), None);
    }
}
