//! Checking `policy NAME { arrows }` blocks: named policies drawn as policy art, which a
//! predicting learner follows (`predict NAME`). Their names are known before the learners
//! are checked, so `predict NAME` resolves; their art is read once the grid and the
//! actions are, and fills in each learner's [`TargetPolicy::Declared`].

use super::Checker;
use super::Grid;
use super::error::PredictError;
use super::expect::drawn_cells;
use super::grid::cut_rows;
use crate::ast::PolicyBlock;
use crate::scenario::{Action, ArtCell, Learner, TargetPolicy};

/// The words `predict` takes itself, which no declared policy may be named.
pub(super) const BUILT_IN: [&str; 2] = ["random", "optimal"];

/// The declared policies' names, in file order; a repeated or built-in name is reported.
pub(super) fn declared_names(cx: &mut Checker, blocks: &[&PolicyBlock]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for (i, block) in blocks.iter().enumerate() {
        let name = &block.name;
        if BUILT_IN.contains(&name.value.as_str()) {
            cx.report(
                PredictError::BuiltInPolicyName {
                    name: name.value.clone(),
                },
                name.span,
            );
        } else if let Some(first) = blocks[..i].iter().find(|b| b.name.value == name.value) {
            let twice = PredictError::DuplicatePolicy {
                name: name.value.clone(),
                first: first.name.span,
            };
            cx.report(twice, name.span);
        } else {
            names.push(name.value.clone());
        }
    }
    names
}

/// Reads every declared policy's art on the checked grid (each block once, whether or not
/// a learner predicts it) and gives each learner that predicts one its actions.
pub(super) fn resolve(
    cx: &mut Checker,
    blocks: &[&PolicyBlock],
    grid: Option<&Grid>,
    actions: Option<&[Action]>,
    learners: &mut [Learner],
) {
    let (Some(grid), Some(actions)) = (grid, actions) else {
        return;
    };
    let mut read: Vec<(&str, Vec<Option<usize>>)> = Vec::new();
    for (i, block) in blocks.iter().enumerate() {
        let name = block.name.value.as_str();
        if BUILT_IN.contains(&name) || blocks[..i].iter().any(|b| b.name.value == name) {
            continue;
        }
        let rows = cut_rows(&block.art.lines, &mut cx.errors);
        if let Some(cells) = drawn_cells(cx, grid, actions, &rows, block.art.span) {
            read.push((
                name,
                cells.iter().map(|c| action_index(*c, actions)).collect(),
            ));
        }
    }
    for learner in learners {
        let Some(prediction) = &mut learner.prediction else {
            continue;
        };
        if let TargetPolicy::Declared { name, actions } = &mut prediction.target {
            if let Some((_, cells)) = read.iter().find(|(n, _)| n == name) {
                actions.clone_from(cells);
            }
        }
    }
}

/// The index into the scenario's actions of a cell's action; `None` for any action or a
/// cell without a choice.
fn action_index(cell: ArtCell, actions: &[Action]) -> Option<usize> {
    match cell {
        ArtCell::Action(a) => actions.iter().position(|&b| b == a),
        ArtCell::Any | ArtCell::Tile => None,
    }
}
