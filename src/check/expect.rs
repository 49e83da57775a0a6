//! Checking `expect` statements: subjects resolved to learners, cells and windows in range,
//! policy art cut into cells that match the grid.

use std::collections::BTreeMap;

use super::grid::cut_rows;
use super::settings::{count, finite, integer};
use super::{Checker, Grid, action_alias, is_state};
use crate::ast::{
    self, ClaimExpr, Cmp, ExpectStmt, QuantityExpr, QuantityKind, Rhs, Spanned, WindowExpr,
};
use crate::diagnostic::{Diagnostic, did_you_mean_or_list};
use crate::render::number::literal;
use crate::scenario::{
    Action, ArtCell, Claim, Comparison, Expectation, Learner, PathCheck, PolicyArt, Quantity,
    StopRule, Subject, Tile, TileKind, Window,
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
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        format!("{}% is not a share of runs", literal(v)),
                        p.span,
                    )
                    .with_help("write a percentage from 0% to 100%."),
                );
                return None;
            }
            if subject == Subject::Optimal {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::misplaced",
                        "the optimum has no runs",
                        p.span,
                    )
                    .with_help("`in at least P% of runs` is for learners."),
                );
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
    let names: Vec<&str> = ctx
        .learners
        .iter()
        .map(|l| l.name.as_str())
        .chain(["optimal"])
        .collect();
    let d = Diagnostic::error(
        "rlgrid::check::unknown_learner",
        format!("no learner is called `{}`", name.value),
        name.span,
    )
    .with_label("unknown learner");
    cx.error(d.with_help(did_you_mean_or_list(
        &name.value,
        &names,
        "expectations are about",
    )));
    None
}

fn comparison(cmp: Cmp) -> Comparison {
    match cmp {
        Cmp::Eq => Comparison::Eq,
        Cmp::Ne => Comparison::Ne,
        Cmp::Lt => Comparison::Lt,
        Cmp::Le => Comparison::Le,
        Cmp::Gt => Comparison::Gt,
        Cmp::Ge => Comparison::Ge,
    }
}

fn claim(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    claim: &ClaimExpr,
) -> Option<Claim> {
    Some(match claim {
        ClaimExpr::Policy { snapshot, art } => {
            let cells = if art.lines.is_empty() {
                if !snapshot {
                    cx.error(Diagnostic::error("rlgrid::check::empty_policy", "the expected policy is empty", art.span).with_help("draw the policy as arrows, or write `policy snapshot { }` and run `rlscript test --update` to fill it in."));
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
        ClaimExpr::ActionAt { cell, action } => {
            let a = action_name(cx, ctx, action);
            let grid = ctx.grid?;
            let c = grid.cell(cx, cell)?;
            let a = a?;
            if !is_state(grid.tile(c)) {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::not_a_state",
                        format!("no action is taken on a `{}` tile", grid.tile(c).symbol),
                        cell.span,
                    )
                    .with_help("pick a cell the agent can act in."),
                );
                return None;
            }
            Claim::ActionAt { cell: c, action: a }
        }
        ClaimExpr::PathReachesGoal(_) => Claim::Path(PathCheck::ReachesGoal),
        ClaimExpr::PathLength(cmp, n) => {
            let v = integer(cx, n, "a path length")?;
            Claim::Path(PathCheck::Length(
                comparison(cmp.value),
                u64::try_from(v).ok()?,
            ))
        }
        ClaimExpr::PathAvoids(what) => {
            let tiles: Vec<usize> = ctx
                .grid?
                .tiles
                .iter()
                .enumerate()
                .filter(|(_, t)| t.symbol == what.value || kind_name(&t.kind) == what.value)
                .map(|(i, _)| i)
                .collect();
            if tiles.is_empty() {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::unknown_tile",
                        format!("no tile is `{}`", what.value),
                        what.span,
                    )
                    .with_help(
                        "name a tile kind such as `cliff` or `hole`, or a symbol of the legend.",
                    ),
                );
                return None;
            }
            Claim::Path(PathCheck::Avoids {
                tiles,
                name: what.value.clone(),
            })
        }
        ClaimExpr::PathIs(moves) => Claim::Path(PathCheck::Moves(path_moves(cx, ctx, moves)?)),
        ClaimExpr::Number { quantity, cmp, rhs } => {
            let q = self::quantity(cx, ctx, subject, quantity)?;
            match rhs {
                Rhs::Value { value, tolerance } => {
                    let v = finite(cx, value, "a value")?;
                    let tol = match tolerance {
                        Some(t) => {
                            let t = finite(cx, &t.clone(), "a tolerance")?;
                            if t < 0.0 {
                                cx.error(
                                    Diagnostic::error(
                                        "rlgrid::check::out_of_range",
                                        "a tolerance must not be negative",
                                        tolerance.as_ref()?.span,
                                    )
                                    .with_help("write e.g. `within 0.01`."),
                                );
                                return None;
                            }
                            t
                        }
                        None => DEFAULT_TOLERANCE,
                    };
                    Claim::Number {
                        quantity: q,
                        cmp: comparison(cmp.value),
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
                        cmp: comparison(cmp.value),
                        other,
                        other_quantity: other_q,
                    }
                }
            }
        }
    })
}

