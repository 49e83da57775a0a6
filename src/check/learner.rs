//! Checking learner blocks: names resolved, every setting in range, defaults filled in.
//!
//! The defaults are documented in `docs/learners.md`; change both together.

use std::collections::BTreeMap;

use super::settings::{bounded, count, integer, probability, probability_named};
use super::{Checker, LearnerError};
use crate::ast::{LearnerBlock, ScheduleExpr, Setting, SettingValue, Span, Spanned};
use crate::scenario::{
    Algorithm, Exploration, InitialValues, Learner, Schedule, StepSize, StopRule,
};
use crate::vocab::{AlgorithmFamily, ExplorationName, LearnerSetting as Key};

pub const DEFAULT_EPSILON: f64 = 0.1;
pub const DEFAULT_STEP_SIZE: f64 = 0.1;
pub const DEFAULT_POLICY_STEP_SIZE: f64 = 0.1;
pub const DEFAULT_EPISODES: u64 = 500;
/// Replicates are capped so that a typo cannot ask for hours of work.
pub const MAX_RUNS: u64 = 100_000;
pub const DEFAULT_GOOD_ENOUGH_EVERY: u64 = 10;
pub use super::algorithm_params::{
    DEFAULT_KAPPA, DEFAULT_LAMBDA, DEFAULT_PLANNING_STEPS, DEFAULT_STEPS, DEFAULT_THETA,
};

/// The valid learners, and the names of those with a mistake in their block: they still
/// exist for the expectations, which must not add "no learner is called" to that mistake.
/// `scenario_discount` is the discount of a learner that sets none.
pub(super) fn check_learners(
    cx: &mut Checker,
    blocks: &[&LearnerBlock],
    scenario_discount: f64,
) -> (Vec<Learner>, Vec<String>) {
    let mut learners: Vec<Learner> = Vec::new();
    let mut invalid: Vec<String> = Vec::new();
    // The name span of each learner kept so far: a lookup per block keeps this n log n.
    let mut declared: BTreeMap<&str, Span> = BTreeMap::new();
    for block in blocks {
        if let Some(problem) = super::names::name_problem(&block.name) {
            cx.report(problem, block.name.span);
            continue;
        }
        if block.name.value == "optimal" {
            cx.report(LearnerError::ReservedName, block.name.span);
            continue;
        }
        if let Some(&first) = declared.get(block.name.value.as_str()) {
            let twice = LearnerError::DuplicateLearner {
                name: block.name.value.clone(),
                first,
            };
            cx.report(twice, block.name.span);
            continue;
        }
        if let Some(points) = super::sweep::expand(cx, block) {
            // A mistake of one point is that of every point (or of its value alone): the
            // points after it are not checked, so it is reported once.
            let valid = !points.is_empty()
                && points.into_iter().all(|(point, at, name)| {
                    let Some(mut learner) = check_learner(cx, &point, scenario_discount) else {
                        return false;
                    };
                    learner.name = name;
                    learner.point = Some(at);
                    learners.push(learner);
                    true
                });
            declared.insert(&block.name.value, block.name.span);
            if !valid {
                learners.retain(|l| l.point.as_ref().is_none_or(|p| p.of != block.name.value));
                invalid.push(block.name.value.clone());
            }
            continue;
        }
        match check_learner(cx, block, scenario_discount) {
            Some(learner) => {
                declared.insert(&block.name.value, learner.name_span);
                learners.push(learner);
            }
            None => invalid.push(block.name.value.clone()),
        }
    }
    (learners, invalid)
}

