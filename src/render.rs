//! Rendering: the only place that formats numbers for people or other programs.
//!
//! - [`text`]: the terminal reports of `run` and `solve`.
//! - [`json`]: the JSON of `run`, `solve` and `test` (`docs/json.md`).
//! - [`junit`]: the JUnit XML of `test --format junit`.
//! - [`csv`]: the averaged learning curves as CSV.
//! - [`progress`]: the progress bar on stderr while training (feature `cli`).
//! - [`solve_bar`]: the progress bar on stderr while `solve` runs (feature `cli`).
//! - [`describe`]: expectations and learner settings in words, shared by all of them.
//! - [`export`]: the compiled model as JSON in Gymnasium's `P` layout.
//! - [`frame`]: the map with the agent on it, as text or an RGB raster (the Gymnasium
//!   environment's `render()`).
//! - [`show`]: a checked scenario as plain text (grid, legend, dynamics in words).
//! - [`svg`]: pictures of a run: learning curves and value heat maps with policy arrows
//!   (feature `svg`).
//! - [`trace`]: `rlscript trace`'s steps and updates, as the lecture writes them.
//! - [`number`]: every way a number is written, each a named function.
//! - [`terminal`]: control characters escaped and columns padded for every text output.
//! - [`warnings`]: the warnings of a run (limits that cut work short) in words.

pub mod csv;
#[doc(hidden)]
pub mod describe;
pub mod export;
pub mod frame;
pub mod json;
#[doc(hidden)]
pub mod junit;
#[doc(hidden)]
pub mod number;
#[cfg(feature = "cli")]
pub mod progress;
pub mod show;
#[cfg(feature = "cli")]
pub mod solve_bar;
#[cfg(feature = "svg")]
pub mod svg;
#[doc(hidden)]
pub mod terminal;
pub mod text;
#[doc(hidden)]
pub mod trace;
#[doc(hidden)]
pub mod warnings;
