//! Writing to stdout and stderr without panicking, as `print!` does on a closed pipe or a
//! full disk.
//!
//! stdout: a closed pipe (`rlscript run FILE | head -c1`) ends the output quietly; the rest
//! of it is dropped, the command finishes its work (a `--curve-csv` file is still written)
//! and keeps its exit code, as Unix tools end quietly on `SIGPIPE`. Any other write error
//! (`>/dev/full`) is one line on stderr, the rest of the output is dropped, and the exit
//! code is 2 ([`super::error::exit`]). stderr: a write error is ignored, there is nowhere left to
//! report it.

use std::io::{ErrorKind, Write};
use std::sync::atomic::{AtomicU8, Ordering};

use crate::render::terminal::visible;

/// What became of stdout: [`OPEN`], [`CLOSED`] (a reader went away) or [`FAILED`].
static STDOUT: AtomicU8 = AtomicU8::new(OPEN);
const OPEN: u8 = 0;
const CLOSED: u8 = 1;
const FAILED: u8 = 2;

/// Write `text` (already made [`visible`] where it is the user's) to stdout and flush it, so that an error shows here and not at exit.
pub fn out(text: &str) {
    out_with(|stdout| stdout.write_all(text.as_bytes()));
}

/// Let `write` write to stdout (buffered) and flush it, with [`out`]'s handling of a
/// closed pipe or a failed write: for output too large to build as one string first.
pub fn out_with(write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) {
    if STDOUT.load(Ordering::Relaxed) != OPEN {
        return;
    }
    let mut stdout = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    if let Err(e) = write(&mut stdout).and_then(|()| stdout.flush()) {
        if e.kind() == ErrorKind::BrokenPipe {
            STDOUT.store(CLOSED, Ordering::Relaxed);
        } else {
            STDOUT.store(FAILED, Ordering::Relaxed);
            errln(&format!("error: cannot write the output: {e}"));
        }
    }
}

/// One line on stdout, its control characters escaped ([`visible`]).
pub fn outln(text: &str) {
    let mut line = visible(text).into_owned();
    line.push('\n');
    out(&line);
}

/// Write `text` (already made [`visible`]) to stderr; a failure is ignored (there is nowhere to report it).
pub fn err(text: &str) {
    let mut stderr = std::io::stderr().lock();
    let _ = stderr
        .write_all(text.as_bytes())
        .and_then(|()| stderr.flush());
}

/// One line on stderr (a message), its control characters escaped ([`visible`]).
pub fn errln(text: &str) {
    let mut line = visible(text).into_owned();
    line.push('\n');
    err(&line);
}

/// Whether writing stdout failed (not a reader that went away): the command exits 2.
pub(crate) fn stdout_failed() -> bool {
    STDOUT.load(Ordering::Relaxed) == FAILED
}

/// JSON on stdout, with a line end; its DEL and C1 characters escaped too.
pub fn out_json(json: String) {
    let mut text = crate::render::terminal::json_visible(json);
    text.push('\n');
    out(&text);
}
