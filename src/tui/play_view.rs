//! `rlscript play`, the screen: a [`PlayState`] drawn on a ratatui [`Frame`]. The grid on
//! the left (the agent `@`; in mystery mode only the cells visited, each with what was
//! found there), the episode on the right (steps, return, last reward; the tiles' legend,
//! or in mystery mode what the marks mean; at the end, the person's return next to the
//! optimum's and the learners'), the keys at the bottom. A terminal too small for the grid
//! gets a message saying how large it must be, never a cut grid.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};

use super::play::{Ending, PlayState, Revealed, action_key, mystery_key};
use crate::render::number::{compact, fixed};
use crate::render::terminal::{pad_left, pad_right, shorten, visible};
use crate::scenario::{Action, EntryReward, Reward, TileKind};
use crate::vocab::article;

/// Columns of the panel beside the grid.
const PANEL_WIDTH: u16 = 38;
/// Rows the panel needs for the longest ending (mystery mode's questions).
const PANEL_HEIGHT: u16 = 19;
/// Characters of a cell in mystery mode: room for a reward such as `-100`.
const MYSTERY_CELL: usize = 4;

/// The lecture's closing questions of the Mystery Game.
pub const QUESTIONS: [&str; 4] = [
    "What was the process you took?",
    "What did you learn?",
    "What assumptions did you use?",
    "Imagine how hard it is for a computer that doesn't have any assumptions or intuition!",
];

/// Draw the game on the whole frame.
pub fn draw(frame: &mut Frame, game: &PlayState) {
    let area = frame.area();
    let (width, height) = needed(game);
    if area.width < width || area.height < height {
        too_small(frame, game, area, (width, height));
        return;
    }
    let [title, body, help] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(2),
    ])
    .areas(area);
    let name = if game.mystery.is_some() {
        "the mystery game".to_string()
    } else {
        visible(&game.scenario.name).into_owned()
    };
    frame.render_widget(
        Line::from(format!("rlscript play: {}", shorten(&name, 60))),
        title,
    );
    let [grid_area, panel_area] =
        Layout::horizontal([Constraint::Length(grid_width(game)), Constraint::Min(0)]).areas(body);
    let grid_area = Rect {
        height: grid_area.height.min(game.scenario.rows as u16 + 2),
        ..grid_area
    };
    frame.render_widget(
        Paragraph::new(grid_lines(game)).block(Block::bordered()),
        grid_area,
    );
    frame.render_widget(
        Paragraph::new(panel_lines(game)).wrap(Wrap { trim: false }),
        panel_area.inner(ratatui::layout::Margin::new(1, 0)),
    );
    frame.render_widget(
        Paragraph::new(help_line(game)).wrap(Wrap { trim: false }),
        help,
    );
}

/// The smallest terminal the game fits in, `(columns, rows)`.
#[must_use]
pub fn needed(game: &PlayState) -> (u16, u16) {
    let rows = u16::try_from(game.scenario.rows).unwrap_or(u16::MAX);
    let width = grid_width(game).saturating_add(PANEL_WIDTH);
    let height = rows.saturating_add(2).max(PANEL_HEIGHT).saturating_add(3);
    (width, height)
}

/// The note of a key pressed on the too-small screen: the game did not take it.
pub const KEY_NOT_TAKEN: &str = "That key was not taken: the game waits for a larger window.";

fn too_small(frame: &mut Frame, game: &PlayState, area: Rect, (width, height): (u16, u16)) {
    let mut text = format!(
        "This terminal is {}x{}; this grid needs at least {width}x{height} (columns x rows). \
         Make the window larger, or press q to quit.",
        area.width, area.height
    );
    if game.note == Some(KEY_NOT_TAKEN) {
        text.push(' ');
        text.push_str(KEY_NOT_TAKEN);
    }
    frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
}

/// Characters of one cell: the widest tile symbol, or room for a reward in mystery mode.
fn cell_width(game: &PlayState) -> usize {
    if game.mystery.is_some() {
        return MYSTERY_CELL;
    }
    game.scenario
        .tiles
        .iter()
        .map(|t| visible(&t.symbol).chars().count())
        .max()
        .unwrap_or(1)
}

/// Columns of the bordered grid: each cell and a space before it, a space after the last.
fn grid_width(game: &PlayState) -> u16 {
    let cols = game.scenario.cols.saturating_mul(cell_width(game) + 1) + 3;
    u16::try_from(cols).unwrap_or(u16::MAX)
}

