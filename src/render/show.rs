//! `show`: a checked [`Scenario`] as plain text for people.
//!
//! Takes a scenario, gives the grid as art, the legend in words (rewards included), the
//! actions in order, the dynamics in words, discount, step and bump rewards, episode
//! limit and start distribution; for a `states` file, the states by name with their
//! actions' outcomes (`show/states.rs`). No colours, no widths that depend on the terminal:
//! the same scenario always gives the same text. Numbers are compact (`0.8`, `-100`,
//! `1/3`; see [`number`]).

mod states;

use std::fmt::Write;

use super::describe::{cell, plural};
use super::number::compact;
use super::terminal::{pad_left, pad_right, visible};
use crate::scenario::{
    Action, Coords, Dynamics, EntryReward, Reward, Scenario, Slip, Tile, TileKind, Wind,
};

/// A changing environment's maps before the final one (drawn above), with the steps each
/// is stepped in.
fn earlier_maps(out: &mut String, scenario: &Scenario) {
    let Some(last) = scenario.earlier.last() else {
        return;
    };
    let _ = writeln!(
        out,
        "the map changes: the grid above is stepped in from step {} on; before it",
        last.until + 1
    );
    let mut from = 1;
    for e in &scenario.earlier {
        let _ = writeln!(out, "steps {from} to {}:", e.until);
        let map = Scenario {
            cells: e.cells.clone(),
            learners: Vec::new(),
            expectations: Vec::new(),
            earlier: Vec::new(),
            ..scenario.clone()
        };
        grid(out, &map);
        from = e.until + 1;
    }
}

/// The scenario as text (see the module doc).
#[must_use]
pub fn show(scenario: &Scenario) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scenario: {}", visible(&scenario.name));
    if let Some(description) = &scenario.description {
        for line in description.lines() {
            let _ = writeln!(out, "  {}", visible(line));
        }
    }
    if let Some(explicit) = &scenario.explicit {
        states::states(&mut out, scenario, explicit);
        actions(&mut out, scenario);
        settings(&mut out, scenario);
        let _ = writeln!(out, "start: {}", states::start(scenario, explicit));
        return out;
    }
    let convention = match scenario.coords {
        Coords::RowCol => "cells are (row, col), row 0 at the top",
        Coords::XyFromBottom { .. } => "cells are (x, y), y 0 at the bottom",
    };
    let _ = writeln!(
        out,
        "\ngrid: {} x {}, {convention}",
        plural(scenario.rows, "row"),
        plural(scenario.cols, "column")
    );
    grid(&mut out, scenario);
    earlier_maps(&mut out, scenario);
    out.push_str("\nlegend:\n");
    legend(&mut out, scenario);

    actions(&mut out, scenario);
    let _ = writeln!(out, "dynamics: {}", dynamics(&scenario.dynamics));
    if let Some(wind) = &scenario.dynamics.wind {
        winds(&mut out, wind);
    }
    let _ = writeln!(out, "step reward: {}", reward(&scenario.step_reward));
    let bump = scenario.bump_reward.as_ref().map_or_else(
        || "as landing on the current cell".to_string(),
        |r| format!("{} (a move blocked by a wall or the edge)", reward(r)),
    );
    let _ = writeln!(out, "bump reward: {bump}");
    settings(&mut out, scenario);
    let _ = writeln!(out, "start: {}", start(scenario));
    out
}

/// The actions in order, with their indices.
fn actions(out: &mut String, scenario: &Scenario) {
    let names: Vec<String> = scenario
        .actions
        .iter()
        .enumerate()
        .map(|(i, a)| format!("{i} {}", visible(a.name())))
        .collect();
    let _ = writeln!(out, "\nactions: {}", names.join(", "));
}

