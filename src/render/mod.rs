//! Rendering: the only place that formats numbers for people or other programs.
//!
//! - [`export`]: the compiled model as JSON in Gymnasium's `P` layout.
//! - [`show`]: a checked scenario as plain text (grid, legend, dynamics in words).
//! - [`svg`]: pictures of a run: learning curves and value heat maps with policy arrows.

pub mod export;
pub mod json;
pub mod show;
pub mod svg;
pub mod text;
