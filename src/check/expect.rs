//! Checking `expect` statements: subjects resolved to learners, cells and windows in range,
//! policy art cut into cells that match the grid.

use std::collections::BTreeMap;

use super::grid::cut_rows;
use super::settings::{count, finite, integer};
use super::{Checker, ExpectError, Grid, StatesError};
use crate::art;
use crate::ast::{
    self, ClaimExpr, ExpectStmt, QuantityExpr, QuantityKind, Rhs, SnapshotOf, Spanned, WindowExpr,
};
use crate::scenario::{
    Action, ArtCell, Claim, Comparison, Expectation, Learner, PathCheck, PolicyArt, Quantity,
    StopRule, Subject, TileKind, Window,
};

/// Tolerance of `==` and `!=` when none is written: float noise, not a real margin.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

struct Context<'a> {
    /// `None` when the grid has errors: what needs it is not checked.
    grid: Option<&'a Grid>,
    actions: &'a [Action],
    learners: &'a [Learner],
    /// Learners declared with a mistake: already reported, so not "unknown" here.
    invalid_learners: &'a [String],
    /// Each learner's index by name, so that many expectations resolve in n log n.
    by_name: BTreeMap<&'a str, usize>,
    source: &'a str,
}

pub(super) fn check_expectations(
    cx: &mut Checker,
    stmts: &[&ExpectStmt],
    grid: Option<&Grid>,
    actions: &Option<Vec<Action>>,
    (learners, invalid_learners): (&[Learner], &[String]),
    source: &str,
) -> Vec<Expectation> {
    let Some(actions) = actions else {
        return Vec::new();
    };
    let ctx = Context {
        grid,
        actions,
        learners,
        invalid_learners,
        by_name: learners
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect(),
        source,
    };
    stmts
        .iter()
        .filter_map(|s| check_expect(cx, &ctx, s))
        .collect()
}

fn check_expect(cx: &mut Checker, ctx: &Context<'_>, stmt: &ExpectStmt) -> Option<Expectation> {
    let subject = subject(cx, ctx, &stmt.subject)?;
    let in_runs = match &stmt.in_runs {
        Some(p) => {
            let v = finite(cx, p, "a percentage")?;
            if !(0.0..=100.0).contains(&v) {
                cx.report(ExpectError::BadShare { percent: v }, p.span);
                return None;
            }
            if subject == Subject::Optimal {
                cx.report(ExpectError::OptimumHasNoRuns, p.span);
                return None;
            }
            Some(v / 100.0)
        }
        None => None,
    };
    let claim = claim(cx, ctx, subject, &stmt.claim)?;
    Some(Expectation {
        span: stmt.span,
        text: statement_text(
            ctx.source
                .get(stmt.span.start..stmt.span.end)
                .unwrap_or_default(),
        ),
        subject,
        in_runs,
        claim,
    })
}

fn subject(cx: &mut Checker, ctx: &Context<'_>, name: &Spanned<String>) -> Option<Subject> {
    if name.value == "optimal" {
        return Some(Subject::Optimal);
    }
    if let Some(&i) = ctx.by_name.get(name.value.as_str()) {
        return Some(Subject::Learner(i));
    }
    if ctx.invalid_learners.contains(&name.value) {
        return None;
    }
    let known = ctx
        .learners
        .iter()
        .map(|l| l.name.clone())
        .chain([String::from("optimal")])
        .collect();
    let unknown = ExpectError::UnknownLearner {
        name: name.value.clone(),
        known,
    };
    cx.report(unknown, name.span);
    None
}

