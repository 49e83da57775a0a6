//! The states table of the text report for a file of named states (a `states` block has no
//! map to draw): one line per state, its name, its value and its greedy action.

use crate::model::Mdp;
use crate::render::number::fixed;
use crate::scenario::{Explicit, Scenario};

/// States beyond this many are summarised instead of listed.
const MAX_LISTED: usize = 60;

/// The table: `name  value  action`, `?` after the action in the states `marked` (no
/// action has more than half of the runs), `terminal` or `goal` for a state without one.
#[must_use]
pub fn lines(
    scenario: &Scenario,
    explicit: &Explicit,
    mdp: &Mdp,
    policy: &[Option<usize>],
    marked: &[bool],
    v: &[f64],
) -> Vec<String> {
    if explicit.names.len() > MAX_LISTED {
        return vec![format!(
            "  ({} states: too many to list; use --format json)",
            explicit.names.len()
        )];
    }
    let rows: Vec<[String; 3]> = explicit
        .names
        .iter()
        .enumerate()
        .map(|(s, name)| {
            let symbol = &scenario.tiles[scenario.cells[s]].symbol;
            let value = if mdp.terminal[s] {
                String::from(".")
            } else {
                v.get(s).map_or(String::from("?"), |&x| fixed(x, 2))
            };
            let action = match policy.get(s).copied().flatten() {
                _ if mdp.terminal[s] => symbol.clone(),
                Some(a) if marked.get(s).copied().unwrap_or(false) => {
                    format!("{} ?", mdp.actions[a].name())
                }
                Some(a) => mdp.actions[a].name().to_owned(),
                None => String::from("?"),
            };
            [name.clone(), value, action]
        })
        .collect();
    let header = [
        String::from("state"),
        String::from("value"),
        String::from("action"),
    ];
    let width = |i: usize| {
        rows.iter()
            .chain([&header])
            .map(|r| r[i].chars().count())
            .max()
            .unwrap_or(0)
    };
    let (w0, w1) = (width(0), width(1));
    std::iter::once(&header)
        .chain(&rows)
        .map(|[name, value, action]| format!("  {name:<w0$}  {value:>w1$}  {action}"))
        .map(|line| line.trim_end().to_owned())
        .collect()
}