pub(crate) fn kind_name(kind: &TileKind) -> &'static str {
    match kind {
        TileKind::Floor => "floor",
        TileKind::Start => "start",
        TileKind::Wall => "wall",
        TileKind::Goal => "goal",
        TileKind::Hole => "hole",
        TileKind::Cliff => "cliff",
        TileKind::Teleport { .. } => "teleport",
        TileKind::Exit { .. } => "exit",
    }
}

fn action_name(cx: &mut Checker, ctx: &Context<'_>, word: &Spanned<String>) -> Option<Action> {
    let found = Action::from_name(&word.value).or_else(|| action_alias(&word.value));
    match found {
        Some(a) if ctx.actions.contains(&a) => Some(a),
        _ => {
            let names: Vec<&str> = ctx.actions.iter().map(|a| a.name()).collect();
            let d = Diagnostic::error(
                "rlgrid::check::unknown_action",
                format!("`{}` is not an action of this scenario", word.value),
                word.span,
            );
            cx.error(d.with_help(did_you_mean_or_list(&word.value, &names, "the actions are")));
            None
        }
    }
}

/// The glyph of an action in policy art and path strings; also accepted when reading.
#[must_use]
pub fn glyph(action: Action) -> char {
    match action {
        Action::Up => '^',
        Action::Right => '>',
        Action::Down => 'v',
        Action::Left => '<',
        Action::UpRight => '↗',
        Action::DownRight => '↘',
        Action::DownLeft => '↙',
        Action::UpLeft => '↖',
        Action::Stay => 'o',
        Action::Exit => 'x',
    }
}

pub(super) fn from_glyph(c: &str) -> Option<Action> {
    Some(match c {
        "^" | "↑" => Action::Up,
        ">" | "→" => Action::Right,
        "v" | "↓" => Action::Down,
        "<" | "←" => Action::Left,
        "↗" => Action::UpRight,
        "↘" => Action::DownRight,
        "↙" => Action::DownLeft,
        "↖" => Action::UpLeft,
        "o" => Action::Stay,
        "x" => Action::Exit,
        _ => return None,
    })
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
        match from_glyph(w).or_else(|| Action::from_name(w)) {
            Some(a) if ctx.actions.contains(&a) => out.push(a),
            _ => {
                cx.error(Diagnostic::error("rlgrid::check::bad_path", format!("`{w}` is not a move of this scenario"), moves.span).with_help("write the path as arrows `^ > v <` (diagonals `↗ ↘ ↙ ↖`, `o` for stay), or as action names separated by spaces."));
                return None;
            }
        }
    }
    Some(out)
}

