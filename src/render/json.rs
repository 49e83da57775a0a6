//! Machine-readable output: the JSON of `run`, `solve` and `test` with `--format json`,
//! built from serde structs (schema [`SCHEMA`], every field documented in `docs/json.md`).
//!
//! Conventions: states are numbered row-major as in `rlscript export`; actions are named
//! (`"up"`); a number that is not finite (the `-inf` value of a disallowed action, the
//! `+inf` of an unbounded optimal return, listed in `unbounded`) or undefined (the
//! return of a policy that never ends) is `null`, since JSON has no infinity. Wall-clock time appears only as `train_seconds`.

mod run;
mod test;

pub use run::{run_json, run_value};
pub use test::{TestExpectation, TestFile, TestReport};

use serde::{Serialize, Serializer};

use crate::model::Mdp;
use crate::plan::Solution;

/// The version of the JSON layout; bumped when a field changes meaning or disappears.
pub const SCHEMA: u32 = 2;

/// An `f64` written as a JSON number, or `null` when it is not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_none()
        }
    }
}

fn nums(xs: &[f64]) -> Vec<Num> {
    xs.iter().copied().map(Num).collect()
}

/// `Q` as one row per state, one entry per action in declared order.
fn q_rows(mdp: &Mdp, q: &[f64]) -> Vec<Vec<Num>> {
    q.chunks(mdp.n_actions.max(1)).map(nums).collect()
}

/// The action name of each state's greedy action, `null` where there is no choice.
fn policy_names(mdp: &Mdp, policy: &[Option<usize>]) -> Vec<Option<&'static str>> {
    policy
        .iter()
        .map(|a| a.map(|a| mdp.actions[a].name()))
        .collect()
}

/// A value-iteration solution.
#[derive(Debug, Serialize)]
struct Solved {
    values: Vec<Num>,
    q: Vec<Vec<Num>>,
    policy: Vec<Option<&'static str>>,
    iterations: u64,
    residual: Num,
    converged: bool,
    /// Discount 1 and values that grow without bound (see `plan::value_iteration`).
    diverged: bool,
    /// The states whose optimal return is unbounded (their `values` are `null`); left
    /// out when there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    unbounded: Vec<usize>,
}

impl Solved {
    fn new(mdp: &Mdp, solution: &Solution) -> Solved {
        Solved {
            values: nums(&solution.v),
            q: q_rows(mdp, &solution.q),
            policy: policy_names(mdp, &solution.policy),
            iterations: solution.iterations,
            residual: Num(solution.residual),
            converged: solution.converged,
            diverged: solution.diverged,
            unbounded: solution.unbounded.as_ref().map_or_else(Vec::new, |u| {
                (0..u.states.len()).filter(|&s| u.states[s]).collect()
            }),
        }
    }
}

#[derive(Debug, Serialize)]
struct SolveJson {
    schema: u32,
    #[serde(flatten)]
    solved: Solved,
}

/// `rlscript solve --format json`: `{"schema": 1, "values": [...], "q": [[...]...],
/// "policy": [...], "iterations": k, "residual": r, "converged": b,
/// "diverged": b}`, and `"unbounded": [states]` when some are.
#[must_use]
pub fn solve_json(mdp: &Mdp, solution: &Solution) -> String {
    to_string(&SolveJson {
        schema: SCHEMA,
        solved: Solved::new(mdp, solution),
    })
}

/// Serialise; our structs hold only strings, numbers, bools and sequences, which
/// serde_json always writes, so the error case is unreachable and yields `null`.
fn to_string(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| String::from("null"))
}
