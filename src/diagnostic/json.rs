//! Diagnostics as data: a file's [`Diagnostics`] as serde structs for `rlscript check
//! --format json`, `rlscript test --format json` and any front end (the playground, a
//! language server), schema [`SCHEMA`] in `docs/json.md`.
//!
//! Spans stay byte offsets until here; lines and columns are computed once per label from
//! one [`LineIndex`] of the file, so n diagnostics cost n log n. Columns are 1-based, in
//! Unicode scalar values (`column`) and in UTF-16 code units (`column_utf16`, as LSP counts).
//! Bounded as the text is: at most [`MAX_SHOWN`] diagnostics a file (the rest counted in
//! `not_shown`), `MAX_RELATED` secondary labels, texts cut at [`MAX_TEXT_CHARS`].

use serde::Serialize;

use super::{Diagnostic, Diagnostics, MAX_RELATED, MAX_SHOWN, MAX_TEXT_CHARS, Severity};
use crate::ast::Span;
use crate::render::describe::LineIndex;
use crate::render::terminal::shorten;

/// The version of this layout; bumped when a field changes meaning or disappears.
pub const SCHEMA: u32 = 1;

/// The code of a file that could not be read (missing, a directory, no permission).
pub const UNREADABLE: &str = "rlgrid::io::unreadable";

/// `rlscript check --format json`: `{"schema": 1, "files": [...]}`.
#[derive(Debug, Serialize)]
pub struct CheckJson {
    schema: u32,
    files: Vec<FileJson>,
}

impl CheckJson {
    #[must_use]
    pub fn new(files: Vec<FileJson>) -> CheckJson {
        CheckJson {
            schema: SCHEMA,
            files,
        }
    }

    /// On one line.
    #[must_use]
    pub fn to_json(&self) -> String {
        // Only strings, numbers, bools and sequences: serde_json cannot fail on them.
        serde_json::to_string(self).unwrap_or_else(|_| String::from("null"))
    }
}

/// One file: whether it is valid (no error, warnings aside) and its diagnostics.
#[derive(Debug, Clone, Serialize)]
pub struct FileJson {
    pub file: String,
    pub valid: bool,
    pub diagnostics: Vec<DiagnosticJson>,
    /// How many diagnostics after the first [`MAX_SHOWN`] are left out.
    pub not_shown: usize,
}

/// One diagnostic.
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticJson {
    pub code: &'static str,
    pub severity: &'static str,
    pub message: String,
    /// The primary label first, then the related ones; empty for [`UNREADABLE`].
    pub labels: Vec<LabelJson>,
    pub help: Option<String>,
    pub file: String,
}

/// A labelled span, and where it begins and ends in lines and columns.
#[derive(Debug, Clone, Serialize)]
pub struct LabelJson {
    pub span: SpanJson,
    pub start: Position,
    pub end: Position,
    pub text: String,
    pub primary: bool,
}

/// Byte offsets into the file, `end` exclusive.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SpanJson {
    pub start: usize,
    pub end: usize,
}

/// 1-based line and columns of a byte offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Position {
    pub line: usize,
    pub column: usize,
    pub column_utf16: usize,
}

impl FileJson {
    /// The diagnostics of a file that was read.
    #[must_use]
    pub fn new(diagnostics: &Diagnostics) -> FileJson {
        let items = &diagnostics.items[..diagnostics.items.len().min(MAX_SHOWN)];
        let positions = Positions::new(&diagnostics.source, items);
        let json = |d: &Diagnostic| DiagnosticJson {
            code: d.code,
            severity: severity(d.severity),
            message: text(&d.message),
            labels: labels(&positions, d),
            help: d.help.as_deref().map(text),
            file: diagnostics.file_name.clone(),
        };
        FileJson {
            file: diagnostics.file_name.clone(),
            valid: !diagnostics.has_errors(),
            diagnostics: items.iter().map(json).collect(),
            not_shown: diagnostics.items.len() - items.len(),
        }
    }

    /// A file that could not be read, or a path that names none: one [`UNREADABLE`] error
    /// without labels, `message` as the text output words it.
    #[must_use]
    pub fn unreadable(file: &str, message: &str) -> FileJson {
        FileJson {
            file: file.to_owned(),
            valid: false,
            diagnostics: vec![DiagnosticJson {
                code: UNREADABLE,
                severity: severity(Severity::Error),
                message: text(message),
                labels: Vec::new(),
                help: None,
                file: file.to_owned(),
            }],
            not_shown: 0,
        }
    }
}

