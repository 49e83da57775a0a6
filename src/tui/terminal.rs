//! The terminal of the full-screen views: raw mode and the alternate screen, set up on
//! [`Screen::open`] and always restored, on a normal return, on an error (the guard's
//! `Drop`) and on a panic (a hook that restores before the panic message is printed, so
//! the message lands on the normal screen).
//!
//! The views draw on [`Screen::terminal`]; their tests draw on ratatui's `TestBackend`
//! instead and never open one.

use std::io::{IsTerminal as _, Stdout, Write as _};
use std::sync::Once;

use crossterm::{cursor, execute, terminal};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

/// The terminal a view draws on.
pub type Backend = CrosstermBackend<Stdout>;

/// Why the terminal could not be set up.
#[derive(Debug)]
pub enum OpenError {
    /// Stdout is a file or a pipe: a full-screen view cannot be drawn there.
    NotATerminal,
    /// The terminal refused raw mode or the alternate screen.
    Io(std::io::Error),
}

impl std::fmt::Display for OpenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OpenError::NotATerminal => write!(f, "stdout is not a terminal"),
            OpenError::Io(e) => write!(f, "cannot set up the terminal: {e}"),
        }
    }
}

impl std::error::Error for OpenError {}

/// The terminal in raw mode on the alternate screen, restored when dropped.
pub struct Screen {
    terminal: Terminal<Backend>,
}

impl Screen {
    /// Switch the terminal to raw mode and the alternate screen.
    ///
    /// # Errors
    /// [`OpenError::NotATerminal`] when stdout is not a terminal (nothing is changed), and
    /// [`OpenError::Io`] when setting it up fails (what was set up is undone).
    pub fn open() -> Result<Screen, OpenError> {
        if !std::io::stdout().is_terminal() {
            return Err(OpenError::NotATerminal);
        }
        restore_on_panic();
        let set_up = || -> std::io::Result<Terminal<Backend>> {
            terminal::enable_raw_mode()?;
            execute!(
                std::io::stdout(),
                terminal::EnterAlternateScreen,
                cursor::Hide
            )?;
            Terminal::new(CrosstermBackend::new(std::io::stdout()))
        };
        match set_up() {
            Ok(terminal) => Ok(Screen { terminal }),
            Err(e) => {
                restore();
                Err(OpenError::Io(e))
            }
        }
    }

    /// The terminal to draw on.
    pub fn terminal(&mut self) -> &mut Terminal<Backend> {
        &mut self.terminal
    }
}

impl Drop for Screen {
    fn drop(&mut self) {
        restore();
    }
}

/// Raw mode off, the cursor shown, the alternate screen left. Each step is tried even
/// when one before it failed; restoring a terminal that was never set up changes nothing
/// visible.
fn restore() {
    let _ = terminal::disable_raw_mode();
    let mut out = std::io::stdout();
    let _ = execute!(out, cursor::Show, terminal::LeaveAlternateScreen);
    let _ = out.flush();
}

/// Install, once per process, a panic hook that restores the terminal before the
/// previous hook prints the message.
fn restore_on_panic() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore();
            previous(info);
        }));
    });
}