fn check_learner(
    cx: &mut Checker,
    block: &LearnerBlock,
    scenario_discount: f64,
) -> Option<Learner> {
    let errors_before = cx.errors.len();
    let algorithm = match one(cx, block, Key::Algorithm) {
        Some(s) => check_algorithm(cx, s)?,
        None => default_algorithm(cx, block)?,
    };
    let algorithm = super::algorithm_params::with_params(cx, block, algorithm);
    let exploration = exploration_of(cx, block, &algorithm);
    let step_size = step_size_of(cx, block, &algorithm);
    let policy_step_size = policy_step_size_of(cx, block, &algorithm);
    let own_discount = match one(cx, block, Key::Discount) {
        Some(s) => constant(s).and_then(|n| {
            let v = probability_named(cx, n, "the learner's discount")?;
            Some(Some(v))
        }),
        None => Some(None),
    };
    let initial = match one(cx, block, Key::InitialValues) {
        Some(s) => check_initial(cx, s),
        None => Some(InitialValues::Constant(0.0)),
    };
    let episodes = match one(cx, block, Key::Episodes) {
        Some(s) => constant(s).and_then(|n| count(cx, n, "the number of episodes")),
        None => Some(DEFAULT_EPISODES),
    };
    let runs = one(cx, block, Key::Runs).map_or(Some(1), |s| check_runs(cx, s));
    let seed = one(cx, block, Key::Seed).map_or(Some(0), |s| check_seed(cx, s));
    let stop = match one(cx, block, Key::Until) {
        Some(s) => check_until(cx, s),
        None => Some(StopRule::Episodes),
    };
    let prediction = super::predict::prediction_of(cx, block, &algorithm);
    if cx.errors.len() > errors_before {
        return None;
    }
    Some(Learner {
        name: block.name.value.clone(),
        name_span: block.name.span,
        algorithm,
        exploration: exploration.unwrap_or(Exploration::Greedy),
        step_size: step_size?,
        policy_step_size: policy_step_size?,
        discount: own_discount?.unwrap_or(scenario_discount),
        own_discount: own_discount?,
        initial: initial?,
        max_episodes: episodes?,
        stop: stop?,
        runs: runs?,
        seed: seed?,
        initial_entries: Vec::new(),
        experiences: Vec::new(),
        prediction: prediction?,
        point: None,
    })
}

/// The block's setting `key`, reporting every repeat of it.
pub(super) fn one<'b>(cx: &mut Checker, block: &'b LearnerBlock, key: Key) -> Option<&'b Setting> {
    let found: Vec<&Setting> = block
        .settings
        .iter()
        .filter(|s| s.key.value == key)
        .collect();
    for extra in found.iter().skip(1) {
        let first = found[0].key.span;
        cx.report(
            LearnerError::DuplicateSetting { key, first },
            extra.key.span,
        );
    }
    found.first().copied()
}

/// The algorithm a learner without `algorithm` gets from its name.
fn default_algorithm(cx: &mut Checker, block: &LearnerBlock) -> Option<Algorithm> {
    let found = Algorithm::from_name(&block.name.value);
    if found.is_none() {
        let learner = block.name.value.clone();
        cx.report(LearnerError::MissingAlgorithm { learner }, block.name.span);
    }
    found
}

fn exploration_of(
    cx: &mut Checker,
    block: &LearnerBlock,
    algorithm: &Algorithm,
) -> Option<Exploration> {
    let setting = one(cx, block, Key::Exploration);
    match setting {
        Some(s) if !Key::Exploration.applies_to(algorithm) => {
            let not_for = LearnerError::NotForAlgorithm {
                key: Key::Exploration,
                algorithm: algorithm.name(),
            };
            cx.report(not_for, s.key.span);
            None
        }
        Some(s) => check_exploration(cx, s),
        None => Some(Exploration::EpsilonGreedy(Schedule::Constant(
            DEFAULT_EPSILON,
        ))),
    }
}

fn step_size_of(cx: &mut Checker, block: &LearnerBlock, algorithm: &Algorithm) -> Option<StepSize> {
    let setting = one(cx, block, Key::StepSize);
    match setting {
        Some(s) => match &s.value {
            SettingValue::SampleAverage(_) => Some(StepSize::SampleAverage),
            SettingValue::CountStep(span, a, b) => {
                super::algorithm_params::count_step(cx, *span, a, b)
            }
            SettingValue::PowerStep(_, omega) => {
                in_range(cx, omega, "the power of `1/N^W`", Range::UnitOpenLeft)
                    .map(StepSize::Power)
            }
            SettingValue::Schedule(e) => {
                schedule(cx, e, "a step size", Range::UnitOpenLeft).map(StepSize::Schedule)
            }
            _ => None,
        },
        None if algorithm.family() == AlgorithmFamily::MonteCarlo => Some(StepSize::SampleAverage),
        None => Some(StepSize::Schedule(Schedule::Constant(DEFAULT_STEP_SIZE))),
    }
}

