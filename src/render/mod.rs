//! Rendering: the only place that formats numbers for people or other programs.
//!
//! - [`export`]: the compiled model as JSON in Gymnasium's `P` layout.
//! - [`show`]: a checked scenario as plain text (grid, legend, dynamics in words).

pub mod export;
pub mod json;
pub mod show;
pub mod text;
