//! Line and point charts written as PNG and SVG with plotters, with a
//! bundled font (DejaVu Sans, its licence beside it) so that no system font
//! library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The bundled font, registered once as "sans-serif".
pub(crate) fn ensure_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("fonts/DejaVuSans.ttf");
        // The bytes are a valid TTF; a failure would only mean no text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// How a series is drawn.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// A dashed line (theory curves).
    Dashed,
    /// Dots.
    Points,
}

/// One named series of (x, y) points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Line or dots.
    pub mark: Mark,
    /// Colour index into the palette.
    pub colour: usize,
}

/// A chart: title, axis labels (with units), series, axis scales.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Logarithmic x and y axes.
    pub log: (bool, bool),
    /// Where the legend goes (away from the curves).
    pub legend: Legend,
}

/// Corner of the legend.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Legend {
    /// Upper right (falling curves).
    UpperRight,
    /// Lower right (rising curves).
    LowerRight,
    /// Upper left.
    UpperLeft,
}

/// A tick label with at most 4 significant digits, in exponent form for
/// very small or large values; on a log axis only mantissas 1, 2 and 5 are
/// labelled (the others stay unlabelled grid lines).
pub fn tick(v: f64, log: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if log {
        let mantissa = v / 10f64.powf(v.abs().log10().floor());
        if ![1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
            return String::new();
        }
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        // 1.00e-4 -> 1e-4, 2.50e-4 -> 2.5e-4
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Colour-blind-safe palette (Okabe-Ito).
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Size of the written images, px.
pub const SIZE: (u32, u32) = (960, 640);

fn io_error(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

impl Chart {
    /// Writes `stem.png` and `stem.svg`; returns their paths.
    pub fn write(&self, stem: &Path) -> std::io::Result<Vec<std::path::PathBuf>> {
        ensure_font();
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        self.draw(BitMapBackend::new(&png, SIZE).into_drawing_area())?;
        self.draw(SVGBackend::new(&svg, SIZE).into_drawing_area())?;
        Ok(vec![png, svg])
    }

    /// The data range of all series on one axis, padded; positive only on a log axis.
    fn range(&self, axis: usize, log: bool) -> (f64, f64) {
        let values = self.series.iter().flat_map(|s| {
            s.points
                .iter()
                .map(move |p| if axis == 0 { p.0 } else { p.1 })
        });
        let values: Vec<f64> = values
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .collect();
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        if !lo.is_finite() {
            return if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            (lo / 1.5, hi * 1.5)
        } else {
            let pad = if hi > lo { 0.04 * (hi - lo) } else { 0.5 };
            (lo - pad, hi + pad)
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> std::io::Result<()> {
        root.fill(&WHITE).map_err(io_error)?;
        let (x0, x1) = self.range(0, self.log.0);
        let (y0, y1) = self.range(1, self.log.1);
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(&self.title, ("sans-serif", 26))
            .margin(20)
            .x_label_area_size(60)
            .y_label_area_size(90);
        match self.log {
            (false, false) => {
                let chart = builder
                    .build_cartesian_2d(x0..x1, y0..y1)
                    .map_err(io_error)?;
                self.fill(chart)?
            }
            (true, true) => {
                let chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(io_error)?;
                self.fill(chart)?
            }
            (false, true) => {
                let chart = builder
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(io_error)?;
                self.fill(chart)?
            }
            (true, false) => {
                let chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                    .map_err(io_error)?;
                self.fill(chart)?
            }
        }
        root.present().map_err(io_error)
    }

    fn fill<'a, DB, X, Y>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> std::io::Result<()>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let (log_x, log_y) = self.log;
        let fx = move |v: &f64| tick(*v, log_x);
        let fy = move |v: &f64| tick(*v, log_y);
        chart
            .configure_mesh()
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 20))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(io_error)?;
        for s in &self.series {
            let colour = PALETTE[s.colour % PALETTE.len()];
            let points: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let legend_line = move |(x, y): (i32, i32)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            };
            match s.mark {
                Mark::Line => chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(io_error)?
                    .label(&s.name)
                    .legend(legend_line),
                Mark::Dashed => chart
                    .draw_series(DashedLineSeries::new(points, 8, 6, colour.stroke_width(2)))
                    .map_err(io_error)?
                    .label(&s.name)
                    .legend(legend_line),
                Mark::Points => chart
                    .draw_series(points.iter().map(|p| Circle::new(*p, 4, colour.filled())))
                    .map_err(io_error)?
                    .label(&s.name)
                    .legend(move |(x, y)| Circle::new((x + 12, y), 4, colour.filled())),
            };
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 18))
            .position(match self.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            })
            .draw()
            .map_err(io_error)
    }
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn tick_labels() {
        assert_eq!(tick(0.0, false), "0");
        assert_eq!(tick(2.5, false), "2.5");
        assert_eq!(tick(100.0, false), "100");
        assert_eq!(tick(0.0003, false), "3e-4");
        assert_eq!(tick(1.25e-4, false), "1.25e-4");
        assert_eq!(tick(200.0, true), "200");
        assert_eq!(tick(70.0, true), "");
        assert_eq!(tick(5e-5, true), "5e-5");
    }
}
