//! The terminal side of `rlscript test --review`: whether it may run, and the key reader.
//!
//! The review reads single keys from the terminal (`console`, already the progress bar's
//! crate) and draws on stderr, so stdout keeps the `PASS`/`FAIL` lines. It refuses to start
//! under `CI` (nothing is ever written there) and when stdin or stderr is not a terminal
//! (nobody is there to press a key; `--update` accepts everything without asking).

use std::io::{self, IsTerminal};

use super::in_ci;
use super::review::{Key, KeyReader};

/// Why `--review` cannot run here, as the usage error's message; `None` when it can.
pub(crate) fn refusal() -> Option<&'static str> {
    if in_ci() {
        Some(
            "`--review` is refused because `CI` is set: snapshots are never written in CI; \
             review them locally and commit the result",
        )
    } else if !io::stdin().is_terminal() || !io::stderr().is_terminal() {
        Some(
            "`--review` needs a terminal on stdin and stderr to ask about each snapshot; \
             run it in a terminal, or use `--update` to accept every snapshot",
        )
    } else {
        None
    }
}

/// Keys from the terminal, read one at a time without echo.
pub(crate) struct TermKeys(console::Term);

impl TermKeys {
    pub fn new() -> TermKeys {
        TermKeys(console::Term::stderr())
    }
}

impl KeyReader for TermKeys {
    fn next_key(&mut self) -> io::Result<Key> {
        // Ctrl-C is left to the terminal: it stops the process before anything is written.
        match self.0.read_key()? {
            console::Key::Char(c) => Ok(Key::from_char(c)),
            _ => Ok(Key::Other),
        }
    }
}