fn grid_lines(game: &PlayState) -> Vec<Line<'static>> {
    let width = cell_width(game);
    let agent = Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD);
    (0..game.scenario.rows)
        .map(|row| {
            let mut spans = Vec::with_capacity(2 * game.scenario.cols + 1);
            for col in 0..game.scenario.cols {
                let s = row * game.scenario.cols + col;
                spans.push(Span::raw(" "));
                if s == game.state {
                    spans.push(Span::styled(pad_left("@", width), agent));
                } else {
                    spans.push(Span::raw(pad_left(&cell_text(game, s), width)));
                }
            }
            spans.push(Span::raw(" "));
            Line::from(spans)
        })
        .collect()
}

/// A cell as the person knows it: its symbol, or in mystery mode what was found there.
fn cell_text(game: &PlayState, s: usize) -> String {
    if game.mystery.is_none() {
        let tile = &game.scenario.tiles[game.scenario.cells[s]];
        return visible(&tile.symbol).into_owned();
    }
    match game.revealed[s] {
        None => "·".to_string(),
        Some(Revealed::Visited) => "o".to_string(),
        Some(Revealed::Reward(r)) => short_number(r),
        Some(Revealed::Ended { won: true, .. }) => "*".to_string(),
        Some(Revealed::Ended { won: false, .. }) => "x".to_string(),
    }
}

/// A reward in at most [`MYSTERY_CELL`] characters.
fn short_number(x: f64) -> String {
    let fits = |text: &String| text.chars().count() <= MYSTERY_CELL;
    let text = compact(x);
    if fits(&text) {
        return text;
    }
    // A decimal below 1 without its leading zero: the lecture's step reward -0.04 is `-.04`.
    let short = match text.strip_prefix('-') {
        Some(rest) => rest.strip_prefix("0.").map(|d| format!("-.{d}")),
        None => text.strip_prefix("0.").map(|d| format!(".{d}")),
    };
    if let Some(short) = short.filter(fits) {
        return short;
    }
    let rounded = crate::render::number::abbreviated(x);
    // Rounding a small cost to `0.0` would hide that it costs: keep its sign.
    if x < 0.0 && !rounded.starts_with('-') {
        return format!("-{}", &rounded[..rounded.len().min(MYSTERY_CELL - 1)]);
    }
    rounded
}

fn panel_lines(game: &PlayState) -> Vec<Line<'static>> {
    let mut lines = vec![
        Line::from(format!("episode      {}", game.episode)),
        Line::from(format!("steps        {}", game.steps)),
        Line::from(format!(
            "return       {}{}",
            fixed(game.ret, 2),
            discount_note(game)
        )),
        Line::from(format!("last reward  {}", last_step(game))),
    ];
    if let Some(note) = game.note {
        lines.push(Line::from(note));
    } else {
        lines.push(Line::default());
    }
    match &game.ending {
        None if game.mystery.is_some() => lines.extend(mystery_legend()),
        None => lines.extend(legend(game)),
        Some(ending) if game.mystery.is_some() => lines.extend(mystery_ending(game, ending)),
        Some(ending) => lines.extend(ending_lines(game, ending)),
    }
    lines
}

fn discount_note(game: &PlayState) -> String {
    if game.mdp.discount < 1.0 {
        format!("  (γ {})", compact(game.mdp.discount))
    } else {
        String::new()
    }
}

/// The last reward and the action that earned it (a mystery action is only its key).
fn last_step(game: &PlayState) -> String {
    let Some(last) = game.last else {
        return "-".to_string();
    };
    let action = match &game.mystery {
        Some(slots) => {
            let slot = slots.iter().position(|&a| a == last.action).unwrap_or(0);
            format!("key {}", mystery_key(slot))
        }
        None => game.mdp.actions[last.action].name().to_string(),
    };
    // In mystery mode where an action meant to go is for the person to find out.
    let scenario = game.scenario;
    let meant = scenario
        .cells
        .get(last.intended)
        .map(|&t| &scenario.tiles[t].kind);
    let diverted = match meant {
        _ if !last.diverted || game.mystery.is_some() => "",
        Some(TileKind::Cliff) => ", a cliff: back to start",
        _ => ", off course",
    };
    format!("{}  ({action}{diverted})", compact(last.reward))
}

