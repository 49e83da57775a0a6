//! The full-screen terminal views (`rlscript play` and `rlscript watch`; ratatui with
//! crossterm, the `tui` feature). Each view is a pure model that takes keys (and, for
//! `watch`, ticks) and a draw function from the model to a ratatui `Frame`, so that tests
//! drive it with scripted keys on a `TestBackend`; the command line only reads events and
//! hands them on. [`terminal`] sets the terminal up and restores it, for every view.

pub mod play;
pub mod play_view;
pub mod terminal;
pub mod watch;
pub mod watch_draw;
