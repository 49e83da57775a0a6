//! The full-screen terminal views (ratatui with crossterm, the `tui` feature). Each view
//! is a pure model that takes keys and ticks, and a draw function from the model to a
//! ratatui `Frame`, so that tests drive it with scripted keys on a `TestBackend`; the
//! command line only reads events and hands them on.

pub mod watch;
pub mod watch_draw;
pub mod watch_terminal;
