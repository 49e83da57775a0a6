//! One chart of lines over a numeric x axis, the layout the cumulative reward, % optimal
//! action and sweep charts share: a title and a note above, axes with their names, one
//! coloured line per series (solid or dashed), grey vertical marks, a legend.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::curves::{PALETTE, decimals_for};
use super::{FONT, SvgError};
use crate::render::number::fixed;

const W: u32 = 900;
const H: u32 = 560;

/// A chart to draw.
pub(super) struct LineChart {
    pub title: String,
    pub note: String,
    pub x_desc: &'static str,
    pub y_desc: &'static str,
    /// Decimals of the x axis labels.
    pub x_decimals: usize,
    /// The y range to show; `None`: the lines' range (and 0), padded.
    pub y_range: Option<(f64, f64)>,
    /// x values marked with a grey vertical line.
    pub marks: Vec<f64>,
    pub lines: Vec<Line>,
    /// Where the legend goes: the corner the lines leave free.
    pub legend: SeriesLabelPosition,
}

/// One series of a [`LineChart`].
pub(super) struct Line {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the palette.
    pub colour: usize,
    pub dashed: bool,
}

impl LineChart {
    /// The SVG text.
    ///
    /// # Errors
    /// When plotters fails to draw (it draws into memory, so this is not expected).
    pub fn draw(&self) -> Result<String, SvgError> {
        let xs = || {
            self.lines
                .iter()
                .flat_map(|l| l.points.iter().map(|&(x, _)| x))
        };
        let x_min = xs().fold(f64::INFINITY, f64::min);
        let x_max = xs().fold(f64::NEG_INFINITY, f64::max);
        let (x_min, x_max) = if x_min < x_max {
            (x_min, x_max)
        } else if x_min.is_finite() {
            (x_min - 0.5, x_min + 0.5)
        } else {
            (0.0, 1.0)
        };
        let (lo, hi) = self.y_range.unwrap_or_else(|| self.data_range());
        let mut buf = String::new();
        {
            let root = SVGBackend::with_string(&mut buf, (W, H)).into_drawing_area();
            root.fill(&WHITE)?;
            let body = super::header(&root, self.title.clone(), self.note.clone())?;
            let mut chart = ChartBuilder::on(&body)
                .margin_left(16)
                .margin_right(28)
                .margin_bottom(12)
                .x_label_area_size(48)
                .y_label_area_size(76)
                .build_cartesian_2d(x_min..x_max, lo..hi)?;
            let y_decimals = decimals_for(hi - lo);
            let y_fmt = |y: &f64| fixed(*y, y_decimals);
            let x_fmt = |x: &f64| fixed(*x, self.x_decimals);
            chart
                .configure_mesh()
                .x_desc(self.x_desc)
                .y_desc(self.y_desc)
                .axis_desc_style((FONT, 17))
                .label_style((FONT, 14))
                .x_labels(10)
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .max_light_lines(0)
                .bold_line_style(RGBColor(215, 215, 215))
                .draw()?;
            for &x in self.marks.iter().filter(|&&x| x > x_min && x < x_max) {
                let style = RGBColor(90, 90, 90).stroke_width(1);
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    style,
                )))?;
            }
            for line in &self.lines {
                let style = PALETTE[line.colour % PALETTE.len()].stroke_width(2);
                let points = line.points.clone();
                let series = if line.dashed {
                    chart
                        .draw_series(std::iter::once(DashedPathElement::new(points, 8, 5, style)))?
                } else {
                    chart.draw_series(std::iter::once(PathElement::new(points, style)))?
                };
                let dashed = line.dashed;
                series.label(line.name.clone()).legend(move |(x, y)| {
                    let ends = vec![(x, y), (x + 24, y)];
                    if dashed {
                        DashedPathElement::new(ends, 6, 4, style).into_dyn()
                    } else {
                        PathElement::new(ends, style).into_dyn()
                    }
                });
            }
            chart
                .configure_series_labels()
                .position(self.legend.clone())
                .margin(12)
                .label_font((FONT, 15))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()?;
            root.present()?;
        }
        Ok(buf)
    }

    /// The lines' y range with 0, padded by 5% each side.
    fn data_range(&self) -> (f64, f64) {
        let (lo, hi) = self
            .lines
            .iter()
            .flat_map(|l| l.points.iter().map(|&(_, y)| y))
            .filter(|y| y.is_finite())
            .fold((0.0_f64, 0.0_f64), |(lo, hi), y| (lo.min(y), hi.max(y)));
        let pad = ((hi - lo) * 0.05).max(1e-9);
        (lo - pad, hi + pad)
    }
}
