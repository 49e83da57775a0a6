//! The value map of one policy: the grid as a heat map of V with the greedy action's
//! arrow in every cell that has a choice, the tiles marked, and a colour bar. A learner
//! of several runs is drawn as its majority policy over the mean of the runs' V: where
//! runs disagree the arrow is faint and the cell prints the share of runs that agree.
//! The greedy path from each start is drawn over the arrows (`path.rs`).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::HPos;

use super::path::segments;
use super::{SvgError, text_style};
use crate::expect::greedy_path_from;
use crate::learn::Majority;
use crate::model::Mdp;
use crate::render::frame;
use crate::render::number::fixed;
use crate::report::{LearnerReport, RunReport};
use crate::scenario::{Action, Scenario, TileKind};

/// The picture of one learner: see [`grid_svg`].
///
/// # Errors
/// As [`grid_svg`].
pub fn learner_svg(scenario: &Scenario, mdp: &Mdp, lr: &LearnerReport) -> Result<String, SvgError> {
    let r = &lr.result;
    let majority = (r.majority.runs > 1).then_some(&r.majority);
    grid_svg(
        scenario,
        mdp,
        &lr.name,
        &r.majority.policy,
        &r.mean_v,
        majority,
    )
}

/// The picture of the value-iteration optimum: see [`grid_svg`].
///
/// # Errors
/// As [`grid_svg`].
pub fn optimal_svg(scenario: &Scenario, mdp: &Mdp, report: &RunReport) -> Result<String, SvgError> {
    grid_svg(
        scenario,
        mdp,
        "optimal (value iteration)",
        &report.training.optimal.policy,
        &report.training.optimal.v,
        None,
    )
}

/// Pixel sizes of a grid picture.
struct GridLayout {
    cell: i32,
    left: i32,
    top: i32,
    width: u32,
    height: u32,
}

impl GridLayout {
    const TOP: i32 = 56;
    const BOTTOM: i32 = 44;
    /// The colour bar and its labels, right of the grid.
    const BAR: i32 = 112;

    fn new(scenario: &Scenario, title: &str) -> Self {
        let cols = i32::try_from(scenario.cols).unwrap_or(i32::MAX).max(1);
        let rows = i32::try_from(scenario.rows).unwrap_or(i32::MAX).max(1);
        let cell = (720 / cols).min(480 / rows).clamp(8, 72);
        let block = cell.saturating_mul(cols).saturating_add(Self::BAR);
        let title_width = i32::try_from(title.chars().count())
            .unwrap_or(i32::MAX)
            .saturating_mul(10);
        let width = block.max(title_width).max(420).saturating_add(48);
        let grid_height = cell.saturating_mul(rows).max(160);
        GridLayout {
            cell,
            left: (width - block) / 2,
            top: Self::TOP,
            width: u32::try_from(width).unwrap_or(u32::MAX),
            height: u32::try_from(Self::TOP + grid_height + Self::BOTTOM).unwrap_or(u32::MAX),
        }
    }

    /// The top-left corner of a cell.
    fn corner(&self, row: usize, col: usize) -> (i32, i32) {
        let r = i32::try_from(row).unwrap_or(i32::MAX);
        let c = i32::try_from(col).unwrap_or(i32::MAX);
        (
            self.left.saturating_add(c.saturating_mul(self.cell)),
            self.top.saturating_add(r.saturating_mul(self.cell)),
        )
    }
}

// The tile colours, shared with the raster frames of `render::frame`.
const WALL: RGBColor = rgb(frame::WALL);
const TERMINAL: RGBColor = rgb(frame::TERMINAL);
const GOAL: RGBColor = rgb(frame::GOAL);
const HOLE: RGBColor = rgb(frame::HOLE);
const NO_VALUE: RGBColor = rgb(frame::NO_VALUE);

const fn rgb([r, g, b]: frame::Rgb) -> RGBColor {
    RGBColor(r, g, b)
}