fn policy_step_size_of(
    cx: &mut Checker,
    block: &LearnerBlock,
    algorithm: &Algorithm,
) -> Option<Schedule> {
    let setting = one(cx, block, Key::PolicyStepSize);
    match setting {
        Some(s) if !Key::PolicyStepSize.applies_to(algorithm) => {
            let not_for = LearnerError::NotForAlgorithm {
                key: Key::PolicyStepSize,
                algorithm: algorithm.name(),
            };
            cx.report(not_for, s.key.span);
            None
        }
        Some(s) => match &s.value {
            SettingValue::Schedule(e) => schedule(cx, e, "a policy step size", Range::Positive),
            _ => None,
        },
        None => Some(Schedule::Constant(DEFAULT_POLICY_STEP_SIZE)),
    }
}

fn check_runs(cx: &mut Checker, s: &Setting) -> Option<u32> {
    let n = constant(s)?;
    let v = count(cx, n, "the number of runs")?;
    if v > MAX_RUNS {
        cx.report(LearnerError::TooManyRuns { runs: v }, n.span);
        return None;
    }
    u32::try_from(v).ok()
}

fn check_seed(cx: &mut Checker, s: &Setting) -> Option<u64> {
    let n = constant(s)?;
    let v = integer(cx, n, "a seed")?;
    if v < 0 {
        cx.report(LearnerError::NegativeSeed, n.span);
        return None;
    }
    u64::try_from(v).ok()
}

pub(super) fn constant(s: &Setting) -> Option<&crate::ast::Number> {
    match &s.value {
        SettingValue::Schedule(ScheduleExpr::Constant(n)) => Some(n),
        _ => None,
    }
}

fn check_algorithm(cx: &mut Checker, s: &Setting) -> Option<Algorithm> {
    let SettingValue::Words(words) = &s.value else {
        return None;
    };
    let (name, rest) = words.split_first()?;
    let Some(algorithm) = Algorithm::from_name(&name.value) else {
        let unknown = LearnerError::UnknownAlgorithm {
            name: name.value.clone(),
        };
        cx.report(unknown, name.span);
        return None;
    };
    let rest: Vec<&str> = rest.iter().map(|w| w.value.as_str()).collect();
    let with_options = algorithm.with_options(&rest);
    if with_options.is_none() {
        let span = words[1].span.join(words[words.len() - 1].span);
        let unknown = LearnerError::UnknownOption {
            algorithm,
            name: name.value.clone(),
            words: rest.join(" "),
        };
        cx.report(unknown, span);
    }
    with_options
}

fn check_exploration(cx: &mut Checker, s: &Setting) -> Option<Exploration> {
    if let SettingValue::NamedTries(name, reward, tries) = &s.value {
        return super::algorithm_params::optimistic(cx, name, reward, tries);
    }
    let SettingValue::NamedSchedule(name, value) = &s.value else {
        return None;
    };
    let Some(kind) = ExplorationName::from_name(&name.value) else {
        let unknown = LearnerError::UnknownExploration {
            name: name.value.clone(),
        };
        cx.report(unknown, name.span);
        return None;
    };
    match (kind, value) {
        (ExplorationName::Greedy | ExplorationName::Uniform, Some(v)) => {
            let name = name.value.clone();
            cx.report(LearnerError::TakesNoValue { name }, schedule_span(v));
            None
        }
        (ExplorationName::Greedy, None) => Some(Exploration::Greedy),
        (ExplorationName::Uniform, None) => Some(Exploration::Uniform),
        (ExplorationName::EpsilonGreedy, Some(v)) => {
            schedule(cx, v, "epsilon", Range::Unit).map(Exploration::EpsilonGreedy)
        }
        (ExplorationName::Softmax, Some(v)) => {
            schedule(cx, v, "a temperature", Range::Positive).map(Exploration::Softmax)
        }
        (ExplorationName::Ucb, Some(v)) => {
            schedule(cx, v, "the constant c of `ucb`", Range::NonNegative).map(Exploration::Ucb)
        }
        (ExplorationName::Optimistic, Some(v)) => {
            let name = name.value.clone();
            cx.report(LearnerError::MissingTries { name }, schedule_span(v));
            None
        }
        (
            ExplorationName::EpsilonGreedy
            | ExplorationName::Softmax
            | ExplorationName::Ucb
            | ExplorationName::Optimistic,
            None,
        ) => {
            let needs = LearnerError::MissingValue {
                name: name.value.clone(),
                // `value()` names what these two take.
                what: kind.value().unwrap_or_default(),
            };
            cx.report(needs, name.span);
            None
        }
    }
}

