//! The report of a predicting learner: the mean learned V beside the policy's exact
//! values, the RMS error curve and the final errors (`learn::predict`).

use super::{curve, grid, step_size, stop_reasons, widths};
use crate::learn::predict::PredictionResult;
use crate::model::Mdp;
use crate::render::describe::plural;
use crate::render::number::fixed;
use crate::report::LearnerReport;
use crate::scenario::{Learner, PredictMethod, Prediction, Scenario, TargetPolicy, Traces, Visit};

/// The prediction method as the report names it: `td(0)`, `4-step td`, `td(λ 0.8)`.
#[must_use]
pub fn method(m: PredictMethod) -> String {
    match m {
        PredictMethod::Td { steps: 1 } => String::from("td(0)"),
        PredictMethod::Td { steps } => format!("{steps}-step td"),
        PredictMethod::TdLambda {
            lambda,
            traces: Traces::Accumulating,
        } => format!("td(λ {})", fixed(lambda, 2)),
        PredictMethod::TdLambda {
            lambda,
            traces: Traces::Replacing,
        } => format!("td(λ {}, replacing traces)", fixed(lambda, 2)),
        PredictMethod::MonteCarlo {
            visit: Visit::First,
        } => String::from("monte-carlo first-visit"),
        PredictMethod::MonteCarlo {
            visit: Visit::Every,
        } => String::from("monte-carlo every-visit"),
    }
}

/// The policy predicted: `the random policy`, `the optimal policy, ε-soft 0.10`.
#[must_use]
pub fn target(p: &Prediction) -> String {
    let name = match &p.target {
        TargetPolicy::Random => String::from("the random policy"),
        TargetPolicy::Optimal => String::from("the optimal policy"),
        TargetPolicy::Declared { name, .. } => format!("the policy `{name}`"),
    };
    if p.epsilon_soft > 0.0 {
        format!("{name}, ε-soft {}", fixed(p.epsilon_soft, 2))
    } else {
        name
    }
}

pub(super) fn section(
    scenario: &Scenario,
    mdp: &Mdp,
    (learner, p): (&Learner, &Prediction),
    lr: &LearnerReport,
    result: &PredictionResult,
    options: &super::Options,
) -> Vec<String> {
    let r = &lr.result;
    let mut lines = vec![format!(
        "{} ({}, predicting {}, {}, {})",
        lr.name,
        method(p.method),
        target(p),
        step_size(&learner.step_size),
        plural(r.runs.len(), "run")
    )];
    // Arrows where the policy is one action (the optimum or a drawn policy, ε-soft or not).
    let arrows: Vec<Option<usize>> = match &p.target {
        TargetPolicy::Optimal => r.majority.policy.clone(),
        TargetPolicy::Random => vec![None; mdp.n_states],
        TargetPolicy::Declared { actions, .. } => actions.clone(),
    };
    let none = vec![None; mdp.n_states];
    let truth: Vec<f64> = result.truth.iter().map(|t| t.unwrap_or(0.0)).collect();
    let (width, color) = (options.width, options.color);
    lines.extend(grid::lines(scenario, mdp, &arrows, &r.mean_v, color, width));
    lines.extend(grid::lines(scenario, mdp, &none, &truth, color, width));
    lines.push(format!(
        "  values: mean V of {}, then the exact values of the policy",
        plural(r.runs.len(), "run")
    ));
    if result.truth.iter().any(Option::is_none) {
        lines.push(String::from(
            "  some states may loop forever under this policy: their value is undefined (drawn 0)",
        ));
    }
    lines.extend(curve::labelled(
        "  rms error per episode  ",
        &result.rms_error,
        width,
    ));
    let episodes = result.rms_error.len();
    let tail = (episodes / 10).max(1);
    let last = result.rms_error.iter().rev().take(tail);
    let tail_mean = last.clone().sum::<f64>() / tail.min(episodes).max(1) as f64;
    let rows = [
        (String::from("episodes"), episodes.to_string()),
        (String::from("steps"), r.total_steps.to_string()),
        (
            String::from("stopped"),
            stop_reasons(r.runs.iter().map(|run| run.stop)),
        ),
        (
            String::from("rms error, last episode"),
            result
                .rms_error
                .last()
                .map_or(String::from("none"), |e| fixed(*e, 4)),
        ),
        (format!("rms error, last {tail}"), fixed(tail_mean, 4)),
    ];
    let (lw, _) = widths(&rows);
    lines.extend(rows.iter().map(|(l, v)| format!("  {l:<lw$}  {v}")));
    lines
}
