//! The terminal report of `rlscript run` and `rlscript solve`: policies as arrows over the
//! grid, values, a one-line learning curve, a table of figures, and the expectations.
//! A learner of several runs is drawn as its runs' majority policy (`?` where they
//! disagree) over the mean of their V, and its figures are the mean, spread and
//! extremes of each run's greedy policy's.
//!
//! Stable by construction: fixed decimals, the declared action order, no timings and no
//! paths other than the one given on the command line, so the output can be snapshotted.
//! Colour and the width are [`Options`]: within a width, learners go side by side only when
//! they fit, values go below the arrows (with fewer decimals, then abbreviated) when they do
//! not fit beside them, and long lines are wrapped. The defaults (no colour, no width, one
//! learner after another) are what files and snapshots get.

mod curve;
mod grid;
pub(crate) mod predict;
mod states;
pub(crate) mod sweep;

// For the terminal views (`tui`): the same curve and heat map as the report.
#[cfg(feature = "tui")]
pub(crate) use curve::sparkline;
#[cfg(feature = "tui")]
pub(crate) use grid::shade_of;

use std::fmt::Write;

use crate::expect::ExpectationResult;
use crate::learn::{Majority, StopReason};
use crate::model::Mdp;
use crate::plan::{Evaluation, Method, Solution};
use crate::render::describe::{LineIndex, observed, plural};
use crate::render::number::{fixed, scientific};
use crate::report::{LearnerReport, RunEvaluation, RunReport, Spread, episode_length};
use crate::scenario::{Explicit, Exploration, Learner, Scenario, Schedule, StepSize};

/// Columns between learners drawn side by side.
const GAP: usize = 4;

