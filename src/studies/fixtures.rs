//! The article's specimens as cases: the bundled uncracked plates, the
//! centre-cracked plate at any a0 and d, and its Paris law. One source for
//! the validation suite, the tests and the benches.

use std::sync::atomic::AtomicBool;

use crate::case::{Case, Paris};
use crate::drive::run_loop::RunResult;
use crate::lattice::ids::ContactId;
use crate::model::state::DamageState;
use crate::model::Model;
use crate::runner::{run_case, Failure, RunOptions};

/// The Paris law of the article's centre-cracked plate (§5.2):
/// c = 3e-10 m/cycle/(Pa·√m)^m, m = 1.03, no threshold, no toughness, ΔK
/// that of the case's within-cycle scheme.
pub const ARTICLE_PARIS: Paris = Paris {
    c: 3e-10,
    m: 1.03,
    threshold: None,
    toughness: None,
    delta_k: None,
};

/// The intact contact across the centre crack's line nearest to the right
/// of its centre: the right tip's next contact.
pub fn next_right_contact(model: &Model, state: &DamageState) -> Option<ContactId> {
    let l = &model.lattice;
    let line = model.crack;
    (0..l.contacts.len())
        .map(ContactId::from_usize)
        .filter(|&c| line.crosses(l, c) && !state.broken[c.idx()])
        .filter(|&c| l.midpoint(c)[0] > line.centre_x)
        .min_by(|&a, &b| l.midpoint(a)[0].total_cmp(&l.midpoint(b)[0]))
}

/// Parses a case bundled into the binary (`cases/`); every bundled case is
/// valid (the tests parse each one).
fn bundled(text: &str) -> Case {
    Case::from_toml(text).unwrap_or_else(|e| unreachable!("a bundled case is invalid: {e}"))
}

/// The bundled uncracked plate under imposed strain.
pub fn strain_plate() -> Case {
    bundled(include_str!("../../cases/uncracked_plate.toml"))
}

/// The bundled uncracked plate under imposed stress.
pub fn stress_plate() -> Case {
    bundled(include_str!("../../cases/uncracked_plate_stress.toml"))
}

/// The article's centre-cracked plate (80 × 120 mm, 1.25 MPa, R = -1) with
/// a crack of half-length `a0` (m) at disc diameter `d` (m), without a
/// Paris law (damage only; set [`ARTICLE_PARIS`] for crack growth).
pub fn centre_cracked_plate(a0: f64, d: f64) -> Case {
    let mut case = stress_plate();
    case.geometry.height = 0.120;
    case.geometry.diameter = d;
    case.geometry.thickness = d;
    case.geometry.crack_half_length = Some(a0);
    case
}

/// Runs a case in memory (no output folder).
pub fn simulate(case: &Case) -> Result<RunResult, Failure> {
    let stop = AtomicBool::new(false);
    let options = RunOptions {
        out: None,
        progress: false,
        interrupt: &stop,
        resume: false,
        threads: None,
        allow_large: false,
    };
    run_case(case, &options).map(|(_, result)| result)
}

/// The bundled four-point bending beam (AASHTO T321 geometry).
pub fn four_point_beam() -> Case {
    bundled(include_str!("../../cases/four_point_bending.toml"))
}

/// The bundled indirect tensile disc (EN 12697-24 annex E geometry).
pub fn tensile_disc() -> Case {
    bundled(include_str!("../../cases/indirect_tensile_disc.toml"))
}

/// `case` at disc diameter `d` (m), its support and load regions re-drawn
/// for it: each keeps its x centre, spans `half_width` (m, a function of
/// its width in the case; `d/2`: a pin on a single disc) either side of it,
/// and holds the lattice's bottom row (a region below the middle of the
/// bounding box) or its top row (above it), half a row pitch either side.
pub fn at_diameter(case: &Case, d: f64, half_width: impl Fn(f64) -> f64) -> Case {
    let mut case = case.clone();
    case.geometry.diameter = d;
    let top = case.geometry.height;
    // The grid's rows (SPEC §9): y = r + i √3/2 d from the bounding box.
    let (r, pitch) = (0.5 * d, crate::lattice::row_spacing(d));
    let top_row = r + ((top - r) / pitch + 1e-9).floor() * pitch;
    let redraw = |region: &mut crate::case::specimen::Region| {
        let x = 0.5 * (region.lo[0] + region.hi[0]);
        let w = half_width(region.hi[0] - region.lo[0]);
        let (lo, hi) = if region.lo[1] < 0.5 * top {
            (0.0, r + 0.5 * pitch)
        } else {
            (top_row - 0.5 * pitch, top)
        };
        *region = crate::case::specimen::Region {
            lo: [x - w, lo],
            hi: [x + w, hi],
        };
    };
    for s in &mut case.specimen.supports {
        redraw(&mut s.region);
    }
    for l in &mut case.specimen.loads {
        redraw(&mut l.region);
    }
    case
}

/// The bundled notched three-point bending beam (SE(B) proportions).
pub fn notched_beam() -> Case {
    bundled(include_str!("../../cases/notched_three_point_bending.toml"))
}

/// The notched beam at disc diameter `d` (m) with a notch `a0` (m) deep:
/// pins on single discs, the notch between disc centres at `x = L/2 + d/4`.
pub fn notched_beam_at(d: f64, a0: f64) -> Case {
    let mut case = at_diameter(&notched_beam(), d, |_| 0.5 * d);
    let x = 0.5 * case.geometry.width + 0.25 * d;
    case.specimen.cuts = vec![crate::case::specimen::Cut {
        from: [x, 0.0],
        to: [x, a0],
    }];
    case
}
