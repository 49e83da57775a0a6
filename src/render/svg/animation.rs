//! The animated picture of `rlscript watch --plot DIR`: the grid's tiles, and over them
//! one group per recorded frame with that frame's greedy path (a line from the start, a
//! dot where it ends) and a caption, shown one after the other by SMIL `<animate>` of
//! `visibility` (discrete, no JavaScript), the last frame held four times as long. A
//! viewer that does not animate shows the last frame.
//!
//! Written by hand rather than through plotters, which draws no animation. Deterministic:
//! the frames in order, numbers through [`fixed`].

use std::fmt::Write as _;

use super::path::{ending, segments};
use crate::model::Mdp;
use crate::render::frame;
use crate::render::number::fixed;
use crate::scenario::{Cell, Scenario, TileKind};
use crate::watch::Watched;

/// Seconds each frame is shown.
const SECONDS_A_FRAME: f64 = 0.4;
/// Slots the last frame holds, against one for every other.
const LAST_HOLDS: usize = 4;
const PATH: &str = "#e6288c";

/// The animated greedy path of `watched` over training, as SVG text.
#[must_use]
pub fn animation_svg(scenario: &Scenario, mdp: &Mdp, watched: &Watched) -> String {
    let every = match watched.every {
        1 => String::from("a frame every episode"),
        k => format!("a frame every {k} episodes"),
    };
    let title = format!(
        "{} — {}: greedy path over training, {every}",
        scenario.name, watched.learner
    );
    let layout = Layout::new(scenario, title.chars().count());
    let mut out = String::new();
    let _ = write!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#,
        w = layout.width,
        h = layout.height
    );
    out.push('\n');
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        out,
        r#"<text x="{}" y="26" font-size="18" text-anchor="middle">{}</text>"#,
        layout.width / 2,
        escape(&title)
    );
    tiles(&mut out, scenario, mdp, &layout);
    let n = watched.frames.len();
    let slots = n + LAST_HOLDS - 1;
    let dur = fixed(slots as f64 * SECONDS_A_FRAME, 1);
    for (i, f) in watched.frames.iter().enumerate() {
        let last = i + 1 == n;
        let shown = if last { "visible" } else { "hidden" };
        let _ = writeln!(out, r#"<g visibility="{shown}">"#);
        if n > 1 {
            let at = |k: usize| fixed(k as f64 / slots as f64, 4);
            let (values, times) = match (i, last) {
                (0, _) => ("visible;hidden", format!("0;{}", at(1))),
                (_, true) => ("hidden;visible", format!("0;{}", at(i))),
                _ => (
                    "hidden;visible;hidden",
                    format!("0;{};{}", at(i), at(i + 1)),
                ),
            };
            let _ = writeln!(
                out,
                r#"<animate attributeName="visibility" values="{values}" keyTimes="{times}" calcMode="discrete" dur="{dur}s" repeatCount="indefinite"/>"#
            );
        }
        for run in segments(scenario, &f.path) {
            path_line(&mut out, &layout, &run);
        }
        let caption = format!("after {} episodes: {}", f.episode, ending(&f.path));
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="14">{}</text>"#,
            layout.left,
            layout.height - 16,
            escape(&caption)
        );
        out.push_str("</g>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// Pixel sizes of the picture.
struct Layout {
    cell: usize,
    left: usize,
    top: usize,
    width: usize,
    height: usize,
}

impl Layout {
    /// For a title of `title` characters.
    fn new(scenario: &Scenario, title: usize) -> Layout {
        let (rows, cols) = (scenario.rows.max(1), scenario.cols.max(1));
        let cell = (720 / cols).min(480 / rows).clamp(4, 48);
        let width = (cell * cols).max(480).max(title.saturating_mul(10)) + 48;
        Layout {
            cell,
            left: (width - cell * cols) / 2,
            top: 48,
            width,
            height: 48 + cell * rows + 44,
        }
    }

    fn centre(&self, cell: Cell) -> (usize, usize) {
        (
            self.left + cell.col * self.cell + self.cell / 2,
            self.top + cell.row * self.cell + self.cell / 2,
        )
    }
}

/// Every cell's tile: walls dark, goals a green frame, holes and cliffs red, exits framed,
/// the start marked `S`.
fn tiles(out: &mut String, scenario: &Scenario, mdp: &Mdp, layout: &Layout) {
    let hex = |[r, g, b]: frame::Rgb| format!("#{r:02x}{g:02x}{b:02x}");
    let size = layout.cell;
    for s in 0..scenario.rows * scenario.cols {
        let cell = scenario.cell_of(s);
        let (x, y) = (layout.left + cell.col * size, layout.top + cell.row * size);
        let kind = &scenario.tile_at(cell).kind;
        let fill = match kind {
            TileKind::Wall => hex(frame::WALL),
            TileKind::Goal | TileKind::Hole | TileKind::Cliff => hex(frame::TERMINAL),
            _ => String::from("#fafafa"),
        };
        let _ = writeln!(
            out,
            r##"<rect x="{x}" y="{y}" width="{size}" height="{size}" fill="{fill}" stroke="#d0d0d0"/>"##
        );
        let mark = match kind {
            TileKind::Goal => Some(("G", hex(frame::GOAL))),
            TileKind::Hole | TileKind::Cliff => Some(("×", hex(frame::HOLE))),
            TileKind::Exit { success: true, .. } => Some(("+", hex(frame::GOAL))),
            TileKind::Exit { success: false, .. } => Some(("−", hex(frame::HOLE))),
            _ if mdp.initial.iter().any(|&(st, _)| st == s) => Some(("S", String::from("#555555"))),
            _ => None,
        };
        if let (Some((text, colour)), true) = (mark, size >= 12) {
            let (cx, cy) = layout.centre(cell);
            let _ = writeln!(
                out,
                r#"<text x="{cx}" y="{}" font-size="{}" text-anchor="middle" fill="{colour}">{text}</text>"#,
                cy + size * 3 / 20,
                size * 2 / 5
            );
        }
    }
}

/// A run of neighbouring cells as a line through their centres, with a dot at its end.
fn path_line(out: &mut String, layout: &Layout, run: &[Cell]) {
    let points: Vec<String> = run
        .iter()
        .map(|&c| {
            let (x, y) = layout.centre(c);
            format!("{x},{y}")
        })
        .collect();
    let width = (layout.cell / 8).max(2);
    let _ = writeln!(
        out,
        r#"<polyline points="{}" fill="none" stroke="{PATH}" stroke-width="{width}" stroke-linecap="round" stroke-linejoin="round" opacity="0.85"/>"#,
        points.join(" ")
    );
    if let Some(&end) = run.last() {
        let (x, y) = layout.centre(end);
        let _ = writeln!(
            out,
            r#"<circle cx="{x}" cy="{y}" r="{}" fill="{PATH}"/>"#,
            width * 2
        );
    }
}

/// Text for SVG: `&`, `<`, `>` and `"` escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}
