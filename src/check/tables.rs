//! Checking what reproduces a worked example (`rlscript trace`): the file's cell
//! convention (`cells (x, y) from bottom left`), declared entries of the
//! initial Q table (`Q((r, c), action) = v`, at the top level for every learner or in a
//! learner) and a learner's fixed experiences (`experience (r, c) action reward R to
//! (r, c)`), resolved against the checked grid and actions.
//!
//! A learner's table takes the file's entries, then its own, a later entry of the same
//! pair winning. An entry must name a cell the agent acts in and one of the actions;
//! experiences go only to learners that act through an exploration policy (policy-gradient
//! learners choose through their own softmax).

use std::collections::BTreeMap;

use super::ExpectError;
use super::Grid;
use super::{Checker, settings};
use crate::ast::{ExperienceExpr, LearnerBlock, Number, QEntryExpr, Span, Spanned};
use crate::diagnostic::Diagnostic;
use crate::scenario::{Action, Cell, Coords, Experience, Learner, QEntry, Tile, TileKind};

/// Fills in `initial_entries` and `experiences` of the valid `learners` from their
/// `blocks` and the file's `top` entries. Without a grid or actions only the numbers
/// are checked.
pub(super) fn check_tables(
    cx: &mut Checker,
    top: &[&QEntryExpr],
    blocks: &[&LearnerBlock],
    grid: Option<&Grid>,
    actions: Option<&[Action]>,
    learners: &mut [Learner],
) {
    let ctx = grid.zip(actions);
    let shared: Vec<QEntry> = top.iter().filter_map(|e| entry(cx, ctx, e)).collect();
    // Each valid learner by where its block names it: a lookup per block keeps this
    // n log n, and a second block of the same name (reported) finds no learner.
    // The points of a sweep share their block's name span, so a block may have several.
    let mut by_block: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, l) in learners.iter().enumerate() {
        by_block.entry(l.name_span.start).or_default().push(i);
    }
    for block in blocks {
        let own: Vec<QEntry> = block
            .entries
            .iter()
            .filter_map(|e| entry(cx, ctx, e))
            .collect();
        let fed: Vec<Experience> = block
            .experiences
            .iter()
            .filter_map(|e| experience(cx, ctx, e))
            .collect();
        let Some(points) = by_block.get(&block.name.span.start) else {
            continue;
        };
        let i = points[0];
        if let Some(first) = block.experiences.first() {
            let learner = &learners[i];
            if !crate::learn::can_be_fed(&learner.algorithm) {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::cannot_be_fed",
                        format!("`{}` chooses through its own softmax policy", learner.algorithm.name()),
                        first.span,
                    )
                    .with_help(
                        "experiences feed the learners that act through an exploration policy: every algorithm but `reinforce` and `actor-critic`.",
                    ),
                );
            }
        }
        // Only a file without errors gets a scenario; one with (the budget's) copies nothing.
        if cx.errors.is_empty() {
            for &i in points {
                learners[i].initial_entries = merged(&shared, &own);
                learners[i].experiences.clone_from(&fed);
            }
        }
    }
}

/// `cells (x, y) from bottom left` (true) or `cells (row, col) from top left` (false).
pub(super) fn check_cells(cx: &mut Checker, words: &[Spanned<String>], span: Span) -> bool {
    // The grammar gives exactly four words.
    let text: Vec<&str> = words.iter().map(|w| w.value.as_str()).collect();
    match text.as_slice() {
        ["x", "y", "bottom", "left"] => true,
        ["row", "col", "top", "left"] => false,
        _ => {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::unknown_convention",
                    format!("unknown cell convention `({}, {}) from {} {}`", text[0], text[1], text[2], text[3]),
                    span,
                )
                .with_help(
                    "write `cells (x, y) from bottom left` (CS188, AIMA) or `cells (row, col) from top left` (the default).",
                ),
            );
            false
        }
    }
}

/// Teleport targets, written `(x, y)` under that convention, as `(row, col)` (those
/// outside the grid are reported by the grid's check and left as they are).
pub(super) fn teleports_to_rows(tiles: &mut [Tile], coords: Coords) {
    for tile in tiles {
        if let TileKind::Teleport { to, .. } = &mut tile.kind {
            let (row, col) = coords.read(to.row as f64, to.col as f64);
            if row >= 0.0 && col >= 0.0 {
                *to = Cell {
                    row: row as usize,
                    col: col as usize,
                };
            }
        }
    }
}

/// The file's entries then the learner's, one per pair (a later one wins), in pair order:
/// at most one per entry of the learner's table.
fn merged(shared: &[QEntry], own: &[QEntry]) -> Vec<QEntry> {
    let mut by_pair: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    for e in shared.iter().chain(own) {
        by_pair.insert((e.state, e.action), e.value);
    }
    by_pair
        .into_iter()
        .map(|((state, action), value)| QEntry {
            state,
            action,
            value,
        })
        .collect()
}

type Ctx<'c> = Option<(&'c Grid, &'c [Action])>;

fn entry(cx: &mut Checker, ctx: Ctx<'_>, e: &QEntryExpr) -> Option<QEntry> {
    let value = finite(cx, &e.value);
    let (grid, actions) = ctx?;
    let state = state(cx, grid, &e.cell);
    let action = action(cx, actions, &e.action);
    Some(QEntry {
        state: state?,
        action: action?,
        value: value?,
    })
}

fn experience(cx: &mut Checker, ctx: Ctx<'_>, e: &ExperienceExpr) -> Option<Experience> {
    let reward = finite(cx, &e.reward);
    let (grid, actions) = ctx?;
    let from = state(cx, grid, &e.state);
    let action = action(cx, actions, &e.action);
    let next = grid.cell(cx, &e.next).map(|c| c.row * grid.cols + c.col);
    Some(Experience {
        state: from?,
        action: action?,
        reward: reward?,
        next: next?,
    })
}

fn finite(cx: &mut Checker, n: &Number) -> Option<f64> {
    settings::bounded(cx, n, "a value")
}

/// The state of a cell the agent acts in.
fn state(cx: &mut Checker, grid: &Grid, cell: &Spanned<(Number, Number)>) -> Option<usize> {
    let c = grid.cell(cx, cell)?;
    let tile = grid.tile(c);
    if !tile.kind.is_state() {
        let symbol = tile.symbol.clone();
        cx.report(ExpectError::NoActionOn { symbol }, cell.span);
        return None;
    }
    Some(c.row * grid.cols + c.col)
}

fn action(cx: &mut Checker, actions: &[Action], word: &Spanned<String>) -> Option<usize> {
    let found = Action::from_name(&word.value).or_else(|| Action::from_alias(&word.value));
    match found.and_then(|a| actions.iter().position(|&b| b == a)) {
        Some(i) => Some(i),
        None => {
            let not_one = ExpectError::NotAnAction {
                word: word.value.clone(),
                actions: actions.iter().map(|a| a.name().to_owned()).collect(),
            };
            cx.report(not_one, word.span);
            None
        }
    }
}