/// The grid as a heat map of `v` (viridis, from the lowest to the highest value of the
/// states that have one) with an arrow for the greedy action of `policy` on every
/// state with a choice. Walls are dark, goals a green `G` frame, holes and cliffs a red
/// cross, start cells an `S` in the corner, CS188 exits their symbol in a frame; a
/// colour bar with the minimum and maximum sits to the right; the title is
/// `<scenario> — <subject>: greedy policy and state values`. Cells of 48 pixels or more
/// also print their value.
///
/// With `majority` (a learner of several runs; `policy` is then its majority policy and
/// `v` the mean of the runs' V), the title says so, and in a cell where fewer than all
/// runs take the majority action the arrow is faint and, in cells of 24 pixels or
/// more, the share of runs that take it is printed in the corner.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn grid_svg(
    scenario: &Scenario,
    mdp: &Mdp,
    subject: &str,
    policy: &[Option<usize>],
    v: &[f64],
    majority: Option<&Majority>,
) -> Result<String, SvgError> {
    let title = match majority {
        Some(m) => format!(
            "{} — {subject}: majority greedy action of {} runs and mean state values",
            scenario.name, m.runs
        ),
        None => format!(
            "{} — {subject}: greedy policy and state values",
            scenario.name
        ),
    };
    let layout = GridLayout::new(scenario, &title);
    let (lo, hi) = value_range(scenario, v);
    let mut buf = String::new();
    {
        let root =
            SVGBackend::with_string(&mut buf, (layout.width, layout.height)).into_drawing_area();
        root.fill(&WHITE)?;
        root.draw(&Text::new(
            title,
            (i32::try_from(layout.width / 2).unwrap_or(0), 26),
            text_style(18.0, BLACK, HPos::Center),
        ))?;
        for s in 0..scenario.rows * scenario.cols {
            let kind = &scenario.tile_at(scenario.cell_of(s)).kind;
            let share = majority
                .filter(|m| !m.unanimous(s) && !kind.has_no_choice())
                .map(|m| f64::from(m.agreeing[s]) / f64::from(m.runs));
            let drawn = Drawn { policy, v, share };
            draw_cell(&root, &layout, scenario, mdp, s, &drawn, (lo, hi))?;
        }
        draw_paths(&root, &layout, scenario, mdp, policy)?;
        draw_colour_bar(&root, &layout, scenario, lo, hi)?;
        let key_y = i32::try_from(layout.height).unwrap_or(0) - GridLayout::BOTTOM / 2;
        root.draw(&Text::new(
            key(scenario, majority.is_some()),
            (layout.left, key_y),
            text_style(12.0, RGBColor(80, 80, 80), HPos::Left),
        ))?;
        root.present()?;
    }
    Ok(buf)
}

/// The lowest and highest finite value over states that have one (not walls, goals,
/// holes or cliffs).
fn value_range(scenario: &Scenario, v: &[f64]) -> (f64, f64) {
    let (lo, hi) = (0..v.len())
        .filter(|&s| has_value(&scenario.tile_at(scenario.cell_of(s)).kind))
        .map(|s| v[s])
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 0.0) }
}

fn has_value(kind: &TileKind) -> bool {
    !matches!(
        kind,
        TileKind::Wall | TileKind::Goal | TileKind::Hole | TileKind::Cliff
    )
}

/// Matplotlib's viridis at eight evenly spaced points (the stops plotters' `colormaps`
/// feature uses; that feature does not build without `full_palette` in plotters 0.3.7).
const VIRIDIS: [(f64, f64, f64); 8] = [
    (68.0, 1.0, 84.0),
    (70.0, 50.0, 127.0),
    (54.0, 92.0, 141.0),
    (39.0, 127.0, 143.0),
    (31.0, 162.0, 136.0),
    (74.0, 194.0, 110.0),
    (160.0, 219.0, 57.0),
    (254.0, 232.0, 37.0),
];

/// Viridis at `x` between `lo` and `hi` (linear between the stops); the middle colour
/// when they are equal.
fn heat(x: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.5 };
    let scaled = t.clamp(0.0, 1.0) * 7.0;
    let i = (scaled.floor() as usize).min(6);
    let f = scaled - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Black on light cells, white on dark ones.
fn ink_on(background: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = background;
    let luminance = 0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b);
    if luminance > 120.0 { BLACK } else { WHITE }
}

