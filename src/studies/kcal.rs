//! Static K-calibration of the centre-cracked plate (SPEC §5).
//!
//! For a crack whose crossing contacts with `|x - W/2| < a` are broken, the
//! peak state is solved, one more crossing contact is removed at the right
//! tip (`da = d/2`), and the state solved again. Under the platen's constant
//! force F the potential energy is `Π = -F u/2`, so the release is
//! `ΔΠ = F (u_after - u_before)/2 = G t da` and `K = sqrt(E0 G)` (plane
//! stress). It is compared with Tada's centre-crack formula
//! `K = σ sqrt(π a) (1 - 0.025 x² + 0.06 x⁴) sqrt(sec(π x/2))`, `x = 2a/W`.

use crate::case::Case;
use crate::lattice::ids::ContactId;
use crate::model::boundary::Control;
use crate::model::Model;
use crate::solver::quasi_static::{QuasiStatic, SolveError};
use crate::theory::tada;

/// One crack length of the calibration.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct KcalRow {
    /// Crack half-length a, m.
    pub a: f64,
    /// Energy release rate from the lattice, J/m².
    pub g: f64,
    /// `sqrt(E0 G)`, Pa·√m.
    pub k_lattice: f64,
    /// Tada's K at a, Pa·√m.
    pub k_tada: f64,
}

/// Why a calibration cannot run.
#[derive(Debug, thiserror::Error)]
pub enum KcalError {
    /// The case is not a centre-cracked plate under imposed stress.
    #[error("{0}")]
    Input(String),
    /// A solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// A calibration as `demfat kcal` runs it: the centre crack's, or the
/// first cut's when the case has cuts.
#[derive(Clone, Debug)]
pub enum Calibration {
    /// [`calibrate`]'s rows.
    Crack(Vec<KcalRow>),
    /// [`calibrate_cut`]'s rows.
    Cut(Vec<CutKcalRow>),
}

impl Calibration {
    /// Calibrates the case's crack, or its first cut.
    pub fn of(case: &Case) -> Result<Self, KcalError> {
        Ok(if case.specimen.cuts.is_empty() {
            Self::Crack(calibrate(case)?)
        } else {
            Self::Cut(calibrate_cut(case)?)
        })
    }

    /// Writes `kcal.csv` ([`write_kcal`] or [`write_cut_kcal`]).
    pub fn write(&self, path: &std::path::Path) -> std::io::Result<()> {
        match self {
            Self::Crack(rows) => write_kcal(path, rows),
            Self::Cut(rows) => write_cut_kcal(path, rows),
        }
    }
}

/// Calibrates K for crack lengths from the case's a0 to `0.8 W/2`.
pub fn calibrate(case: &Case) -> Result<Vec<KcalRow>, KcalError> {
    let Some(a0) = case.geometry.crack_half_length else {
        return Err(KcalError::Input(
            "key 'geometry.crack.half_length' is missing: kcal calibrates a centre-cracked plate or the [[geometry.cut]] of a specimen"
                .into(),
        ));
    };
    if case.loading.control != Control::Stress {
        return Err(KcalError::Input(
            "key 'loading.control' = \"strain\": kcal needs \"stress\" (the platen's constant force)".into(),
        ));
    }
    let model = Model::from_case(case).map_err(|e| KcalError::Input(e.to_string()))?;
    let l = &model.lattice;
    let mut solver = QuasiStatic::new(l, model.dofs(case))?;
    let platen = l.top_row()[0].idx() * 3 + 1;
    let force = case.loading.amplitude * l.carrying_width() * model.thickness;
    let line = model.crack;
    // Crossing contacts right of the centre, by distance.
    let mut right: Vec<(f64, ContactId)> = (0..l.contacts.len())
        .map(ContactId::from_usize)
        .filter(|&c| line.crosses(l, c))
        .map(|c| (l.midpoint(c)[0] - line.centre_x, c))
        .filter(|(x, _)| *x > 0.0)
        .collect();
    right.sort_by(|p, q| p.0.total_cmp(&q.0));
    let da = 0.5 * l.diameter;
    let a_max = 0.8 * 0.5 * case.geometry.width;
    let mut state = model.initial_state();
    let mut rows = Vec::new();
    loop {
        let a = model.crack_length(&state);
        if a > a_max + 1e-12 {
            break;
        }
        if a >= a0 - 1e-12 {
            let Some(&(_, tip)) = right
                .iter()
                .find(|(x, c)| *x > 0.0 && !state.broken[c.idx()])
            else {
                break;
            };
            let before = solver.solve(l, &model.law, &model.stiffness_factors(&state))?[platen];
            let mut extended = state.clone();
            extended.broken[tip.idx()] = true;
            let after = solver.solve(l, &model.law, &model.stiffness_factors(&extended))?[platen];
            let g = 0.5 * force * (after - before) / (model.thickness * da);
            rows.push(KcalRow {
                a,
                g,
                k_lattice: (model.elastic.young * g.max(0.0)).sqrt(),
                k_tada: tada(case.loading.amplitude, a, case.geometry.width),
            });
        }
        // Grow the crack symmetrically by one contact at each tip.
        let cut: Vec<ContactId> = line.initial_crack(l, a + da);
        if cut.iter().all(|c| state.broken[c.idx()]) {
            break;
        }
        for c in cut {
            state.broken[c.idx()] = true;
        }
    }
    Ok(rows)
}
/// Writes `kcal.csv`: `a` (m), `k_lattice`, `k_tada` (Pa·√m), `k_ratio` (-),
/// `g` (J/m²).
pub fn write_kcal(path: &std::path::Path, rows: &[KcalRow]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(std::fs::File::create(path)?));
    w.write_record(["a", "k_lattice", "k_tada", "k_ratio", "g"])?;
    for r in rows {
        w.write_record([
            r.a.to_string(),
            r.k_lattice.to_string(),
            r.k_tada.to_string(),
            (r.k_lattice / r.k_tada).to_string(),
            r.g.to_string(),
        ])?;
    }
    w.flush()
}

