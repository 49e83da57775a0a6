//! The mistakes of the grid, its cells and the start (`check::grid`, `check::hints` and the
//! grid and start checks of `check`).

use super::Render;
use crate::ast::Span;
use crate::diagnostic::suggest;
use crate::scenario::Coords;

#[derive(Debug, Clone, PartialEq)]
pub enum GridError {
    NoGrid,
    EmptyGrid,
    Tab,
    /// An empty cell in a CS188 list row (`[' ',,'#']`).
    EmptyListCell,
    Ragged {
        row: usize,
        cells: usize,
        cols: usize,
        first_row: Span,
    },
    TooLarge {
        cells: usize,
        limit: usize,
    },
    /// A cell's symbol is not in the legend, which has `legend`.
    UnknownTile {
        symbol: String,
        legend: Vec<String>,
    },
    /// A cell `(row, col)` as written, outside a grid of `rows` x `cols`.
    /// `row` and `col` as written (`(x, y)` under `cells (x, y) from bottom left`).
    CellOutside {
        row: f64,
        col: f64,
        rows: usize,
        cols: usize,
        coords: Coords,
    },
    TeleportOutside {
        symbol: String,
        row: usize,
        col: usize,
        rows: usize,
        cols: usize,
        coords: Coords,
    },
    /// A teleport leading to a tile it cannot lead to.
    BadTeleport {
        symbol: String,
        target: String,
    },
    NoStart,
    /// A comment after a grid row, read as cells.
    CommentInGrid,
    /// `# KIND` in `tiles`, a comment, so the grid's `#` cells are unknown; `fix` is the
    /// entry as it should be written.
    UnquotedHash {
        first: Span,
        fix: String,
    },
}

/// The help line of a cell outside a grid of `rows` x `cols`.
fn cells_help(rows: usize, cols: usize, coords: Coords) -> String {
    if let Coords::XyFromBottom { .. } = coords {
        return format!(
            "cells are (x, y) counted from 0 at the bottom left (`cells (x, y) from bottom left`); this grid has x 0 to {} and y 0 to {}.",
            cols.saturating_sub(1),
            rows.saturating_sub(1)
        );
    }
    format!(
        "cells are (row, col) counted from 0 at the top left; this grid has rows 0 to {} and columns 0 to {}.",
        rows.saturating_sub(1),
        cols.saturating_sub(1)
    )
}

