//! One frame of an episode: the map with the agent on it, as text or as an RGB raster.
//!
//! Takes a scenario and the agent's state, gives what a Gymnasium environment's
//! `render()` returns: [`ansi`] for `render_mode="ansi"` (the grid's symbols, the agent's
//! cell highlighted in red as Gymnasium's toy-text environments do, after the last action
//! in parentheses) and [`rgb`] for `"rgb_array"` (cells in the colours of the SVG
//! pictures, [`render::svg`](crate::render) when built with `svg`, outlined in light grey
//! when they are large enough, and the agent as a disc). Both are bounded: the image has at most [`MAX_SIDE`] pixels a side when the grid
//! fits, and one pixel a cell when it does not.

use std::fmt::Write as _;

use super::terminal::{pad_left, visible};
use crate::scenario::{Scenario, TileKind};

/// An RGB colour: the tile colours shared with the SVG pictures.
pub type Rgb = [u8; 3];
/// A wall.
pub const WALL: Rgb = [48, 48, 48];
/// The background of a goal, hole or cliff (its mark is drawn on it).
pub const TERMINAL: Rgb = [242, 242, 242];
/// The mark of a goal, or of an exit that is a success.
pub const GOAL: Rgb = [0, 140, 70];
/// The mark of a hole, a cliff, or an exit that is a failure.
pub const HOLE: Rgb = [200, 30, 30];
/// A cell without a value to colour (the heat map of the SVG pictures).
pub const NO_VALUE: Rgb = [190, 190, 190];
const FLOOR: Rgb = [255, 255, 255];
const TELEPORT: Rgb = [200, 215, 240];
const AGENT: Rgb = [30, 60, 160];
const GRID_LINE: Rgb = [210, 210, 210];
/// Below this many pixels a cell, its outline would outweigh its colour (as in the SVG).
const OUTLINED: usize = 16;

/// The longest side of an image whose cells are at least one pixel.
pub const MAX_SIDE: usize = 512;
/// The largest cell, reached on small grids (Gymnasium's toy texts draw 64-pixel cells).
const MAX_CELL: usize = 64;

/// The map as text with the agent at state `agent`, after `last_action` (an index into
/// the scenario's actions) when there was one.
#[must_use]
pub fn ansi(scenario: &Scenario, agent: usize, last_action: Option<usize>) -> String {
    let mut out = String::new();
    match last_action.and_then(|a| scenario.actions.get(a)) {
        Some(action) => {
            let _ = writeln!(out, "  ({})", action.name());
        }
        None => out.push('\n'),
    }
    let symbol = |s: usize| visible(&scenario.tiles[scenario.cells[s]].symbol).into_owned();
    let width = (0..scenario.cells.len())
        .map(|s| symbol(s).chars().count())
        .max()
        .unwrap_or(1);
    for row in 0..scenario.rows {
        for col in 0..scenario.cols {
            let s = row * scenario.cols + col;
            if width > 1 && col > 0 {
                out.push(' ');
            }
            let text = pad_left(&symbol(s), width);
            if s == agent {
                let _ = write!(out, "\x1b[41m{text}\x1b[0m");
            } else {
                out.push_str(&text);
            }
        }
        out.push('\n');
    }
    out
}

/// A raster image, row-major, three bytes (red, green, blue) a pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Pixels a row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height * 3` bytes, the top row first.
    pub pixels: Vec<u8>,
}

/// The map as an image with the agent at state `agent`.
#[must_use]
pub fn rgb(scenario: &Scenario, agent: usize) -> Image {
    let cell = (MAX_SIDE / scenario.rows.max(scenario.cols).max(1)).clamp(1, MAX_CELL);
    let (width, height) = (scenario.cols * cell, scenario.rows * cell);
    let mut image = Image {
        width,
        height,
        pixels: vec![0; width * height * 3],
    };
    for s in 0..scenario.cells.len() {
        let (row, col) = (s / scenario.cols, s % scenario.cols);
        let kind = &scenario.tiles[scenario.cells[s]].kind;
        image.fill(row * cell, col * cell, cell, 0, background(kind));
        if cell >= OUTLINED {
            image.outline(row * cell, col * cell, cell, GRID_LINE);
        }
        if let Some((colour, inset)) = mark(kind, cell) {
            image.fill(row * cell, col * cell, cell, inset, colour);
        }
        if s == agent {
            image.disc(row * cell, col * cell, cell, AGENT);
        }
    }
    image
}

