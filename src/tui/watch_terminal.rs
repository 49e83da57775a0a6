//! The terminal `rlscript watch` draws on: raw mode and the alternate screen, set up by
//! [`Screen::open`] (ratatui's `init`, which also restores the terminal before a panic
//! message is printed) and restored when the screen is dropped, on every way out.

use std::io::IsTerminal as _;

use ratatui::DefaultTerminal;

/// The terminal in raw mode on the alternate screen, restored when dropped.
pub struct Screen {
    terminal: DefaultTerminal,
}

impl Screen {
    /// Switch the terminal to raw mode and the alternate screen.
    ///
    /// # Errors
    /// When stdout is not a terminal (nothing is changed), or setting it up fails (what
    /// was set up is undone).
    pub fn open() -> std::io::Result<Screen> {
        if !std::io::stdout().is_terminal() {
            return Err(std::io::Error::other("stdout is not a terminal"));
        }
        ratatui::try_init()
            .map(|terminal| Screen { terminal })
            .inspect_err(|_| ratatui::restore())
    }

    /// The terminal to draw on.
    pub fn terminal(&mut self) -> &mut DefaultTerminal {
        &mut self.terminal
    }
}

impl Drop for Screen {
    fn drop(&mut self) {
        ratatui::restore();
    }
}
