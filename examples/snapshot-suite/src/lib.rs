//! Pin the scenarios of a folder with insta: each `.rlgrid` is run through rlscript's
//! library and its greedy policies and its report are snapshotted
//! (`tests/scenarios.rs`). Review a change with `cargo insta review`; CI sets `CI=true`,
//! so a mismatch fails there instead of being written.
//!
//! [`policies`] draws the greedy policies with rlscript's public API alone.

use rlscript::{Loaded, RunReport};

/// The greedy policy of the optimum and of each learner, drawn as arrows over the grid as
/// `rlscript run` draws them: for a learner of several runs the action most runs take, `?`
/// where none is taken by more than half of them; a cell without a choice (a wall, goal,
/// hole or cliff) shows its tile.
#[must_use]
pub fn policies(loaded: &Loaded, report: &RunReport) -> String {
    let optimal = &report.training.optimal.policy;
    let mut text = format!(
        "optimal\n{}",
        grid(loaded, |s| optimal[s].map(glyph(loaded)))
    );
    for learner in &report.training.learners {
        let majority = &learner.result.majority;
        let cell = |s: usize| {
            let action = majority.policy[s].map(glyph(loaded));
            if majority.has_majority(s) {
                action
            } else {
                action.map(|_| '?')
            }
        };
        text.push_str(&format!("{}\n{}", learner.name, grid(loaded, cell)));
    }
    text
}

/// The glyph of an action given by its index.
fn glyph(loaded: &Loaded) -> impl Fn(usize) -> char + '_ {
    |a| loaded.mdp.actions[a].glyph()
}

/// Rows of glyphs, one a cell: `cell(state)` (states numbered row by row), or the tile's
/// symbol where there is no choice.
fn grid(loaded: &Loaded, cell: impl Fn(usize) -> Option<char>) -> String {
    let scenario = &loaded.scenario;
    let mut text = String::new();
    for row in 0..scenario.rows {
        let cells: Vec<String> = (0..scenario.cols)
            .map(|col| {
                let state = row * scenario.cols + col;
                let tile = &scenario.tiles[scenario.cells[state]];
                match cell(state) {
                    Some(glyph) if !tile.kind.has_no_choice() => glyph.to_string(),
                    _ => tile.symbol.clone(),
                }
            })
            .collect();
        text.push_str("  ");
        text.push_str(&cells.join(" "));
        text.push('\n');
    }
    text
}