fn claim(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    claim: &ClaimExpr,
) -> Option<Claim> {
    if let Some((form, span)) = grid_only(claim) {
        if ctx.grid.is_some_and(|g| !g.names.is_empty()) {
            cx.report(StatesError::NeedsGrid { form }, span);
            return None;
        }
    }
    Some(match claim {
        ClaimExpr::Policy { snapshot, art } => {
            let cells = if art.lines.is_empty() {
                if !snapshot {
                    cx.report(ExpectError::EmptyPolicy, art.span);
                    return None;
                }
                None
            } else {
                Some(policy_art(cx, ctx, art, *snapshot)?)
            };
            Claim::Policy {
                art: cells,
                snapshot: *snapshot,
                body_span: art.span,
            }
        }
        ClaimExpr::Optimal(_) => Claim::Optimal,
        ClaimExpr::Snapshot { kind, body } => snapshot_claim(cx, ctx, *kind, body)?,
        ClaimExpr::ActionAt { cell, action } => {
            let a = action_name(cx, ctx, action);
            let grid = ctx.grid?;
            let c = grid.place(cx, cell)?;
            let a = a?;
            if !grid.tile(c).kind.is_state() {
                let symbol = grid.tile(c).symbol.clone();
                cx.report(ExpectError::NoActionOn { symbol }, cell.span());
                return None;
            }
            Claim::ActionAt { cell: c, action: a }
        }
        ClaimExpr::PathReachesGoal(_) => Claim::Path(PathCheck::ReachesGoal),
        ClaimExpr::PathLength(cmp, n) => {
            let v = integer(cx, n, "a path length")?;
            Claim::Path(PathCheck::Length(cmp.value, u64::try_from(v).ok()?))
        }
        ClaimExpr::PathAvoids(what) => {
            let tiles: Vec<usize> = ctx
                .grid?
                .tiles
                .iter()
                .enumerate()
                .filter(|(_, t)| t.symbol == what.value || t.kind.name() == what.value)
                .map(|(i, _)| i)
                .collect();
            if tiles.is_empty() {
                let name = what.value.clone();
                cx.report(ExpectError::NoSuchTile { name }, what.span);
                return None;
            }
            Claim::Path(PathCheck::Avoids {
                tiles,
                name: what.value.clone(),
            })
        }
        ClaimExpr::PathIs(moves) => Claim::Path(PathCheck::Moves(path_moves(cx, ctx, moves)?)),
        ClaimExpr::Number { quantity, cmp, rhs } => {
            number_claim(cx, ctx, subject, quantity, cmp.value, rhs)?
        }
    })
}

/// The claims that draw or walk the map, which a file of named states does not have: the
/// form's words and where it is written.
fn grid_only(claim: &ClaimExpr) -> Option<(&'static str, ast::Span)> {
    Some(match claim {
        ClaimExpr::Policy { snapshot, art } => {
            let form = if *snapshot {
                "policy snapshot"
            } else {
                "policy"
            };
            (form, art.span)
        }
        ClaimExpr::Snapshot {
            kind: SnapshotOf::Values,
            body,
        } => ("values snapshot", body.span),
        ClaimExpr::Snapshot {
            kind: SnapshotOf::Path,
            body,
        } => ("path snapshot", body.span),
        ClaimExpr::PathReachesGoal(span) => ("path reaches goal", *span),
        ClaimExpr::PathLength(cmp, _) => ("path length", cmp.span),
        ClaimExpr::PathAvoids(what) => ("path avoids", what.span),
        ClaimExpr::PathIs(moves) => ("path is", moves.span),
        _ => return None,
    })
}

/// A `values`, `path` or `metrics` snapshot; an empty body never holds until `--update`.
fn snapshot_claim(
    cx: &mut Checker,
    ctx: &Context<'_>,
    kind: SnapshotOf,
    body: &ast::Block,
) -> Option<Claim> {
    let empty = body.lines.is_empty();
    let body_span = body.span;
    Some(match kind {
        SnapshotOf::Values => Claim::Values {
            art: if empty {
                None
            } else {
                Some(super::bodies::values(cx, ctx.grid?, body)?)
            },
            body_span,
        },
        SnapshotOf::Path => Claim::PathSnapshot {
            art: if empty {
                None
            } else {
                Some(super::bodies::path(cx, ctx.grid?, ctx.actions, body)?)
            },
            body_span,
        },
        SnapshotOf::Metrics => Claim::Metrics {
            lines: if empty {
                None
            } else {
                Some(super::bodies::metrics(cx, body)?)
            },
            body_span,
        },
    })
}

/// A quantity compared with a number, or with a quantity of another subject.
fn number_claim(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    quantity: &QuantityExpr,
    cmp: Comparison,
    rhs: &Rhs,
) -> Option<Claim> {
    let q = self::quantity(cx, ctx, subject, quantity)?;
    Some(match rhs {
        Rhs::Value { value, tolerance } => {
            let v = finite(cx, value, "a value")?;
            let tol = match tolerance {
                Some(t) => {
                    let t = finite(cx, &t.clone(), "a tolerance")?;
                    if t < 0.0 {
                        cx.report(ExpectError::NegativeTolerance, tolerance.as_ref()?.span);
                        return None;
                    }
                    t
                }
                None => DEFAULT_TOLERANCE,
            };
            Claim::Number {
                quantity: q,
                cmp,
                value: v,
                tolerance: tol,
            }
        }
        Rhs::Other {
            subject: other,
            quantity: other_q,
        } => {
            let other = self::subject(cx, ctx, other)?;
            let other_q = self::quantity(cx, ctx, other, other_q)?;
            Claim::Versus {
                quantity: q,
                cmp,
                other,
                other_quantity: other_q,
            }
        }
    })
}

