//! The lengths and characters of tile symbols and learner names.
//!
//! A symbol or name is drawn in reports, in `show`, in `test`'s policy grids and in
//! diagnostics; one of 65,536 characters would make every column of those that wide, and a
//! control character in a symbol is invisible in the grid and would act on the terminal.

use crate::ast::Spanned;
use crate::diagnostic::Diagnostic;
use crate::render::terminal::{shorten, visible};

/// The longest tile symbol, in characters (CS188's exits such as `-100` are four).
pub const MAX_SYMBOL_CHARS: usize = 32;
/// The longest learner name, in characters.
pub const MAX_NAME_CHARS: usize = 64;

/// What is wrong with a tile symbol of the legend, if anything.
pub(super) fn symbol_problem(symbol: &Spanned<String>) -> Option<Diagnostic> {
    let shown = shorten(&visible(&symbol.value), 20).into_owned();
    let length = symbol.value.chars().count();
    if length > MAX_SYMBOL_CHARS {
        return Some(
            Diagnostic::error(
                "rlgrid::check::too_long",
                format!(
                    "tile symbol `{shown}` is {length} characters long, more than {MAX_SYMBOL_CHARS}"
                ),
                symbol.span,
            )
            .with_label("too long")
            .with_help("use a short symbol: it is drawn in every cell of the grid."),
        );
    }
    symbol.value.chars().any(char::is_control).then(|| {
        Diagnostic::error(
            "rlgrid::check::control_character",
            format!("tile symbol `{shown}` has a control character"),
            symbol.span,
        )
        .with_label("invisible in the grid")
        .with_help("use visible characters for a symbol.")
    })
}

/// What is wrong with a learner's name, if anything.
pub(super) fn name_problem(name: &Spanned<String>) -> Option<Diagnostic> {
    let length = name.value.chars().count();
    (length > MAX_NAME_CHARS).then(|| {
        Diagnostic::error(
            "rlgrid::check::too_long",
            format!(
                "learner name `{}` is {length} characters long, more than {MAX_NAME_CHARS}",
                shorten(&name.value, 20)
            ),
            name.span,
        )
        .with_label("too long")
        .with_help("use a shorter name: it heads the learner's part of every report.")
    })
}

/// Whether a grid token is short enough to be a symbol (CS188's numbered exits).
pub(super) fn symbol_fits(token: &str) -> bool {
    token.chars().nth(MAX_SYMBOL_CHARS).is_none()
}