/// How the report is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Columns available: learners are drawn side by side when they fit, and every line is
    /// kept within them (a grid too wide for its arrows aside). `None`: one after another,
    /// whatever their width (the stable default for files and snapshots).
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
    header(&mut out, scenario, &report.training.file, options.width);
    optimum(
        &mut out,
        scenario,
        mdp,
        &report.training.optimal,
        &report.training.optimal_evaluation,
        options,
    );
    // A sweep's points are summed up in its table, not drawn one by one.
    let mut sections: Vec<Vec<String>> = scenario
        .learners
        .iter()
        .zip(&report.training.learners)
        .filter(|(learner, _)| learner.point.is_none())
        .map(|(learner, lr)| learner_section(scenario, mdp, learner, lr, options))
        .collect();
    for table in crate::report::sweep_tables(scenario, &report.training) {
        let runs: Vec<u32> = table
            .lines
            .iter()
            .flat_map(|l| l.learners.iter().map(|&i| scenario.learners[i].runs))
            .collect();
        sections.push(sweep::lines(&table, &runs));
    }
    for group in side_by_side(&sections, options.width) {
        for line in group {
            let _ = writeln!(out, "{line}");
        }
        out.push('\n');
    }
    if !report.expectations.is_empty() || !scenario.skipped.is_empty() {
        expectations(
            &mut out,
            scenario,
            source,
            &report.training.file,
            &report.expectations,
            options.width,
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
    header(&mut out, scenario, file, None);
    optimum(
        &mut out,
        scenario,
        mdp,
        optimal,
        evaluation,
        &Options::default(),
    );
    out
}

fn header(out: &mut String, scenario: &Scenario, file: &str, width: Option<usize>) {
    let actions: Vec<&str> = scenario.actions.iter().map(|a| a.name()).collect();
    let _ = writeln!(
        out,
        "{} ({})",
        super::terminal::visible(&scenario.name),
        super::terminal::visible(file)
    );
    let layout = match &scenario.explicit {
        Some(explicit) => plural(explicit.names.len(), "state"),
        None => format!("{} x {} grid", scenario.rows, scenario.cols),
    };
    let dynamics = match &scenario.explicit {
        Some(_) => String::from("outcomes as written"),
        None => super::show::declared(&scenario.dynamics),
    };
    let model = format!(
        "  {layout}, actions {}, {dynamics}, discount {}{}",
        actions.join(" "),
        fixed(scenario.discount, 2),
        scenario
            .episode_limit
            .map_or(String::new(), |l| format!(", episode limit {l} steps"))
    );
    // A changing environment: the steps after which the map changes; what is drawn
    // below is the final map.
    let changes: Vec<String> = scenario
        .earlier
        .iter()
        .map(|e| e.until.to_string())
        .collect();
    let model = if changes.is_empty() {
        model
    } else {
        format!(
            "{model}; the map changes after {} steps (drawn: the final map)",
            changes.join(", ")
        )
    };
    for line in wrap(&model, width, "  ") {
        let _ = writeln!(out, "{line}");
    }
    let drawn = scenario.explicit.as_ref().map_or(0, Explicit::drawn);
    if drawn > 0 {
        let note = format!(
            "  a new problem per run: {} drawn once per run; the optimum is the average \
             problem's, each run's greedy policy and optimal action rate are measured in \
             its own problem",
            plural(drawn, "reward mean")
        );
        for line in wrap(&note, width, "  ") {
            let _ = writeln!(out, "{line}");
        }
    }
    out.push('\n');
}

fn optimum(
    out: &mut String,
    scenario: &Scenario,
    mdp: &Mdp,
    optimal: &Solution,
    evaluation: &Evaluation,
    options: &Options,
) {
    let Options { width, color } = *options;
    let _ = writeln!(
        out,
        "optimal ({}: {} {}, residual {}{})",
        match optimal.method {
            Method::Synchronous => "value iteration",
            Method::InPlace => "in-place value iteration",
            Method::Prioritized => "prioritized sweeping",
        },
        optimal.iterations,
        if optimal.updates { "updates" } else { "sweeps" },
        scientific(optimal.residual, 1),
        if optimal.unbounded.is_some() {
            ", returns unbounded: discount 1 and a loop that pays forever"
        } else if optimal.diverged {
            ", diverges: discount 1 and a loop that pays forever"
        } else if optimal.converged {
            ""
        } else {
            ", not converged"
        }
    );
    for line in grid::lines(scenario, mdp, &optimal.policy, &optimal.v, color, width) {
        let _ = writeln!(out, "{line}");
    }
    let unbounded = optimal.unbounded.as_ref().is_some_and(|u| {
        evaluation.within_limit.is_none()
            && mdp.initial.iter().any(|&(s, p)| p > 0.0 && u.states[s])
    });
    let line = format!("  {}", evaluation_line(evaluation, unbounded));
    for line in wrap(&line, width, "  ") {
        let _ = writeln!(out, "{line}");
    }
    out.push('\n');
}

/// A learner's lines: its header, grids, learning curve and figures.
fn learner_section(
    scenario: &Scenario,
    mdp: &Mdp,
    learner: &Learner,
    lr: &LearnerReport,
    options: &Options,
) -> Vec<String> {
    let Options { width, color } = *options;
    let r = &lr.result;
    if let (Some(p), Some(result)) = (&learner.prediction, &r.prediction) {
        return predict::section(scenario, mdp, (learner, p), lr, result, options);
    }
    // Policy-gradient learners explore through their softmax policy: they have a policy
    // step size instead of an exploration.
    let explores = if learner.algorithm.is_policy_gradient() {
        format!("policy step size {}", schedule(&learner.policy_step_size))
    } else {
        exploration(&learner.exploration)
    };
    let mut algorithm = super::describe::algorithm(learner);
    for (key, value) in super::describe::parameters(&learner.algorithm) {
        algorithm.push_str(&format!(", {} {value}", key.name()));
    }
    let mut lines = vec![format!(
        "{} ({algorithm}, {explores}, {}, {})",
        lr.name,
        step_size(&learner.step_size),
        plural(r.runs.len(), "run")
    )];
    let m = &r.majority;
    if m.runs > 1 {
        // The picture keeps the action most runs take, so a route that most runs learned
        // stays visible; `?` only where no action has more than half of the runs. Every
        // disagreement is counted, and the weakest listed, below the grid.
        let marked: Vec<bool> = (0..m.policy.len()).map(|s| !m.has_majority(s)).collect();
        // (`marked_lines` draws tiles without a choice as themselves, marked or not.)
        lines.extend(grid::marked_lines(
            scenario, mdp, &m.policy, &marked, &r.mean_v, color, width,
        ));
        for line in agreement(scenario, mdp, m) {
            lines.extend(wrap(&line, width, "    "));
        }
    } else {
        lines.extend(grid::lines(
            scenario, mdp, &m.policy, &r.mean_v, color, width,
        ));
    }
    lines.extend(curve::lines(&r.curves.return_mean, width));
    lines.extend(figures(lr, width));
    lines
}

/// Cells listed by name under the grid of a learner of several runs, at most.
const LISTED_CELLS: usize = 3;
/// The widest the line that lists them may get.
const LISTED_WIDTH: usize = 78;

/// What the grid of a learner of several runs shows, the number of distinct greedy
/// policies and the cells where the fewest runs agree.
fn agreement(scenario: &Scenario, mdp: &Mdp, m: &Majority) -> Vec<String> {
    let mut lines = vec![format!(
        "  {}: majority of {} runs, ? where none has over half; values: mean V",
        if scenario.explicit.is_some() {
            "actions"
        } else {
            "arrows"
        },
        m.runs
    )];
    let distinct = m.distinct();
    let drawn = |s: usize| !scenario.tile_at(scenario.cell_of(s)).kind.has_no_choice();
    let mut split: Vec<usize> = (0..m.policy.len())
        .filter(|&s| !m.unanimous(s) && drawn(s))
        .collect();
    if split.is_empty() {
        lines.push(format!(
            "  {distinct} distinct greedy polic{}: every run takes the same action everywhere",
            if distinct == 1 { "y" } else { "ies" }
        ));
        return lines;
    }
    split.sort_by_key(|&s| (m.agreeing[s], s));
    let mut listed = String::new();
    let mut count = 0;
    for &s in split.iter().take(LISTED_CELLS) {
        let Some(a) = m.policy[s] else { continue };
        let drawn = match scenario.explicit {
            Some(_) => mdp.actions[a].name().to_owned(),
            None => mdp.actions[a].glyph().to_string(),
        };
        let item = format!(
            " {} {drawn} {} of {}",
            scenario.place_name(scenario.cell_of(s)),
            m.agreeing[s],
            m.runs
        );
        if count > 0 && listed.chars().count() + item.len() + 1 > LISTED_WIDTH {
            break;
        }
        if count > 0 {
            listed.push(',');
        }
        listed.push_str(&item);
        count += 1;
    }
    lines.push(format!(
        "  {distinct} distinct greedy policies; runs disagree at {}{}",
        plural(
            split.len(),
            if scenario.explicit.is_some() {
                "state"
            } else {
                "cell"
            }
        ),
        if split.len() > count {
            "; the fewest agree at"
        } else {
            ":"
        },
    ));
    lines.push(format!("   {listed}"));
    lines
}

/// The figures of a learner: with one run a two-column table, training on the left and
/// the exact evaluation of its greedy policy on the right; with several, the training
/// figures, then the mean, spread and extremes of the figures of each run's greedy
/// policy.
fn figures(lr: &LearnerReport, width: Option<usize>) -> Vec<String> {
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
    let last_mean = if last.is_empty() {
        0.0
    } else {
        last.iter().sum::<f64>() / last.len() as f64
    };
    let mut left = vec![
        (String::from("episodes"), episodes.to_string()),
        (String::from("steps"), r.total_steps.to_string()),
        (
            String::from("stopped"),
            stop_reasons(r.runs.iter().map(|run| run.stop)),
        ),
        (format!("mean return, last {tail}"), fixed(last_mean, 2)),
    ];
    // The last point of the cumulative reward curve (`until N steps`).
    let c = &r.cumulative;
    if let Some(&mean) = c.mean.last() {
        let step = c.every * c.mean.len() as u64;
        let label = String::from("cumulative reward");
        left.push((label, format!("{} at step {step}", fixed(mean, 2))));
    }
    let (lw, vw) = widths(&left);
    let [run] = lr.runs.as_slice() else {
        return left
            .iter()
            .map(|(l, v)| format!("  {l:<lw$}  {v}"))
            .chain(spread_table(lr, width))
            .collect();
    };
    let e = &run.evaluation;
    let right = [
        ("success probability", fixed(e.success_in_episode(), 4)),
        (
            "expected return",
            e.return_in_episode()
                .map_or(String::from("undefined"), |r| fixed(r, 4)),
        ),
        ("expected length", expected_length(e)),
        (
            "gap to optimum",
            run.gap.map_or(String::from("undefined"), |g| fixed(g, 4)),
        ),
    ];
    let rw = right.iter().map(|(l, _)| l.len()).max().unwrap_or(0);
    let beside: Vec<String> = left
        .iter()
        .zip(&right)
        .map(|((ll, lv), (rl, rv))| format!("  {ll:<lw$}  {lv:<vw$}    {rl:<rw$}  {rv}"))
        .collect();
    if width.is_none_or(|w| beside.iter().all(|l| l.chars().count() <= w)) {
        return beside;
    }
    // Too narrow for two columns: the evaluation below the training.
    let w = lw.max(rw);
    left.iter()
        .map(|(l, v)| (l.as_str(), v))
        .chain(right.iter().map(|(l, v)| (*l, v)))
        .map(|(l, v)| format!("  {l:<w$}  {v}"))
        .collect()
}

/// The widths of the labels and of the values of a table.
fn widths(rows: &[(String, String)]) -> (usize, usize) {
    let lw = rows
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0);
    let vw = rows
        .iter()
        .map(|(_, v)| v.chars().count())
        .max()
        .unwrap_or(0);
    (lw, vw)
}

