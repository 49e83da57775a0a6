//! `rlscript test --update`: rewriting `policy snapshot { ... }` bodies in place, and the
//! bodies of `values`, `path` and `metrics` snapshots (written in [`bodies`]).
//!
//! Takes the source of a scenario file, its [`Loaded`] form and the [`RunReport`] of a run;
//! gives a list of [`Rewrite`]s (byte ranges and their new text) and the new source with them
//! applied. Every byte outside a rewritten body is kept as it was: comments, blank lines,
//! the text on the opening `{` line, non-ASCII text and the line ending (the body is written
//! with the line ending of its own opening line, so a CRLF file stays CRLF).
//!
//! The body is the learned greedy policy drawn as policy art in token mode (cells separated
//! by single spaces), which `check::expect::policy_art` reads back: arrows for actions and
//! the tile's own symbol where there is no choice (walls, goals, holes, exits, cliffs).
//! For a learner of several runs it is their majority policy, with `?` (any action) where
//! fewer than all runs take the majority action, so those cells never fail the snapshot;
//! the opening line then gets the comment [`DISAGREE_NOTE`] unless it has one.
//! The file is written by [`crate::files::write_atomically`], only while it still holds what
//! was read. [`snapshot_diffs`] gives the same rewrites as data for a review: the old body,
//! the new body and the cells that change.

use std::ops::Range;

mod bodies;
mod diff;

pub use bodies::{snapshot_values, value_rows, written_decimals};
pub use diff::body_rows as body_cells;
pub use diff::{SnapshotDiff, SnapshotKind, kind as snapshot_kind, snapshot_diffs};

use crate::Loaded;
use crate::expect::ExpectationResult;
use crate::report::RunReport;
use crate::scenario::{Action, Expectation, Subject};

/// The new text of one snapshot body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rewrite {
    /// Index into `Scenario::expectations`.
    pub index: usize,
    /// The bytes replaced: from the end of the opening `{` line to the closing `}`.
    pub range: Range<usize>,
    pub text: String,
}

/// Policy art is drawn by [`crate::art`], which the checker reads it back with.
pub use crate::art::{art_rows, cell_token, glyph};

/// The comment that says what `?` means in a snapshot of several runs.
pub const DISAGREE_NOTE: &str = "# ?: the runs' greedy actions disagree here; any action passes";

/// The greedy policy of a subject, as actions per state: `None` where there is no
/// choice or, for a learner of several runs, where they do not all take the majority's.
#[must_use]
pub fn greedy_actions(
    loaded: &Loaded,
    report: &RunReport,
    subject: Subject,
) -> Vec<Option<Action>> {
    let action = |a: Option<usize>| a.map(|a| loaded.mdp.actions[a]);
    match subject {
        Subject::Optimal => report
            .training
            .optimal
            .policy
            .iter()
            .map(|&a| action(a))
            .collect(),
        Subject::Learner(i) => {
            let m = &report.training.learners[i].result.majority;
            (0..m.policy.len())
                .map(|s| action(m.policy[s].filter(|_| m.unanimous(s))))
                .collect()
        }
    }
}

/// The rewrites of every snapshot whose expectation does not hold (an empty body never holds).
/// A body that still holds is kept as written, so `?` cells and tied actions survive.
#[must_use]
pub fn plan(
    source: &str,
    loaded: &Loaded,
    report: &RunReport,
    results: &[ExpectationResult],
) -> Vec<Rewrite> {
    results
        .iter()
        .filter(|r| !r.passed)
        .filter_map(|r| {
            let e = loaded.scenario.expectations.get(r.index)?;
            let rewrite = rewrite_for(source, loaded, report, e)?;
            let current = source.get(rewrite.range.clone())?;
            (current != rewrite.text).then_some(Rewrite {
                index: r.index,
                ..rewrite
            })
        })
        .collect()
}

