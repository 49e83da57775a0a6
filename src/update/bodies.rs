//! The bodies `--update` writes for `values`, `path` and `metrics` snapshots, as lines
//! without their indentation.
//!
//! - Values: V per cell (the optimum's, or the mean of a learner's runs) at the most
//!   decimals the old body wrote (4 for an empty one), right-aligned in columns; a tile's
//!   symbol where there is no choice; `?` where V is not finite. A number that still holds
//!   is kept as written.
//! - Path: the greedy path drawn on the map ([`crate::art::path_rows`]); for a learner of
//!   several runs, the path most runs take (the first of equals).
//! - Metrics: every [`Metric`] of the greedy policy's exact evaluation (the mean over a
//!   learner's runs), at the decimals and tolerance of the old line (4 decimals and
//!   `0.0001` for a new one); a value that still holds is kept as written.
//!
//! These bodies are laid out as `rlscript fmt` keeps them: the formatter leaves the lines
//! of a `values` or `metrics` snapshot as written (`crate::format`).

use crate::Loaded;
use crate::art::{cell_token, path_rows};
use crate::expect::drawn_path;
use crate::render::number::fixed;
use crate::report::{Figures, RunReport, Spread, episode_length};
use crate::scenario::{Claim, Metric, MetricLine, Scenario, Subject, ValueCell, ValuesArt};

/// Decimals of a new values or metrics body, as CS188 grades value grids.
const DECIMALS: u32 = 4;
/// The tolerance of a new metrics line: one unit in its last decimal.
const TOLERANCE: &str = "0.0001";

/// The new lines of a values, path or metrics snapshot; `None` for other claims.
pub(super) fn lines(
    loaded: &Loaded,
    report: &RunReport,
    subject: Subject,
    claim: &Claim,
    old: &[Vec<String>],
) -> Option<Vec<String>> {
    Some(match claim {
        Claim::Values { art, .. } => values(loaded, report, subject, art.as_ref(), old),
        Claim::PathSnapshot { .. } => path(loaded, report, subject),
        Claim::Metrics { lines, .. } => metrics(report, subject, lines.as_deref(), old),
        _ => return None,
    })
}

/// V per state as a values snapshot reads it: the optimum's, or the mean of the runs'.
#[must_use]
pub fn snapshot_values(report: &RunReport, subject: Subject) -> Vec<f64> {
    match subject {
        Subject::Optimal => report.training.optimal.v.clone(),
        Subject::Learner(i) => {
            let runs = &report.training.learners[i].result.runs;
            let n = runs.first().map_or(0, |r| r.v.len());
            (0..n)
                .map(|s| Spread::of(runs.iter().map(|r| Some(r.v[s]))).map_or(f64::NAN, |m| m.mean))
                .collect()
        }
    }
}

fn values(
    loaded: &Loaded,
    report: &RunReport,
    subject: Subject,
    art: Option<&ValuesArt>,
    old: &[Vec<String>],
) -> Vec<String> {
    let v = snapshot_values(report, subject);
    right_aligned(&value_rows(&loaded.scenario, &v, art, old))
}

/// The cells of a values body for `v`: a number that still holds kept as written (`old`),
/// any other at the most decimals the old body wrote (4 for none).
#[must_use]
pub fn value_rows(
    scenario: &Scenario,
    v: &[f64],
    art: Option<&ValuesArt>,
    old: &[Vec<String>],
) -> Vec<Vec<String>> {
    let cells = art.map_or(&[][..], |a| a.cells.as_slice());
    let decimals = written_decimals(art);
    let old: Vec<&String> = old.iter().flatten().collect();
    let token = |s: usize| -> String {
        let tile = &scenario.tiles[scenario.cells[s]];
        if tile.kind.has_no_choice() {
            return cell_token(scenario, s, None);
        }
        let value = v.get(s).copied().unwrap_or(f64::NAN);
        match (cells.get(s), old.get(s)) {
            (Some(c @ ValueCell::Value { .. }), Some(text)) if c.holds(value) => (*text).clone(),
            _ if value.is_finite() => fixed(value, decimals as usize),
            _ => String::from(crate::art::ANY),
        }
    };
    (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| token(r * scenario.cols + c))
                .collect()
        })
        .collect()
}

