//! Whether a `policy snapshot { }` body still fits the map: a body written by `--update`
//! goes stale when the grid or the actions change afterwards. A stale body is no mistake
//! in the file but a failing expectation (the map changed, so the pinned policy no longer
//! holds), which `--update` rewrites; so it is checked here into a [`Misfit`] rather than
//! reported as an error. A cell that is no policy art at all (neither an arrow, `?`, `*`
//! nor a symbol of the legend) is still an error at that cell.
//!
//! Hand-written `policy { }` art stays strict ([`super::expect`]): nothing rewrites it.

use std::collections::BTreeSet;

use super::grid::CellToken;
use super::{Checker, ExpectError, Grid};
use crate::art;
use crate::render::describe::plural;
use crate::scenario::{Action, Misfit, Tile};

/// How one drawn cell of a snapshot relates to the map.
pub(super) enum Fit {
    Fits,
    /// It does not fit: the reason, for the failure's help line.
    Stale(String),
}

/// The misfit of a snapshot body, if any; `Err` when a cell is unreadable (reported).
pub(super) fn misfit(
    cx: &mut Checker,
    grid: &Grid,
    actions: &[Action],
    rows: &[Vec<CellToken>],
) -> Result<Option<Misfit>, ()> {
    // A set, so that a large body against a large legend is read in n log n.
    let symbols: BTreeSet<&str> = grid.tiles.iter().map(|t| t.symbol.as_str()).collect();
    let mut unreadable: Vec<&str> = Vec::new();
    for token in rows.iter().flatten() {
        if !readable(&symbols, &token.value) && !unreadable.contains(&token.value.as_str()) {
            unreadable.push(&token.value);
            let token_text = token.value.clone();
            cx.report(
                ExpectError::UnreadableSnapshotCell { token: token_text },
                token.span,
            );
        }
    }
    if !unreadable.is_empty() {
        return Err(());
    }
    let drawn: Vec<Vec<String>> = rows
        .iter()
        .map(|r| r.iter().map(|t| t.value.clone()).collect())
        .collect();
    if let Some(reason) = wrong_size(grid, rows) {
        return Ok(Some(Misfit {
            reason,
            drawn,
            cells: Vec::new(),
        }));
    }
    let mut stale = Vec::new();
    let mut first = None;
    for (s, token) in rows.iter().flatten().enumerate() {
        let tile = &grid.tiles[grid.cells[s]];
        if let Fit::Stale(why) = fit(tile, actions, &token.value) {
            stale.push(s);
            let (row, col) = (s / grid.cols, s % grid.cols);
            first.get_or_insert(format!("`{}` at ({row}, {col}) {why}", token.value));
        }
    }
    Ok(first.map(|first| {
        let reason = match stale.len() {
            1 => first,
            2 => format!("{first} (and 1 more cell)"),
            n => format!("{first} (and {} more cells)", n - 1),
        };
        Misfit {
            reason,
            drawn,
            cells: stale,
        }
    }))
}

/// Whether a token is policy art at all, whatever cell it is drawn on.
pub(super) fn readable(symbols: &BTreeSet<&str>, token: &str) -> bool {
    art::is_any(token) || Action::from_glyph(token).is_some() || symbols.contains(token)
}

pub(super) fn wrong_size(grid: &Grid, rows: &[Vec<CellToken>]) -> Option<String> {
    if rows.len() != grid.rows {
        return Some(format!(
            "the snapshot has {}, the grid {}",
            plural(rows.len(), "row"),
            grid.rows
        ));
    }
    let (r, row) = rows
        .iter()
        .enumerate()
        .find(|(_, row)| row.len() != grid.cols)?;
    Some(format!(
        "row {r} of the snapshot has {}, the grid {}",
        plural(row.len(), "cell"),
        plural(grid.cols, "column")
    ))
}

pub(super) fn fit(tile: &Tile, actions: &[Action], token: &str) -> Fit {
    if art::is_any(token) {
        return Fit::Fits;
    }
    let no_choice = tile.kind.has_no_choice();
    if no_choice && token == tile.symbol {
        return Fit::Fits;
    }
    let kind = tile.kind.kind_name().with_article();
    match Action::from_glyph(token) {
        Some(_) if no_choice => Fit::Stale(format!("is not an action on {kind}")),
        Some(a) if actions.contains(&a) => Fit::Fits,
        Some(_) => Fit::Stale(String::from("is not an action of this scenario")),
        None if no_choice => Fit::Stale(format!("is not the tile there, {kind}")),
        None => Fit::Stale(format!(
            "is a tile, but the cell is now {kind} with a choice of action"
        )),
    }
}
