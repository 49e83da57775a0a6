//! Checking the settings that parameterize the multi-step and planning algorithms
//! (`steps`, `lambda`, `traces`, `planning steps`, `kappa`, `theta`), which the checked
//! [`Algorithm`] carries, and the counted step sizes `A/(B + N)`.
//!
//! A setting the algorithm does not read is an error at its key; one it reads but the
//! block leaves out takes its default (`docs/learners.md`, "Settings").

use super::Checker;
use super::LearnerError;
use super::learner::{Range, constant, in_range, one};
use super::settings::{bounded, count, integer};
use crate::ast::{LearnerBlock, Number, Setting, SettingValue, Span, Spanned};
use crate::scenario::{Algorithm, Exploration, StepSize, Traces};
use crate::vocab::ExplorationName;
use crate::vocab::LearnerSetting as Key;

pub const DEFAULT_STEPS: u32 = 4;
pub const DEFAULT_LAMBDA: f64 = 0.9;
pub const DEFAULT_PLANNING_STEPS: u32 = 5;
pub const DEFAULT_KAPPA: f64 = 0.001;
pub const DEFAULT_THETA: f64 = 0.0001;
/// The most steps an n-step learner sums: its buffer holds them all.
pub const MAX_STEPS: i64 = 1000;
/// The most planning updates after one real step, so a typo cannot ask for hours.
pub const MAX_PLANNING_STEPS: i64 = 10_000;

/// `algorithm` with the parameters the block gives it. Each mistake is reported; the
/// caller sees them in the error count and keeps no learner.
pub(super) fn with_params(
    cx: &mut Checker,
    block: &LearnerBlock,
    algorithm: Algorithm,
) -> Algorithm {
    let mut given: Vec<(Key, &Setting)> = Vec::new();
    for key in [
        Key::Steps,
        Key::Lambda,
        Key::Traces,
        Key::PlanningSteps,
        Key::Kappa,
        Key::Theta,
    ] {
        let Some(s) = one(cx, block, key) else {
            continue;
        };
        if key.applies_to(&algorithm) {
            given.push((key, s));
        } else {
            let not_for = LearnerError::NotForAlgorithm {
                key,
                algorithm: algorithm.name(),
            };
            cx.report(not_for, s.key.span);
        }
    }
    let get = |key: Key| given.iter().find(|(k, _)| *k == key).map(|(_, s)| *s);
    let number = |cx: &mut Checker, key: Key, range: Range, default: f64| -> f64 {
        let what = match key {
            Key::Lambda => "`lambda`",
            Key::Kappa => "`kappa`",
            _ => "`theta`",
        };
        get(key)
            .and_then(constant)
            .map_or(Some(default), |n| in_range(cx, n, what, range))
            .unwrap_or(default)
    };
    let steps = |cx: &mut Checker, key: Key, low: i64, high: i64, default: u32| -> u32 {
        match get(key).and_then(constant) {
            Some(n) => {
                let what = match key {
                    Key::Steps => "`steps`",
                    _ => "`planning steps`",
                };
                whole(cx, n, what, low, high).unwrap_or(default)
            }
            None => default,
        }
    };
    match algorithm {
        Algorithm::NStepSarsa { .. } => Algorithm::NStepSarsa {
            steps: steps(cx, Key::Steps, 1, MAX_STEPS, DEFAULT_STEPS),
        },
        Algorithm::NStepExpectedSarsa { .. } => Algorithm::NStepExpectedSarsa {
            steps: steps(cx, Key::Steps, 1, MAX_STEPS, DEFAULT_STEPS),
        },
        Algorithm::SarsaLambda { .. } => Algorithm::SarsaLambda {
            lambda: number(cx, Key::Lambda, Range::Unit, DEFAULT_LAMBDA),
            traces: traces(cx, get(Key::Traces)),
        },
        Algorithm::WatkinsQ { .. } => Algorithm::WatkinsQ {
            lambda: number(cx, Key::Lambda, Range::Unit, DEFAULT_LAMBDA),
            traces: traces(cx, get(Key::Traces)),
        },
        Algorithm::DynaQ { .. } => Algorithm::DynaQ {
            planning: steps(
                cx,
                Key::PlanningSteps,
                0,
                MAX_PLANNING_STEPS,
                DEFAULT_PLANNING_STEPS,
            ),
        },
        Algorithm::DynaQPlus { .. } => Algorithm::DynaQPlus {
            planning: steps(
                cx,
                Key::PlanningSteps,
                0,
                MAX_PLANNING_STEPS,
                DEFAULT_PLANNING_STEPS,
            ),
            kappa: number(cx, Key::Kappa, Range::NonNegative, DEFAULT_KAPPA),
        },
        // Its values change only through planning updates, so it needs at least one.
        Algorithm::PrioritizedSweeping { .. } => Algorithm::PrioritizedSweeping {
            planning: steps(
                cx,
                Key::PlanningSteps,
                1,
                MAX_PLANNING_STEPS,
                DEFAULT_PLANNING_STEPS,
            ),
            theta: number(cx, Key::Theta, Range::NonNegative, DEFAULT_THETA),
        },
        other => other,
    }
}

