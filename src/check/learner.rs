//! Checking learner blocks: names resolved, every setting in range, defaults filled in.
//!
//! The defaults are documented in `docs/learners.md`; change both together.

use std::collections::BTreeMap;

use super::Checker;
use super::settings::{bounded, count, integer, probability, probability_named};
use crate::ast::{LearnerBlock, ScheduleExpr, Setting, SettingValue, Span, Spanned};
use crate::diagnostic::{Diagnostic, did_you_mean_or_list, suggest};
use crate::render::number::literal;
use crate::scenario::{
    Algorithm, Exploration, InitialValues, Learner, Schedule, StepSize, StopRule, Visit,
};

pub const DEFAULT_EPSILON: f64 = 0.1;
pub const DEFAULT_STEP_SIZE: f64 = 0.1;
pub const DEFAULT_POLICY_STEP_SIZE: f64 = 0.1;
pub const DEFAULT_EPISODES: u64 = 500;
/// Replicates are capped so that a typo cannot ask for hours of work.
pub const MAX_RUNS: u64 = 100_000;
pub const DEFAULT_GOOD_ENOUGH_EVERY: u64 = 10;

const ALGORITHMS: [&str; 7] = [
    "q-learning",
    "sarsa",
    "expected-sarsa",
    "double-q",
    "monte-carlo",
    "reinforce",
    "actor-critic",
];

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
        if let Some(d) = super::names::name_problem(&block.name) {
            cx.error(d);
            continue;
        }
        if block.name.value == "optimal" {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::reserved_name",
                    "`optimal` is reserved for the value-iteration optimum",
                    block.name.span,
                )
                .with_help("give the learner another name."),
            );
            continue;
        }
        if let Some(&first) = declared.get(block.name.value.as_str()) {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::duplicate",
                    format!("learner `{}` is declared twice", block.name.value),
                    block.name.span,
                )
                .with_related(first, "first declared here")
                .with_help("give every learner its own name."),
            );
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
    let get = |key: &str| {
        block
            .settings
            .iter()
            .filter(|s| s.key.value == key)
            .collect::<Vec<_>>()
    };
    let one = |cx: &mut Checker, key: &'static str| -> Option<&Setting> {
        let found = get(key);
        for extra in found.iter().skip(1) {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::duplicate",
                    format!("`{key}` is given twice"),
                    extra.key.span,
                )
                .with_related(found[0].key.span, "first given here")
                .with_help(format!("keep one `{key}`.")),
            );
        }
        found.first().copied()
    };
    let algorithm = match one(cx, "algorithm") {
        Some(s) => check_algorithm(cx, s)?,
        None => match algorithm_by_name(&block.name.value) {
            Some(a) => a,
            None => {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::missing_algorithm",
                        format!("learner `{}` has no `algorithm`", block.name.value),
                        block.name.span,
                    )
                    .with_help(format!(
                        "add a line `algorithm NAME` with one of {}.",
                        ALGORITHMS.map(|a| format!("`{a}`")).join(", ")
                    )),
                );
                return None;
            }
        },
    };
    let policy_gradient = matches!(
        algorithm,
        Algorithm::Reinforce { .. } | Algorithm::ActorCritic
    );
    let exploration = match one(cx, "exploration") {
        Some(s) if policy_gradient => {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::misplaced",
                    format!(
                        "`{}` explores through its own softmax policy",
                        algorithm.name()
                    ),
                    s.key.span,
                )
                .with_help("remove `exploration`; tune `policy step size` instead."),
            );
            None
        }
        Some(s) => check_exploration(cx, s),
        None => Some(Exploration::EpsilonGreedy(Schedule::Constant(
            DEFAULT_EPSILON,
        ))),
    };
    let monte_carlo = matches!(algorithm, Algorithm::MonteCarlo { .. });
    let step_size = match one(cx, "step size") {
        Some(s) => match &s.value {
            SettingValue::SampleAverage(_) => Some(StepSize::SampleAverage),
            SettingValue::Schedule(e) => {
                schedule(cx, e, "a step size", Range::UnitOpenLeft).map(StepSize::Schedule)
            }
            _ => None,
        },
        None if monte_carlo => Some(StepSize::SampleAverage),
        None => Some(StepSize::Schedule(Schedule::Constant(DEFAULT_STEP_SIZE))),
    };
    let policy_step_size = match one(cx, "policy step size") {
        Some(s) if !policy_gradient => {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::misplaced",
                    format!("`{}` has no policy parameters", algorithm.name()),
                    s.key.span,
                )
                .with_help("`policy step size` is for `reinforce` and `actor-critic`."),
            );
            None
        }
        Some(s) => match &s.value {
            SettingValue::Schedule(e) => schedule(cx, e, "a policy step size", Range::Positive),
            _ => None,
        },
        None => Some(Schedule::Constant(DEFAULT_POLICY_STEP_SIZE)),
    };
    let own_discount = match one(cx, "discount") {
        Some(s) => constant(s).and_then(|n| {
            let v = probability_named(cx, n, "the learner's discount")?;
            Some(Some(v))
        }),
        None => Some(None),
    };
    let initial = match one(cx, "initial values") {
        Some(s) => check_initial(cx, s),
        None => Some(InitialValues::Constant(0.0)),
    };
    let episodes = match one(cx, "episodes") {
        Some(s) => constant(s).and_then(|n| count(cx, n, "the number of episodes")),
        None => Some(DEFAULT_EPISODES),
    };
    let runs = match one(cx, "runs") {
        Some(s) => constant(s).and_then(|n| {
            let v = count(cx, n, "the number of runs")?;
            if v > MAX_RUNS {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::limit",
                        format!("{v} runs is more than the limit of {MAX_RUNS}"),
                        n.span,
                    )
                    .with_help(
                        "use fewer runs; their curves are averaged, so a few hundred are plenty.",
                    ),
                );
                return None;
            }
            u32::try_from(v).ok()
        }),
        None => Some(1),
    };
    let seed = match one(cx, "seed") {
        Some(s) => constant(s).and_then(|n| {
            let v = integer(cx, n, "a seed")?;
            if v < 0 {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        "a seed must not be negative",
                        n.span,
                    )
                    .with_help("use a whole number from 0 up."),
                );
                return None;
            }
            u64::try_from(v).ok()
        }),
        None => Some(0),
    };
    let stop = match one(cx, "until") {
        Some(s) => check_until(cx, s),
        None => Some(StopRule::Episodes),
    };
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
    })
}

