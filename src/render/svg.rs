//! Pictures of a run as SVG, drawn with plotters' SVG backend: the learning curves of
//! every learner on one chart ([`curves_svg`]) and, per learner and for the optimum, the
//! grid as a heat map of the state values with the greedy policy's arrows ([`grid_svg`]).
//!
//! Plotters is built without its font features: an SVG `<text>` element names a font
//! family and the viewer draws it, so nothing here reads a font file or needs a system
//! library. Text widths are only estimated (plotters' naive layout), which is why the
//! layout leaves generous room around labels.
//!
//! Deterministic by construction: no timings, no ids, numbers through [`fixed`](crate::render::number::fixed), and
//! learners in declaration order, so the same report always gives the same bytes.
//!
//! - `curves.rs`: [`curves_svg`], the chart of the learning curves;
//! - `grid.rs`: [`grid_svg`] and its two uses, [`learner_svg`] and [`optimal_svg`];
//! - `path.rs`: greedy paths as lines, drawn on the value maps and in the animation;
//! - `animation.rs`: [`animation_svg`], `rlscript watch`'s greedy path over training;
//! - `lines.rs`: the line chart that `cumulative.rs` ([`cumulative_svg`]) and `rates.rs`
//!   ([`optimal_action_svg`], [`sweep_svg`]) fill in.

mod animation;
mod cumulative;
mod curves;
mod grid;
mod lines;
mod path;
mod rates;
#[cfg(test)]
mod tests;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub use animation::animation_svg;
pub use cumulative::cumulative_svg;
pub use curves::curves_svg;
pub use grid::{grid_svg, learner_svg, optimal_svg};
pub use rates::{optimal_action_svg, sweep_svg};

/// A picture could not be drawn (plotters reported an error while drawing into memory).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot draw the picture: {0}")]
pub struct SvgError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for SvgError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        SvgError(e.to_string())
    }
}

const FONT: &str = "sans-serif";

/// A chart's title and the grey note under it, across the top 64 pixels of `root`: the
/// area below them, for the chart itself.
fn header<'b>(
    root: &DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: String,
    note: String,
) -> Result<DrawingArea<SVGBackend<'b>, plotters::coord::Shift>, SvgError> {
    let (head, body) = root.split_vertically(64);
    let centre = i32::try_from(root.dim_in_pixel().0 / 2).unwrap_or(0);
    head.draw(&Text::new(
        title,
        (centre, 20),
        text_style(20.0, BLACK, HPos::Center),
    ))?;
    head.draw(&Text::new(
        note,
        (centre, 46),
        text_style(13.0, RGBColor(80, 80, 80), HPos::Center),
    ))?;
    Ok(body)
}

/// Text of `size` (plotters' units) in `colour`, centred vertically on its anchor.
fn text_style(size: f64, colour: RGBColor, h: HPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, size).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(h, VPos::Center),
    }
}