/// Cliffs send the agent away at once and exits have one action: nothing to choose.
pub(super) fn no_choice(tile: &Tile) -> bool {
    !is_state(tile) || matches!(tile.kind, TileKind::Exit { .. } | TileKind::Cliff)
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
                    .map(|(s, t)| match super::expect::from_glyph(&t.value) {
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
    if rows.len() != grid.rows || rows.iter().any(|r| r.len() != grid.cols) {
        let shape = rows.iter().map(Vec::len).max().unwrap_or(0);
        cx.error(
            Diagnostic::error(
                "rlgrid::check::policy_shape",
                format!(
                    "the policy is {} x {shape}, the grid is {} x {}",
                    rows.len(),
                    grid.rows,
                    grid.cols
                ),
                art.span,
            )
            .with_help("draw one arrow per cell, in rows and columns like the grid."),
        );
        return None;
    }
    let mut cells = Vec::with_capacity(grid.rows * grid.cols);
    let mut bad: Vec<&str> = Vec::new();
    for (s, token) in rows.iter().flatten().enumerate() {
        let tile = &grid.tiles[grid.cells[s]];
        let no_choice = no_choice(tile);
        let cell = if token.value == "?" || token.value == "*" {
            Some(ArtCell::Any)
        } else if no_choice {
            (token.value == tile.symbol).then_some(ArtCell::Tile)
        } else {
            from_glyph(&token.value)
                .filter(|a| ctx.actions.contains(a))
                .map(ArtCell::Action)
        };
        match cell {
            Some(c) => cells.push(c),
            None if bad.contains(&token.value.as_str()) => {}
            None => {
                bad.push(&token.value);
                let help = if no_choice {
                    format!(
                        "this cell is a `{}` tile, where there is no choice: draw it as `{}` or `?`.",
                        tile.symbol, tile.symbol
                    )
                } else {
                    format!(
                        "draw the action as one of {} (or `?` for any).",
                        ctx.actions
                            .iter()
                            .map(|a| format!("`{}`", glyph(*a)))
                            .collect::<Vec<_>>()
                            .join(" ")
                    )
                };
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::bad_policy_cell",
                        format!("`{}` is not an action here", token.value),
                        token.span,
                    )
                    .with_help(help),
                );
            }
        }
    }
    bad.is_empty().then_some(PolicyArt {
        cells,
        misfit: None,
    })
}

fn window(
    cx: &mut Checker,
    ctx: &Context<'_>,
    subject: Subject,
    w: &Spanned<WindowExpr>,
) -> Option<Window> {
    let Subject::Learner(i) = subject else {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::misplaced",
                "the optimum is not trained, so it has no episodes",
                w.span,
            )
            .with_help("measure episodes of a learner."),
        );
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
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        format!("episodes {first}..{last} is empty"),
                        w.span,
                    )
                    .with_help("write the first episode first; episodes count from 1."),
                );
                return None;
            }
            (Window::Range { first, last }, last)
        }
    };
    if last > episodes {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::out_of_range",
                format!(
                    "the window reaches episode {last}, but `{}` trains for {episodes}",
                    ctx.learners[i].name
                ),
                w.span,
            )
            .with_help("measure within the learner's episodes, or train it for more."),
        );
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
            let c = grid.cell(cx, cell)?;
            if matches!(grid.tile(c).kind, TileKind::Wall) {
                // A wall is no state: its "value" would be a 0 that any claim could match.
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::not_a_state",
                        format!(
                            "a `{}` tile is a wall: it has no value",
                            grid.tile(c).symbol
                        ),
                        cell.span,
                    )
                    .with_help("pick a cell the agent can be in."),
                );
                return None;
            }
            Quantity::Value(c)
        }
        QuantityKind::EpisodesToConverge => {
            if subject == Subject::Optimal {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::misplaced",
                        "the optimum is not trained",
                        q.span,
                    )
                    .with_help("`episodes to converge` is about a learner."),
                );
                return None;
            }
            if let Subject::Learner(i) = subject {
                let learner = &ctx.learners[i];
                if !matches!(learner.stop, StopRule::Converged { .. }) {
                    // Caught here rather than as a failure after all the training.
                    cx.error(
                        Diagnostic::error(
                            "rlgrid::check::misplaced",
                            format!("`{}` has no convergence rule to meet", learner.name),
                            q.span,
                        )
                        .with_label("never measured")
                        .with_help(format!(
                            "give `{}` a rule such as `until converged within 1e-6 for 100 episodes`.",
                            learner.name
                        )),
                    );
                    return None;
                }
            }
            Quantity::EpisodesToConverge
        }
        QuantityKind::GapToOptimum => Quantity::GapToOptimum,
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