fn constant(s: &Setting) -> Option<&crate::ast::Number> {
    match &s.value {
        SettingValue::Schedule(ScheduleExpr::Constant(n)) => Some(n),
        _ => None,
    }
}

fn algorithm_by_name(name: &str) -> Option<Algorithm> {
    Some(match name {
        "q-learning" | "qlearning" | "q" => Algorithm::QLearning,
        "sarsa" => Algorithm::Sarsa,
        "expected-sarsa" => Algorithm::ExpectedSarsa,
        "double-q" | "double-q-learning" => Algorithm::DoubleQ,
        "monte-carlo" => Algorithm::MonteCarlo {
            visit: Visit::First,
        },
        "reinforce" => Algorithm::Reinforce { baseline: false },
        "actor-critic" => Algorithm::ActorCritic,
        _ => return None,
    })
}

/// Our name for an algorithm as textbooks and other tools write it (`REINFORCE`, `mc`).
fn algorithm_alias(name: &str) -> Option<&'static str> {
    let lower = name.to_lowercase().replace('_', "-");
    if let Some(ours) = ALGORITHMS.iter().find(|a| **a == lower) {
        return Some(ours);
    }
    Some(match lower.as_str() {
        "policy-gradient" | "pg" | "vpg" | "vanilla-policy-gradient" => "reinforce",
        "mc" | "montecarlo" | "mc-control" => "monte-carlo",
        "ac" | "a2c" | "actorcritic" => "actor-critic",
        "doubleq" => "double-q",
        "expectedsarsa" => "expected-sarsa",
        _ => return None,
    })
}

