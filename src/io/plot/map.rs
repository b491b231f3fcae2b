//! Damage maps in the style of the article's Fig. 19: every disc coloured by
//! the mean damage of its contacts (a broken contact counts as D = 1), the
//! broken contacts drawn as crack faces (a segment of length d across the
//! contact point), and a colour bar.

use std::path::Path;

use plotters::prelude::*;

use super::chart::ensure_font;
use crate::lattice::ids::{ContactId, ParticleId};
use crate::lattice::Lattice;
use crate::model::state::DamageState;

/// The viridis colour map at `v` in [0, 1], interpolated between five of
/// its published anchor colours.
pub fn viridis(v: f64) -> RGBColor {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = v.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let (a, b) = (ANCHORS[k], ANCHORS[k + 1]);
    let mix = |x: f64, y: f64| (x + f * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Mean damage of each particle's contacts (broken = 1).
pub fn particle_damage(lattice: &Lattice, state: &DamageState) -> Vec<f64> {
    (0..lattice.particles.len())
        .map(|p| {
            let cs = lattice.contacts_of(ParticleId::from_usize(p));
            if cs.is_empty() {
                return 1.0;
            }
            cs.iter()
                .map(|c| {
                    if state.broken[c.idx()] {
                        1.0
                    } else {
                        state.damage[c.idx()]
                    }
                })
                .sum::<f64>()
                / cs.len() as f64
        })
        .collect()
}

fn io_error(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Writes the damage map of `state` at `cycle` to `path` (PNG): the discs
/// coloured by their damage, broken contacts in red, and with aggregates
/// the boundaries of the phases in black.
pub fn write_damage_map(
    path: &Path,
    model: &crate::model::Model,
    state: &DamageState,
    cycle: u64,
) -> std::io::Result<()> {
    let lattice = &model.lattice;
    ensure_font();
    let xs = &lattice.particles.x;
    let ys = &lattice.particles.y;
    let r = lattice.radius();
    let (w, h) = (
        xs.iter().fold(0.0f64, |a, x| a.max(*x)) + r,
        ys.iter().fold(0.0f64, |a, y| a.max(*y)) + r,
    );
    // Plate area about 860 px tall; the colour bar gets 150 px.
    let scale = 800.0 / h;
    let plate_px = ((w * scale) as u32 + 130).max(300);
    let size = (plate_px + 150, 920);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(io_error)?;
    let (left, right) = root.split_horizontally(plate_px);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            format!("damage after N = {cycle} cycles"),
            ("sans-serif", 24),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..w * 1e3, 0.0..h * 1e3)
        .map_err(io_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| super::chart::tick(*v, false))
        .y_label_formatter(&|v| super::chart::tick(*v, false))
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(io_error)?;
    let damage = particle_damage(lattice, state);
    let radius_px = ((r * scale) as i32).max(1);
    chart
        .draw_series((0..xs.len()).map(|p| {
            Circle::new(
                (xs[p] * 1e3, ys[p] * 1e3),
                radius_px,
                viridis(damage[p]).filled(),
            )
        }))
        .map_err(io_error)?;
    let cs = &lattice.contacts;
    // A contact's segment across it (the face two discs share).
    let face = |c: usize, style: ShapeStyle| {
        let m = lattice.midpoint(ContactId::from_usize(c));
        let t = [-cs.ny[c] * r, cs.nx[c] * r];
        PathElement::new(
            vec![
                ((m[0] - t[0]) * 1e3, (m[1] - t[1]) * 1e3),
                ((m[0] + t[0]) * 1e3, (m[1] + t[1]) * 1e3),
            ],
            style,
        )
    };
    if let Some(phase) = &model.factors.aggregate {
        chart
            .draw_series(
                (0..cs.len())
                    .filter(|&c| phase[cs.i[c].idx()] != phase[cs.j[c].idx()])
                    .map(|c| face(c, BLACK.stroke_width(1))),
            )
            .map_err(io_error)?;
    }
    chart
        .draw_series(
            (0..cs.len())
                .filter(|&c| state.broken[c])
                .map(|c| face(c, RED.stroke_width(3))),
        )
        .map_err(io_error)?;
    // Colour bar.
    let mut bar = ChartBuilder::on(&right)
        .margin_top(80)
        .margin_bottom(120)
        .margin_right(70)
        .y_label_area_size(0)
        .right_y_label_area_size(50)
        .caption("D", ("sans-serif", 22))
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(io_error)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(io_error)?;
    bar.draw_series((0..100).map(|k| {
        let (a, b) = (k as f64 / 100.0, (k + 1) as f64 / 100.0);
        Rectangle::new([(0.0, a), (1.0, b)], viridis(0.5 * (a + b)).filled())
    }))
    .map_err(io_error)?;
    // The key of the crack faces, under the colour bar (not over the plate).
    let y = size.1 as i32 - 70;
    right
        .draw(&PathElement::new(
            vec![(8, y), (32, y)],
            RED.stroke_width(3),
        ))
        .map_err(io_error)?;
    right
        .draw(&Text::new("broken", (38, y - 16), ("sans-serif", 16)))
        .map_err(io_error)?;
    right
        .draw(&Text::new("contact", (38, y + 2), ("sans-serif", 16)))
        .map_err(io_error)?;
    root.present().map_err(io_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_middle() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        // Clamped outside [0, 1].
        assert_eq!(viridis(-1.0), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
    }
}