fn action_name(cx: &mut Checker, ctx: &Context<'_>, word: &Spanned<String>) -> Option<Action> {
    // A `states` file's actions are its own names, found among the declared ones.
    let named = ctx.actions.iter().find(|a| a.name() == word.value).copied();
    let found = named
        .or_else(|| Action::from_name(&word.value))
        .or_else(|| Action::from_alias(&word.value));
    match found {
        Some(a) if ctx.actions.contains(&a) => Some(a),
        _ => {
            let not_one = ExpectError::NotAnAction {
                word: word.value.clone(),
                actions: ctx.actions.iter().map(|a| a.name().to_owned()).collect(),
            };
            cx.report(not_one, word.span);
            None
        }
    }
}

fn path_moves(cx: &mut Checker, ctx: &Context<'_>, moves: &Spanned<String>) -> Option<Vec<Action>> {
    let text = moves.value.as_str();
    let words: Vec<&str> = if text.contains(' ') || text.contains(',') {
        text.split([' ', ',']).filter(|w| !w.is_empty()).collect()
    } else {
        text.char_indices()
            .map(|(i, c)| &text[i..i + c.len_utf8()])
            .collect()
    };
    let mut out = Vec::new();
    for w in words {
        match Action::from_glyph(w).or_else(|| Action::from_name(w)) {
            Some(a) if ctx.actions.contains(&a) => out.push(a),
            _ => {
                let word = w.to_owned();
                cx.report(ExpectError::BadPath { word }, moves.span);
                return None;
            }
        }
    }
    Some(out)
}

/// The cells of policy art. A snapshot body that no longer fits the map is kept as a
/// [`Misfit`](crate::scenario::Misfit) that fails; hand-written art must fit.
fn policy_art(
    cx: &mut Checker,
    ctx: &Context<'_>,
    art: &ast::Block,
    snapshot: bool,
) -> Option<PolicyArt> {
    let rows = cut_rows(&art.lines, &mut cx.errors);
    let grid = ctx.grid?;
    if snapshot {
        if let Some(misfit) = super::snapshot::misfit(cx, grid, ctx.actions, &rows).ok()? {
            let cells = if misfit.cells.is_empty() {
                Vec::new()
            } else {
                // The stale cells fail through the misfit; the rest are compared as drawn.
                rows.iter()
                    .flatten()
                    .enumerate()
                    .map(|(s, t)| match Action::from_glyph(&t.value) {
                        Some(a) if misfit.cells.binary_search(&s).is_err() => ArtCell::Action(a),
                        _ => ArtCell::Any,
                    })
                    .collect()
            };
            return Some(PolicyArt {
                cells,
                misfit: Some(misfit),
            });
        }
    }
    let cells = drawn_cells(cx, grid, ctx.actions, &rows, art.span)?;
    Some(PolicyArt {
        cells,
        misfit: None,
    })
}

/// The cells of hand-drawn policy art (an expectation's, or a `policy NAME { }` block's),
/// which must fit the grid; every bad cell is reported once per distinct token.
pub(super) fn drawn_cells(
    cx: &mut Checker,
    grid: &Grid,
    actions: &[Action],
    rows: &[Vec<super::grid::CellToken>],
    span: crate::ast::Span,
) -> Option<Vec<ArtCell>> {
    if rows.len() != grid.rows || rows.iter().any(|r| r.len() != grid.cols) {
        let shape = rows.iter().map(Vec::len).max().unwrap_or(0);
        let shape = ExpectError::PolicyShape {
            rows: rows.len(),
            cols: shape,
            grid_rows: grid.rows,
            grid_cols: grid.cols,
        };
        cx.report(shape, span);
        return None;
    }
    let mut cells = Vec::with_capacity(grid.rows * grid.cols);
    let mut bad: Vec<&str> = Vec::new();
    for (s, token) in rows.iter().flatten().enumerate() {
        let tile = &grid.tiles[grid.cells[s]];
        let no_choice = tile.kind.has_no_choice();
        match art::read_cell(&token.value, tile, actions) {
            Some(c) => cells.push(c),
            None if bad.contains(&token.value.as_str()) => {}
            None => {
                bad.push(&token.value);
                let bad_cell = ExpectError::BadPolicyCell {
                    token: token.value.clone(),
                    tile: no_choice.then(|| tile.symbol.clone()),
                    glyphs: actions.iter().map(|a| a.glyph()).collect(),
                };
                cx.report(bad_cell, token.span);
            }
        }
    }
    bad.is_empty().then_some(cells)
}

