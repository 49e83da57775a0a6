//! Drawing `rlscript watch`'s [`View`] on a ratatui frame: a title with the episode
//! count, the grid (the greedy arrows over the value heat map of the report,
//! [`crate::render::text`]'s shades, the agent as `@`), the key to it beside the grid,
//! the run's return curve so far (the report's sparkline), and the keys. A grid larger
//! than the window is cut at its right and bottom edges.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

use super::watch::View;
use crate::Loaded;
use crate::art::cell_token;
use crate::render::number::fixed;
use crate::render::text::{shade_of, sparkline};
use crate::scenario::{Scenario, TileKind};

/// Draw `view` of `loaded`'s scenario over the whole frame.
pub fn draw(frame: &mut Frame<'_>, loaded: &Loaded, view: &View<'_>) {
    let scenario = &loaded.scenario;
    let grid_height = u16::try_from(scenario.rows).unwrap_or(u16::MAX).max(4);
    let mut areas = Areas::new(frame.area(), grid_height);
    let mut grid = grid_lines(loaded, view, areas.fits());
    // The key beside the grid wraps in a narrow window, and is left out where even
    // its words would not fit.
    let room = areas.right(&grid).width;
    let key = if room >= KEY_MIN_WIDTH {
        key_lines(scenario, view)
    } else {
        Vec::new()
    };
    let wrapped = wrapped_height(&key, room);
    if wrapped > grid_height {
        areas = Areas::new(frame.area(), wrapped);
        grid = grid_lines(loaded, view, areas.fits());
    }
    let title = title_line(scenario, view, areas.title.width);
    frame.render_widget(Paragraph::new(title), areas.title);
    let right = areas.right(&grid);
    let [left, _, _] = areas.columns(&grid);
    frame.render_widget(Paragraph::new(grid), inset(left));
    frame.render_widget(Paragraph::new(key).wrap(Wrap { trim: true }), right);
    let curve = areas.curve;
    frame.render_widget(Paragraph::new(curve_lines(view, curve.width)), curve);
    frame.render_widget(Paragraph::new(status_line(view)), areas.keys);
}

/// The narrowest column the key beside the grid wraps into.
const KEY_MIN_WIDTH: u16 = 24;

/// Where the title, the grid with its key, the curve and the keys go.
struct Areas {
    title: Rect,
    body: Rect,
    curve: Rect,
    keys: Rect,
}

impl Areas {
    fn new(area: Rect, body_height: u16) -> Areas {
        let [title, _, body, _, curve, keys] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Length(1),
            Constraint::Length(body_height),
            Constraint::Length(1),
            Constraint::Length(2),
            Constraint::Length(1),
        ])
        .areas(area);
        Areas {
            title,
            body,
            curve,
            keys,
        }
    }

    /// The rows and columns of cells that can show: a cell takes at least three
    /// columns, after the margin and the gap before the key.
    fn fits(&self) -> (usize, usize) {
        let cols = usize::from(self.body.width.saturating_sub(4)) / 3;
        (usize::from(self.body.height), cols)
    }

    fn columns(&self, grid: &[Line<'_>]) -> [Rect; 3] {
        let grid_width = grid.first().map_or(0, Line::width);
        Layout::horizontal([
            Constraint::Length(u16::try_from(grid_width + 2).unwrap_or(u16::MAX)),
            Constraint::Length(2),
            Constraint::Min(0),
        ])
        .areas(self.body)
    }

    fn right(&self, grid: &[Line<'_>]) -> Rect {
        self.columns(grid)[2]
    }
}

/// The rows `lines` take word-wrapped at `width` columns: a line of `w` columns takes
/// `w / width` rows rounded up, and one more where words pushed down leave gaps.
fn wrapped_height(lines: &[Line<'_>], width: u16) -> u16 {
    let width = usize::from(width.max(1));
    let rows: usize = lines
        .iter()
        .map(|l| match l.width().div_ceil(width) {
            0 | 1 => 1,
            n => n + 1,
        })
        .sum();
    u16::try_from(rows).unwrap_or(u16::MAX)
}

/// Two columns of margin on the left.
fn inset(area: Rect) -> Rect {
    Rect {
        x: area.x.saturating_add(2),
        width: area.width.saturating_sub(2),
        ..area
    }
}

/// The name, the learner and how far training is; in a window too narrow for the whole
/// sentence (80 columns and a long name), the short form `after 100/500 episodes, frame 5/21`.
fn title_line(scenario: &Scenario, view: &View<'_>, width: u16) -> Line<'static> {
    let w = view.watched;
    let name = Span::styled(
        format!("{} — {}", scenario.name, w.learner),
        Style::new().add_modifier(Modifier::BOLD),
    );
    let (episode, frame) = (view.frame.episode, view.frame_index + 1);
    let long = format!(
        ": after {episode} of {} episodes (frame {frame} of {}, one every {})",
        w.planned, view.frames, w.every
    );
    let tail = if name.width() + long.chars().count() <= usize::from(width) {
        long
    } else {
        format!(
            ": after {episode}/{} episodes, frame {frame}/{}",
            w.planned, view.frames
        )
    };
    Line::from(vec![name, Span::raw(tail)])
}

/// One line per grid row: each cell its arrow or tile, on its value's shade; at most
/// `rows` rows of `cols` cells (the top left of a grid larger than the window).
fn grid_lines(
    loaded: &Loaded,
    view: &View<'_>,
    (rows, cols): (usize, usize),
) -> Vec<Line<'static>> {
    let (scenario, mdp) = (&loaded.scenario, &loaded.mdp);
    let frame = view.frame;
    let token = |s: usize| {
        if s == view.agent {
            String::from("@")
        } else {
            cell_token(scenario, s, frame.policy[s].map(|a| mdp.actions[a]))
        }
    };
    let (rows, cols) = (rows.min(scenario.rows), cols.min(scenario.cols));
    let shown = || (0..rows).flat_map(|row| (0..cols).map(move |col| row * scenario.cols + col));
    let width = shown().map(|s| token(s).chars().count()).max().unwrap_or(1);
    let (lo, hi) = value_range(scenario, &frame.v);
    (0..rows)
        .map(|row| {
            let spans: Vec<Span<'static>> = (0..cols)
                .map(|col| {
                    let s = row * scenario.cols + col;
                    let text = format!(" {:^width$} ", token(s));
                    Span::styled(text, cell_style(scenario, s, frame.v[s], (lo, hi), view))
                })
                .collect();
            Line::from(spans)
        })
        .collect()
}

fn cell_style(scenario: &Scenario, s: usize, v: f64, (lo, hi): (f64, f64), view: &View) -> Style {
    let kind = &scenario.tile_at(scenario.cell_of(s)).kind;
    let style = match kind {
        TileKind::Wall => Style::new().fg(Color::DarkGray),
        TileKind::Goal => Style::new().fg(Color::Green).add_modifier(Modifier::BOLD),
        TileKind::Hole | TileKind::Cliff => Style::new().fg(Color::Red),
        _ => {
            let (bg, fg) = shade_of(v, lo, hi);
            Style::new().bg(Color::Indexed(bg)).fg(Color::Indexed(fg))
        }
    };
    if s == view.agent {
        style.add_modifier(Modifier::BOLD | Modifier::REVERSED)
    } else {
        style
    }
}

/// The lowest and highest value of the states that have one.
fn value_range(scenario: &Scenario, v: &[f64]) -> (f64, f64) {
    let valued = |s: &usize| {
        !matches!(
            scenario.tile_at(scenario.cell_of(*s)).kind,
            TileKind::Wall | TileKind::Goal | TileKind::Hole | TileKind::Cliff
        )
    };
    let (lo, hi) = (0..v.len())
        .filter(valued)
        .map(|s| v[s])
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 0.0) }
}

