//! Changing environments (`grid after N steps { ... }`, Sutton & Barto Section 8.3): the
//! later grids of a file, checked against the first. Takes the first grid and the later
//! blocks; gives the grid with the final map's cells and the maps before it
//! ([`EarlierMap`]), which `model` compiles one by one.
//!
//! Every map has the first grid's size and legend, so a cell is the same state in all of
//! them; the start distribution is shared, so start tiles stay where they are and every
//! start cell is a cell an episode can start on in every map; a CS188 exit stays the same
//! exit (it allows other actions than a move). Anything else may change.

use super::error::PhaseError;
use super::{Checker, Grid, grid};
use crate::ast::{self, Span};
use crate::scenario::{
    Cell, EarlierMap, Learner, Quantity, StartDistribution, StopRule, Subject, TileKind,
};
use std::collections::BTreeSet;

/// One map before the final one, with the spans of its cells (for diagnostics).
pub(crate) struct Earlier {
    pub map: EarlierMap,
    pub spans: Vec<Span>,
    /// From `grid` to `}`.
    pub block: Span,
}

/// The largest change step: beyond any run's steps, and exact as an `f64`.
const MAX_STEP: f64 = 9_007_199_254_740_992.0;

impl Checker {
    /// Checks the later grids against `grid` (the first, written at `first`) and, when
    /// there are any and all are right, makes `grid` the final map; gives the maps before
    /// it. `None` after reporting a mistake.
    pub(crate) fn later_grids(
        &mut self,
        grid: &mut Grid,
        first: &ast::Block,
        later: &[&ast::GridAfter],
        failed: &BTreeSet<String>,
    ) -> Option<Vec<Earlier>> {
        let mut ok = true;
        let mut previous: Option<(u64, Span)> = None;
        let mut maps: Vec<(u64, Vec<usize>, Vec<Span>, Span)> = Vec::new();
        for g in later {
            let step = self.change_step(&g.after, previous);
            if let Some(step) = step {
                previous = Some((step, g.block.span));
            }
            let cells = self.later_cells(grid, first, g, failed);
            match (step, cells) {
                (Some(step), Some((cells, spans))) => maps.push((step, cells, spans, g.block.span)),
                _ => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let Some(last) = maps.pop() else {
            return Some(Vec::new());
        };
        let mut earlier = Vec::with_capacity(maps.len() + 1);
        let mut cells = std::mem::replace(&mut grid.cells, last.1);
        let mut spans = std::mem::replace(&mut grid.spans, last.2);
        let mut block = first.span;
        for (until, next_cells, next_spans, next_block) in maps
            .into_iter()
            .chain(std::iter::once((last.0, Vec::new(), Vec::new(), last.3)))
        {
            earlier.push(Earlier {
                map: EarlierMap { cells, until },
                spans,
                block,
            });
            (cells, spans, block) = (next_cells, next_spans, next_block);
        }
        Some(earlier)
    }

    /// The step of `grid after N steps`, a whole number after `previous`'s.
    fn change_step(&mut self, n: &ast::Number, previous: Option<(u64, Span)>) -> Option<u64> {
        let v = n.value;
        if !(v.fract() == 0.0 && (1.0..=MAX_STEP).contains(&v)) {
            self.report(PhaseError::BadStep { value: v }, n.span);
            return None;
        }
        // A whole number within 2^53: the conversion is exact.
        let step = v as u64;
        if let Some((prev, before)) = previous {
            if step <= prev {
                let wrong = PhaseError::NotIncreasing {
                    step,
                    previous: prev,
                    before,
                };
                self.report(wrong, n.span);
                return None;
            }
        }
        Some(step)
    }

    /// The cells of a later grid, resolved with the first grid's legend and checked
    /// against it.
    fn later_cells(
        &mut self,
        grid: &Grid,
        first: &ast::Block,
        later: &ast::GridAfter,
        failed: &BTreeSet<String>,
    ) -> Option<(Vec<usize>, Vec<Span>)> {
        let block = &later.block;
        let rows = grid::cut_rows(&block.lines, &mut self.errors);
        if rows.is_empty() || rows.iter().all(Vec::is_empty) {
            self.report(super::GridError::EmptyGrid, block.span);
            return None;
        }
        if self.ragged_rows(block, &rows) {
            return None;
        }
        if rows.len() != grid.rows || rows[0].len() != grid.cols {
            let other = PhaseError::OtherSize {
                rows: rows.len(),
                cols: rows[0].len(),
                first_rows: grid.rows,
                first_cols: grid.cols,
                first: first.span,
            };
            self.report(other, block.span);
            return None;
        }
        // The first grid's tiles, CS188 exits included: a later grid adds none.
        let (cells, _) = self.resolve_cells(&rows, &grid.tiles, failed, false)?;
        let spans: Vec<Span> = rows.iter().flatten().map(|t| t.span).collect();
        let mut ok = true;
        for (s, (&was, &now)) in grid.cells.iter().zip(&cells).enumerate() {
            let (a, b) = (&grid.tiles[was].kind, &grid.tiles[now].kind);
            let cell = grid.coords.written(Cell {
                row: s / grid.cols,
                col: s % grid.cols,
            });
            let start = |k: &TileKind| matches!(k, TileKind::Start);
            let exit = |k: &TileKind| matches!(k, TileKind::Exit { .. });
            if start(a) != start(b) {
                ok = false;
                let moved = PhaseError::StartMoved {
                    row: cell.0,
                    col: cell.1,
                };
                self.report(moved, spans[s]);
            } else if (exit(a) || exit(b)) && was != now {
                ok = false;
                let changed = PhaseError::ExitChanged {
                    row: cell.0,
                    col: cell.1,
                };
                self.report(changed, spans[s]);
            }
        }
        ok.then_some((cells, spans))
    }

    /// Reports every start cell that is not a cell an episode can start on in one of the
    /// earlier maps (the final map's are checked with the start itself).
    pub(crate) fn earlier_starts(
        &mut self,
        grid: &Grid,
        earlier: &[Earlier],
        start: &StartDistribution,
    ) -> bool {
        let mut ok = true;
        for map in earlier {
            for &(cell, _) in &start.0 {
                let s = cell.row * grid.cols + cell.col;
                let kind = &grid.tiles[map.map.cells[s]].kind;
                if !kind.is_state() || matches!(kind, TileKind::Cliff) {
                    ok = false;
                    let (row, col) = grid.coords.written(cell);
                    let blocked = PhaseError::StartBlocked {
                        row,
                        col,
                        kind: kind.kind_name().with_article(),
                    };
                    self.report(blocked, map.spans.get(s).copied().unwrap_or(map.block));
                }
            }
        }
        ok
    }
}

/// `cumulative reward at step N` or `over steps A..B` of `subject`, a learner that stops
/// `until N steps`, at points of its curve.
pub(crate) fn cumulative_quantity(
    cx: &mut Checker,
    learners: &[Learner],
    subject: Subject,
    steps: &ast::Spanned<ast::StepsExpr>,
    span: Span,
) -> Option<Quantity> {
    let Subject::Learner(i) = subject else {
        cx.report(PhaseError::CumulativeOfOptimum, span);
        return None;
    };
    let learner = &learners[i];
    let StopRule::Steps(budget) = learner.stop else {
        let learner = learner.name.clone();
        cx.report(PhaseError::NoStepBudget { learner }, span);
        return None;
    };
    let every = crate::learn::cumulative_every(learner);
    let mut point = |n: &ast::Number| {
        let v = n.value;
        let whole = v.fract() == 0.0 && v >= 0.0 && v <= budget as f64;
        // A whole number within the learner's steps (a u64): the conversion is exact.
        if whole && (v as u64).is_multiple_of(every) {
            return Some(v as u64);
        }
        let bad = PhaseError::BadCurveStep {
            step: v,
            learner: learner.name.clone(),
            steps: budget,
            every,
        };
        cx.report(bad, n.span);
        None
    };
    let (from, to) = match &steps.value {
        ast::StepsExpr::At(n) => (0, point(n)?),
        ast::StepsExpr::Range(a, b) => {
            let (from, to) = (point(a), point(b));
            let (from, to) = (from?, to?);
            if from >= to {
                cx.report(PhaseError::EmptySteps { from, to }, steps.span);
                return None;
            }
            (from, to)
        }
    };
    Some(Quantity::CumulativeReward { from, to })
}
