//! The cumulative reward chart: per learner stopped `until N steps`, the mean over runs
//! of the reward collected up to each step, with the steps at which a changing
//! environment's map changes marked (Sutton & Barto, Figures 8.4 and 8.5).

use plotters::prelude::*;
use plotters::style::text_anchor::HPos;

use super::curves::{PALETTE, decimals_for};
use super::{FONT, SvgError, text_style};
use crate::render::number::fixed;
use crate::report::RunReport;
use crate::scenario::Scenario;

/// Curves with more points are drawn through every k-th one.
const MAX_POINTS: usize = 1000;

/// One line per learner that noted its cumulative reward; `None` when none did.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn cumulative_svg(report: &RunReport, scenario: &Scenario) -> Result<Option<String>, SvgError> {
    const W: u32 = 900;
    const H: u32 = 560;
    let lines: Vec<(&str, Vec<(f64, f64)>)> = report
        .training
        .learners
        .iter()
        .filter(|l| !l.result.cumulative.mean.is_empty())
        .map(|l| {
            let c = &l.result.cumulative;
            let stride = c.mean.len().div_ceil(MAX_POINTS).max(1);
            let mut points = vec![(0.0, 0.0)];
            let last = c.mean.len() - 1;
            // Steps are counted in u64 and fit an f64 exactly below 2^53.
            let x = |i: usize| ((i as u64 + 1) * c.every) as f64;
            points.extend(
                c.mean
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i % stride == stride - 1 || i == last)
                    .map(|(i, &m)| (x(i), m)),
            );
            (l.name.as_str(), points)
        })
        .collect();
    if lines.is_empty() {
        return Ok(None);
    }
    let x_max = lines
        .iter()
        .flat_map(|(_, p)| p.last().map(|&(x, _)| x))
        .fold(1.0, f64::max);
    let (lo, hi) = lines
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(_, y)| y))
        .filter(|y| y.is_finite())
        .fold((0.0_f64, 0.0_f64), |(lo, hi), y| (lo.min(y), hi.max(y)));
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(64);
        let centre = i32::try_from(W / 2).unwrap_or(0);
        head.draw(&Text::new(
            format!("{} — cumulative reward", scenario.name),
            (centre, 20),
            text_style(20.0, BLACK, HPos::Center),
        ))?;
        let changes: Vec<String> = scenario
            .earlier
            .iter()
            .map(|e| e.until.to_string())
            .collect();
        let note = if changes.is_empty() {
            String::from("mean over runs of the reward collected up to each step")
        } else {
            format!(
                "mean over runs of the reward collected up to each step; the map changes after {} steps (grey lines)",
                changes.join(", ")
            )
        };
        head.draw(&Text::new(
            note,
            (centre, 46),
            text_style(13.0, RGBColor(80, 80, 80), HPos::Center),
        ))?;
        let mut chart = ChartBuilder::on(&body)
            .margin_left(16)
            .margin_right(28)
            .margin_bottom(12)
            .x_label_area_size(48)
            .y_label_area_size(76)
            .build_cartesian_2d(0.0..x_max, lo..hi)?;
        let y_decimals = decimals_for(hi - lo);
        let y_fmt = |y: &f64| fixed(*y, y_decimals);
        let x_fmt = |x: &f64| fixed(*x, 0);
        chart
            .configure_mesh()
            .x_desc("Time steps")
            .y_desc("Cumulative reward")
            .axis_desc_style((FONT, 17))
            .label_style((FONT, 14))
            .x_labels(10)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .max_light_lines(0)
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()?;
        for change in &scenario.earlier {
            let x = change.until as f64;
            if x < x_max {
                let style = RGBColor(90, 90, 90).stroke_width(1);
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    style,
                )))?;
            }
        }
        for (i, (name, points)) in lines.into_iter().enumerate() {
            let style = PALETTE[i % PALETTE.len()].stroke_width(2);
            chart
                .draw_series(std::iter::once(PathElement::new(points, style)))?
                .label(name.to_owned())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .margin(12)
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
        root.present()?;
    }
    Ok(Some(buf))
}