/// What a cell shows: the policy, the values, and the share of runs that agree with
/// the cell's arrow when fewer than all do.
struct Drawn<'a> {
    policy: &'a [Option<usize>],
    v: &'a [f64],
    share: Option<f64>,
}

fn draw_cell(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    scenario: &Scenario,
    mdp: &Mdp,
    s: usize,
    drawn: &Drawn<'_>,
    (lo, hi): (f64, f64),
) -> Result<(), SvgError> {
    let (policy, v) = (drawn.policy, drawn.v);
    let cell = scenario.cell_of(s);
    let tile = scenario.tile_at(cell);
    let size = layout.cell;
    let (x0, y0) = layout.corner(cell.row, cell.col);
    let (x1, y1) = (x0 + size, y0 + size);
    let centre = (x0 + size / 2, y0 + size / 2);
    let value = v.get(s).copied().filter(|x| x.is_finite());
    let fill = match tile.kind {
        TileKind::Wall => WALL,
        TileKind::Goal | TileKind::Hole | TileKind::Cliff => TERMINAL,
        _ => value.map_or(NO_VALUE, |x| heat(x, lo, hi)),
    };
    let ink = ink_on(fill);
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], fill.filled()))?;
    // Below 16 pixels the white grid lines would outweigh the colours.
    if size >= 16 {
        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(1)))?;
    }
    let inset = (size / 8).max(1);
    let big = f64::from(size) * 0.42;
    match &tile.kind {
        TileKind::Wall => {}
        TileKind::Goal => {
            root.draw(&Rectangle::new(
                [(x0 + inset, y0 + inset), (x1 - inset, y1 - inset)],
                GOAL.stroke_width(u32::try_from(size / 16).unwrap_or(1).max(2)),
            ))?;
            if size >= 12 {
                root.draw(&Text::new("G", centre, text_style(big, GOAL, HPos::Center)))?;
            }
        }
        TileKind::Hole | TileKind::Cliff => {
            let style = HOLE.stroke_width(u32::try_from(size / 14).unwrap_or(1).max(2));
            let (a, b) = (x0 + inset * 2, x1 - inset * 2);
            let (c, d) = (y0 + inset * 2, y1 - inset * 2);
            root.draw(&PathElement::new(vec![(a, c), (b, d)], style))?;
            root.draw(&PathElement::new(vec![(a, d), (b, c)], style))?;
        }
        TileKind::Exit { success, .. } => {
            // The frame runs along the cell's edge so the value printed inside stays clear.
            let frame = if *success { GOAL } else { HOLE };
            let edge = (size / 24).max(2);
            root.draw(&Rectangle::new(
                [(x0 + edge, y0 + edge), (x1 - edge, y1 - edge)],
                frame.stroke_width(u32::try_from(edge).unwrap_or(2)),
            ))?;
            if size >= 12 {
                root.draw(&Text::new(
                    tile.symbol.clone(),
                    (centre.0, centre.1 - size / 10),
                    text_style(f64::from(size) * 0.3, ink, HPos::Center),
                ))?;
            }
        }
        _ => {
            if let Some(a) = policy.get(s).copied().flatten() {
                // A faint arrow: the runs disagree here.
                let ink = match drawn.share {
                    Some(_) => ink.mix(0.35),
                    None => ink.mix(1.0),
                };
                draw_action(root, layout, centre, mdp.actions[a], ink)?;
            }
        }
    }
    let small = f64::from(size) * 0.22;
    if size >= 24 && marks_starts(scenario) && scenario.start.0.iter().any(|&(c, _)| c == cell) {
        root.draw(&Text::new(
            "S",
            (x0 + size / 14 + 2, y0 + size / 7 + 1),
            text_style(small.max(10.0), ink, HPos::Left),
        ))?;
    }
    if let TileKind::Teleport { .. } = tile.kind {
        if size >= 24 {
            root.draw(&Text::new(
                tile.symbol.clone(),
                (x1 - size / 14 - 2, y0 + size / 7 + 1),
                text_style(small.max(10.0), ink, HPos::Right),
            ))?;
        }
    }
    if let (Some(share), true) = (drawn.share, size >= 24) {
        root.draw(&Text::new(
            format!("{}%", fixed(share * 100.0, 0)),
            (x1 - size / 14 - 2, y0 + size / 7 + 1),
            text_style(small.max(10.0), ink, HPos::Right),
        ))?;
    }
    if size >= 48 && has_value(&tile.kind) {
        if let Some(x) = value {
            root.draw(&Text::new(
                short_number(x),
                (centre.0, y1 - size / 7),
                text_style(small.min(13.0), ink, HPos::Center),
            ))?;
        }
    }
    Ok(())
}

