//! The terminal report of `rlscript run` and `rlscript solve`: policies as arrows over the
//! grid, values, a one-line learning curve, a table of figures, and the expectations.
//!
//! Stable by construction: fixed decimals, the declared action order, no timings and no
//! paths other than the one given on the command line, so the output can be snapshotted.
//! Colour and the width available for drawing learners side by side are [`Options`]; the
//! defaults (no colour, one learner after another) are what files and snapshots get.

mod grid;

use std::fmt::Write;

use crate::expect::{ExpectationResult, episode_return};
use crate::learn::StopReason;
use crate::model::Mdp;
use crate::plan::{Evaluation, Solution};
use crate::render::describe::{line_of, observed};
use crate::report::{LearnerReport, RunReport};
use crate::scenario::{Exploration, Learner, Scenario, Schedule, StepSize};

/// Columns between learners drawn side by side.
const GAP: usize = 4;

/// How the report is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Columns available: learners are drawn side by side when they fit. `None`: one after
    /// another, whatever their width (the stable default for files and snapshots).
    pub width: Option<usize>,
    /// ANSI colour: the values as a heat map of shaded cells.
    pub color: bool,
}

/// The whole report of a run, without colour, learners one after another.
#[must_use]
pub fn run_report(scenario: &Scenario, mdp: &Mdp, source: &str, report: &RunReport) -> String {
    run_report_with(scenario, mdp, source, report, &Options::default())
}

/// The whole report of a run, drawn as `options` say.
#[must_use]
pub fn run_report_with(
    scenario: &Scenario,
    mdp: &Mdp,
    source: &str,
    report: &RunReport,
    options: &Options,
) -> String {
    let mut out = String::new();
    header(&mut out, scenario, &report.file);
    optimum(
        &mut out,
        scenario,
        mdp,
        &report.optimal,
        &report.optimal_evaluation,
        options.color,
    );
    let sections: Vec<Vec<String>> = scenario
        .learners
        .iter()
        .zip(&report.learners)
        .map(|(learner, lr)| learner_section(scenario, mdp, learner, lr, options.color))
        .collect();
    for group in side_by_side(&sections, options.width) {
        for line in group {
            let _ = writeln!(out, "{line}");
        }
        out.push('\n');
    }
    if !report.expectations.is_empty() {
        expectations(
            &mut out,
            scenario,
            source,
            &report.file,
            &report.expectations,
        );
    }
    out
}

/// Blocks of lines laid out in rows of as many blocks as fit in `width` (one per row when
/// `None`), each block padded to its widest line.
fn side_by_side(blocks: &[Vec<String>], width: Option<usize>) -> Vec<Vec<String>> {
    let widths: Vec<usize> = blocks
        .iter()
        .map(|b| b.iter().map(|l| grid::visible_width(l)).max().unwrap_or(0))
        .collect();
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0;
    for (i, &w) in widths.iter().enumerate() {
        match (rows.last_mut(), width) {
            (Some(row), Some(limit)) if used + GAP + w <= limit => {
                row.push(i);
                used += GAP + w;
            }
            _ => {
                rows.push(vec![i]);
                used = w;
            }
        }
    }
    rows.iter()
        .map(|row| {
            let height = row.iter().map(|&i| blocks[i].len()).max().unwrap_or(0);
            (0..height)
                .map(|k| {
                    let mut line = String::new();
                    for (n, &i) in row.iter().enumerate() {
                        let cell = blocks[i].get(k).map_or("", String::as_str);
                        if n + 1 < row.len() {
                            let fill = widths[i] - grid::visible_width(cell) + GAP;
                            line.push_str(cell);
                            line.push_str(&" ".repeat(fill));
                        } else {
                            line.push_str(cell);
                        }
                    }
                    line.trim_end().to_owned()
                })
                .collect()
        })
        .collect()
}

/// The report of `rlscript solve`.
#[must_use]
pub fn solve_report(
    scenario: &Scenario,
    mdp: &Mdp,
    file: &str,
    optimal: &Solution,
    evaluation: &Evaluation,
) -> String {
    let mut out = String::new();
    header(&mut out, scenario, file);
    optimum(&mut out, scenario, mdp, optimal, evaluation, false);
    out
}

fn header(out: &mut String, scenario: &Scenario, file: &str) {
    let actions: Vec<&str> = scenario.actions.iter().map(|a| a.name()).collect();
    let _ = writeln!(out, "{} ({file})", scenario.name);
    let _ = writeln!(
        out,
        "  {} x {} grid, actions {}, {}, discount {}{}",
        scenario.rows,
        scenario.cols,
        actions.join(" "),
        super::show::declared(&scenario.dynamics),
        fixed(scenario.discount, 2),
        scenario
            .episode_limit
            .map_or(String::new(), |l| format!(", episode limit {l} steps"))
    );
    out.push('\n');
}

