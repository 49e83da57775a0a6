//! An upper bound on the number of outcomes [`super::compile`] stores, computed without
//! building them, so that a model too large for memory is refused before it is allocated.
//!
//! A move action on an ordinary cell has one raw outcome per slip and combination of
//! gusts. Raw outcomes merge when they land on the same cell with the same reward, so the
//! distinct displacements bound the outcomes, plus one where landing back on the cell can
//! pay two rewards (a bump, and a stay or a move of displacement zero). A gust set
//! `{w - 1, w, w + 1}` is a translation of `{-1, 0, 1}`, so the count depends only on
//! which winds are stochastic. Landing on a cliff fans out to every start cell; that is
//! bounded through the cells within reach of a cliff.

use super::{Builder, actual};
use crate::scenario::{Action, Scenario, TileKind};

/// At most this many outcomes: what `compile(scenario).outcomes.len()` cannot exceed.
#[must_use]
pub fn outcome_bound(scenario: &Scenario) -> u64 {
    if let Some(explicit) = &scenario.explicit {
        return super::explicit::outcome_bound(explicit);
    }
    let builder = Builder::new(scenario);
    let moves: Vec<Action> = scenario
        .actions
        .iter()
        .copied()
        .filter(|&a| a != Action::Exit)
        .collect();
    // Per (column wind stochastic, row wind stochastic): the outcomes of all move actions.
    let per_cell = |col: bool, row: bool| -> u64 {
        moves
            .iter()
            .map(|&a| displacements(&builder, a, col, row))
            .sum()
    };
    let table = [
        [per_cell(false, false), per_cell(false, true)],
        [per_cell(true, false), per_cell(true, true)],
    ];
    let cols = scenario.cols;
    let mut total = 0u64;
    let mut cliffs = 0u64;
    for (s, kind) in builder.kinds.iter().enumerate() {
        total = total.saturating_add(match kind {
            TileKind::Wall | TileKind::Goal | TileKind::Hole => 0,
            TileKind::Exit { .. } => 1,
            TileKind::Teleport { .. } => moves.len() as u64,
            TileKind::Floor | TileKind::Start | TileKind::Cliff => {
                let col = usize::from(builder.column_wind[s % cols].len > 1);
                let row = usize::from(builder.row_wind[s / cols].len > 1);
                table[col][row]
            }
        });
        cliffs += u64::from(matches!(kind, TileKind::Cliff));
    }
    let starts = builder.starts.len() as u64;
    if cliffs > 0 && starts > 1 {
        // Every outcome of a cell within reach of a cliff may fan out to every start.
        let side = 2 * max_reach(scenario) + 1;
        let cells = (scenario.rows * cols) as u64;
        let near = cliffs.saturating_mul(side * side).min(cells);
        let most = table.iter().flatten().copied().max().unwrap_or(0);
        total = total.saturating_add(near.saturating_mul(most).saturating_mul(starts));
    }
    total
}

/// Distinct landings of `action` on an ordinary cell (see the module doc).
fn displacements(builder: &Builder<'_>, action: Action, col: bool, row: bool) -> u64 {
    let dynamics = &builder.scenario.dynamics;
    let gusts = |stochastic: bool| {
        if stochastic {
            &[-1, 0, 1][..]
        } else {
            &[0][..]
        }
    };
    let mut seen: Vec<(i64, i64)> = Vec::new();
    if dynamics.stay_probability > 0.0 {
        seen.push((0, 0));
    }
    for &(slip, p) in &dynamics.slips {
        if p <= 0.0 {
            continue;
        }
        let (dr, dc) = actual(action, slip).delta();
        for &wc in gusts(col) {
            for &wr in gusts(row) {
                let d = (
                    dr + builder.column_dir.0 * wc + builder.row_dir.0 * wr,
                    dc + builder.column_dir.1 * wc + builder.row_dir.1 * wr,
                );
                if !seen.contains(&d) {
                    seen.push(d);
                }
            }
        }
    }
    // A bump lands on the cell too, paying another reward than a stay.
    let bump = u64::from(seen.contains(&(0, 0)) && seen.len() > 1);
    seen.len() as u64 + bump
}

/// The farthest one step can take the agent, in rows or columns: a move and the winds.
fn max_reach(scenario: &Scenario) -> u64 {
    let strongest = |per: Option<&(Action, Vec<i64>)>| {
        per.map_or(0, |(_, w)| {
            w.iter().map(|x| x.unsigned_abs()).max().unwrap_or(0)
        })
    };
    let wind = scenario.dynamics.wind.as_ref();
    let gust = u64::from(wind.is_some_and(|w| w.stochastic));
    1 + strongest(wind.and_then(|w| w.per_column.as_ref()))
        + strongest(wind.and_then(|w| w.per_row.as_ref()))
        + 2 * gust
}
