//! Checking `expect` statements: subjects resolved to learners, cells and windows in range,
//! policy art cut into cells that match the grid.

use std::collections::BTreeMap;

use super::grid::cut_rows;
use super::settings::{count, finite, integer};
use super::{Checker, ExpectError, Grid, StatesError, SweepError};
use crate::art;
use crate::ast::{
    self, ClaimExpr, ExpectStmt, QuantityExpr, QuantityKind, Rhs, SnapshotOf, Spanned, WindowExpr,
};
use crate::scenario::{
    Action, ArtCell, Claim, Comparison, Expectation, Learner, PathCheck, PolicyArt, Quantity,
    StopRule, Subject, Sweep, TileKind, Window, same_value, sweeps_of,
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
    /// The swept learners, in file order.
    sweeps: Vec<Sweep>,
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
        sweeps: sweeps_of(learners),
        source,
    };
    stmts
        .iter()
        .filter_map(|s| check_expect(cx, &ctx, s))
        .collect()
}

fn check_expect(cx: &mut Checker, ctx: &Context<'_>, stmt: &ExpectStmt) -> Option<Expectation> {
    if let ClaimExpr::SweepBeats {
        other,
        setting,
        window,
    } = &stmt.claim
    {
        let claim = sweep_beats(cx, ctx, (&stmt.subject, other), setting, window);
        if let Some(p) = &stmt.in_runs {
            cx.report(SweepError::WholeSweepInRuns, p.span);
            return None;
        }
        let claim = claim?;
        let Claim::SweepBeats { mine, .. } = &claim else {
            return None;
        };
        return Some(Expectation {
            span: stmt.span,
            text: statement_text(
                ctx.source
                    .get(stmt.span.start..stmt.span.end)
                    .unwrap_or_default(),
            ),
            subject: Subject::Learner(mine[0]),
            in_runs: None,
            claim,
        });
    }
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
    if let Some((base, _)) = name.value.split_once('[') {
        if ctx.invalid_learners.iter().any(|n| n == base) {
            return None;
        }
        if let Some(sweep) = ctx.sweeps.iter().find(|s| s.of == base) {
            return point(cx, ctx, sweep, name).map(Subject::Learner);
        }
        if ctx.by_name.contains_key(base) {
            let not_swept = SweepError::NotSwept {
                name: base.to_owned(),
            };
            cx.report(not_swept, name.span);
            return None;
        }
    }
    if ctx.invalid_learners.contains(&name.value) {
        return None;
    }
    if let Some(sweep) = ctx.sweeps.iter().find(|s| s.of == name.value) {
        let needs = SweepError::NeedsPoint {
            name: name.value.clone(),
            example: ctx.learners[sweep.learners[0]].name.clone(),
        };
        cx.report(needs, name.span);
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

/// The point `NAME[setting=value]` of `sweep`, matched by setting and value (so
/// `step size=0.50` is the point `step size=0.5`); a miss names the nearest point.
fn point(
    cx: &mut Checker,
    ctx: &Context<'_>,
    sweep: &Sweep,
    name: &Spanned<String>,
) -> Option<usize> {
    let inside = name
        .value
        .split_once('[')
        .and_then(|(_, rest)| rest.strip_suffix(']'))
        .unwrap_or_default();
    let (setting, value) = inside.split_once('=').unwrap_or((inside, ""));
    let setting = setting.split_whitespace().collect::<Vec<_>>().join(" ");
    let value = value.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    let nearest = match value {
        Some(v) if setting == sweep.setting => {
            if let Some(k) = sweep.values.iter().position(|&x| same_value(x, v)) {
                return Some(sweep.learners[k]);
            }
            (0..sweep.values.len())
                .min_by(|&a, &b| {
                    (sweep.values[a] - v)
                        .abs()
                        .total_cmp(&(sweep.values[b] - v).abs())
                })
                .unwrap_or(0)
        }
        _ => 0,
    };
    let unknown = SweepError::UnknownPoint {
        name: name.value.clone(),
        nearest: ctx.learners[sweep.learners[nearest]].name.clone(),
    };
    cx.report(unknown, name.span);
    None
}

/// `A beats B at every SETTING over WINDOW`: both sweeps of `SETTING` over the same values.
fn sweep_beats(
    cx: &mut Checker,
    ctx: &Context<'_>,
    (mine, theirs): (&Spanned<String>, &Spanned<String>),
    setting: &Spanned<String>,
    window: &Spanned<WindowExpr>,
) -> Option<Claim> {
    let mut side = |name: &Spanned<String>| -> Option<&Sweep> {
        if let Some(sweep) = ctx.sweeps.iter().find(|s| s.of == name.value) {
            return Some(sweep);
        }
        if !ctx.invalid_learners.contains(&name.value) {
            if ctx.by_name.contains_key(name.value.as_str()) {
                let not_swept = SweepError::NotSwept {
                    name: name.value.clone(),
                };
                cx.report(not_swept, name.span);
            } else {
                subject(cx, ctx, name);
            }
        }
        None
    };
    let (a, b) = (side(mine), side(theirs));
    let (a, b) = (a?, b?);
    for sweep in [a, b] {
        if sweep.setting != setting.value {
            let detail = format!(
                "`{}` sweeps `{}`, not `{}`",
                sweep.of, sweep.setting, setting.value
            );
            cx.report(SweepError::Mismatch { detail }, setting.span);
            return None;
        }
    }
    let same = a.values.len() == b.values.len()
        && a.values
            .iter()
            .zip(&b.values)
            .all(|(&x, &y)| same_value(x, y));
    if !same {
        let detail = format!("`{}` and `{}` sweep different values", a.of, b.of);
        cx.report(SweepError::Mismatch { detail }, theirs.span);
        return None;
    }
    let mut w = None;
    for &i in a.learners.iter().chain(&b.learners) {
        w = Some(self::window(cx, ctx, Subject::Learner(i), window)?);
    }
    Some(Claim::SweepBeats {
        mine: a.learners.clone(),
        theirs: b.learners.clone(),
        values: a.values.clone(),
        setting: a.setting,
        window: w?,
    })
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
        // Checked before the subject, in `check_expect`.
        ClaimExpr::SweepBeats { .. } => return None,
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
        QuantityKind::CumulativeReward(steps) => {
            super::phases::cumulative_quantity(cx, ctx.learners, subject, steps, q.span)?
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