fn optimum(
    out: &mut String,
    scenario: &Scenario,
    mdp: &Mdp,
    optimal: &Solution,
    evaluation: &Evaluation,
    color: bool,
) {
    let _ = writeln!(
        out,
        "optimal (value iteration: {} sweeps, residual {:.1e}{})",
        optimal.iterations,
        optimal.residual,
        if optimal.diverged {
            ", diverges: discount 1 and a loop that pays forever"
        } else if optimal.converged {
            ""
        } else {
            ", not converged"
        }
    );
    for line in grid::lines(scenario, mdp, &optimal.policy, &optimal.v, color) {
        let _ = writeln!(out, "{line}");
    }
    let _ = writeln!(out, "  {}", evaluation_line(evaluation));
    out.push('\n');
}

/// A learner's lines: its header, grids, learning curve and figures.
fn learner_section(
    scenario: &Scenario,
    mdp: &Mdp,
    learner: &Learner,
    lr: &LearnerReport,
    color: bool,
) -> Vec<String> {
    let r = &lr.result;
    let mut lines = vec![format!(
        "{} ({}, {}, {}, {} run{})",
        lr.name,
        lr.algorithm,
        exploration(&learner.exploration),
        step_size(&learner.step_size),
        r.runs.len(),
        if r.runs.len() == 1 { "" } else { "s" }
    )];
    lines.extend(grid::lines(scenario, mdp, &r.policy, &r.v, color));
    let curve = &r.curves.return_mean;
    if !curve.is_empty() {
        let spark = sparkline(curve, 48);
        lines.push(format!(
            "  return per episode  {}  ({}-episode means: first {}, last {})",
            spark.bars,
            spark.bucket,
            fixed(spark.first, 1),
            fixed(spark.last, 1)
        ));
    }
    lines.extend(figures(lr));
    lines
}

/// The figures of a learner as a two-column table: training on the left, the exact
/// evaluation of its greedy policy on the right.
fn figures(lr: &LearnerReport) -> Vec<String> {
    let r = &lr.result;
    let episodes: usize = r
        .runs
        .iter()
        .map(|run| run.episodes.len())
        .max()
        .unwrap_or(0);
    let tail = (episodes / 10).max(1);
    let last: Vec<f64> = r
        .runs
        .iter()
        .flat_map(|run| run.episodes.iter().rev().take(tail).map(|e| e.ret))
        .collect();
    #[allow(clippy::cast_precision_loss)]
    let last_mean = if last.is_empty() {
        0.0
    } else {
        last.iter().sum::<f64>() / last.len() as f64
    };
    let e = &lr.evaluation;
    let left = [
        (String::from("episodes"), episodes.to_string()),
        (String::from("steps"), r.total_steps.to_string()),
        (
            String::from("stopped"),
            stop_reasons(r.runs.iter().map(|run| run.stop)),
        ),
        (format!("mean return, last {tail}"), fixed(last_mean, 2)),
    ];
    let right = [
        ("success probability", fixed(e.success_in_episode(), 4)),
        (
            "expected return",
            episode_return(e).map_or(String::from("undefined"), |r| fixed(r, 4)),
        ),
        ("expected length", expected_length(e)),
        (
            "gap to optimum",
            lr.gap.map_or(String::from("undefined"), |g| fixed(g, 4)),
        ),
    ];
    let lw = left
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0);
    let vw = left
        .iter()
        .map(|(_, v)| v.chars().count())
        .max()
        .unwrap_or(0);
    let rw = right.iter().map(|(l, _)| l.len()).max().unwrap_or(0);
    left.iter()
        .zip(&right)
        .map(|((ll, lv), (rl, rv))| format!("  {ll:<lw$}  {lv:<vw$}    {rl:<rw$}  {rv}"))
        .collect()
}

fn expected_length(e: &Evaluation) -> String {
    match &e.within_limit {
        Some(h) => fixed(h.expected_length, 2),
        None => e
            .expected_length
            .map_or(String::from("infinite"), |l| fixed(l, 2)),
    }
}

fn evaluation_line(e: &Evaluation) -> String {
    let ret = episode_return(e).map_or(String::from("undefined"), |r| fixed(r, 4));
    let length = expected_length(e);
    format!(
        "success probability {}, expected return {ret}, expected length {length}",
        fixed(e.success_in_episode(), 4)
    )
}

