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
        let lines = LineIndex::new(&diagnostics.source);
        let items = &diagnostics.items;
        let json = |d: &Diagnostic| DiagnosticJson {
            code: d.code,
            severity: severity(d.severity),
            message: text(&d.message),
            labels: labels(&lines, &diagnostics.source, d),
            help: d.help.as_deref().map(text),
            file: diagnostics.file_name.clone(),
        };
        FileJson {
            file: diagnostics.file_name.clone(),
            valid: !diagnostics.has_errors(),
            diagnostics: items.iter().take(MAX_SHOWN).map(json).collect(),
            not_shown: items.len().saturating_sub(MAX_SHOWN),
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

fn labels(lines: &LineIndex, source: &str, d: &Diagnostic) -> Vec<LabelJson> {
    let label = |span: Span, label: &str, primary: bool| LabelJson {
        span: SpanJson {
            start: span.start,
            end: span.end,
        },
        start: position(lines, source, span.start),
        end: position(lines, source, span.end),
        text: text(label),
        primary,
    };
    std::iter::once(label(d.span, &d.label, true))
        .chain(
            d.related
                .iter()
                .take(MAX_RELATED)
                .map(|(span, text)| label(*span, text, false)),
        )
        .collect()
}

/// The line and columns of byte `at` (clamped to the source, and back to a character's
/// start should it fall inside one).
fn position(lines: &LineIndex, source: &str, at: usize) -> Position {
    let mut at = at.min(source.len());
    while !source.is_char_boundary(at) {
        at -= 1;
    }
    let start = lines.line_start(at);
    let before = &source[start..at];
    Position {
        line: lines.line(at),
        column: before.chars().count() + 1,
        column_utf16: before.encode_utf16().count() + 1,
    }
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
}
