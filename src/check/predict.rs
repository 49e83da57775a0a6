//! Checking a predicting learner (`predict`, `steps`, `trace decay`): which policy it
//! evaluates and with which prediction method. A `td` learner must predict; a predicting
//! learner is `td` or `monte-carlo`, explores only as its policy does and stops only after
//! its episodes.

use super::Checker;
use super::error::PredictError;
use super::learner::one;
use super::settings::{count, probability_named};
use crate::ast::{LearnerBlock, ScheduleExpr, SettingValue};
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
    let steps = one(cx, block, Key::Steps);
    let decay = one(cx, block, Key::TraceDecay);
    let Some(predict) = predict else {
        if *algorithm == Algorithm::Td {
            cx.report(PredictError::MissingPolicy, block.name.span);
            return None;
        }
        if let Some(s) = steps.or(decay) {
            cx.report(PredictError::OnlyForTd { key: s.key.value }, s.key.span);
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
        Algorithm::MonteCarlo { visit } => {
            if let Some(s) = steps.or(decay) {
                cx.report(PredictError::OnlyForTd { key: s.key.value }, s.key.span);
                return None;
            }
            PredictMethod::MonteCarlo { visit: *visit }
        }
        Algorithm::Td => match (steps, decay) {
            (Some(_), Some(d)) => {
                cx.report(PredictError::StepsAndDecay, d.key.span);
                return None;
            }
            (Some(s), None) => {
                let n = number(s)?;
                let n = count(cx, n, "the number of steps")?;
                let steps = u32::try_from(n).ok().filter(|&n| n <= MAX_STEPS);
                let Some(steps) = steps else {
                    cx.report(PredictError::TooManySteps, s.span);
                    return None;
                };
                PredictMethod::Td { steps }
            }
            (None, Some(d)) => {
                let lambda = probability_named(cx, number(d)?, "the trace decay")?;
                PredictMethod::TdLambda { lambda }
            }
            (None, None) => PredictMethod::Td { steps: 1 },
        },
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
        _ => {
            let unknown = PredictError::UnknownPolicy {
                name: policy.value.clone(),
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

/// The most steps n-step TD may look ahead: the episode is kept whole anyway, so this
/// only keeps a typo from meaning Monte Carlo.
pub const MAX_STEPS: u32 = 1_000_000;

fn number(s: &crate::ast::Setting) -> Option<&crate::ast::Number> {
    match &s.value {
        SettingValue::Schedule(ScheduleExpr::Constant(n)) => Some(n),
        _ => None,
    }
}