fn expectations(
    out: &mut String,
    scenario: &Scenario,
    source: &str,
    file: &str,
    results: &[ExpectationResult],
) {
    let _ = writeln!(out, "expectations");
    for r in results {
        let e = &scenario.expectations[r.index];
        let first_line = e.text.lines().next().unwrap_or_default();
        let _ = writeln!(
            out,
            "  {} {file}:{}: {first_line}{}",
            if r.passed { "PASS" } else { "FAIL" },
            line_of(source, e.span.start),
            if r.passed {
                String::new()
            } else {
                format!("  (got {})", observed(&r.observed))
            }
        );
    }
    let passed = results.iter().filter(|r| r.passed).count();
    let _ = writeln!(out, "{passed} passed, {} failed", results.len() - passed);
}

fn exploration(e: &Exploration) -> String {
    match e {
        Exploration::Greedy => String::from("greedy"),
        Exploration::Uniform => String::from("uniform random"),
        Exploration::EpsilonGreedy(s) => format!("ε-greedy {}", schedule(s)),
        Exploration::Softmax(s) => format!("softmax temperature {}", schedule(s)),
    }
}

fn step_size(s: &StepSize) -> String {
    match s {
        StepSize::SampleAverage => String::from("α 1/N"),
        StepSize::Schedule(s) => format!("α {}", schedule(s)),
    }
}

fn schedule(s: &Schedule) -> String {
    use crate::render::show::number;
    match s {
        Schedule::Constant(v) => number(*v),
        Schedule::Linear { from, to, episodes } => format!(
            "{} to {} over {episodes} episodes",
            number(*from),
            number(*to)
        ),
        Schedule::Exponential { from, rate, floor } => format!(
            "{} decay {} floor {}",
            number(*from),
            number(*rate),
            number(*floor)
        ),
    }
}

fn stop_reasons(stops: impl Iterator<Item = StopReason>) -> String {
    let (mut episodes, mut budget, mut converged, mut good) = (0, 0, 0, 0);
    let mut work = 0;
    for s in stops {
        match s {
            StopReason::Episodes => episodes += 1,
            StopReason::StepBudget => budget += 1,
            StopReason::WorkBudget => work += 1,
            StopReason::Converged { .. } => converged += 1,
            StopReason::GoodEnough { .. } => good += 1,
        }
    }
    let parts: Vec<String> = [
        (episodes, "all episodes run"),
        (budget, "step budget"),
        (work, "work budget"),
        (converged, "converged"),
        (good, "good enough"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{what} ({n})"))
    .collect();
    parts.join(", ")
}

/// A learning curve in one line of bars.
struct Sparkline {
    bars: String,
    /// Episodes per bar.
    bucket: usize,
    first: f64,
    last: f64,
}

/// One bar per bucket of episodes, scaled between the lowest tenth of the bucket means and
/// the highest: the first episodes of a cliff (-1000 and worse) would otherwise flatten the
/// rest of the curve into full bars.
fn sparkline(values: &[f64], width: usize) -> Sparkline {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let bucket = values.len().div_ceil(width.max(1)).max(1);
    let means: Vec<f64> = values
        .chunks(bucket)
        .map(|c| {
            #[allow(clippy::cast_precision_loss)]
            let n = c.len() as f64;
            c.iter().sum::<f64>() / n
        })
        .collect();
    let mut sorted = means.clone();
    sorted.sort_by(f64::total_cmp);
    let lo = sorted[sorted.len() / 10];
    let hi = sorted[sorted.len() - 1];
    let bars = means
        .iter()
        .map(|&m| {
            let t = if hi > lo {
                ((m - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            BARS[((t * 7.0).round() as usize).min(7)]
        })
        .collect();
    Sparkline {
        bars,
        bucket,
        first: means[0],
        last: means[means.len() - 1],
    }
}

/// A number with fixed decimals; `-0.00` is shown as `0.00`.
#[must_use]
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::side_by_side;

    fn block(lines: &[&str]) -> Vec<String> {
        lines.iter().map(|l| (*l).to_owned()).collect()
    }

    #[test]
    fn blocks_go_side_by_side_only_when_they_fit() {
        let blocks = [block(&["ab", "abcd"]), block(&["xyz"]), block(&["123456"])];
        // 4 + GAP + 3 = 11 fits in 12; adding 4 + 6 more does not.
        assert_eq!(
            side_by_side(&blocks, Some(12)),
            vec![block(&["ab      xyz", "abcd"]), block(&["123456"])]
        );
        assert_eq!(side_by_side(&blocks, None).len(), 3);
        // A block wider than the width still gets a row of its own.
        assert_eq!(side_by_side(&blocks, Some(2)).len(), 3);
    }
}
