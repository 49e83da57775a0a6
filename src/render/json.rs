//! Machine-readable output: the JSON of `run`, `solve` and `test` with `--format json`
//! (and the parts `run --partition` writes for `merge`, `partial`, whose numbers are exact),
//! built from serde structs (schema [`SCHEMA`], every field documented in `docs/json.md`).
//!
//! Conventions: states are numbered row-major as in `rlscript export`; actions are named
//! (`"up"`); a number that is not finite (the `-inf` value of a disallowed action, the
//! `+inf` of an unbounded optimal return, listed in `unbounded`) or undefined (the
//! return of a policy that never ends) is `null`, since JSON has no infinity. Wall-clock time appears only as `train_seconds`.

mod partial;
mod run;
mod test;

pub use partial::partial_json;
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

pub(crate) fn nums(xs: &[f64]) -> Vec<Num> {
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

/// A value-iteration solution, borrowed: serialised straight from the solution's
/// tables, so a million-state solve writes its JSON without a copy of them.
#[derive(Debug, Serialize)]
struct Solved<'a> {
    values: Nums<'a>,
    q: QRows<'a>,
    policy: PolicyNames<'a>,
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

impl Solved<'_> {
    fn new<'a>(mdp: &'a Mdp, solution: &'a Solution) -> Solved<'a> {
        Solved {
            values: Nums(&solution.v),
            q: QRows {
                q: &solution.q,
                n_actions: mdp.n_actions.max(1),
            },
            policy: PolicyNames {
                mdp,
                policy: &solution.policy,
            },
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

/// A slice of `f64` written as [`Num`]s.
#[derive(Debug)]
struct Nums<'a>(&'a [f64]);

impl Serialize for Nums<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().copied().map(Num))
    }
}

/// `Q` as one row per state, as [`q_rows`] gives it.
#[derive(Debug)]
struct QRows<'a> {
    q: &'a [f64],
    n_actions: usize,
}

impl Serialize for QRows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.q.chunks(self.n_actions).map(Nums))
    }
}

/// The greedy actions' names, as [`policy_names`] gives them.
#[derive(Debug)]
struct PolicyNames<'a> {
    mdp: &'a Mdp,
    policy: &'a [Option<usize>],
}

impl Serialize for PolicyNames<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(
            self.policy
                .iter()
                .map(|a| a.map(|a| self.mdp.actions[a].name())),
        )
    }
}

#[derive(Debug, Serialize)]
struct SolveJson<'a> {
    schema: u32,
    #[serde(flatten)]
    solved: Solved<'a>,
}

/// `rlscript solve --format json`: `{"schema": 1, "values": [...], "q": [[...]...],
/// "policy": [...], "iterations": k, "residual": r, "converged": b,
/// "diverged": b}`, and `"unbounded": [states]` when some are.
#[must_use]
pub fn solve_json(mdp: &Mdp, solution: &Solution) -> String {
    to_string(&solve_value(mdp, solution))
}

/// [`solve_json`] written to `out` as it is made (no string of the whole document),
/// byte for byte the same. Its only strings are action names, so it needs none of
/// `terminal::json_visible`'s escapes.
///
/// # Errors
/// The writer's error.
pub fn write_solve_json(
    out: impl std::io::Write,
    mdp: &Mdp,
    solution: &Solution,
) -> std::io::Result<()> {
    serde_json::to_writer(out, &solve_value(mdp, solution)).map_err(std::io::Error::from)
}

fn solve_value<'a>(mdp: &'a Mdp, solution: &'a Solution) -> SolveJson<'a> {
    SolveJson {
        schema: SCHEMA,
        solved: Solved::new(mdp, solution),
    }
}

/// Serialise; our structs hold only strings, numbers, bools and sequences, which
/// serde_json always writes, so the error case is unreachable and yields `null`.
fn to_string(value: &impl Serialize) -> String {
    serde_json::to_string(value).unwrap_or_else(|_| String::from("null"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::testkit::{self, Grid};
    use crate::plan::{Sweeps, value_iteration};

    #[test]
    fn streamed_solve_json_is_the_string_byte_for_byte() {
        // The small grid has walls and a goal (`null` Q rows, `null` policy entries);
        // the loop that pays forever gives `null` values and an `unbounded` list.
        let small = testkit::small();
        let looping = Grid {
            step: 1.0,
            ..Grid::new(&["S.#G"])
        }
        .build();
        for (mdp, discount) in [(&small, 0.9), (&looping, 1.0)] {
            let solution = value_iteration(mdp, discount, Sweeps::default());
            let mut streamed = Vec::new();
            write_solve_json(&mut streamed, mdp, &solution).expect("a Vec takes every write");
            let text = solve_json(mdp, &solution);
            assert!(text.contains("null"), "{text}");
            assert_eq!(String::from_utf8(streamed).expect("JSON is UTF-8"), text);
        }
        let solution = value_iteration(&looping, 1.0, Sweeps::default());
        assert!(solve_json(&looping, &solution).contains("\"unbounded\":["));
    }
}
