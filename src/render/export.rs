//! `export`: the compiled [`Mdp`] as JSON, laid out like Gymnasium's `env.unwrapped.P`.
//!
//! Takes a scenario and its model, gives one JSON document that Python's `json.load`
//! reads as is. Keys appear in this order (one key per line, one state per line in
//! `allowed` and `P`, so diffs stay readable and the text is stable):
//!
//! - `name`, `rows`, `cols`, `actions` (names in declared order: action index `a` is
//!   `actions[a]`), `n_states`, `n_actions`, `discount`, `episode_limit` (steps, or null);
//! - `initial`: `[[state, probability], ...]` sorted by state;
//! - `terminal`, `walls`: state lists;
//! - `allowed`: per state, the indices of the allowed actions;
//! - `P`: `P[s][a]` is a list of `[probability, next_state, reward, terminated]`, as in
//!   Gymnasium, with the differences that walls, terminal states and disallowed actions
//!   have empty lists and that outcomes leading to the same place with the same reward
//!   are merged (sum Gymnasium's duplicates to compare). A stochastic reward appears as
//!   its mean;
//! - only when some reward is stochastic: `reward_distributions` (`{"kind": "normal",
//!   "mean", "sd"}` or `{"kind": "choice", "values": [[value, probability], ...]}`) and
//!   `stochastic_rewards`: `[[state, action, outcome_index, distribution_index], ...]`
//!   pointing into `P` and `reward_distributions`.
//!
//! Numbers are JSON numbers written in their shortest round-trip form (`0.1`, `1.0`);
//! the checker keeps every reward and probability finite, and a non-finite value would
//! be written as `null` rather than break the document.

use std::fmt::Write;

use crate::model::{Mdp, Outcome};
use crate::scenario::{Reward, Scenario};

/// The model as a JSON document (see the module doc for the layout).
#[must_use]
pub fn export_json(scenario: &Scenario, mdp: &Mdp) -> String {
    let mut out = String::with_capacity(64 + mdp.outcomes.len() * 24 + mdp.n_states * 24);
    out.push_str("{\n");
    field(&mut out, "name", &string(&scenario.name));
    field(&mut out, "rows", &mdp.rows.to_string());
    field(&mut out, "cols", &mdp.cols.to_string());
    let names: Vec<String> = mdp.actions.iter().map(|a| string(a.name())).collect();
    field(&mut out, "actions", &format!("[{}]", names.join(", ")));
    field(&mut out, "n_states", &mdp.n_states.to_string());
    field(&mut out, "n_actions", &mdp.n_actions.to_string());
    let mut discount = String::new();
    number(&mut discount, mdp.discount);
    field(&mut out, "discount", &discount);
    let limit = mdp
        .episode_limit
        .map_or("null".to_string(), |l| l.to_string());
    field(&mut out, "episode_limit", &limit);

    let mut initial = String::from("[");
    for (i, &(s, p)) in mdp.initial.iter().enumerate() {
        if i > 0 {
            initial.push_str(", ");
        }
        let _ = write!(initial, "[{s}, ");
        number(&mut initial, p);
        initial.push(']');
    }
    initial.push(']');
    field(&mut out, "initial", &initial);
    field(&mut out, "terminal", &states(&mdp.terminal));
    field(&mut out, "walls", &states(&mdp.wall));

    out.push_str("  \"allowed\": [\n");
    for s in 0..mdp.n_states {
        out.push_str("    [");
        for (i, a) in mdp.allowed_actions(s).enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            let _ = write!(out, "{a}");
        }
        out.push(']');
        out.push_str(if s + 1 < mdp.n_states { ",\n" } else { "\n" });
    }
    out.push_str("  ],\n");

    out.push_str("  \"P\": [\n");
    for s in 0..mdp.n_states {
        out.push_str("    [");
        for a in 0..mdp.n_actions {
            if a > 0 {
                out.push_str(", ");
            }
            out.push('[');
            for (i, o) in mdp.outcomes(s, a).iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                out.push('[');
                number(&mut out, o.prob);
                let _ = write!(out, ", {}, ", o.next);
                number(&mut out, o.reward);
                out.push_str(if o.terminated { ", true]" } else { ", false]" });
            }
            out.push(']');
        }
        out.push(']');
        out.push_str(if s + 1 < mdp.n_states { ",\n" } else { "\n" });
    }
    out.push_str("  ]");

    if !mdp.reward_dists.is_empty() {
        out.push_str(",\n  \"reward_distributions\": [\n");
        for (i, dist) in mdp.reward_dists.iter().enumerate() {
            out.push_str("    ");
            distribution(&mut out, dist);
            out.push_str(if i + 1 < mdp.reward_dists.len() {
                ",\n"
            } else {
                "\n"
            });
        }
        out.push_str("  ],\n  \"stochastic_rewards\": [");
        let mut first = true;
        for s in 0..mdp.n_states {
            for a in 0..mdp.n_actions {
                for (i, o) in mdp.outcomes(s, a).iter().enumerate() {
                    if o.reward_dist == Outcome::CONSTANT_REWARD {
                        continue;
                    }
                    out.push_str(if first { "\n    " } else { ",\n    " });
                    first = false;
                    let _ = write!(out, "[{s}, {a}, {i}, {}]", o.reward_dist);
                }
            }
        }
        out.push_str("\n  ]");
    }
    out.push_str("\n}\n");
    out
}

/// One `"key": value,` line (every key but the last, `P` or the distributions).
fn field(out: &mut String, key: &str, value: &str) {
    let _ = writeln!(out, "  \"{key}\": {value},");
}

fn states(flags: &[bool]) -> String {
    let list: Vec<String> = flags
        .iter()
        .enumerate()
        .filter(|(_, f)| **f)
        .map(|(s, _)| s.to_string())
        .collect();
    format!("[{}]", list.join(", "))
}

fn string(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

/// A float as a JSON number in shortest round-trip form; `null` if not finite.
fn number(out: &mut String, x: f64) {
    match serde_json::Number::from_f64(x) {
        Some(n) => {
            let _ = write!(out, "{n}");
        }
        None => out.push_str("null"),
    }
}

fn distribution(out: &mut String, dist: &Reward) {
    match dist {
        Reward::Constant(r) => {
            out.push_str("{\"kind\": \"constant\", \"value\": ");
            number(out, *r);
            out.push('}');
        }
        Reward::Normal { mean, sd } => {
            out.push_str("{\"kind\": \"normal\", \"mean\": ");
            number(out, *mean);
            out.push_str(", \"sd\": ");
            number(out, *sd);
            out.push('}');
        }
        Reward::Choice(items) => {
            out.push_str("{\"kind\": \"choice\", \"values\": [");
            for (i, &(v, p)) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                out.push('[');
                number(out, v);
                out.push_str(", ");
                number(out, p);
                out.push(']');
            }
            out.push_str("]}");
        }
    }
}
