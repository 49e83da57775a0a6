//! Two charts of figures that are not the learning curve: the % optimal action over
//! episodes (Sutton & Barto, Figure 2.2, lower plot) and a sweep's interim and asymptotic
//! performance against the swept value (Figure 6.3).

use plotters::prelude::SeriesLabelPosition;

use super::SvgError;
use super::lines::{Line, LineChart};
use crate::model::Mdp;
use crate::report::{self, RunReport, SweepTable};
use crate::scenario::Scenario;

/// Curves with more episodes are drawn as the means of buckets of consecutive episodes.
const MAX_POINTS: usize = 500;

/// Per learner that chose its own actions, the % of runs whose episode began with an
/// optimal action; `None` when no learner did.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn optimal_action_svg(
    report: &RunReport,
    scenario: &Scenario,
    mdp: &Mdp,
) -> Result<Option<String>, SvgError> {
    let best = report::optimal_actions(mdp, &report.training);
    let curves: Vec<(&str, Vec<f64>)> = report
        .training
        .learners
        .iter()
        .filter_map(|l| {
            Some((
                l.name.as_str(),
                report::optimal_action_curve(&best, &l.result)?,
            ))
        })
        .filter(|(_, c)| !c.is_empty())
        .collect();
    let Some(longest) = curves.iter().map(|(_, c)| c.len()).max() else {
        return Ok(None);
    };
    let bucket = longest.div_ceil(MAX_POINTS).max(1);
    let lines = curves
        .into_iter()
        .enumerate()
        .map(|(i, (name, curve))| Line {
            name: name.to_owned(),
            points: bucket_means(&curve, bucket),
            colour: i,
            dashed: false,
        })
        .collect();
    let mut note = String::from("% of runs whose episode began with an optimal action");
    if bucket > 1 {
        note.push_str(&format!(", each point the mean of {bucket} episodes"));
    }
    let chart = LineChart {
        title: format!("{} — % optimal action", scenario.name),
        note,
        x_desc: "Episodes",
        y_desc: "% optimal action",
        x_decimals: 0,
        y_range: Some((0.0, 100.0)),
        marks: Vec::new(),
        lines,
        // Rates rise from the bottom left and level off high.
        legend: SeriesLabelPosition::LowerRight,
    };
    chart.draw().map(Some)
}

/// `(episode, %)` at the middle of each bucket of `bucket` episodes (1-based episodes).
fn bucket_means(curve: &[f64], bucket: usize) -> Vec<(f64, f64)> {
    curve
        .chunks(bucket)
        .enumerate()
        .map(|(k, chunk)| {
            let first = (k * bucket + 1) as f64;
            let middle = first + (chunk.len() - 1) as f64 / 2.0;
            let mean = chunk.iter().sum::<f64>() / chunk.len() as f64;
            (middle, 100.0 * mean)
        })
        .collect()
}

/// A sweep table as a chart: per learner, its asymptotic performance (solid) and its
/// interim performance (dashed) at each swept value.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn sweep_svg(table: &SweepTable, scenario: &Scenario) -> Result<String, SvgError> {
    let series = |values: &[Option<f64>]| -> Vec<(f64, f64)> {
        table
            .values
            .iter()
            .zip(values)
            .filter_map(|(&x, y)| y.map(|y| (x, y)))
            .collect()
    };
    let mut lines = Vec::new();
    for (i, line) in table.lines.iter().enumerate() {
        let interim = line.interim_episodes.iter().max().copied().unwrap_or(0);
        lines.push(Line {
            name: format!("{} asymptotic", line.of),
            points: series(&line.asymptotic),
            colour: i,
            dashed: false,
        });
        lines.push(Line {
            name: format!("{} interim (first {interim})", line.of),
            points: series(&line.interim),
            colour: i,
            dashed: true,
        });
    }
    // Enough decimals to write every swept value exactly (0.25: two).
    let exact = |d: i32| {
        let scale = 10f64.powi(d);
        table
            .values
            .iter()
            .all(|v| ((v * scale).round() - v * scale).abs() < 1e-6)
    };
    let x_decimals = (0..=6u8)
        .find(|&d| exact(i32::from(d)))
        .map_or(3, usize::from);
    // Declared windows are named as the text report's header names them; the default
    // note is the same words as before windows could be declared.
    let over = if table.windows.declared() {
        use crate::render::text::sweep::episodes;
        let the = |words: String| {
            if words.starts_with("the ") {
                words
            } else {
                format!("the {words}")
            }
        };
        format!(
            "{} (solid) and {} (dashed)",
            the(episodes(table, |l| &l.asymptotic_episodes, "last")),
            the(episodes(table, |l| &l.interim_episodes, "first")),
        )
    } else {
        String::from("the last half of the episodes (solid) and the first ones (dashed)")
    };
    let chart = LineChart {
        title: format!("{} — sweep of {}", scenario.name, table.setting),
        note: format!(
            "mean return per episode at each {}: over {over}, averaged over runs",
            table.setting
        ),
        x_desc: table.setting,
        y_desc: "Sum of rewards per episode",
        x_decimals,
        y_range: None,
        marks: Vec::new(),
        lines,
        // Interim lines start low at small values, asymptotes of large ones may fall.
        legend: SeriesLabelPosition::LowerMiddle,
    };
    chart.draw()
}
