//! Checking a predicting learner (`predict`, and for `td` the settings `steps`, `lambda`
//! and `traces` that the control learners share): which policy it evaluates and with which
//! prediction method. A `td` learner must predict; a predicting learner is `td` or
//! `monte-carlo`, explores only as its policy does and stops only after its episodes.
//! Whether `steps`, `lambda` and `traces` apply to the algorithm at all, and their repeats,
//! are checked once for every learner (`check::algorithm_params`).

use super::Checker;
use super::algorithm_params::{MAX_STEPS, traces, whole};
use super::error::PredictError;
use super::learner::{Range, constant, in_range, one};
use super::settings::probability_named;
use crate::ast::{LearnerBlock, Setting, SettingValue};
use crate::scenario::{Algorithm, PredictMethod, Prediction, TargetPolicy};
use crate::vocab::LearnerSetting as Key;

/// `Some(None)` for a learner that learns control, `Some(Some(_))` for one that predicts,
/// `None` after reporting a mistake.
pub(super) fn prediction_of(
    cx: &mut Checker,
    block: &LearnerBlock,
    algorithm: &Algorithm,
) -> Option<Option<Prediction>> {
    let predict = one(cx, block, Key::Predict);
    let Some(predict) = predict else {
        if *algorithm == Algorithm::Td {
            cx.report(PredictError::MissingPolicy, block.name.span);
            return None;
        }
        return Some(None);
    };
    let mut ok = true;
    for key in [Key::Exploration, Key::Until] {
        if let Some(s) = one(cx, block, key) {
            cx.report(PredictError::NotWhenPredicting { key }, s.key.span);
            ok = false;
        }
    }
    if let Some(e) = block.entries.first() {
        cx.report(PredictError::EntriesWhenPredicting, e.span);
        ok = false;
    }
    if let Some(e) = block.experiences.first() {
        cx.report(PredictError::EntriesWhenPredicting, e.span);
        ok = false;
    }
    let method = match algorithm {
        Algorithm::MonteCarlo { visit } => PredictMethod::MonteCarlo { visit: *visit },
        Algorithm::Td => td_method(cx, block)?,
        other => {
            let not = PredictError::NotAPredictor {
                algorithm: other.name(),
            };
            cx.report(not, predict.key.span);
            return None;
        }
    };
    let SettingValue::Predict {
        policy,
        epsilon_soft,
    } = &predict.value
    else {
        return None;
    };
    let target = match policy.value.as_str() {
        "random" => TargetPolicy::Random,
        "optimal" => TargetPolicy::Optimal,
        name if cx.policy_names.iter().any(|n| n == name) => TargetPolicy::Declared {
            name: name.to_owned(),
            actions: Vec::new(),
        },
        _ => {
            let unknown = PredictError::UnknownPolicy {
                name: policy.value.clone(),
                declared: cx.policy_names.clone(),
            };
            cx.report(unknown, policy.span);
            return None;
        }
    };
    let epsilon_soft = match epsilon_soft {
        Some(n) => probability_named(cx, n, "ε of an ε-soft policy")?,
        None => 0.0,
    };
    ok.then_some(Some(Prediction {
        method,
        target,
        epsilon_soft,
    }))
}

/// `rms error` is about a predicting learner: not the optimum, not a control learner.
pub(super) fn check_rms_subject(
    cx: &mut Checker,
    learners: &[crate::scenario::Learner],
    subject: crate::scenario::Subject,
    span: crate::ast::Span,
) -> Option<()> {
    let learner = match subject {
        crate::scenario::Subject::Optimal => None,
        crate::scenario::Subject::Learner(i) => Some(&learners[i]),
    };
    match learner {
        Some(l) if l.prediction.is_some() => Some(()),
        _ => {
            let name = learner.map_or_else(|| String::from("optimal"), |l| l.name.clone());
            cx.report(PredictError::NoPrediction { learner: name }, span);
            None
        }
    }
}

/// n-step TD (`steps N`, TD(0) without it) or TD(λ) (`lambda L`, with `traces`), from
/// the same settings and ranges as n-step SARSA and SARSA(λ).
fn td_method(cx: &mut Checker, block: &LearnerBlock) -> Option<PredictMethod> {
    let steps = first(block, Key::Steps);
    let lambda = first(block, Key::Lambda);
    let kind = first(block, Key::Traces);
    match (steps, lambda) {
        (Some(_), Some(l)) => {
            cx.report(PredictError::StepsAndLambda, l.key.span);
            None
        }
        (Some(s), None) => {
            if let Some(t) = kind {
                cx.report(PredictError::TracesWithoutLambda, t.key.span);
                return None;
            }
            let n = whole(cx, constant(s)?, "`steps`", 1, MAX_STEPS)?;
            Some(PredictMethod::Td { steps: n })
        }
        (None, Some(l)) => {
            let lambda = in_range(cx, constant(l)?, "`lambda`", Range::Unit)?;
            let errors = cx.errors.len();
            let traces = traces(cx, kind);
            (cx.errors.len() == errors).then_some(PredictMethod::TdLambda { lambda, traces })
        }
        (None, None) => {
            if let Some(t) = kind {
                cx.report(PredictError::TracesWithoutLambda, t.key.span);
                return None;
            }
            Some(PredictMethod::Td { steps: 1 })
        }
    }
}

/// The block's first `key`, its repeats being reported by `check::algorithm_params`.
fn first(block: &LearnerBlock, key: Key) -> Option<&Setting> {
    block.settings.iter().find(|s| s.key.value == key)
}
