//! Explaining a failed expectation: the diagnostic at the statement (expected against
//! actual, 4 decimals) and the text after it, such as a policy beside the expected art.

mod kinds;

use crate::Loaded;
use crate::ast::Span;
use crate::diagnostic::Diagnostic;
use crate::expect::{ExpectationResult, GreedyPath, Observed};
use crate::render::describe::{self, number_claim, subject_name, versus_claim};
use crate::render::number::{claim, fixed};
use crate::render::terminal::pad_right;
use crate::report::RunReport;
use crate::scenario::{ArtCell, Claim, Expectation, Misfit, PathCheck, PolicyArt};
use crate::update::{self, art_rows, cell_token, glyph};

/// The diagnostic of a failed expectation and text to print after it (policy grids).
pub(super) fn failure(
    loaded: &Loaded,
    report: &RunReport,
    e: &Expectation,
    r: &ExpectationResult,
) -> (Diagnostic, String) {
    let base = Diagnostic::error(
        "rlgrid::expect::failed",
        "this expectation does not hold",
        Span::new(e.span.start, e.span.end),
    );
    let (label, help, extra) = failure_parts(loaded, report, e, r);
    (base.with_label(label).with_help(help), extra)
}

/// What the result beside a snapshot is called: `learned` for a learner's, `optimal` for
/// the exact optimum's (`expect optimal policy snapshot { }`).
fn found(e: &Expectation) -> &'static str {
    match e.subject {
        crate::scenario::Subject::Learner(_) => "learned",
        crate::scenario::Subject::Optimal => "optimal",
    }
}

/// The label, help and text after the diagnostic of a failed expectation.
fn failure_parts(
    loaded: &Loaded,
    report: &RunReport,
    e: &Expectation,
    r: &ExpectationResult,
) -> (String, String, String) {
    match (&r.observed, &e.claim) {
        (
            Observed::Runs {
                holding,
                runs,
                required,
            },
            _,
        ) => (
            format!("held in {holding} of {runs} runs"),
            format!(
                "expected it to hold in at least {}% of runs, it held in {}%.",
                fixed(required * 100.0, 1),
                fixed(share(*holding, *runs) * 100.0, 1)
            ),
            String::new(),
        ),
        (
            Observed::EveryRun {
                holding,
                runs,
                failure: Some((run, observed)),
            },
            _,
        ) => {
            let one = ExpectationResult {
                observed: (**observed).clone(),
                ..r.clone()
            };
            let (label, help, extra) = failure_parts(loaded, report, e, &one);
            (
                format!("held in {holding} of {runs} runs; run {}: {label}", run + 1),
                format!(
                    "without `in at least P% of runs` it must hold in every run. In run {}: {help}",
                    run + 1
                ),
                extra,
            )
        }
        (
            Observed::Policy {
                actions, differing, ..
            },
            claim,
        ) => policy_failure(loaded, report, claim, actions, differing, found(e)),
        (Observed::Path(path), Claim::Path(check)) => path_failure(loaded, path, check),
        (Observed::Action(got), Claim::ActionAt { cell, action }) => {
            let got = got.map_or_else(|| String::from("no action"), |a| format!("`{}`", a.name()));
            (
                format!("the greedy action is {got}"),
                format!(
                    "expected `{}` at {}, the greedy action there is {got}.",
                    action.name(),
                    loaded.scenario.place_name(*cell)
                ),
                String::new(),
            )
        }
        (
            observed,
            Claim::Number {
                quantity,
                cmp,
                value,
                tolerance,
            },
        ) => {
            let expected = number_claim(&loaded.scenario, quantity, *cmp, *value, *tolerance);
            match observed {
                Observed::Number(x) => (
                    format!("actual {}", claim(*x)),
                    format!(
                        "expected `{expected}`, actual {} (difference {}).",
                        claim(*x),
                        claim(x - value)
                    ),
                    String::new(),
                ),
                other => undefined(&expected, other),
            }
        }
        (
            observed,
            Claim::Versus {
                quantity,
                cmp,
                other,
                other_quantity,
            },
        ) => {
            let other_name = subject_name(&loaded.scenario, *other);
            let expected = versus_claim(&loaded.scenario, quantity, *cmp, *other, other_quantity);
            match (observed, &r.other) {
                (Observed::Number(x), Some(Observed::Number(y))) => (
                    format!("actual {} vs {}", claim(*x), claim(*y)),
                    format!(
                        "expected `{expected}`: this side is {}, `{other_name}` is {}.",
                        claim(*x),
                        claim(*y)
                    ),
                    String::new(),
                ),
                (Observed::Number(_), Some(o)) => undefined(&expected, o),
                (o, _) => undefined(&expected, o),
            }
        }
        (
            Observed::Values {
                values, differing, ..
            },
            Claim::Values { art, body_span },
        ) => kinds::values(
            loaded,
            *body_span,
            art.as_ref(),
            values,
            differing,
            found(e),
        ),
        (
            Observed::PathDrawn {
                path,
                drawn,
                differing,
                ..
            },
            Claim::PathSnapshot { art, body_span },
        ) => kinds::path(
            loaded,
            *body_span,
            art.as_ref(),
            (path, drawn),
            differing,
            found(e),
        ),
        (Observed::Metrics { figures, differing }, Claim::Metrics { lines, .. }) => {
            kinds::metrics(lines.as_deref(), figures, differing, found(e))
        }
        (other, _) => (
            String::from("does not hold"),
            format!("observed {}.", describe(other)),
            String::new(),
        ),
    }
}

