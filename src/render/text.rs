//! The terminal report of `rlscript run` and `rlscript solve`: policies as arrows over the
//! grid, values, a one-line learning curve, a table of figures, and the expectations.
//!
//! Stable by construction: fixed decimals, the declared action order, no timings and no
//! paths other than the one given on the command line, so the output can be snapshotted.

use std::fmt::Write;

use crate::check::glyph;
use crate::expect::{ExpectationResult, Observed, episode_return};
use crate::learn::StopReason;
use crate::model::Mdp;
use crate::plan::{Evaluation, Solution};
use crate::report::{LearnerReport, RunReport};
use crate::scenario::{Exploration, Learner, Scenario, Schedule, StepSize, TileKind};

/// Grids wider than this are summarised instead of drawn.
const MAX_DRAWN_COLS: usize = 40;
const MAX_DRAWN_ROWS: usize = 40;

/// The whole report of a run.
#[must_use]
pub fn run_report(scenario: &Scenario, mdp: &Mdp, source: &str, report: &RunReport) -> String {
    let mut out = String::new();
    header(&mut out, scenario, &report.file);
    optimum(
        &mut out,
        scenario,
        mdp,
        &report.optimal,
        &report.optimal_evaluation,
    );
    for (learner, lr) in scenario.learners.iter().zip(&report.learners) {
        learner_section(&mut out, scenario, mdp, learner, lr);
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
    optimum(&mut out, scenario, mdp, optimal, evaluation);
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
    grids(out, scenario, mdp, &optimal.policy, &optimal.v);
    let _ = writeln!(out, "  {}", evaluation_line(evaluation));
    out.push('\n');
}

fn learner_section(
    out: &mut String,
    scenario: &Scenario,
    mdp: &Mdp,
    learner: &Learner,
    lr: &LearnerReport,
) {
    let r = &lr.result;
    let _ = writeln!(
        out,
        "{} ({}, {}, {}, {} run{})",
        lr.name,
        lr.algorithm,
        exploration(&learner.exploration),
        step_size(&learner.step_size),
        r.runs.len(),
        if r.runs.len() == 1 { "" } else { "s" }
    );
    grids(out, scenario, mdp, &r.policy, &r.v);
    let curve = &r.curves.return_mean;
    if !curve.is_empty() {
        let (lo, hi) = min_max(curve);
        let _ = writeln!(
            out,
            "  return per episode  {}  ({} to {})",
            sparkline(curve, 48),
            fixed(lo, 1),
            fixed(hi, 1)
        );
    }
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
    let _ = writeln!(
        out,
        "  episodes {episodes}, steps {}, stopped: {}",
        r.total_steps,
        stop_reasons(r.runs.iter().map(|run| run.stop))
    );
    let _ = writeln!(
        out,
        "  mean return over the last {tail} episodes: {}",
        fixed(last_mean, 2)
    );
    let gap = lr.gap.map_or(String::from("undefined"), |g| fixed(g, 4));
    let _ = writeln!(
        out,
        "  greedy policy: {}, gap to optimum {gap}",
        evaluation_line(&lr.evaluation)
    );
    out.push('\n');
}

fn evaluation_line(e: &Evaluation) -> String {
    let ret = episode_return(e).map_or(String::from("undefined"), |r| fixed(r, 4));
    let length = match &e.within_limit {
        Some(h) => fixed(h.expected_length, 2),
        None => e
            .expected_length
            .map_or(String::from("infinite"), |l| fixed(l, 2)),
    };
    format!(
        "success probability {}, expected return {ret}, expected length {length}",
        fixed(e.success_in_episode(), 4)
    )
}

/// The policy as arrows and the values as numbers, side by side.
fn grids(out: &mut String, scenario: &Scenario, mdp: &Mdp, policy: &[Option<usize>], v: &[f64]) {
    if scenario.rows > MAX_DRAWN_ROWS || scenario.cols > MAX_DRAWN_COLS {
        let _ = writeln!(
            out,
            "  ({} x {} grid: too large to draw; use --format json)",
            scenario.rows, scenario.cols
        );
        return;
    }
    let arrows = policy_rows(scenario, mdp, policy);
    let values: Vec<Vec<String>> = (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| value_cell(scenario, v, r * scenario.cols + c))
                .collect()
        })
        .collect();
    let width = values
        .iter()
        .flatten()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(1);
    let arrow_width = arrows
        .iter()
        .flatten()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(1);
    for (arrow_row, value_row) in arrows.iter().zip(&values) {
        let left: Vec<String> = arrow_row.iter().map(|a| pad(a, arrow_width)).collect();
        let right: Vec<String> = value_row.iter().map(|v| pad(v, width)).collect();
        let _ = writeln!(out, "  {}    {}", left.join(" "), right.join(" "));
    }
}

