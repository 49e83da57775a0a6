//! `rlscript fmt [--check] [PATH...]`: lay scenario files out canonically ([`crate::format`]).
//!
//! Files are rewritten through [`files::write_atomically`], as `test --update` writes: never
//! over an edit made meanwhile, through a planted link or over a special file. With
//! `--check` nothing is written: a unified diff of each file that is not formatted goes to
//! stdout and the exit code is 1. `-` formats stdin to stdout. A file with syntax errors
//! gets its diagnostics and exit 2; the other files are still formatted.

use super::collect::collect;
use super::context::Ctx;
use super::error::CliError;
use super::output::{err, errln, out};
use crate::files::{self, Stamp, Unchanged};
use crate::render::terminal::visible;
use crate::{Diagnostics, LoadError};
use std::path::{Path, PathBuf};

/// What became of one file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    Formatted,
    /// `--check` found it not formatted.
    Unformatted,
    /// Unreadable, not UTF-8, a syntax error, or the write was refused.
    Invalid,
}

pub(crate) fn fmt(ctx: &Ctx, paths: &[PathBuf], check: bool) -> Result<(), CliError> {
    let default = [PathBuf::from(".")];
    let paths = if paths.is_empty() { &default } else { paths };
    let mut worst = Outcome::Formatted;
    for path in paths {
        let outcome = if path.as_os_str() == "-" {
            stdin(ctx, check)
        } else {
            let (found, unreadable) = collect(path);
            let mut outcome = Outcome::Formatted;
            let none = found.is_empty() && unreadable.is_empty();
            for (entry, error) in unreadable {
                cannot_read(&entry, error);
                outcome = Outcome::Invalid;
            }
            if none {
                errln(&format!(
                    "error: no `.rlgrid` file under `{}`",
                    visible(&path.display().to_string())
                ));
                outcome = Outcome::Invalid;
            }
            found
                .iter()
                .map(|file| one_file(ctx, file, check))
                .fold(outcome, Outcome::max)
        };
        worst = worst.max(outcome);
    }
    match worst {
        Outcome::Formatted => Ok(()),
        Outcome::Unformatted => Err(CliError::NotFormatted),
        Outcome::Invalid => Err(CliError::Invalid),
    }
}

fn cannot_read(path: &Path, error: std::io::Error) {
    let message = LoadError::Io {
        path: path.display().to_string(),
        error,
    };
    errln(&format!("error: {}", visible(&message.to_string())));
}

/// Format one file in place, or with `check` print its diff.
fn one_file(ctx: &Ctx, path: &Path, check: bool) -> Outcome {
    let stamp = Stamp::of(path).ok();
    let bytes = match files::read_regular(path, ctx.limits.max_input_bytes) {
        Ok(bytes) => bytes,
        Err(error) => {
            cannot_read(path, error);
            return Outcome::Invalid;
        }
    };
    let name = path.display().to_string();
    let Some(formatted) = formatted(ctx, &bytes, &name) else {
        return Outcome::Invalid;
    };
    if formatted.as_bytes() == bytes {
        return Outcome::Formatted;
    }
    if check {
        // The bytes were UTF-8, or they would not have been formatted.
        let source = String::from_utf8_lossy(&bytes);
        out(&diff(&source, &formatted, &name));
        return Outcome::Unformatted;
    }
    let unchanged = Unchanged {
        stamp,
        content: &bytes,
    };
    match files::write_atomically(path, formatted.as_bytes(), Some(unchanged)) {
        Ok(()) => Outcome::Formatted,
        Err(e) => {
            err(&e.render(ctx.style()));
            Outcome::Invalid
        }
    }
}

/// `-`: stdin formatted to stdout; with `check`, the diff when it is not formatted.
fn stdin(ctx: &Ctx, check: bool) -> Outcome {
    let bytes = match crate::load::read_at_most(std::io::stdin().lock(), ctx.limits.max_input_bytes)
    {
        Ok(bytes) => bytes,
        Err(error) => {
            cannot_read(Path::new("<stdin>"), error);
            return Outcome::Invalid;
        }
    };
    let Some(formatted) = formatted(ctx, &bytes, "<stdin>") else {
        return Outcome::Invalid;
    };
    if !check {
        out(&formatted);
        return Outcome::Formatted;
    }
    if formatted.as_bytes() == bytes {
        return Outcome::Formatted;
    }
    let source = String::from_utf8_lossy(&bytes);
    out(&diff(&source, &formatted, "<stdin>"));
    Outcome::Unformatted
}

/// The file formatted, or `None` after printing why it cannot be: too large, not UTF-8 or
/// with syntax errors (the same diagnostics as `check`).
fn formatted(ctx: &Ctx, bytes: &[u8], name: &str) -> Option<String> {
    let too_large = u64::try_from(bytes.len()).map_or(true, |n| n > ctx.limits.max_input_bytes);
    let source = match std::str::from_utf8(bytes) {
        Ok(source) if !too_large => source,
        _ => {
            // `load_bytes` says which: it stops at the size or the first bad byte.
            if let Err(LoadError::Invalid(d)) = crate::load_bytes(bytes, name, ctx.limits) {
                err(&d.render(ctx.style()));
            }
            return None;
        }
    };
    match crate::format::format(source) {
        Ok(formatted) => Some(formatted),
        Err(items) => {
            let diagnostics = Diagnostics {
                file_name: name.to_owned(),
                source: source.to_owned(),
                items,
            };
            err(&diagnostics.render(ctx.style()));
            None
        }
    }
}

/// A unified diff from the file to its formatted text, with three lines of context; the
/// control characters of each line escaped (a carriage return shows as `\r`).
fn diff(source: &str, formatted: &str, name: &str) -> String {
    let diff = similar::TextDiff::from_lines(source, formatted)
        .unified_diff()
        .context_radius(3)
        .header(name, &format!("{name} (formatted)"))
        .to_string();
    let mut shown = String::with_capacity(diff.len());
    for line in diff.split_inclusive('\n') {
        let body = line.strip_suffix('\n');
        shown.push_str(&visible(body.unwrap_or(line)));
        if body.is_some() {
            shown.push('\n');
        }
    }
    shown
}