fn legend(game: &PlayState) -> Vec<Line<'static>> {
    let scenario = game.scenario;
    let mut lines = vec![Line::from("tiles")];
    for (i, tile) in scenario.tiles.iter().enumerate() {
        if !scenario.cells.contains(&i) {
            continue;
        }
        let reward = match (&tile.kind, &tile.entry) {
            (TileKind::Exit { reward, .. } | TileKind::Teleport { reward, .. }, _)
            | (_, EntryReward::Instead(reward)) => format!(", reward {}", reward_text(reward)),
            (_, EntryReward::PlusStep(reward)) => format!(", reward +{}", reward_text(reward)),
            (_, EntryReward::Step) => String::new(),
        };
        lines.push(Line::from(format!(
            "  {} {}{reward}",
            pad_right(&visible(&tile.symbol), 2),
            tile.kind.name()
        )));
    }
    lines.push(Line::from(format!(
        "step reward {}",
        reward_text(&scenario.step_reward)
    )));
    lines
}

fn reward_text(reward: &Reward) -> String {
    match reward {
        Reward::Constant(r) => compact(*r),
        _ => format!("random, mean {}", compact(reward.mean())),
    }
}

fn mystery_legend() -> Vec<Line<'static>> {
    [
        "What the keys do, and what the cells",
        "are, is for you to find out.",
        "",
        "  ·    not visited",
        "  o    visited",
        "  3    entering it paid 3",
        "  *    entering it won",
        "  x    entering it ended the game",
    ]
    .into_iter()
    .map(Line::from)
    .collect()
}

fn ending_lines(game: &PlayState, ending: &Ending) -> Vec<Line<'static>> {
    let tile = &game.scenario.tiles[game.scenario.cells[game.state]];
    let how = if ending.won {
        "You win :) you reached a goal.".to_string()
    } else if ending.truncated {
        "Time is up: the episode limit.".to_string()
    } else {
        format!(
            "The episode is over: {} {}.",
            article(tile.kind.name()),
            tile.kind.name()
        )
    };
    let mut lines = vec![
        Line::from(how),
        Line::default(),
        Line::from(format!("{} return", pad_right("from this start", 16))),
        Line::from(format!(
            "{} {}",
            pad_right("you", 16),
            pad_left(&fixed(game.ret, 2), 7)
        )),
    ];
    for rival in &ending.rivals {
        let figure = rival
            .expected_return
            .map_or_else(|| "none".to_string(), |r| fixed(r, 2));
        lines.push(Line::from(format!(
            "{} {} expected",
            pad_right(&shorten(&visible(&rival.name), 16), 16),
            pad_left(&figure, 7)
        )));
    }
    lines.push(Line::default());
    lines.push(Line::from("r plays again, q quits"));
    lines
}

fn mystery_ending(game: &PlayState, ending: &Ending) -> Vec<Line<'static>> {
    let optimum = ending.rivals.first().and_then(|r| r.expected_length);
    let mut lines = if ending.won {
        let against = optimum.map_or_else(String::new, |n| {
            format!(", the optimum {} on average", fixed(n, 1))
        });
        vec![
            Line::from("You win :)").style(Style::new().add_modifier(Modifier::BOLD)),
            Line::from(format!("You needed {} steps{against}.", game.steps)),
        ]
    } else {
        vec![
            Line::from("The game is over, and not won."),
            Line::from("r tries again."),
        ]
    };
    lines.push(Line::default());
    lines.extend(QUESTIONS.iter().map(|q| Line::from(*q)));
    lines
}

/// The keys of the declared actions, then restart and quit.
fn help_line(game: &PlayState) -> String {
    let mut keys = Vec::new();
    if let Some(slots) = &game.mystery {
        let last = mystery_key(slots.len().saturating_sub(1));
        keys.push(format!("keys 1-{last} act"));
    } else {
        let actions = &game.mdp.actions;
        if Action::COMPASS.iter().any(|a| actions.contains(a)) {
            keys.push("arrows or w a s d move".to_string());
        }
        for &action in actions {
            if !Action::COMPASS.contains(&action) {
                keys.push(format!("{} {}", action_key(action), action.name()));
            }
        }
    }
    keys.push("r restart".to_string());
    keys.push("q quit".to_string());
    keys.join(" · ")
}

#[cfg(test)]
mod tests {
    use super::short_number;

    #[test]
    fn a_mystery_cell_keeps_a_small_cost_visible_in_four_characters() {
        // The lecture's step reward: `0.0` would say entering the cell was free.
        assert_eq!(short_number(-0.04), "-.04");
        assert_eq!(short_number(0.125), ".125");
        assert_eq!(short_number(-0.004), "-0.0");
        assert_eq!(short_number(-100.0), "-100");
        assert_eq!(short_number(1.0), "1");
        assert_eq!(short_number(12345.0), "12k");
        for x in [-0.04, 0.125, -0.004, -100.0, 12345.0, -0.5, 2.75] {
            assert!(
                short_number(x).chars().count() <= super::MYSTERY_CELL,
                "{x}"
            );
        }
    }
}