/// Beside the grid: what the colours, the arrows and the walk are.
fn key_lines(scenario: &Scenario, view: &View<'_>) -> Vec<Line<'static>> {
    let (lo, hi) = value_range(scenario, &view.frame.v);
    let path = &view.frame.path;
    let steps = path.cells.len().saturating_sub(1);
    let end = if path.reached_goal {
        "reaches the goal"
    } else if path.looped {
        "goes round in a loop"
    } else {
        "ends without the goal"
    };
    let mut lines = vec![
        Line::from(format!(
            "values: max_a Q(s, a), dark {} to light {}",
            fixed(lo, 2),
            fixed(hi, 2)
        )),
        Line::from("arrows: the greedy action"),
        Line::from(format!(
            "@ walks the greedy path: step {} of {steps}, {end}",
            view.step
        )),
    ];
    if view.finished {
        let bold = Style::new().add_modifier(Modifier::BOLD);
        lines.push(Line::styled("training done: q quits, ← goes back", bold));
    }
    lines
}

/// The return of each episode so far, as the report's sparkline, and its range.
fn curve_lines(view: &View<'_>, width: u16) -> Vec<Line<'static>> {
    const LEAD: &str = "  return per episode  ";
    let done = usize::try_from(view.frame.episode).unwrap_or(usize::MAX);
    let returns: Vec<f64> = view
        .watched
        .episodes
        .iter()
        .take(done)
        .map(|e| e.ret)
        .collect();
    let Some(last) = returns.last() else {
        return vec![Line::from(format!("{LEAD}(no episode yet)"))];
    };
    let room = usize::from(width).saturating_sub(LEAD.chars().count() + 2);
    let spark = sparkline(&returns, room.clamp(8, 60));
    vec![
        Line::from(format!("{LEAD}{}", spark.bars)),
        Line::from(format!(
            "{}{}, last episode {}",
            " ".repeat(LEAD.chars().count()),
            spark.range(),
            fixed(*last, 1)
        )),
    ]
}

fn status_line(view: &View<'_>) -> Line<'static> {
    let state = if view.paused {
        String::from("paused")
    } else {
        format!("playing at {} steps/s", view.speed)
    };
    Line::from(vec![
        Span::styled(
            format!("  {state}"),
            Style::new().add_modifier(Modifier::BOLD),
        ),
        Span::raw("   space pause · n step · +/- speed · ←/→ frame · q quit"),
    ])
}