/// The greedy path of `policy` from each start (from the most likely one only when the
/// starts are too many to mark), as a line through the cells' centres with a dot where
/// it ends.
fn draw_paths(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
) -> Result<(), SvgError> {
    let mut starts: Vec<usize> = mdp.initial.iter().map(|&(s, _)| s).collect();
    if !marks_starts(scenario) {
        starts = vec![crate::expect::greedy_path(scenario, mdp, policy).cells[0]];
    }
    let width = u32::try_from(layout.cell / 18).unwrap_or(1).max(2);
    let style = PATH.mix(0.7).stroke_width(width);
    let centre = |c: crate::scenario::Cell| {
        let (x, y) = layout.corner(c.row, c.col);
        (x + layout.cell / 2, y + layout.cell / 2)
    };
    for start in starts {
        let path = greedy_path_from(scenario, mdp, policy, start);
        for run in segments(scenario, &path) {
            let points: Vec<(i32, i32)> = run.iter().map(|&c| centre(c)).collect();
            root.draw(&PathElement::new(points.clone(), style))?;
            if let Some(&end) = points.last() {
                let radius = i32::try_from(width).unwrap_or(2) * 2;
                root.draw(&Circle::new(end, radius, PATH.mix(0.7).filled()))?;
            }
        }
    }
    Ok(())
}

/// The colour of the greedy paths: a magenta that stands out on every viridis shade.
const PATH: RGBColor = RGBColor(230, 40, 140);

/// Start cells get an `S` unless there are so many (a start anywhere) that the marks
/// would only clutter the picture; the key says so then.
fn marks_starts(scenario: &Scenario) -> bool {
    let starts = scenario.start.0.len();
    starts <= 4 || starts * 4 <= scenario.rows * scenario.cols
}

/// A value in at most about six characters: fewer decimals for larger numbers.
fn short_number(x: f64) -> String {
    let decimals = if x.abs() >= 99.95 {
        0
    } else if x.abs() >= 9.995 {
        1
    } else {
        2
    };
    fixed(x, decimals)
}

/// An arrow (shaft and head) along the action's move, a ring for `stay`; nothing for
/// `exit` (its cell shows the exit's symbol).
fn draw_action(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    centre: (i32, i32),
    action: Action,
    ink: RGBAColor,
) -> Result<(), SvgError> {
    let size = f64::from(layout.cell);
    if size < 10.0 {
        return Ok(());
    }
    // With a value printed under it the arrow sits a little higher.
    let lift = if layout.cell >= 48 { size * 0.1 } else { 0.0 };
    let (cx, cy) = (f64::from(centre.0), f64::from(centre.1) - lift);
    let (dr, dc) = action.delta();
    if (dr, dc) == (0, 0) {
        if action == Action::Stay {
            let radius = (size * 0.16).round() as i32;
            root.draw(&Circle::new(
                (round(cx), round(cy)),
                radius,
                ink.stroke_width(2),
            ))?;
        }
        return Ok(());
    }
    let (dx, dy) = (dc as f64, dr as f64);
    let norm = dx.hypot(dy);
    let (ux, uy) = (dx / norm, dy / norm);
    let (px, py) = (-uy, ux);
    // Small cells get a relatively longer arrow with a thin shaft and a head that stays
    // visible (at least 4 pixels long).
    let half = size * if size < 24.0 { 0.36 } else { 0.26 };
    let head = (size * 0.17).max(4.0);
    let width = (size * 0.11).max(3.0);
    let tail = (cx - ux * half, cy - uy * half);
    let tip = (cx + ux * half, cy + uy * half);
    let base = (tip.0 - ux * head, tip.1 - uy * head);
    let shaft = if size < 24.0 {
        1
    } else {
        (size * 0.05).round().max(2.0) as u32
    };
    root.draw(&PathElement::new(
        vec![pixel(tail), pixel(base)],
        ink.stroke_width(shaft),
    ))?;
    root.draw(&Polygon::new(
        vec![
            pixel(tip),
            pixel((base.0 + px * width, base.1 + py * width)),
            pixel((base.0 - px * width, base.1 - py * width)),
        ],
        ink.filled(),
    ))?;
    Ok(())
}