fn check_algorithm(cx: &mut Checker, s: &Setting) -> Option<Algorithm> {
    let SettingValue::Words(words) = &s.value else {
        return None;
    };
    let (name, rest) = words.split_first()?;
    let Some(mut algorithm) = algorithm_by_name(&name.value) else {
        let d = Diagnostic::error(
            "rlgrid::check::unknown_algorithm",
            format!("unknown algorithm `{}`", name.value),
            name.span,
        )
        .with_label("not an algorithm");
        cx.error(d.with_help(match algorithm_alias(&name.value) {
            Some(ours) => format!("did you mean `{ours}`?"),
            None => did_you_mean_or_list(&name.value, &ALGORITHMS, "the algorithms are"),
        }));
        return None;
    };
    let rest: Vec<&str> = rest.iter().map(|w| w.value.as_str()).collect();
    let ok = match (&mut algorithm, rest.as_slice()) {
        (_, []) => true,
        (Algorithm::MonteCarlo { visit }, ["first-visit"]) => {
            *visit = Visit::First;
            true
        }
        (Algorithm::MonteCarlo { visit }, ["every-visit"]) => {
            *visit = Visit::Every;
            true
        }
        (Algorithm::Reinforce { baseline }, ["with", "baseline"]) => {
            *baseline = true;
            true
        }
        _ => false,
    };
    if !ok {
        let span = words[1].span.join(words[words.len() - 1].span);
        let help = match algorithm {
            Algorithm::MonteCarlo { .. } => {
                "`monte-carlo` takes `first-visit` (the default) or `every-visit`."
            }
            Algorithm::Reinforce { .. } => "`reinforce` takes `with baseline`.",
            _ => "this algorithm takes no options.",
        };
        cx.error(
            Diagnostic::error(
                "rlgrid::check::unknown_option",
                format!("`{}` has no option `{}`", name.value, rest.join(" ")),
                span,
            )
            .with_help(help),
        );
        return None;
    }
    Some(algorithm)
}

fn check_exploration(cx: &mut Checker, s: &Setting) -> Option<Exploration> {
    let SettingValue::NamedSchedule(name, value) = &s.value else {
        return None;
    };
    let needs = |cx: &mut Checker, what: &str| {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::missing_value",
                format!("`{}` needs {what}", name.value),
                name.span,
            )
            .with_help(format!("write e.g. `exploration {} 0.1`.", name.value)),
        );
    };
    match name.value.as_str() {
        "greedy" | "uniform" | "random" => {
            if let Some(v) = value {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::misplaced",
                        format!("`{}` takes no value", name.value),
                        schedule_span(v),
                    )
                    .with_help("remove the value."),
                );
                return None;
            }
            Some(if name.value == "greedy" {
                Exploration::Greedy
            } else {
                Exploration::Uniform
            })
        }
        "epsilon-greedy" => match value {
            Some(v) => schedule(cx, v, "epsilon", Range::Unit).map(Exploration::EpsilonGreedy),
            None => {
                needs(cx, "an epsilon");
                None
            }
        },
        "softmax" | "boltzmann" => match value {
            Some(v) => schedule(cx, v, "a temperature", Range::Positive).map(Exploration::Softmax),
            None => {
                needs(cx, "a temperature");
                None
            }
        },
        other => {
            let names = ["greedy", "epsilon-greedy", "softmax", "uniform"];
            let d = Diagnostic::error(
                "rlgrid::check::unknown_exploration",
                format!("unknown exploration `{other}`"),
                name.span,
            )
            .with_label("not an exploration policy");
            cx.error(match suggest(other, names) {
                Some(s) => d.with_help(format!("did you mean `{s}`?")),
                None => d.with_help(
                    "exploration is `greedy`, `epsilon-greedy E`, `softmax T` or `uniform`.",
                ),
            });
            None
        }
    }
}

fn check_initial(cx: &mut Checker, s: &Setting) -> Option<InitialValues> {
    match &s.value {
        SettingValue::Uniform(low, high) => {
            let (l, h) = (bounded(cx, low, "a bound")?, bounded(cx, high, "a bound")?);
            if l >= h {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        format!("the range {} to {} is empty", literal(l), literal(h)),
                        low.span.join(high.span),
                    )
                    .with_help("write the lower bound first: `uniform -0.01 0.01`."),
                );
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
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        "a tolerance must be positive",
                        tolerance.span,
                    )
                    .with_help("write e.g. `1e-6`."),
                );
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
enum Range {
    /// [0, 1]
    Unit,
    /// (0, 1]
    UnitOpenLeft,
    /// (0, inf)
    Positive,
}

fn in_range(cx: &mut Checker, n: &Spanned<f64>, what: &str, range: Range) -> Option<f64> {
    let v = bounded(cx, n, what)?;
    let (ok, words) = match range {
        Range::Unit => ((0.0..=1.0).contains(&v), "between 0 and 1"),
        Range::UnitOpenLeft => (v > 0.0 && v <= 1.0, "above 0 and at most 1"),
        Range::Positive => (v > 0.0, "above 0"),
    };
    if !ok {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::out_of_range",
                format!("{what} must be {words}, not {}", literal(v)),
                n.span,
            )
            .with_label("out of range")
            .with_help(format!("{what} is a number {words}.")),
        );
        return None;
    }
    Some(v)
}

fn schedule(cx: &mut Checker, e: &ScheduleExpr, what: &str, range: Range) -> Option<Schedule> {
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
