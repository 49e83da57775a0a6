//! The cumulative reward chart: per learner stopped `until N steps`, the mean over runs
//! of the reward collected up to each step, with the steps at which a changing
//! environment's map changes marked (Sutton & Barto, Figures 8.4 and 8.5).

use plotters::prelude::SeriesLabelPosition;

use super::SvgError;
use super::lines::{Line, LineChart};
use crate::report::RunReport;
use crate::scenario::Scenario;

/// Curves with more points are drawn through every k-th one.
const MAX_POINTS: usize = 1000;

/// One line per learner that noted its cumulative reward; `None` when none did.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn cumulative_svg(report: &RunReport, scenario: &Scenario) -> Result<Option<String>, SvgError> {
    let lines: Vec<Line> = report
        .training
        .learners
        .iter()
        .filter(|l| !l.result.cumulative.mean.is_empty())
        .enumerate()
        .map(|(i, l)| {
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
            Line {
                name: l.name.clone(),
                points,
                colour: i,
                dashed: false,
            }
        })
        .collect();
    if lines.is_empty() {
        return Ok(None);
    }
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
    let chart = LineChart {
        title: format!("{} — cumulative reward", scenario.name),
        note,
        x_desc: "Time steps",
        y_desc: "Cumulative reward",
        x_decimals: 0,
        y_range: None,
        marks: scenario.earlier.iter().map(|e| e.until as f64).collect(),
        lines,
        legend: SeriesLabelPosition::UpperLeft,
    };
    chart.draw().map(Some)
}
