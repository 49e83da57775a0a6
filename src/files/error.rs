//! The refusals and failures of [`super::write_atomically`] and [`super::prepare`], as
//! diagnostics with stable codes (`docs/diagnostics.md`). They point at no place in a source
//! file, so they render without a snippet.

use std::io;
use std::path::Path;

use miette::{GraphicalReportHandler, GraphicalTheme};

use crate::diagnostic::Style;

/// Why a file was not written.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum FileError {
    #[error("`{path}` changed while rlscript was running, so it was not updated")]
    #[diagnostic(
        code(rlgrid::file::changed),
        help("its new content is kept as it is; run the command again to update it.")
    )]
    Changed { path: String },
    #[error("`{path}` is read-only")]
    #[diagnostic(
        code(rlgrid::file::read_only),
        help("it has no write permission; make it writable (`chmod u+w`) to have it rewritten.")
    )]
    ReadOnly { path: String },
    #[error("`{path}` has {links} hard links")]
    #[diagnostic(
        code(rlgrid::file::hard_link),
        help(
            "replacing it would leave its other names with the old content; write to a copy, or remove the other links."
        )
    )]
    HardLinks { path: String, links: u64 },
    #[error("`{path}` is the scenario being run")]
    #[diagnostic(
        code(rlgrid::file::scenario),
        help("choose another file name: writing there would overwrite the scenario.")
    )]
    Scenario { path: String },
    #[error("{first} and {second} would both be written to `{file}`")]
    #[diagnostic(code(rlgrid::file::name_collision))]
    Collision {
        first: String,
        second: String,
        file: String,
        #[help]
        help: String,
    },
    #[error("cannot write `{path}`: {why}")]
    #[diagnostic(code(rlgrid::file::not_writable))]
    NotWritable {
        path: String,
        why: String,
        #[help]
        help: String,
    },
    #[error("cannot write `{path}`: {}", reason(.error))]
    #[diagnostic(
        code(rlgrid::file::write_failed),
        help("a file replaced through a temporary file is left as it was.")
    )]
    Io { path: String, error: io::Error },
}

impl FileError {
    /// Rendered like the other diagnostics (it has no place in a source file to point at).
    #[must_use]
    pub fn render(&self, style: Style) -> String {
        render_unplaced(self, style)
    }

    pub(super) fn io(path: &Path, error: io::Error) -> FileError {
        FileError::Io {
            path: shown(path),
            error,
        }
    }

    /// Two outputs named `a` and `b`, which are one file (at least where case is ignored).
    #[must_use]
    pub fn collision(first: String, second: String, a: &str, b: &str, fix: &str) -> FileError {
        let help = if a == b {
            format!("{fix}.")
        } else {
            format!("`{a}` and `{b}` are one file where case is ignored (macOS, Windows); {fix}.")
        };
        FileError::Collision {
            first,
            second,
            file: b.to_owned(),
            help,
        }
    }

    pub(super) fn not_writable(path: &Path, why: impl Into<String>, help: &str) -> FileError {
        FileError::NotWritable {
            path: shown(path),
            why: why.into(),
            help: help.to_owned(),
        }
    }
}

/// A diagnostic that points at no place in a source file, drawn as miette draws the others.
#[must_use]
pub fn render_unplaced(diagnostic: &dyn miette::Diagnostic, style: Style) -> String {
    let theme = match style {
        Style::Plain => GraphicalTheme::unicode_nocolor(),
        Style::Color => GraphicalTheme::unicode(),
    };
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .with_links(false)
        .render_report(&mut out, diagnostic);
    out
}

/// The OS's words for an error, without the error number that varies by platform.
pub(crate) fn reason(error: &io::Error) -> String {
    let text = error.to_string();
    let text = text.split(" (os error").next().unwrap_or_default();
    let mut chars = text.chars();
    chars.next().map_or_else(String::new, |c| {
        c.to_lowercase().chain(chars).collect::<String>()
    })
}

/// A path as messages show it: its control characters escaped, so that a file name cannot
/// drive the terminal ([`crate::render::terminal::visible`]).
pub(crate) fn shown(path: &Path) -> String {
    crate::render::terminal::visible(&path.display().to_string()).into_owned()
}

// The OS's wording is checked on Unix only: Windows words its errors differently.
#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn reasons_are_lower_case_without_the_error_number() {
        let e = io::Error::from_raw_os_error(2);
        assert_eq!(reason(&e), "no such file or directory");
    }
}