fn share(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

fn undefined(expected: &str, observed: &Observed) -> (String, String, String) {
    (
        String::from("undefined"),
        format!("expected `{expected}`, but {}.", describe(observed)),
        String::new(),
    )
}

fn describe(observed: &Observed) -> String {
    match observed {
        Observed::Number(x) => claim(*x),
        Observed::Undefined(why) => (*why).to_owned(),
        Observed::Path(p) => format!("the path `{}`", moves(p)),
        Observed::Action(a) => {
            a.map_or_else(|| String::from("no action"), |a| format!("`{}`", a.name()))
        }
        Observed::Policy { differing, .. } => format!("{} differing cells", differing.len()),
        Observed::Runs { holding, runs, .. } | Observed::EveryRun { holding, runs, .. } => {
            format!("{holding} of {runs} runs")
        }
        other @ (Observed::Values { .. }
        | Observed::PathDrawn { .. }
        | Observed::Metrics { .. }
        | Observed::Sweep { .. }) => describe::observed(other),
    }
}

fn moves(path: &GreedyPath) -> String {
    path.moves.iter().map(|a| glyph(*a)).collect()
}

fn path_failure(loaded: &Loaded, path: &GreedyPath, check: &PathCheck) -> (String, String, String) {
    let n = path.moves.len();
    let ending = if path.looped {
        String::from("it loops and never ends")
    } else if path.reached_goal {
        String::from("it reaches a goal")
    } else {
        let end = path.cells.last().copied().unwrap_or(0);
        let c = loaded.scenario.cell_of(end);
        let at = loaded.scenario.place_name(c);
        format!("it ends at {at} without reaching a goal")
    };
    let label = format!("the greedy path is `{}` ({n} moves)", moves(path));
    let help = match check {
        PathCheck::ReachesGoal => format!("expected the greedy path to reach a goal; {ending}."),
        PathCheck::Length(cmp, k) => {
            format!(
                "expected a path length {} {k}, the path has {n} moves; {ending}.",
                cmp.symbol()
            )
        }
        PathCheck::Avoids { tiles, name } => {
            let at = path
                .cells
                .iter()
                .find(|&&s| tiles.contains(&loaded.scenario.cells[s]))
                .map(|&s| loaded.scenario.cell_of(s));
            match at {
                Some(c) => format!(
                    "expected the path to avoid `{name}`, it enters {}.",
                    loaded.scenario.place_name(c)
                ),
                None => format!("expected the path to avoid `{name}`; {ending}."),
            }
        }
        PathCheck::Moves(expected) => format!(
            "expected the path `{}` ({} moves), the greedy path is `{}` ({n} moves); {ending}.",
            expected.iter().map(|a| glyph(*a)).collect::<String>(),
            expected.len(),
            moves(path)
        ),
    };
    (label, help, String::new())
}

fn policy_failure(
    loaded: &Loaded,
    report: &RunReport,
    claim: &Claim,
    actions: &[Option<crate::scenario::Action>],
    differing: &[usize],
    found: &str,
) -> (String, String, String) {
    let scenario = &loaded.scenario;
    let learned = art_rows(scenario, actions);
    let (expected, what): (Option<Vec<Vec<String>>>, &str) = match claim {
        Claim::Policy {
            art:
                Some(PolicyArt {
                    misfit: Some(misfit),
                    ..
                }),
            ..
        } => return stale_failure(misfit, &learned, differing, found),
        Claim::Policy { art: Some(art), .. } => (
            Some(
                (0..scenario.rows)
                    .map(|r| {
                        (0..scenario.cols)
                            .map(|c| {
                                let s = r * scenario.cols + c;
                                match art.cells[s] {
                                    ArtCell::Any => String::from("?"),
                                    ArtCell::Action(a) => glyph(a).to_string(),
                                    ArtCell::Tile => cell_token(scenario, s, None),
                                }
                            })
                            .collect()
                    })
                    .collect(),
            ),
            "expected",
        ),
        Claim::Optimal => (
            Some(art_rows(
                scenario,
                &update::greedy_actions(loaded, report, crate::scenario::Subject::Optimal),
            )),
            "optimal",
        ),
        _ => (None, ""),
    };
    let Some(expected) = expected else {
        return (
            String::from("the snapshot is empty"),
            format!(
                "run `rlscript test --update` to fill the snapshot in with the {found} policy, then review and commit it.",
            ),
            format!(
                "  {found} policy:\n{}\n\n",
                side_by_side(None, &learned, &[])
            ),
        );
    };
    let n = differing.len();
    let cells = if n == 1 {
        "cell differs"
    } else {
        "cells differ"
    };
    let help = match claim {
        Claim::Policy { snapshot: true, .. } => format!(
            "{what} | {found}: cells marked `*` differ. If the new policy is right, run `rlscript test --update`."
        ),
        _ => format!("{what} | {found}: cells marked `*` differ."),
    };
    (
        format!("{n} {cells} from the {what} policy"),
        help,
        format!(
            "  {what} | {found}\n{}\n\n",
            side_by_side(Some(&expected), &learned, differing)
        ),
    )
}

/// A snapshot body that no longer fits the map, beside the policy found now.
fn stale_failure(
    misfit: &Misfit,
    learned: &[Vec<String>],
    differing: &[usize],
    found: &str,
) -> (String, String, String) {
    (
        String::from("the snapshot no longer fits the map"),
        format!(
            "{}: the map changed since the snapshot was taken. If the new policy is right, run `rlscript test --update`.",
            misfit.reason
        ),
        format!(
            "  snapshot | {found}\n{}\n\n",
            side_by_side(Some(&misfit.drawn), learned, differing)
        ),
    )
}

/// Two grids side by side, `expected | learned`, differing cells marked `*` on both sides.
pub(super) fn side_by_side(
    expected: Option<&[Vec<String>]>,
    learned: &[Vec<String>],
    differing: &[usize],
) -> String {
    let width = learned
        .iter()
        .chain(expected.into_iter().flatten())
        .flatten()
        .map(|t| t.chars().count())
        .max()
        .unwrap_or(1);
    let cols = learned.first().map_or(0, Vec::len);
    let draw = |row: usize, cells: &[String]| -> String {
        cells
            .iter()
            .enumerate()
            .map(|(c, t)| {
                let mark = if differing.contains(&(row * cols + c)) {
                    '*'
                } else {
                    ' '
                };
                format!("{}{mark}", pad_right(t, width))
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let Some(expected) = expected else {
        return learned
            .iter()
            .enumerate()
            .map(|(r, row)| format!("  {}", draw(r, row)).trim_end().to_owned())
            .collect::<Vec<_>>()
            .join("\n");
    };
    // A stale snapshot may have other rows and columns than the grid: the left side is
    // padded to its widest row, and a side without the row is left blank.
    let left: Vec<String> = expected
        .iter()
        .enumerate()
        .map(|(r, row)| draw(r, row))
        .collect();
    let left_width = left.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    (0..learned.len().max(left.len()))
        .map(|r| {
            let l = left.get(r).map_or("", String::as_str);
            let right = learned.get(r).map_or_else(String::new, |row| draw(r, row));
            format!("  {} | {right}", pad_right(l, left_width))
                .trim_end()
                .to_owned()
        })
        .collect::<Vec<_>>()
        .join("\n")
}