fn background(kind: &TileKind) -> Rgb {
    match kind {
        TileKind::Wall => WALL,
        TileKind::Goal | TileKind::Hole | TileKind::Cliff => TERMINAL,
        TileKind::Teleport { .. } => TELEPORT,
        TileKind::Floor | TileKind::Start | TileKind::Exit { .. } => FLOOR,
    }
}

/// The square drawn inside a cell of this kind, as its colour and inset in pixels.
fn mark(kind: &TileKind, cell: usize) -> Option<(Rgb, usize)> {
    let inset = cell / 8;
    match kind {
        TileKind::Goal => Some((GOAL, inset)),
        TileKind::Hole | TileKind::Cliff => Some((HOLE, inset)),
        TileKind::Exit { success: true, .. } => Some((GOAL, inset * 2)),
        TileKind::Exit { success: false, .. } => Some((HOLE, inset * 2)),
        _ => None,
    }
}

impl Image {
    fn put(&mut self, y: usize, x: usize, colour: Rgb) {
        let i = (y * self.width + x) * 3;
        self.pixels[i..i + 3].copy_from_slice(&colour);
    }

    /// The cell of side `cell` at (`top`, `left`), less `inset` pixels on each side.
    fn fill(&mut self, top: usize, left: usize, cell: usize, inset: usize, colour: Rgb) {
        for y in top + inset..top + cell - inset {
            for x in left + inset..left + cell - inset {
                self.put(y, x, colour);
            }
        }
    }

    /// The one-pixel border of the cell at (`top`, `left`).
    fn outline(&mut self, top: usize, left: usize, cell: usize, colour: Rgb) {
        for i in 0..cell {
            self.put(top, left + i, colour);
            self.put(top + cell - 1, left + i, colour);
            self.put(top + i, left, colour);
            self.put(top + i, left + cell - 1, colour);
        }
    }

    /// A disc in the middle of the cell at (`top`, `left`), the whole cell when it is tiny.
    fn disc(&mut self, top: usize, left: usize, cell: usize, colour: Rgb) {
        let centre = cell as f64 / 2.0;
        let radius = (cell as f64 * 0.35).max(0.75);
        for dy in 0..cell {
            for dx in 0..cell {
                let (y, x) = (dy as f64 + 0.5 - centre, dx as f64 + 0.5 - centre);
                if y * y + x * x <= radius * radius {
                    self.put(top + dy, left + dx, colour);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(source: &str) -> Scenario {
        crate::load_str(source, "t.rlgrid", crate::Limits::default())
            .expect("a valid scenario")
            .scenario
    }

    const LAKE: &str = "grid {\n  SF\n  HG\n}\nlegend frozen-lake\nactions left down right up\n";

    #[test]
    fn the_text_highlights_the_agent_after_the_last_action() {
        let lake = scenario(LAKE);
        assert_eq!(ansi(&lake, 0, None), "\n\x1b[41mS\x1b[0mF\nHG\n");
        assert_eq!(ansi(&lake, 3, Some(1)), "  (down)\nSF\nH\x1b[41mG\x1b[0m\n");
    }

    #[test]
    fn the_image_has_the_tile_colours_and_the_agent_disc() {
        let lake = scenario(LAKE);
        let image = rgb(&lake, 1);
        assert_eq!((image.width, image.height), (128, 128));
        assert_eq!(image.pixels.len(), 128 * 128 * 3);
        let at = |y: usize, x: usize| {
            let i = (y * image.width + x) * 3;
            [image.pixels[i], image.pixels[i + 1], image.pixels[i + 2]]
        };
        assert_eq!(at(32, 32), FLOOR);
        assert_eq!(at(32, 96), AGENT);
        assert_eq!(at(1, 65), FLOOR);
        assert_eq!(at(96, 32), HOLE);
        assert_eq!(at(65, 1), TERMINAL);
        assert_eq!(at(96, 96), GOAL);
        assert_eq!(
            [at(0, 0), at(63, 10), at(64, 10), at(127, 127)],
            [GRID_LINE; 4]
        );
    }

    #[test]
    fn a_large_grid_gets_one_pixel_a_cell() {
        let row = "F".repeat(600);
        let source = format!("grid {{\n  S{row}\n  G{row}\n}}\nlegend frozen-lake\n");
        let image = rgb(&scenario(&source), 0);
        assert_eq!((image.width, image.height), (601, 2));
        assert_eq!(image.pixels[..3], AGENT);
        assert_eq!(image.pixels[3..6], FLOOR);
    }
}