fn window(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    w: &Spanned<WindowExpr>,
) -> Option<Window> {
    let Subject::Learner(i) = subject else {
        cx.report(ExpectError::OptimumHasNoEpisodes, w.span);
        return None;
    };
    let episodes = ctx.learners[i].max_episodes;
    let (window, last) = match &w.value {
        WindowExpr::Last(n) => {
            let n = count(cx, n, "the number of episodes")?;
            (Window::Last(n), n)
        }
        WindowExpr::First(n) => {
            let n = count(cx, n, "the number of episodes")?;
            (Window::First(n), n)
        }
        WindowExpr::Range(a, b) => {
            let (first, last) = (count(cx, a, "an episode")?, count(cx, b, "an episode")?);
            if first > last {
                cx.report(ExpectError::EmptyWindow { first, last }, w.span);
                return None;
            }
            (Window::Range { first, last }, last)
        }
    };
    if last > episodes {
        let too_long = ExpectError::WindowTooLong {
            last,
            learner: ctx.learners[i].name.clone(),
            episodes,
        };
        cx.report(too_long, w.span);
        return None;
    }
    Some(window)
}

fn quantity(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    q: &QuantityExpr,
) -> Option<Quantity> {
    Some(match &q.kind {
        QuantityKind::MeanReturn(w) => Quantity::MeanReturn(window(cx, ctx, subject, w)?),
        QuantityKind::MeanLength(w) => Quantity::MeanLength(window(cx, ctx, subject, w)?),
        QuantityKind::SuccessRate(w) => Quantity::SuccessRate(window(cx, ctx, subject, w)?),
        QuantityKind::SuccessProbability => Quantity::SuccessProbability,
        QuantityKind::ExpectedReturn => Quantity::ExpectedReturn,
        QuantityKind::Value(cell) => {
            let grid = ctx.grid?;
            let c = grid.place(cx, cell)?;
            if matches!(grid.tile(c).kind, TileKind::Wall) {
                // A wall is no state: its "value" would be a 0 that any claim could match.
                let symbol = grid.tile(c).symbol.clone();
                cx.report(ExpectError::WallHasNoValue { symbol }, cell.span());
                return None;
            }
            Quantity::Value(c)
        }
        QuantityKind::EpisodesToConverge => {
            if subject == Subject::Optimal {
                cx.report(ExpectError::OptimumNotTrained, q.span);
                return None;
            }
            if let Subject::Learner(i) = subject {
                let learner = &ctx.learners[i];
                if !matches!(learner.stop, StopRule::Converged { .. }) {
                    // Caught here rather than as a failure after all the training.
                    let learner = learner.name.clone();
                    cx.report(ExpectError::NoConvergenceRule { learner }, q.span);
                    return None;
                }
            }
            Quantity::EpisodesToConverge
        }
        QuantityKind::GapToOptimum => Quantity::GapToOptimum,
        QuantityKind::RmsError(w) => {
            super::predict::check_rms_subject(cx, ctx.learners, subject, q.span)?;
            Quantity::RmsError(window(cx, ctx, subject, w)?)
        }
        QuantityKind::ActionRate {
            action,
            at,
            window: w,
        } => {
            let a = action_name(cx, ctx, action);
            let state = ctx.grid?.place(cx, at);
            let w = window(cx, ctx, subject, w)?;
            Quantity::ActionRate {
                action: a?,
                state: state?,
                window: w,
            }
        }
        QuantityKind::OptimalActionRate(w) => {
            Quantity::OptimalActionRate(window(cx, ctx, subject, w)?)
        }
    })
}

/// The statement as written, without a trailing comment (pest's span can take one in).
/// Multi-line statements (policy art, where `#` is a wall) are kept as they are.
fn statement_text(text: &str) -> String {
    if text.contains('{') {
        return text.to_owned();
    }
    let mut quoted = false;
    for (i, c) in text.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '#' if !quoted => return text[..i].trim_end().to_owned(),
            _ => {}
        }
    }
    text.trim_end().to_owned()
}