/// The discount, the episode limit, and the sweep windows when the file declares them.
fn settings(out: &mut String, scenario: &Scenario) {
    let _ = writeln!(out, "discount: {}", compact(scenario.discount));
    let limit = scenario.episode_limit.map_or_else(
        || "none".to_string(),
        |l| format!("{l} steps (truncates, does not terminate)"),
    );
    let _ = writeln!(out, "episode limit: {limit}");
    let windows = scenario.sweep_windows;
    if windows.declared() {
        let first = windows.first.unwrap_or(crate::scenario::INTERIM_EPISODES);
        let last = windows
            .last
            .map_or_else(|| "the last half".to_string(), |k| format!("the last {k}"));
        let _ = writeln!(
            out,
            "sweep windows: the first {first} episodes (interim), {last} (asymptotic)"
        );
    }
}

/// The grid as written: single-character symbols side by side, longer ones in
/// right-aligned columns separated by a space.
fn grid(out: &mut String, scenario: &Scenario) {
    let symbol = |s: usize| scenario.tiles[scenario.cells[s]].symbol.as_str();
    let width = (0..scenario.cells.len())
        .map(|s| symbol(s).chars().count())
        .max()
        .unwrap_or(1);
    for row in 0..scenario.rows {
        out.push_str("  ");
        for col in 0..scenario.cols {
            let s = row * scenario.cols + col;
            if width == 1 {
                out.push_str(symbol(s));
            } else {
                if col > 0 {
                    out.push(' ');
                }
                out.push_str(&pad_left(symbol(s), width));
            }
        }
        out.push('\n');
    }
}

fn legend(out: &mut String, scenario: &Scenario) {
    let width = scenario
        .tiles
        .iter()
        .map(|t| t.symbol.chars().count())
        .max()
        .unwrap_or(1);
    for tile in &scenario.tiles {
        let what = tile_meaning(scenario.coords, tile);
        let _ = writeln!(out, "  {}  {what}", pad_right(&tile.symbol, width));
    }
}

/// What a tile is and what entering it pays, in words (the legend of `show`, the language
/// server's hover).
#[must_use]
pub fn tile_meaning(coords: Coords, tile: &Tile) -> String {
    let entry = match &tile.entry {
        EntryReward::Step => "entering pays the step reward".to_string(),
        EntryReward::Instead(r) => {
            format!("entering pays {} instead of the step reward", reward(r))
        }
        EntryReward::PlusStep(r) => {
            format!("entering pays the step reward plus {}", reward(r))
        }
    };
    match &tile.kind {
        TileKind::Floor => format!("floor; {entry}"),
        TileKind::Start => format!("start (floor an episode may start on); {entry}"),
        TileKind::Wall => {
            "wall: never entered, a move into it leaves the agent in place".to_string()
        }
        TileKind::Goal => format!("goal: ends the episode, a success; {entry}"),
        TileKind::Hole => format!("hole: ends the episode, a failure; {entry}"),
        TileKind::Cliff => {
            format!("cliff: {entry}, then back to a start cell (the episode goes on)")
        }
        TileKind::Teleport { to, reward: r } => format!(
            "teleport: every action pays {} and moves to {}; {entry}",
            reward(r),
            cell(coords, *to)
        ),
        TileKind::Exit { reward: r, success } => format!(
            "exit: only `exit` here, paying {} and ending the episode{}; {entry}",
            reward(r),
            if *success { ", a success" } else { "" }
        ),
    }
}