impl Render for GridError {
    fn code(&self) -> &'static str {
        match self {
            GridError::NoGrid => "rlgrid::check::no_grid",
            GridError::EmptyGrid => "rlgrid::check::empty_grid",
            GridError::Tab => "rlgrid::check::tab_in_grid",
            GridError::EmptyListCell => "rlgrid::check::bad_list_row",
            GridError::Ragged { .. } => "rlgrid::check::ragged_grid",
            GridError::TooLarge { .. } => "rlgrid::check::grid_too_large",
            GridError::UnknownTile { .. } => "rlgrid::check::unknown_tile",
            GridError::CellOutside { .. } | GridError::TeleportOutside { .. } => {
                "rlgrid::check::cell_outside"
            }
            GridError::BadTeleport { .. } => "rlgrid::check::bad_teleport",
            GridError::NoStart => "rlgrid::check::no_start",
            GridError::CommentInGrid => "rlgrid::check::comment_in_grid",
            GridError::UnquotedHash { .. } => "rlgrid::check::unquoted_hash",
        }
    }

    fn message(&self) -> String {
        match self {
            GridError::NoGrid => String::from("the scenario has no `grid`"),
            GridError::EmptyGrid => String::from("the grid has no cells"),
            GridError::Tab => String::from("tab inside a grid row"),
            GridError::EmptyListCell => String::from("empty cell in a list row"),
            GridError::Ragged {
                row, cells, cols, ..
            } => format!("row {row} has {cells} cells, but row 0 has {cols}"),
            GridError::TooLarge { cells, limit } => {
                format!("the grid has {cells} cells, more than the limit of {limit}")
            }
            GridError::UnknownTile { symbol, .. } => {
                format!("`{symbol}` has no entry in the legend")
            }
            GridError::CellOutside { row, col, .. } => {
                format!("cell ({row}, {col}) is not in the grid")
            }
            GridError::TeleportOutside {
                symbol, row, col, ..
            } => format!("teleport `{symbol}` leads to ({row}, {col}), outside the grid"),
            GridError::BadTeleport { symbol, target } => {
                format!("teleport `{symbol}` leads to a `{target}` tile")
            }
            GridError::NoStart => String::from("the grid has no start tile"),
            GridError::CommentInGrid => {
                String::from("a comment cannot follow a grid row: `#` is a cell inside a grid")
            }
            GridError::UnquotedHash { .. } => String::from(
                "the symbol `#` must be quoted in `tiles`: unquoted, it starts a comment",
            ),
        }
    }

    fn label(&self) -> Option<String> {
        Some(match self {
            GridError::NoGrid => String::from("expected a grid in this file"),
            GridError::EmptyGrid => String::from("empty grid"),
            GridError::Tab => String::from("a tab"),
            GridError::Ragged { cells, .. } => format!("{cells} cells"),
            GridError::UnknownTile { .. } => String::from("unknown tile"),
            GridError::CellOutside { .. } => String::from("outside the grid"),
            GridError::NoStart => String::from("no start tile in this grid"),
            GridError::CommentInGrid => String::from("read as cells of the row"),
            GridError::UnquotedHash { .. } => String::from("a comment, not a tile entry"),
            _ => return None,
        })
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            GridError::NoGrid => {
                String::from("declare the map as `grid {`, one row of cells per line, then `}`.")
            }
            GridError::EmptyGrid => {
                String::from("write one row of cells per line between `{` and `}`.")
            }
            GridError::Tab => String::from(
                "separate cells with spaces: a tab's width differs between editors, so the row would not look like the grid it is.",
            ),
            GridError::EmptyListCell => {
                String::from("a CS188 layout cell is `' '`, `'#'`, `'S'` or a number.")
            }
            GridError::Ragged { .. } => {
                String::from("every row of the grid must have the same number of cells.")
            }
            GridError::TooLarge { .. } => {
                String::from("raise the limit with `--max-cells` if you mean it.")
            }
            GridError::UnknownTile { symbol, legend } => unknown_tile_help(symbol, legend),
            GridError::CellOutside {
                rows, cols, coords, ..
            }
            | GridError::TeleportOutside {
                rows, cols, coords, ..
            } => cells_help(*rows, *cols, *coords),
            GridError::BadTeleport { .. } => {
                String::from("a teleport must lead to a floor, start, goal or hole tile.")
            }
            GridError::NoStart => String::from(
                "mark a cell with a tile of kind `start` (e.g. `S start` in `tiles`), or give a `start { (row, col) probability }` block.",
            ),
            GridError::CommentInGrid => {
                String::from("put the comment on a line of its own before `grid {` or after `}`.")
            }
            GridError::UnquotedHash { fix, .. } => format!("write `\"#\"{fix}`."),
        })
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            GridError::Ragged {
                cols, first_row, ..
            } => vec![(*first_row, format!("{cols} cells"))],
            GridError::UnquotedHash { first, .. } => vec![(
                *first,
                String::from("so this `#` has no entry in the legend"),
            )],
            _ => Vec::new(),
        }
    }
}

fn unknown_tile_help(symbol: &str, legend: &[String]) -> String {
    match suggest(symbol, legend.iter().map(String::as_str)) {
        Some(s) if symbol.chars().count() > 1 => format!("did you mean `{s}`?"),
        _ if legend.is_empty() => format!(
            "declare it in `tiles {{ ... }}`, e.g. `{symbol} floor`, or use a built-in `legend`."
        ),
        _ => format!(
            "declare it in `tiles {{ ... }}`; the legend has {}.",
            legend
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