/// Arrow art of a policy: what `expect ... policy { }` reads back.
#[must_use]
pub fn policy_rows(scenario: &Scenario, mdp: &Mdp, policy: &[Option<usize>]) -> Vec<Vec<String>> {
    (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| {
                    let s = r * scenario.cols + c;
                    let tile = scenario.tile_at(scenario.cell_of(s));
                    let no_choice = matches!(
                        tile.kind,
                        TileKind::Wall
                            | TileKind::Goal
                            | TileKind::Hole
                            | TileKind::Cliff
                            | TileKind::Exit { .. }
                    );
                    match policy[s] {
                        Some(a) if !no_choice => glyph(mdp.actions[a]).to_string(),
                        _ => tile.symbol.clone(),
                    }
                })
                .collect()
        })
        .collect()
}

fn value_cell(scenario: &Scenario, v: &[f64], s: usize) -> String {
    let tile = scenario.tile_at(scenario.cell_of(s));
    match tile.kind {
        TileKind::Wall => String::from("#"),
        TileKind::Goal | TileKind::Hole | TileKind::Cliff => String::from("."),
        _ => fixed(v[s], 2),
    }
}

fn pad(s: &str, width: usize) -> String {
    let n = s.chars().count();
    format!("{}{s}", " ".repeat(width.saturating_sub(n)))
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

/// The 1-based line of a byte offset.
#[must_use]
pub fn line_of(source: &str, offset: usize) -> usize {
    source.as_bytes()[..offset.min(source.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// A short description of an observed value.
#[must_use]
pub fn observed(o: &Observed) -> String {
    match o {
        Observed::Number(x) => fixed(*x, 4),
        Observed::Undefined(why) => format!("no value: {why}"),
        Observed::Path(p) => {
            let moves: String = p.moves.iter().map(|&a| glyph(a)).collect();
            let end = if p.reached_goal {
                "reaches a goal"
            } else if p.looped {
                "loops"
            } else {
                "does not reach a goal"
            };
            format!("path \"{moves}\" of {} moves, {end}", p.moves.len())
        }
        Observed::Action(a) => a.map_or(String::from("no action"), |a| format!("`{}`", a.name())),
        Observed::Policy { differing, .. } => format!("{} cells differ", differing.len()),
        Observed::Runs {
            holding,
            runs,
            required,
        } => format!(
            "{holding} of {runs} runs, needed {}%",
            fixed(required * 100.0, 0)
        ),
    }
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
    for s in stops {
        match s {
            StopReason::Episodes => episodes += 1,
            StopReason::StepBudget => budget += 1,
            StopReason::Converged { .. } => converged += 1,
            StopReason::GoodEnough { .. } => good += 1,
        }
    }
    let parts: Vec<String> = [
        (episodes, "all episodes run"),
        (budget, "step budget"),
        (converged, "converged"),
        (good, "good enough"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{what} ({n})"))
    .collect();
    parts.join(", ")
}

fn sparkline(values: &[f64], width: usize) -> String {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let buckets = width.min(values.len()).max(1);
    let means: Vec<f64> = (0..buckets)
        .map(|b| {
            let from = b * values.len() / buckets;
            let to = ((b + 1) * values.len() / buckets).max(from + 1);
            #[allow(clippy::cast_precision_loss)]
            let n = (to - from) as f64;
            values[from..to].iter().sum::<f64>() / n
        })
        .collect();
    let (lo, hi) = min_max(&means);
    means
        .iter()
        .map(|&m| {
            let t = if hi > lo { (m - lo) / (hi - lo) } else { 0.5 };
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            BARS[((t * 7.0).round() as usize).min(7)]
        })
        .collect()
}

fn min_max(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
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