/// The most decimals a values body wrote, or 4 for a body without numbers.
#[must_use]
pub fn written_decimals(art: Option<&ValuesArt>) -> u32 {
    art.into_iter()
        .flat_map(|a| &a.cells)
        .filter_map(|c| match c {
            ValueCell::Value { decimals, .. } => Some(*decimals),
            _ => None,
        })
        .max()
        .unwrap_or(DECIMALS)
}

/// Rows of cells, each right-aligned to its column's width, joined by one space.
fn right_aligned(rows: &[Vec<String>]) -> Vec<String> {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width = |c: usize| {
        rows.iter()
            .filter_map(|r| r.get(c))
            .map(|t| t.chars().count())
            .max()
            .unwrap_or(0)
    };
    let widths: Vec<usize> = (0..cols).map(width).collect();
    rows.iter()
        .map(|r| {
            r.iter()
                .zip(&widths)
                .map(|(t, &w)| format!("{t:>w$}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect()
}

fn path(loaded: &Loaded, report: &RunReport, subject: Subject) -> Vec<String> {
    let draw = |policy: &[Option<usize>]| drawn_path(&loaded.scenario, &loaded.mdp, policy).1;
    let drawn = match subject {
        Subject::Optimal => draw(&report.training.optimal.policy),
        Subject::Learner(i) => {
            let paths: Vec<_> = report.training.learners[i]
                .result
                .runs
                .iter()
                .map(|r| draw(&r.policy))
                .collect();
            // The path most runs take; the first of equals, so the choice is reproducible.
            let count = |p: &Vec<_>| paths.iter().filter(|q| *q == p).count();
            let mut best: Option<(&Vec<_>, usize)> = None;
            for p in &paths {
                let n = count(p);
                if best.is_none_or(|(_, m)| n > m) {
                    best = Some((p, n));
                }
            }
            best.map(|(p, _)| p.clone()).unwrap_or_default()
        }
    };
    path_rows(&loaded.scenario, &drawn)
        .iter()
        .map(|row| row.join(" "))
        .collect()
}

/// Each metric's figure in [`Metric::ALL`] order (the mean over a learner's runs), `None`
/// where it has no value.
fn figures(report: &RunReport, subject: Subject) -> [Option<f64>; 4] {
    let (success, ret, length, gap) = match subject {
        Subject::Optimal => {
            let e = &report.training.optimal_evaluation;
            let ret = e.return_in_episode();
            (
                Some(e.success_in_episode()),
                ret,
                episode_length(e),
                ret.map(|_| 0.0),
            )
        }
        Subject::Learner(i) => {
            let f = Figures::of(&report.training.learners[i].runs);
            let mean = |s: Option<Spread>| s.map(|s| s.mean);
            (
                mean(f.success),
                mean(f.expected_return),
                mean(f.expected_length),
                mean(f.gap),
            )
        }
    };
    [success, ret, length, gap].map(|x| x.filter(|x| x.is_finite()))
}

fn metrics(
    report: &RunReport,
    subject: Subject,
    lines: Option<&[MetricLine]>,
    old: &[Vec<String>],
) -> Vec<String> {
    let figures = figures(report, subject);
    let written = |m: Metric| {
        let lines = lines.unwrap_or_default();
        let at = lines.iter().position(|l| l.metric == m)?;
        Some((&lines[at], old.get(at)?))
    };
    let rows: Vec<(&str, String, String)> = Metric::ALL
        .into_iter()
        .zip(figures)
        .map(|(m, figure)| {
            let name_words = m.name().split(' ').count();
            let (value, tolerance) = match written(m) {
                Some((line, words)) => {
                    let kept = words.get(name_words).filter(|_| line.holds(figure));
                    let value = kept.cloned().unwrap_or_else(|| text(figure, line.decimals));
                    (value, line.tolerance_text.clone())
                }
                None => (text(figure, DECIMALS), String::from(TOLERANCE)),
            };
            (m.name(), value, tolerance)
        })
        .collect();
    let name_width = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let value_width = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0);
    rows.iter()
        .map(|(name, value, tolerance)| {
            format!("{name:<name_width$} {value:>value_width$} ± {tolerance}")
        })
        .collect()
}

fn text(figure: Option<f64>, decimals: u32) -> String {
    figure.map_or_else(
        || String::from("undefined"),
        |x| fixed(x, decimals as usize),
    )
}