fn rewrite_for(
    source: &str,
    loaded: &Loaded,
    report: &RunReport,
    e: &Expectation,
) -> Option<Rewrite> {
    if !e.claim.is_snapshot() {
        return None;
    }
    let body_span = e.claim.body_span()?;
    let body = source.get(body_span.start..body_span.end)?;
    if !body.starts_with('{') || !body.ends_with('}') {
        return None;
    }
    // The grammar puts a line end after `{` (and an optional comment), which is kept;
    // an empty `{ }` on one line is rewritten from just after its `{`, with the line
    // ending that follows the statement.
    let (head_end, line_end) = match body.find('\n') {
        Some(i) => {
            let newline = body_span.start + i;
            if source[..newline].ends_with('\r') {
                (newline - 1, "\r\n")
            } else {
                (newline, "\n")
            }
        }
        None => {
            let after = &source[body_span.end..];
            let line_end = if after
                .trim_start_matches(|c| c != '\n' && c != '\r')
                .starts_with("\r\n")
            {
                "\r\n"
            } else {
                "\n"
            };
            (body_span.start + 1, line_end)
        }
    };
    let indent = indentation(source, e.span.start);
    let mut text = String::new();
    let lines = match bodies::lines(loaded, report, e.subject, &e.claim, &diff::body_rows(body)) {
        Some(lines) => lines,
        None => {
            let opening_line = &source[body_span.start..head_end];
            if disagree(loaded, report, e.subject) && !opening_line.contains('#') {
                text.push_str("  ");
                text.push_str(DISAGREE_NOTE);
            }
            let actions = greedy_actions(loaded, report, e.subject);
            let rows = art_rows(&loaded.scenario, &actions);
            rows.iter().map(|row| row.join(" ")).collect()
        }
    };
    for line in lines {
        text.push_str(line_end);
        text.push_str(indent);
        text.push_str("  ");
        text.push_str(&line);
    }
    text.push_str(line_end);
    text.push_str(indent);
    text.push('}');
    Some(Rewrite {
        index: 0,
        range: head_end..body_span.end,
        text,
    })
}

/// Whether the subject is a learner whose runs take different actions in a cell that
/// policy art draws as an action.
fn disagree(loaded: &Loaded, report: &RunReport, subject: Subject) -> bool {
    let Subject::Learner(i) = subject else {
        return false;
    };
    let m = &report.training.learners[i].result.majority;
    let scenario = &loaded.scenario;
    (0..m.policy.len())
        .any(|s| !m.unanimous(s) && !scenario.tiles[scenario.cells[s]].kind.has_no_choice())
}

/// The blanks at the start of the line that holds byte `at`.
fn indentation(source: &str, at: usize) -> &str {
    let line_start = source[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = &source[line_start..];
    let blanks = line.len() - line.trim_start_matches([' ', '\t']).len();
    &line[..blanks]
}

/// `source` with the rewrites applied (ranges must not overlap).
#[must_use]
pub fn apply(source: &str, rewrites: &[Rewrite]) -> String {
    let mut sorted: Vec<&Rewrite> = rewrites.iter().collect();
    sorted.sort_by_key(|r| r.range.start);
    let mut out = String::with_capacity(source.len());
    let mut at = 0;
    for r in sorted {
        out.push_str(&source[at..r.range.start]);
        out.push_str(&r.text);
        at = r.range.end;
    }
    out.push_str(&source[at..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indentation_is_the_blanks_of_the_statement_line() {
        let src = "a\n    expect x\n";
        assert_eq!(indentation(src, 6), "    ");
        assert_eq!(indentation("expect", 0), "");
    }

    #[test]
    fn apply_keeps_bytes_outside_the_ranges() {
        let src = "héllo {\r\n}\r\nrest";
        let r = Rewrite {
            index: 0,
            range: 8..11,
            text: String::from("\r\n  >\r\n}"),
        };
        assert_eq!(apply(src, &[r]), "héllo {\r\n  >\r\n}\r\nrest");
    }
}