fn severity(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

/// JSON escapes control characters itself; only the length is capped, as in the text.
fn text(s: &str) -> String {
    shorten(s, MAX_TEXT_CHARS).into_owned()
}

/// The spans of a diagnostic's labels: the primary one, then at most `MAX_RELATED` others.
fn spans(d: &Diagnostic) -> impl Iterator<Item = (Span, &str, bool)> {
    std::iter::once((d.span, d.label.as_str(), true)).chain(
        d.related
            .iter()
            .take(MAX_RELATED)
            .map(|(span, text)| (*span, text.as_str(), false)),
    )
}

fn labels(positions: &Positions<'_>, d: &Diagnostic) -> Vec<LabelJson> {
    spans(d)
        .map(|(span, label, primary)| LabelJson {
            span: SpanJson {
                start: span.start,
                end: span.end,
            },
            start: positions.get(span.start),
            end: positions.get(span.end),
            text: text(label),
            primary,
        })
        .collect()
}

/// The positions of every label's ends, found in one walk in the order of the offsets, so
/// that many labels on one long line cost that line once rather than once each.
struct Positions<'s> {
    source: &'s str,
    lines: LineIndex,
    /// Sorted offsets (on character boundaries) and their positions.
    at: Vec<usize>,
    found: Vec<Position>,
}

impl<'s> Positions<'s> {
    fn new(source: &'s str, items: &[Diagnostic]) -> Positions<'s> {
        let lines = LineIndex::new(source);
        let mut at: Vec<usize> = items
            .iter()
            .flat_map(spans)
            .flat_map(|(span, _, _)| [span.start, span.end])
            .map(|a| boundary(source, a))
            .collect();
        at.sort_unstable();
        at.dedup();
        let mut found: Vec<Position> = Vec::with_capacity(at.len());
        let mut previous: Option<(usize, Position)> = None;
        for &a in &at {
            let line = lines.line(a);
            let (from, base) = match previous {
                Some((p, pos)) if pos.line == line => (p, pos),
                _ => (lines.line_start(a), Position::line_start(line)),
            };
            let pos = base.advanced(&source[from..a]);
            found.push(pos);
            previous = Some((a, pos));
        }
        Positions {
            source,
            lines,
            at,
            found,
        }
    }

    /// The position of `at`, one of the offsets given to [`Positions::new`].
    fn get(&self, at: usize) -> Position {
        let a = boundary(self.source, at);
        match self.at.binary_search(&a) {
            Ok(i) => self.found[i],
            // Not one of the offsets found: counted from its line's start instead.
            Err(_) => position(&self.lines, self.source, a),
        }
    }
}

impl Position {
    fn line_start(line: usize) -> Position {
        Position {
            line,
            column: 1,
            column_utf16: 1,
        }
    }

    /// The position after `text`, which holds no line end.
    fn advanced(self, text: &str) -> Position {
        Position {
            line: self.line,
            column: self.column + text.chars().count(),
            column_utf16: self.column_utf16 + text.encode_utf16().count(),
        }
    }
}

/// `at` clamped to the source, and back to a character's start should it fall inside one.
fn boundary(source: &str, at: usize) -> usize {
    let mut at = at.min(source.len());
    while !source.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// The line and columns of byte `at`, counted from its line's start.
fn position(lines: &LineIndex, source: &str, at: usize) -> Position {
    let at = boundary(source, at);
    let start = lines.line_start(at);
    Position::line_start(lines.line(at)).advanced(&source[start..at])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_scalars_and_utf16_units() {
        let source = "ab\n😀x\n";
        let lines = LineIndex::new(source);
        let x = source.find('x').unwrap_or(0);
        assert_eq!(
            position(&lines, source, x),
            Position {
                line: 2,
                column: 2,
                column_utf16: 3
            }
        );
        assert_eq!(
            position(&lines, source, 0),
            Position {
                line: 1,
                column: 1,
                column_utf16: 1
            }
        );
        // Inside the emoji: back to its start; past the end: the end.
        assert_eq!(position(&lines, source, 5).column, 1);
        assert_eq!(position(&lines, source, 99).line, 3);
    }

    #[test]
    fn one_walk_finds_what_each_line_start_gives() {
        let source = "a😀b\ncé d😀\n\nxyz";
        let lines = LineIndex::new(source);
        let items: Vec<Diagnostic> = (0..source.len())
            .map(|i| Diagnostic::error("rlgrid::test", "m", Span::new(i, i + 2)))
            .collect();
        let positions = Positions::new(source, &items);
        for at in 0..=source.len() + 1 {
            assert_eq!(positions.get(at), position(&lines, source, at), "at {at}");
        }
    }
}