/// The figures of the runs' greedy policies: mean, standard deviation, minimum and
/// maximum; `undefined` (`infinite` for the length) when a run's is.
fn spread_table(lr: &LearnerReport, width: Option<usize>) -> Vec<String> {
    let table = spread_rows(lr, false);
    if width.is_none_or(|w| table.iter().all(|l| l.chars().count() <= w)) {
        return table;
    }
    // Too narrow for the columns: each figure on its own line, wrapped.
    spread_rows(lr, true)
        .iter()
        .flat_map(|l| wrap(l, width, "      "))
        .collect()
}

/// The rows of [`spread_table`]: in columns, or `compact` as `label: mean …, sd …, min to max`.
fn spread_rows(lr: &LearnerReport, compact: bool) -> Vec<String> {
    let f = &lr.figures;
    let undefined = |what: fn(&RunEvaluation) -> bool, word: &str| {
        let n = lr.runs.iter().filter(|r| what(r)).count();
        format!("{word} in {n} of {} runs", lr.runs.len())
    };
    let row =
        |label: &str, s: Option<Spread>, decimals: usize, missing: &dyn Fn() -> String| match s {
            Some(s) if compact => format!(
                "  {label}: mean {}, sd {}, {} to {}",
                fixed(s.mean, decimals),
                fixed(s.sd, decimals),
                fixed(s.min, decimals),
                fixed(s.max, decimals)
            ),
            Some(s) => format!(
                "  {label:<24}{:>10}{:>10}{:>10}{:>10}",
                fixed(s.mean, decimals),
                fixed(s.sd, decimals),
                fixed(s.min, decimals),
                fixed(s.max, decimals)
            ),
            None if compact => format!("  {label}: {}", missing()),
            None => format!("  {label:<24}{}", missing()),
        };
    let heading = if compact {
        String::from("  each run's greedy policy, over the runs:")
    } else {
        format!(
            "  {:<24}{:>10}{:>10}{:>10}{:>10}",
            "each run's greedy policy", "mean", "sd", "min", "max"
        )
    };
    vec![
        heading,
        row("success probability", f.success, 4, &|| {
            String::from("none")
        }),
        row("expected return", f.expected_return, 4, &|| {
            undefined(|r| r.evaluation.return_in_episode().is_none(), "undefined")
        }),
        row("expected length", f.expected_length, 2, &|| {
            undefined(|r| episode_length(&r.evaluation).is_none(), "infinite")
        }),
        row("gap to optimum", f.gap, 4, &|| {
            undefined(|r| r.gap.is_none(), "undefined")
        }),
    ]
}