fn check_initial(cx: &mut Checker, s: &Setting) -> Option<InitialValues> {
    match &s.value {
        SettingValue::Uniform(low, high) => {
            let (l, h) = (bounded(cx, low, "a bound")?, bounded(cx, high, "a bound")?);
            if l >= h {
                let empty = LearnerError::EmptyRange { low: l, high: h };
                cx.report(empty, low.span.join(high.span));
                return None;
            }
            Some(InitialValues::Uniform { low: l, high: h })
        }
        _ => constant(s)
            .and_then(|n| bounded(cx, n, "an initial value"))
            .map(InitialValues::Constant),
    }
}

fn check_until(cx: &mut Checker, s: &Setting) -> Option<StopRule> {
    match &s.value {
        SettingValue::Converged {
            tolerance,
            episodes,
        } => {
            let tol = bounded(cx, tolerance, "a tolerance")?;
            if tol <= 0.0 {
                cx.report(LearnerError::TolerancePositive, tolerance.span);
                return None;
            }
            Some(StopRule::Converged {
                tolerance: tol,
                episodes: count(cx, episodes, "the number of episodes")?,
            })
        }
        SettingValue::GoodEnough { level, every } => Some(StopRule::GoodEnough {
            level: probability(cx, level)?,
            every: match every {
                Some(n) => count(cx, n, "the number of episodes")?,
                None => DEFAULT_GOOD_ENOUGH_EVERY,
            },
        }),
        SettingValue::StepBudget(n) => count(cx, n, "a step budget").map(StopRule::Steps),
        _ => None,
    }
}

#[derive(Clone, Copy)]
pub(super) enum Range {
    /// [0, 1]
    Unit,
    /// (0, 1]
    UnitOpenLeft,
    /// (0, inf)
    Positive,
    /// [0, inf)
    NonNegative,
}

pub(super) fn in_range(
    cx: &mut Checker,
    n: &Spanned<f64>,
    what: &'static str,
    range: Range,
) -> Option<f64> {
    let v = bounded(cx, n, what)?;
    let (ok, words) = match range {
        Range::Unit => ((0.0..=1.0).contains(&v), "between 0 and 1"),
        Range::UnitOpenLeft => (v > 0.0 && v <= 1.0, "above 0 and at most 1"),
        Range::Positive => (v > 0.0, "above 0"),
        Range::NonNegative => (v >= 0.0, "at least 0"),
    };
    if !ok {
        let value = v;
        cx.report(LearnerError::OutOfRange { what, words, value }, n.span);
        return None;
    }
    Some(v)
}

fn schedule(
    cx: &mut Checker,
    e: &ScheduleExpr,
    what: &'static str,
    range: Range,
) -> Option<Schedule> {
    match e {
        ScheduleExpr::Constant(n) => in_range(cx, n, what, range).map(Schedule::Constant),
        ScheduleExpr::Linear {
            from, to, episodes, ..
        } => {
            let from = in_range(cx, from, what, range);
            let to = in_range(cx, to, what, range);
            let episodes = count(cx, episodes, "the number of episodes");
            Some(Schedule::Linear {
                from: from?,
                to: to?,
                episodes: episodes?,
            })
        }
        ScheduleExpr::Exponential {
            from, rate, floor, ..
        } => {
            let from_v = in_range(cx, from, what, range);
            let rate_v = in_range(cx, rate, "a decay rate", Range::UnitOpenLeft);
            let floor_v = match floor {
                Some(f) => in_range(cx, f, what, range),
                None if matches!(range, Range::Unit) => Some(0.0),
                // A step size or temperature must stay above 0; the smallest positive float is
                // the documented floor when none is written.
                None => Some(f64::MIN_POSITIVE),
            };
            Some(Schedule::Exponential {
                from: from_v?,
                rate: rate_v?,
                floor: floor_v?,
            })
        }
    }
}

fn schedule_span(e: &ScheduleExpr) -> Span {
    match e {
        ScheduleExpr::Constant(n) => n.span,
        ScheduleExpr::Linear { span, .. } | ScheduleExpr::Exponential { span, .. } => *span,
    }
}
