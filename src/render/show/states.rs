//! `show` for a `states` file: the states by name, as the block declares them (start,
//! terminal, goal), each action with its outcomes, instead of the one-row grid the model
//! keeps inside.

use std::fmt::Write;

use super::{reward, visible};
use crate::render::number::compact;
use crate::scenario::{Cell, Explicit, ExplicitOutcome, Reward, Scenario, TileKind};

/// The states block in words: one line per state, then one per action of it.
pub(super) fn states(out: &mut String, scenario: &Scenario, explicit: &Explicit) {
    let names = &explicit.names;
    let _ = writeln!(
        out,
        "\nstates: {}, in the order the `states` block names them",
        names.len()
    );
    for (s, name) in names.iter().enumerate() {
        let kind = &scenario.tiles[scenario.cells[s]].kind;
        let flag = match kind {
            TileKind::Start => "  start",
            TileKind::Goal => "  goal: ends the episode, a success",
            TileKind::Hole => "  terminal: ends the episode",
            _ => "",
        };
        let _ = writeln!(out, "  {}{flag}", visible(name));
        for (a, outcomes) in explicit.moves[s].iter().enumerate() {
            if outcomes.is_empty() {
                continue;
            }
            let action = scenario.actions.get(a).map_or("?", |x| x.name());
            let _ = writeln!(
                out,
                "    {} -> {}",
                visible(action),
                outcome_list(names, outcomes)
            );
        }
    }
}

/// `B, reward 0` for one outcome; `0.8 B reward 1; 0.2 C reward 0` for several.
fn outcome_list(names: &[String], outcomes: &[ExplicitOutcome]) -> String {
    let name = |o: &ExplicitOutcome| names.get(o.next).map_or("?", String::as_str).to_owned();
    if let [one] = outcomes {
        return format!("{}, reward {}", visible(&name(one)), paid(one));
    }
    let list: Vec<String> = outcomes
        .iter()
        .map(|o| {
            format!(
                "{} {} reward {}",
                compact(o.prob),
                visible(&name(o)),
                paid(o)
            )
        })
        .collect();
    list.join("; ")
}

/// An outcome's reward: `normal(mean 0, sd 1)`, or with a drawn mean
/// `normal(mean drawn per run from normal(mean 0, sd 1), sd 1)`.
fn paid(o: &ExplicitOutcome) -> String {
    match (&o.drawn, &o.reward) {
        (Some(from), Reward::Normal { sd, .. }) => format!(
            "normal(mean drawn per run from {}, sd {})",
            reward(from),
            compact(*sd)
        ),
        _ => reward(&o.reward),
    }
}

/// The start states by name: `A`, `uniform over A, B`, or `A 0.75, B 0.25`.
pub(super) fn start(scenario: &Scenario, explicit: &Explicit) -> String {
    // State `s` is the cell `(0, s)` of the one-row grid.
    let name = |cell: &Cell| {
        explicit
            .names
            .get(cell.col)
            .map_or("?", String::as_str)
            .to_owned()
    };
    let cells = &scenario.start.0;
    match cells.as_slice() {
        [] => "none".to_string(),
        [(c, _)] => visible(&name(c)).into_owned(),
        [(_, p0), ..] if cells.iter().all(|(_, p)| (p - p0).abs() < 1e-12) => {
            let list: Vec<String> = cells
                .iter()
                .map(|(c, _)| visible(&name(c)).into_owned())
                .collect();
            format!("uniform over {}", list.join(", "))
        }
        _ => {
            let list: Vec<String> = cells
                .iter()
                .map(|(c, p)| format!("{} {}", visible(&name(c)), compact(*p)))
                .collect();
            list.join(", ")
        }
    }
}
