//! The lengths and characters of tile symbols and learner names.
//!
//! A symbol or name is drawn in reports, in `show`, in `test`'s policy grids and in
//! diagnostics; one of 65,536 characters would make every column of those that wide, and a
//! control character in a symbol is invisible in the grid and would act on the terminal.

use super::TileError;
use crate::ast::Spanned;
use crate::render::terminal::{shorten, visible};

/// The longest tile symbol, in characters (CS188's exits such as `-100` are four).
pub const MAX_SYMBOL_CHARS: usize = 32;
/// The longest learner name, in characters.
pub const MAX_NAME_CHARS: usize = 64;

/// What is wrong with a tile symbol of the legend, if anything.
pub(super) fn symbol_problem(symbol: &Spanned<String>) -> Option<TileError> {
    let shown = shorten(&visible(&symbol.value), 20).into_owned();
    let length = symbol.value.chars().count();
    if length > MAX_SYMBOL_CHARS {
        return Some(TileError::SymbolTooLong { shown, length });
    }
    (symbol.value.chars().any(char::is_control))
        .then_some(TileError::SymbolControlCharacter { shown })
}

/// What is wrong with a learner's name, if anything.
pub(super) fn name_problem(name: &Spanned<String>) -> Option<TileError> {
    let length = name.value.chars().count();
    (length > MAX_NAME_CHARS).then(|| TileError::NameTooLong {
        shown: shorten(&name.value, 20).into_owned(),
        length,
    })
}

/// Whether a grid token is short enough to be a symbol (CS188's numbered exits).
pub(super) fn symbol_fits(token: &str) -> bool {
    token.chars().nth(MAX_SYMBOL_CHARS).is_none()
}
