//! Cutting grid rows and policy art into cells.
//!
//! A row is read in one of four forms, so layouts can be pasted as they are:
//! characters (`SFFF`), whitespace-separated tokens (`_ _ _ +1`), a quoted Gymnasium map
//! row (`"SFFF",`) or a CS188 Python list row (`[' ',' ',' ',+1],`). A block uses tokens
//! when any of its rows has a space between cells; the other forms are told by their
//! first character.

use super::{CheckError, GridError};
use crate::ast::{Span, Spanned};

/// One cell as written, with its span.
pub type CellToken = Spanned<String>;

/// Cut every line of a block into cells. Errors (tabs, bad list rows) are pushed to `errors`.
pub fn cut_rows(lines: &[Spanned<String>], errors: &mut Vec<CheckError>) -> Vec<Vec<CellToken>> {
    let tokens = token_rows(lines.iter().map(|line| line.value.as_str()));
    lines
        .iter()
        .map(|line| {
            if let Some(at) = line.value.find('\t') {
                let start = line.span.start + at;
                errors.push(CheckError::new(GridError::Tab, Span::new(start, start + 1)));
            }
            if is_list_row(&line.value) {
                cut_list_row(line, errors)
            } else if is_quoted_row(&line.value) {
                cut_quoted_row(line)
            } else if tokens {
                cut_token_row(line)
            } else {
                cut_char_row(line)
            }
        })
        .collect()
}

/// Whether a block's rows (trimmed) are cut into whitespace-separated tokens: when any row
/// that is not a list or quoted row has a space between cells. `crate::format` keeps this.
pub(crate) fn token_rows<'a>(rows: impl IntoIterator<Item = &'a str>) -> bool {
    rows.into_iter()
        .any(|row| !is_list_row(row) && !is_quoted_row(row) && row.contains(' '))
}

pub(crate) fn is_list_row(text: &str) -> bool {
    text.starts_with('[')
}

pub(crate) fn is_quoted_row(text: &str) -> bool {
    text.starts_with('"')
}

fn cut_char_row(line: &Spanned<String>) -> Vec<CellToken> {
    line.value
        .char_indices()
        .filter(|(_, c)| !c.is_whitespace())
        .map(|(i, c)| {
            let start = line.span.start + i;
            Spanned::new(c.to_string(), Span::new(start, start + c.len_utf8()))
        })
        .collect()
}

fn cut_token_row(line: &Spanned<String>) -> Vec<CellToken> {
    let mut cells = Vec::new();
    let mut start = None;
    for (i, c) in line
        .value
        .char_indices()
        .chain(std::iter::once((line.value.len(), ' ')))
    {
        match (start, c.is_whitespace()) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                cells.push(Spanned::new(
                    line.value[s..i].to_owned(),
                    Span::new(line.span.start + s, line.span.start + i),
                ));
                start = None;
            }
            _ => {}
        }
    }
    cells
}

/// `"SFFF",`: the characters between the quotes.
fn cut_quoted_row(line: &Spanned<String>) -> Vec<CellToken> {
    let body = line.value.trim_end_matches(',').trim_end();
    let inner = body.strip_prefix('"').unwrap_or(body);
    let inner = inner.strip_suffix('"').unwrap_or(inner);
    let shifted = Spanned::new(
        inner.to_owned(),
        Span::new(line.span.start + 1, line.span.start + 1 + inner.len()),
    );
    cut_char_row(&shifted)
}

/// `[' ',' ',' ',+1],`: quoted characters or numbers between commas.
fn cut_list_row(line: &Spanned<String>, errors: &mut Vec<CheckError>) -> Vec<CellToken> {
    let text = &line.value;
    let close = text.rfind(']').unwrap_or(text.len());
    let mut cells = Vec::new();
    let mut pos = 1;
    for item in text[1..close.max(1)].split(',') {
        let lead = item.len() - item.trim_start().len();
        let trimmed = item.trim();
        let start = line.span.start + pos + lead;
        pos += item.len() + 1;
        if trimmed.is_empty() {
            continue;
        }
        let value = match trimmed
            .strip_prefix(['\'', '"'])
            .and_then(|t| t.strip_suffix(['\'', '"']))
        {
            Some(inner) => inner.to_owned(),
            None => trimmed.to_owned(),
        };
        if value.is_empty() {
            errors.push(CheckError::new(
                GridError::EmptyListCell,
                Span::new(start, start + trimmed.len()),
            ));
            continue;
        }
        cells.push(Spanned::new(value, Span::new(start, start + trimmed.len())));
    }
    cells
}