/// The slip table (and stay probability) in words.
fn dynamics(dynamics: &Dynamics) -> String {
    let slips = &dynamics.slips;
    let p = |slip: Slip| {
        slips
            .iter()
            .filter(|(s, _)| *s == slip)
            .map(|(_, p)| p)
            .sum::<f64>()
    };
    let only = |allowed: &[Slip]| slips.iter().all(|(s, _)| allowed.contains(s));
    let deterministic = only(&[Slip::Forward]);
    let words = if deterministic {
        "the intended move, always".to_string()
    } else if only(&[Slip::Forward, Slip::Left, Slip::Right])
        && (p(Slip::Left) - p(Slip::Right)).abs() < 1e-12
    {
        format!(
            "intended move with probability {}, each perpendicular move with {}",
            compact(p(Slip::Forward)),
            compact(p(Slip::Left))
        )
    } else {
        let parts: Vec<String> = slips
            .iter()
            .map(|(slip, p)| {
                let name = match slip {
                    Slip::Forward => "intended move",
                    Slip::Left => "turned left",
                    Slip::Right => "turned right",
                    Slip::Back => "reversed",
                    Slip::Stay => "stay",
                };
                format!("{name} {}", compact(*p))
            })
            .collect();
        format!("with probability: {}", parts.join(", "))
    };
    let mut text = format!("{}: {words}", declared(dynamics));
    if dynamics.stay_probability > 0.0 {
        let _ = write!(
            text,
            "; before that, stays in place with probability {}",
            compact(dynamics.stay_probability)
        );
    }
    text
}

fn winds(out: &mut String, wind: &Wind) {
    let line = |label: &str, (dir, strengths): &(Action, Vec<i64>)| {
        let list: Vec<String> = strengths.iter().map(i64::to_string).collect();
        format!(
            "wind: {} per {label} (of the {label} being left, added to the move): {}\n",
            dir.name(),
            list.join(" ")
        )
    };
    if let Some(column) = &wind.per_column {
        out.push_str(&line("column", column));
    }
    if let Some(row) = &wind.per_row {
        out.push_str(&line("row", row));
    }
    if wind.stochastic {
        out.push_str("wind is stochastic: a non-zero strength w is w - 1, w or w + 1, 1/3 each\n");
    }
}

fn start(scenario: &Scenario) -> String {
    let cells = &scenario.start.0;
    match cells.as_slice() {
        [] => "none".to_string(),
        [(c, _)] => cell(scenario.coords, *c),
        [(_, p0), ..] if cells.iter().all(|(_, p)| (p - p0).abs() < 1e-12) => {
            let list: Vec<String> = cells
                .iter()
                .map(|(c, _)| cell(scenario.coords, *c))
                .collect();
            format!("uniform over {} cells: {}", cells.len(), list.join(" "))
        }
        _ => {
            let list: Vec<String> = cells
                .iter()
                .map(|(c, p)| format!("{} {}", cell(scenario.coords, *c), compact(*p)))
                .collect();
            list.join(", ")
        }
    }
}

/// A reward in words: `-1`, `normal(mean -1, sd 2)`, `one of 0 (1/2), -10 (1/2)`.
fn reward(r: &Reward) -> String {
    match r {
        Reward::Constant(v) => compact(*v),
        Reward::Normal { mean, sd } => {
            format!("normal(mean {}, sd {})", compact(*mean), compact(*sd))
        }
        Reward::Choice(items) => {
            let list: Vec<String> = items
                .iter()
                .map(|(v, p)| format!("{} ({})", compact(*v), compact(*p)))
                .collect();
            format!("one of {}", list.join(", "))
        }
    }
}

/// How the dynamics were declared, as in the file: `deterministic`, `noise 0.2`,
/// `slippery, success rate 1/3`, or a slip table `forward 0.8, left 0.1, right 0.1`.
#[must_use]
pub fn declared(dynamics: &crate::scenario::Dynamics) -> String {
    use crate::scenario::Declared;
    match dynamics.declared {
        Declared::Deterministic => String::from("deterministic"),
        Declared::Noise(p) => format!("noise {}", compact(p)),
        Declared::Slippery { success_rate } => {
            format!("slippery, success rate {}", compact(success_rate))
        }
        Declared::Table => dynamics
            .slips
            .iter()
            .map(|(slip, p)| {
                let name = match slip {
                    Slip::Forward => "forward",
                    Slip::Left => "left",
                    Slip::Right => "right",
                    Slip::Back => "back",
                    Slip::Stay => "stay",
                };
                format!("{name} {}", compact(*p))
            })
            .collect::<Vec<_>>()
            .join(", "),
    }
}
