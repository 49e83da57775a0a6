//! Machine-readable output: the JSON of `rlscript solve --format json` (schema in
//! `docs/json.md`). Non-finite numbers (the value of a disallowed action) are `null`.

use serde_json::{Value, json};

use crate::model::Mdp;
use crate::plan::Solution;

fn number(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// `{"values": [...], "q": [[...]...], "policy": [...], "iterations": k, "residual": r}`,
/// states numbered as in `rlscript export`.
#[must_use]
pub fn solve_json(mdp: &Mdp, solution: &Solution) -> String {
    let n = mdp.n_actions;
    let value = json!({
        "values": solution.v.iter().map(|&v| number(v)).collect::<Vec<_>>(),
        "q": (0..mdp.n_states)
            .map(|s| (0..n).map(|a| number(solution.q[s * n + a])).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
        "policy": solution.policy.iter().map(|a| a.map(|a| mdp.actions[a].name())).collect::<Vec<_>>(),
        "iterations": solution.iterations,
        "residual": number(solution.residual),
        "converged": solution.converged,
        "diverged": solution.diverged,
    });
    value.to_string()
}