fn expected_length(e: &Evaluation) -> String {
    episode_length(e).map_or(String::from("infinite"), |l| fixed(l, 2))
}

/// The figures of an exact evaluation; `unbounded`: the return is `+inf` (the optimum's,
/// from a start whose optimal return is unbounded).
fn evaluation_line(e: &Evaluation, unbounded: bool) -> String {
    let ret = match e.return_in_episode() {
        Some(r) => fixed(r, 4),
        None if unbounded => fixed(f64::INFINITY, 4),
        None => String::from("undefined"),
    };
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
    width: Option<usize>,
) {
    let _ = writeln!(out, "expectations");
    // (position in the file, line): evaluated and skipped statements in file order.
    let file = super::terminal::visible(file);
    let index = LineIndex::new(source);
    let mut lines: Vec<(usize, String)> = results
        .iter()
        .map(|r| {
            let e = &scenario.expectations[r.index];
            let first_line = super::terminal::visible(e.text.lines().next().unwrap_or_default());
            let line = format!(
                "  {} {file}:{}: {first_line}{}",
                if r.passed { "PASS" } else { "FAIL" },
                index.line(e.span.start),
                if r.passed {
                    String::new()
                } else {
                    format!("  (got {})", observed(&r.observed))
                }
            );
            (e.span.start, line)
        })
        .collect();
    lines.extend(scenario.skipped.iter().map(|s| {
        let first_line = super::terminal::visible(s.text.lines().next().unwrap_or_default());
        let line = format!(
            "  SKIP {file}:{}: {first_line}  ({})",
            index.line(s.span.start),
            s.reason
        );
        (s.span.start, line)
    }));
    lines.sort_by_key(|(at, _)| *at);
    for (_, line) in lines {
        for part in wrap(&line, width, "       ") {
            let _ = writeln!(out, "{part}");
        }
    }
    let passed = results.iter().filter(|r| r.passed).count();
    let _ = writeln!(
        out,
        "{}",
        closing_line(passed, results.len() - passed, scenario.skipped.len())
    );
}

