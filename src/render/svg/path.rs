//! Greedy paths as lines to draw: a path's cells cut into runs of neighbouring cells (a
//! cliff sends the agent back to the start, a teleport moves it away: no line is drawn
//! across such a jump), with at most [`MAX_DRAWN`] cells of a path, so that a picture of
//! a very long path stays bounded.

use crate::expect::GreedyPath;
use crate::scenario::{Cell, Scenario};

/// The most cells of one path drawn.
pub const MAX_DRAWN: usize = 2000;

/// The path's cells in runs of neighbours (each run two cells or more, or one when the
/// path never leaves its start).
#[must_use]
pub fn segments(scenario: &Scenario, path: &GreedyPath) -> Vec<Vec<Cell>> {
    let mut out: Vec<Vec<Cell>> = Vec::new();
    let mut run: Vec<Cell> = Vec::new();
    for &s in path.cells.iter().take(MAX_DRAWN) {
        let cell = scenario.cell_of(s);
        let next_to = run.last().is_some_and(|last: &Cell| {
            last.row.abs_diff(cell.row) <= 1 && last.col.abs_diff(cell.col) <= 1
        });
        if !next_to && !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
        run.push(cell);
    }
    out.push(run);
    let single = out.len() == 1;
    out.retain(|r| r.len() > 1 || (single && !r.is_empty()));
    out
}

/// How a path ends, in words for a caption.
#[must_use]
pub fn ending(path: &GreedyPath) -> String {
    let steps = path.moves.len();
    let plural = if steps == 1 { "" } else { "s" };
    if path.reached_goal {
        format!("reaches the goal in {steps} step{plural}")
    } else if path.looped {
        format!("loops after {steps} step{plural}")
    } else {
        format!("ends without the goal after {steps} step{plural}")
    }
}