/// One crack length of the calibration of a specimen with a cut.
#[derive(Copy, Clone, Debug, PartialEq, serde::Serialize)]
pub struct CutKcalRow {
    /// Crack length from the cut's `from` end, m.
    pub a: f64,
    /// Energy release rate from the lattice, J/m².
    pub g: f64,
    /// `sqrt(E0 G)`, Pa·√m.
    pub k_lattice: f64,
    /// The specimen's reference K at a, Pa·√m (a three-point bend beam
    /// notched from the bottom at midspan: ASTM E399's SE(B)).
    pub k_reference: Option<f64>,
}

/// The spacing of the contacts a cut along `direction` (rad from x)
/// crosses, m: d/2 along a row family (within 15°), the row pitch
/// `sqrt(3)/2 d` across the rows otherwise.
pub fn crossing_spacing(direction: f64, d: f64) -> f64 {
    let along_rows = (0..3).any(|k| {
        let row = f64::from(k) * std::f64::consts::FRAC_PI_3;
        (direction - row).sin().abs() < 15f64.to_radians().sin()
    });
    if along_rows {
        0.5 * d
    } else {
        0.5 * 3f64.sqrt() * d
    }
}

/// The reference of a three-point bend beam notched at midspan from its
/// bottom edge (two supports, one loading region on top, one vertical cut
/// from y = 0): `(span S, depth W)`, else None.
fn single_edge_bend(case: &Case, model: &Model) -> Option<(f64, f64)> {
    let s = &case.specimen;
    let cut = s.cuts.first()?;
    let vertical = (cut.to[0] - cut.from[0]).abs() < 1e-9 && cut.from[1].abs() < 1e-9;
    if s.cuts.len() != 1 || s.supports.len() != 2 || s.loads.len() != 1 || !vertical {
        return None;
    }
    let xs = &model.lattice.particles.x;
    let b = &model.specimen.boundary;
    let (lo, hi) = b
        .supports
        .iter()
        .map(|(p, _)| xs[p.idx()])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    Some((hi - lo, case.geometry.height))
}