/// A whole number from `low` to `high`.
pub(super) fn whole(
    cx: &mut Checker,
    n: &Number,
    what: &'static str,
    low: i64,
    high: i64,
) -> Option<u32> {
    let v = integer(cx, n, what)?;
    if !(low..=high).contains(&v) {
        let range = LearnerError::WholeOutOfRange { what, low, high };
        cx.report(range, n.span);
        return None;
    }
    u32::try_from(v).ok()
}

pub(super) fn traces(cx: &mut Checker, setting: Option<&Setting>) -> Traces {
    let Some(s) = setting else {
        return Traces::Accumulating;
    };
    let SettingValue::Words(words) = &s.value else {
        return Traces::Accumulating;
    };
    match words.as_slice() {
        [w] if w.value == "accumulating" => Traces::Accumulating,
        [w] if w.value == "replacing" => Traces::Replacing,
        _ => {
            let span = words.first().map_or(s.span, |w| w.span);
            let name = words.iter().map(|w| w.value.as_str()).collect::<Vec<_>>();
            let unknown = LearnerError::UnknownTraces {
                name: name.join(" "),
            };
            cx.report(unknown, span);
            Traces::Accumulating
        }
    }
}

/// `A/(B + N)`: A above 0, B at least 0, and the first step size `A/(B + 1)` at most 1.
pub(super) fn count_step(cx: &mut Checker, span: Span, a: &Number, b: &Number) -> Option<StepSize> {
    let a_v = in_range(cx, a, "the numerator of `A/(B + N)`", Range::Positive);
    let b_v = in_range(cx, b, "the offset of `A/(B + N)`", Range::NonNegative);
    let (a_v, b_v) = (a_v?, b_v?);
    if a_v > b_v + 1.0 {
        cx.report(LearnerError::CountStepAboveOne { a: a_v, b: b_v }, span);
        return None;
    }
    Some(StepSize::Count { a: a_v, b: b_v })
}

/// `exploration optimistic R until N tries`: R any number within the magnitude limit, N at
/// least 1; only `optimistic` takes `until N tries`.
pub(super) fn optimistic(
    cx: &mut Checker,
    name: &Spanned<String>,
    reward: &Number,
    tries: &Number,
) -> Option<Exploration> {
    if ExplorationName::from_name(&name.value) != Some(ExplorationName::Optimistic) {
        if ExplorationName::from_name(&name.value).is_none() {
            let unknown = LearnerError::UnknownExploration {
                name: name.value.clone(),
            };
            cx.report(unknown, name.span);
        } else {
            let name = name.value.clone();
            cx.report(
                LearnerError::NotTries { name },
                reward.span.join(tries.span),
            );
        }
        return None;
    }
    let reward = bounded(cx, reward, "an optimistic value");
    let tries = count(cx, tries, "the number of tries");
    Some(Exploration::Optimistic {
        reward: reward?,
        tries: tries?,
    })
}
