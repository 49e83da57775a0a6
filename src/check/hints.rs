//! Mistakes whose plain diagnostic points at a consequence, not the cause: the checker's
//! diagnostics and the file in, the same diagnostics out with each such consequence
//! replaced by one diagnostic at the real mistake.
//!
//! - A comment after a grid row (`S..#   # top row`): `#` is a cell inside a grid, so the
//!   row grows by the comment's words and the grid looks ragged or full of unknown tiles.
//! - `# wall` inside `tiles`: there `#` starts a comment, so the line declares nothing and
//!   every `#` of the grid has no entry in the legend.

use super::{CheckError, CheckErrorKind, GridError};
use crate::ast::{File, ItemKind, Span, Spanned};
use crate::vocab::TileKindName;

/// Replace the diagnostics that only follow from a comment in the wrong place.
pub(super) fn refine(errors: &mut Vec<CheckError>, file: &File, source: &str) {
    let symbols: Vec<&str> = file
        .items
        .iter()
        .filter_map(|item| match &item.kind {
            ItemKind::Tiles(entries) => Some(entries),
            _ => None,
        })
        .flatten()
        .map(|e| e.symbol.value.as_str())
        .collect();
    for item in &file.items {
        match &item.kind {
            ItemKind::Grid(block) => comment_after_row(errors, &block.lines, block.span, &symbols),
            ItemKind::Tiles(_) => commented_hash_entry(errors, item.span, source),
            _ => {}
        }
    }
}

/// Where a row's trailing comment starts: a `#` after a space, followed by a word (two
/// letters or more) that is not a tile of the legend. Single characters may be cells of a
/// built-in legend, so they do not count.
fn trailing_comment(line: &str, symbols: &[&str]) -> Option<usize> {
    line.match_indices(" #").map(|(i, _)| i + 1).find(|&at| {
        line[at + 1..]
            .split_whitespace()
            .any(|w| !symbols.contains(&w) && w.chars().filter(|c| c.is_alphabetic()).count() >= 2)
    })
}

fn comment_after_row(
    errors: &mut Vec<CheckError>,
    lines: &[Spanned<String>],
    block: Span,
    symbols: &[&str],
) {
    let Some((line, at)) = lines
        .iter()
        .find_map(|l| trailing_comment(&l.value, symbols).map(|at| (l, at)))
    else {
        return;
    };
    let inside = |e: &CheckError| e.span.start >= block.start && e.span.end <= block.end;
    let follows = |e: &CheckError| {
        inside(e)
            && matches!(
                e.kind,
                CheckErrorKind::Grid(GridError::Ragged { .. } | GridError::UnknownTile { .. })
            )
    };
    if !errors.iter().any(follows) {
        return;
    }
    errors.retain(|d| !follows(d));
    let span = Span::new(line.span.start + at, line.span.end);
    errors.push(CheckError::new(GridError::CommentInGrid, span));
}

/// A `# KIND ...` line in the tiles block, when the grid's `#` cells are unknown tiles.
fn commented_hash_entry(errors: &mut Vec<CheckError>, tiles: Span, source: &str) {
    let Some(block) = source.get(tiles.start..tiles.end) else {
        return;
    };
    let mut offset = tiles.start;
    let mut found = None;
    for line in block.split_inclusive('\n') {
        let text = line.trim_end();
        let lead = text.len() - text.trim_start().len();
        let mut words = text.split_whitespace();
        if words.next() == Some("#")
            && words
                .next()
                .is_some_and(|k| TileKindName::from_name(k).is_some())
        {
            found = Some(Span::new(offset + lead, offset + text.len()));
            break;
        }
        offset += line.len();
    }
    let Some(entry) = found else {
        return;
    };
    let is_hash = |e: &CheckError| {
        matches!(e.kind, CheckErrorKind::Grid(GridError::UnknownTile { .. }))
            && source.get(e.span.start..e.span.end) == Some("#")
    };
    let Some(first) = errors.iter().find(|d| is_hash(d)).map(|d| d.span) else {
        return;
    };
    errors.retain(|d| !is_hash(d));
    let fix = source
        .get(entry.start + 1..entry.end)
        .unwrap_or_default()
        .split('#')
        .next()
        .unwrap_or_default()
        .trim_end()
        .to_owned();
    errors.push(CheckError::new(
        GridError::UnquotedHash { first, fix },
        entry,
    ));
}

#[cfg(test)]
mod tests {
    use super::trailing_comment;

    #[test]
    fn a_comment_is_words_after_a_hash() {
        assert_eq!(trailing_comment("S..#   # top row", &["S", "."]), Some(7));
        assert_eq!(trailing_comment("S . # G", &["S", ".", "#", "G"]), None);
        // A built-in legend's cells and CS188's numbered exits are not words.
        assert_eq!(trailing_comment("S F # H", &[]), None);
        assert_eq!(trailing_comment("_ _ # +1", &[]), None);
        // A multi-letter tile of the legend is a cell, not a comment.
        assert_eq!(trailing_comment("S # ice", &["S", "#", "ice"]), None);
    }
}