/// Calibrates K for a specimen with a cut, under imposed force: the first
/// cut is extended from its tip along its direction in steps of the
/// spacing of the contacts it crosses ([`crossing_spacing`]), the contacts
/// crossing the extended cut broken, each state solved. Between two
/// lengths `a` and `a + h`, `G = F (u(a + h) - u(a)) / (2 t h)` (the
/// potential energy `-F u/2` at constant force) is reported at `a + h/2`,
/// up to 0.8 of the way from the cut's `from` end to the outline.
pub fn calibrate_cut(case: &Case) -> Result<Vec<CutKcalRow>, KcalError> {
    let Some(cut) = case.specimen.cuts.first().copied() else {
        return Err(KcalError::Input(
            "the case has no [[geometry.cut]] (nor geometry.crack): kcal calibrates a crack".into(),
        ));
    };
    if case.loading.control != Control::Force {
        return Err(KcalError::Input(
            "key 'loading.control': kcal of a cut needs \"force\" (the head's constant force)"
                .into(),
        ));
    }
    let model = Model::from_case(case).map_err(|e| KcalError::Input(e.to_string()))?;
    let l = &model.lattice;
    let dofs = model.dofs(case);
    let mut solver = QuasiStatic::new(l, dofs.clone())?;
    let (ux, uy) = (cut.to[0] - cut.from[0], cut.to[1] - cut.from[1]);
    let len0 = ux.hypot(uy);
    let dir = [ux / len0, uy / len0];
    let h = crossing_spacing(uy.atan2(ux), l.diameter);
    // How far the cut's line runs inside the specimen from `from`.
    let outline = case.outline();
    let mut reach = len0;
    while outline.contains(
        [
            cut.from[0] + (reach + h) * dir[0],
            cut.from[1] + (reach + h) * dir[1],
        ],
        0.0,
    ) {
        reach += h;
    }
    let a_max = 0.8 * reach;
    let reference = single_edge_bend(case, &model);
    let force = case.loading.amplitude;
    let base = model.initial_state();
    let state_at = |a: f64| {
        let tip = [cut.from[0] + a * dir[0], cut.from[1] + a * dir[1]];
        let mut s = base.clone();
        for c in 0..l.contacts.len() {
            let (i, j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
            let (p, q) = (
                [l.particles.x[i], l.particles.y[i]],
                [l.particles.x[j], l.particles.y[j]],
            );
            if crate::lattice::outline::crosses_cut(p, q, cut.from, tip) {
                s.broken[c] = true;
            }
        }
        s
    };
    let mut rows = Vec::new();
    let mut a = len0;
    let mut u = {
        let s = state_at(a);
        let x = solver.solve(l, &model.law, &model.stiffness_factors(&s))?;
        dofs.head_displacement(&x)
    };
    while a + h <= a_max + 1e-12 {
        let s = state_at(a + h);
        let x = solver.solve(l, &model.law, &model.stiffness_factors(&s))?;
        let next = dofs.head_displacement(&x);
        let g = 0.5 * force * (next - u) / (model.thickness * h);
        let at = a + 0.5 * h;
        rows.push(CutKcalRow {
            a: at,
            g,
            k_lattice: (model.elastic.young * g.max(0.0)).sqrt(),
            k_reference: reference.map(|(span, depth)| {
                crate::theory::astm_e399_seb(force, span, model.thickness, depth, at)
            }),
        });
        (a, u) = (a + h, next);
    }
    Ok(rows)
}

/// Writes the `kcal.csv` of a cut: `a` (m), `k_lattice` (Pa·√m), `g`
/// (J/m²), and where the specimen has a reference `k_reference` (Pa·√m)
/// and `k_ratio` (-).
pub fn write_cut_kcal(path: &std::path::Path, rows: &[CutKcalRow]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(std::fs::File::create(path)?));
    let with_reference = rows.iter().any(|r| r.k_reference.is_some());
    if with_reference {
        w.write_record(["a", "k_lattice", "g", "k_reference", "k_ratio"])?;
    } else {
        w.write_record(["a", "k_lattice", "g"])?;
    }
    for r in rows {
        let mut record = vec![r.a.to_string(), r.k_lattice.to_string(), r.g.to_string()];
        if let Some(k) = r.k_reference {
            record.push(k.to_string());
            record.push((r.k_lattice / k).to_string());
        }
        w.write_record(record)?;
    }
    w.flush()
}
