//! The words the language server offers and explains. Learner settings, algorithms,
//! explorations and tile kinds are the core's ([`crate::vocab`]: each knows its name and its
//! one line); here they are only laid out as hover text. The top-level statements and the
//! expectation forms have no vocabulary type in the core (the grammar and the checker spell
//! them where they read them), so their table is kept here, following `docs/language.md`.

use crate::scenario::Algorithm;
use crate::vocab::{ExplorationName, LearnerSetting, TileKindName};

/// A statement with what it means and, when it may be left out, its default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Entry {
    /// As written in a file.
    pub name: &'static str,
    /// One line.
    pub meaning: &'static str,
    pub default: Option<&'static str>,
}

const fn entry(name: &'static str, meaning: &'static str, default: Option<&'static str>) -> Entry {
    Entry {
        name,
        meaning,
        default,
    }
}

/// The statements of the top level, by their first words.
pub(crate) const STATEMENTS: &[Entry] = &[
    entry(
        "scenario",
        "the scenario's name, a quoted string",
        Some("the file's name"),
    ),
    entry(
        "description",
        "a line about the scenario, a quoted string",
        None,
    ),
    entry(
        "grid",
        "the map: one row of cells per line, row 0 at the top",
        None,
    ),
    entry(
        "policy",
        "a named policy drawn as arrows, one per cell, for `predict NAME`",
        None,
    ),
    entry(
        "tiles",
        "the legend: one `SYMBOL KIND [reward R]` per line",
        None,
    ),
    entry(
        "legend",
        "a built-in legend: `frozen-lake` or `cs188`",
        None,
    ),
    entry(
        "start",
        "the start distribution: `(row, col) probability` per line",
        Some("uniform over the `start` tiles"),
    ),
    entry("step reward", "paid for every move", Some("0")),
    entry(
        "bump reward",
        "paid for a move blocked by a wall or the edge",
        Some("what landing on the current tile pays"),
    ),
    entry(
        "actions",
        "the actions, in order: names, or `compass`, `king`",
        Some("`up right down left`"),
    ),
    entry(
        "dynamics",
        "`deterministic`, `noise P`, `slippery [success rate P]` or a slip table",
        Some("`deterministic`"),
    ),
    entry(
        "stay probability",
        "the probability that a move leaves the agent in place",
        Some("0"),
    ),
    entry(
        "wind",
        "`wind DIRECTION per column|row STRENGTHS [stochastic]`: cells pushed per move",
        None,
    ),
    entry(
        "discount",
        "γ, the weight of the next step's value, in [0, 1]",
        Some("1"),
    ),
    entry(
        "episode limit",
        "`episode limit N steps`: episodes are cut (not ended) after N steps",
        None,
    ),
    // sweeps (issue #15)
    entry(
        "sweep windows",
        "`sweep windows first K last K`: the episodes a sweep table's interim and asymptotic figures average",
        Some("`first 100`, and the last half of each point's episodes"),
    ),
    entry(
        "learner",
        "`learner NAME {`: a learner and its settings",
        None,
    ),
    entry(
        "expect",
        "`expect SUBJECT CLAIM`: what a learner (or `optimal`) must achieve",
        None,
    ),
    // trace (issue #13)
    entry(
        "cells",
        "`cells (x, y) from bottom left`: how the file names its cells",
        Some("`(row, col)` from the top left"),
    ),
];

/// The claims after `expect SUBJECT`, as inserted.
pub(crate) const EXPECTATIONS: &[&str] = &[
    "policy is optimal",
    "policy snapshot { }",
    "values snapshot { }",
    "path snapshot { }",
    "metrics snapshot { }",
    "path reaches goal",
    "path length <= ",
    "path avoids ",
    "path is \"\"",
    "action at (0, 0) is ",
    "mean return over last 100 episodes > ",
    "mean length over last 100 episodes < ",
    "success rate over last 100 episodes >= ",
    "success probability >= ",
    "expected return >= ",
    "value at (0, 0) == ",
    "episodes to converge <= ",
    "gap to optimum <= ",
];

/// The hover text of a statement: its words, its line and its default.
pub(crate) fn statement(e: &Entry) -> String {
    card(
        e.name,
        "statement",
        e.meaning,
        e.default.map(|d| format!("default: {d}")),
    )
}

/// The hover text of a learner setting: what it means, the values it takes, its default.
pub(crate) fn setting(s: LearnerSetting) -> String {
    let values = format!("values: {}", s.range());
    let default = format!("default: {}", s.default_value());
    card(s.name(), "learner setting", s.meaning(), [values, default])
}

/// The hover text of an algorithm: its update rule and its options.
pub(crate) fn algorithm(a: &Algorithm) -> String {
    let options = a.options_help().to_owned();
    card(a.name(), "algorithm", a.update_rule(), Some(options))
}

/// The hover text of an exploration: its rule and the value it takes.
pub(crate) fn exploration(e: ExplorationName) -> String {
    let takes = e.value().unwrap_or("no value");
    let value = format!("`{}` takes {takes}.", e.name());
    card(e.name(), "exploration", e.rule(), Some(value))
}

/// The hover text of a tile kind: what it does.
pub(crate) fn tile_kind(k: TileKindName) -> String {
    card(k.name(), "tile kind", k.meaning(), None)
}

/// A word in bold with what it is, its line, then one paragraph for each note.
fn card(name: &str, what: &str, meaning: &str, notes: impl IntoIterator<Item = String>) -> String {
    let mut text = format!("**{name}** ({what})\n\n{meaning}");
    for note in notes {
        text.push_str("\n\n");
        text.push_str(&note);
    }
    text
}