/// `line` cut at spaces into lines of at most `width` columns (a word longer than that
/// stays whole), the later ones after `indent`.
fn wrap(line: &str, width: Option<usize>, indent: &str) -> Vec<String> {
    let Some(width) = width.filter(|&w| grid::visible_width(line) > w) else {
        return vec![line.to_owned()];
    };
    let lead = line.len() - line.trim_start().len();
    let mut out: Vec<String> = Vec::new();
    let mut current = line[..lead].to_owned();
    let mut empty = true;
    for word in line[lead..].split(' ') {
        let used = grid::visible_width(&current);
        if !empty && used + 1 + grid::visible_width(word) > width {
            out.push(std::mem::replace(&mut current, indent.to_owned()));
            empty = true;
        }
        if !empty {
            current.push(' ');
        }
        current.push_str(word);
        empty = false;
    }
    out.push(current);
    out
}

/// `N passed, N failed`, and `, N skipped` when some were skipped.
#[must_use]
pub fn closing_line(passed: usize, failed: usize, skipped: usize) -> String {
    if skipped == 0 {
        format!("{passed} passed, {failed} failed")
    } else {
        format!("{passed} passed, {failed} failed, {skipped} skipped")
    }
}

fn exploration(e: &Exploration) -> String {
    match e {
        Exploration::Greedy => String::from("greedy"),
        Exploration::Uniform => String::from("uniform random"),
        Exploration::EpsilonGreedy(s) => format!("ε-greedy {}", schedule(s)),
        Exploration::Softmax(s) => format!("softmax temperature {}", schedule(s)),
        Exploration::Ucb(s) => format!("UCB1 c {}", schedule(s)),
        Exploration::Optimistic { reward, tries } => format!(
            "optimistic {} until {tries} tries",
            crate::render::number::compact(*reward)
        ),
    }
}

fn step_size(s: &StepSize) -> String {
    match s {
        StepSize::SampleAverage => String::from("α 1/N"),
        StepSize::Count { a, b } => format!(
            "α {}/({} + N)",
            crate::render::number::compact(*a),
            crate::render::number::compact(*b)
        ),
        StepSize::Power(omega) => format!("α 1/N^{}", crate::render::number::compact(*omega)),
        StepSize::Schedule(s) => format!("α {}", schedule(s)),
    }
}

fn schedule(s: &Schedule) -> String {
    use crate::render::number::compact as number;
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

#[cfg(test)]
mod tests {
    use super::side_by_side;

    /// The report of a small corridor with these learner blocks, trained.
    pub(super) fn report_of(learners: &str) -> String {
        let source = format!(
            "grid {{\n  S..G\n}}\ntiles {{\n  S start\n  . floor\n  G goal reward 1\n}}\n\
             discount 0.9\n{learners}"
        );
        let loaded = crate::load_str(&source, "corridor.rlgrid", crate::Limits::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let options = crate::report::TrainOptions::new(crate::learn::Parallelism::Serial);
        let report = loaded.run(&options);
        super::run_report(&loaded.scenario, &loaded.mdp, &source, &report)
    }

    #[test]
    fn policy_gradient_headers_show_their_own_settings() {
        let text = report_of(
            "learner pg {\n  algorithm reinforce with baseline\n  policy step size 0.05\n  \
             step size 0.2\n  episodes 20\n}\nlearner ac {\n  algorithm actor-critic\n  \
             episodes 20\n}\n",
        );
        assert!(
            text.contains("\npg (reinforce with baseline, policy step size 0.05, α 0.2, 1 run)\n"),
            "{text}"
        );
        assert!(
            text.contains("\nac (actor-critic, policy step size 0.1, α 0.1, 1 run)\n"),
            "{text}"
        );
        assert!(!text.contains('ε'), "{text}");
    }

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