fn round(x: f64) -> i32 {
    // Pixel coordinates of a picture at most a few thousand pixels wide.
    x.round() as i32
}

fn pixel((x, y): (f64, f64)) -> (i32, i32) {
    (round(x), round(y))
}

/// A vertical viridis bar right of the grid, highest value on top, with the minimum
/// and maximum written beside it.
fn draw_colour_bar(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    scenario: &Scenario,
    lo: f64,
    hi: f64,
) -> Result<(), SvgError> {
    const STEPS: i32 = 64;
    let rows = i32::try_from(scenario.rows).unwrap_or(i32::MAX);
    let cols = i32::try_from(scenario.cols).unwrap_or(i32::MAX);
    let height = layout.cell.saturating_mul(rows).max(160);
    let x0 = layout.left + layout.cell.saturating_mul(cols) + 24;
    let x1 = x0 + 18;
    let y0 = layout.top;
    for i in 0..STEPS {
        let top = y0 + height * i / STEPS;
        let bottom = y0 + height * (i + 1) / STEPS;
        let t = 1.0 - (f64::from(i) + 0.5) / f64::from(STEPS);
        root.draw(&Rectangle::new(
            [(x0, top), (x1, bottom)],
            heat(lo + t * (hi - lo), lo, hi).filled(),
        ))?;
    }
    root.draw(&Rectangle::new(
        [(x0, y0), (x1, y0 + height)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))?;
    let label =
        |text: String, y: i32| Text::new(text, (x1 + 6, y), text_style(13.0, BLACK, HPos::Left));
    root.draw(&label(short_number(hi), y0 + 6))?;
    root.draw(&label(short_number(lo), y0 + height - 6))?;
    root.draw(&Text::new(
        "V(s)",
        (x0 + 9, y0 - 12),
        text_style(13.0, BLACK, HPos::Center),
    ))?;
    Ok(())
}

/// The line under the grid explaining the marks that occur in it.
fn key(scenario: &Scenario, majority: bool) -> String {
    let has = |f: fn(&TileKind) -> bool| scenario.tiles.iter().any(|t| f(&t.kind));
    let start = if marks_starts(scenario) {
        String::from("S: start")
    } else {
        format!(
            "start: any of {} cells (not marked)",
            scenario.start.0.len()
        )
    };
    let arrows = if majority {
        "arrows: the runs' majority action (faint, with the share taking it, where they disagree)"
    } else {
        "arrows: greedy action"
    };
    let path = if marks_starts(scenario) {
        "line: greedy path from each start"
    } else {
        "line: greedy path from the likeliest start"
    };
    let mut parts = vec![String::from(arrows), String::from(path), start];
    if has(|k| matches!(k, TileKind::Goal)) {
        parts.push(String::from("G: goal"));
    }
    if has(|k| matches!(k, TileKind::Cliff)) {
        parts.push(String::from("red ×: cliff"));
    }
    if has(|k| matches!(k, TileKind::Hole)) {
        parts.push(String::from("red ×: hole"));
    }
    if has(|k| matches!(k, TileKind::Exit { .. })) {
        parts.push(String::from("framed: exit"));
    }
    if has(|k| matches!(k, TileKind::Wall)) {
        parts.push(String::from("dark: wall"));
    }
    parts.join(" · ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ink_contrasts_with_the_colour_map() {
        assert_eq!(ink_on(heat(0.0, 0.0, 1.0)), WHITE);
        assert_eq!(ink_on(heat(1.0, 0.0, 1.0)), BLACK);
    }
}
