//! The mistakes of learner blocks (`check::learner`).

use super::Render;
use crate::ast::Span;
use crate::check::learner::MAX_RUNS;
use crate::diagnostic::{did_you_mean_or_list, suggest};
use crate::render::number::literal;
use crate::scenario::Algorithm;
use crate::vocab::{ExplorationName, LearnerSetting};

#[derive(Debug, Clone, PartialEq)]
pub enum LearnerError {
    /// A learner named `optimal`.
    ReservedName,
    /// A second learner of this name.
    DuplicateLearner {
        name: String,
        first: Span,
    },
    /// A second line of this setting in one block.
    DuplicateSetting {
        key: LearnerSetting,
        first: Span,
    },
    /// No `algorithm`, and the name is none.
    MissingAlgorithm {
        learner: String,
    },
    UnknownAlgorithm {
        name: String,
    },
    /// Words after the algorithm's name that are none of its options.
    UnknownOption {
        algorithm: Algorithm,
        name: String,
        words: String,
    },
    /// `exploration` or `policy step size` on an algorithm that does not read it.
    NotForAlgorithm {
        key: LearnerSetting,
        algorithm: &'static str,
    },
    UnknownExploration {
        name: String,
    },
    /// `epsilon-greedy` or `softmax` without its value.
    MissingValue {
        name: String,
        what: &'static str,
    },
    /// `greedy` or `uniform` with a value.
    TakesNoValue {
        name: String,
    },
    TooManyRuns {
        runs: u64,
    },
    NegativeSeed,
    EmptyRange {
        low: f64,
        high: f64,
    },
    TolerancePositive,
    /// `exploration optimistic R` without `until N tries`.
    MissingTries {
        name: String,
    },
    /// `until N tries` after an exploration other than `optimistic`.
    NotTries {
        name: String,
    },
    /// `traces` with a word other than `accumulating` or `replacing`.
    UnknownTraces {
        name: String,
    },
    /// A whole-number setting outside its range (`steps 0`).
    WholeOutOfRange {
        what: &'static str,
        low: i64,
        high: i64,
    },
    /// `A/(B + N)` whose first step size `A/(B + 1)` is above 1.
    CountStepAboveOne {
        a: f64,
        b: f64,
    },
    /// A schedule's value outside its range (`between 0 and 1`).
    OutOfRange {
        what: &'static str,
        words: &'static str,
        value: f64,
    },
}

impl Render for LearnerError {
    fn code(&self) -> &'static str {
        match self {
            LearnerError::ReservedName => "rlgrid::check::reserved_name",
            LearnerError::DuplicateLearner { .. } | LearnerError::DuplicateSetting { .. } => {
                "rlgrid::check::duplicate"
            }
            LearnerError::MissingAlgorithm { .. } => "rlgrid::check::missing_algorithm",
            LearnerError::UnknownAlgorithm { .. } => "rlgrid::check::unknown_algorithm",
            LearnerError::UnknownOption { .. } | LearnerError::UnknownTraces { .. } => {
                "rlgrid::check::unknown_option"
            }
            LearnerError::NotForAlgorithm { .. } | LearnerError::TakesNoValue { .. } => {
                "rlgrid::check::misplaced"
            }
            LearnerError::UnknownExploration { .. } => "rlgrid::check::unknown_exploration",
            LearnerError::MissingValue { .. } | LearnerError::MissingTries { .. } => {
                "rlgrid::check::missing_value"
            }
            LearnerError::NotTries { .. } => "rlgrid::check::misplaced",
            LearnerError::TooManyRuns { .. } => "rlgrid::check::limit",
            LearnerError::NegativeSeed
            | LearnerError::EmptyRange { .. }
            | LearnerError::TolerancePositive
            | LearnerError::OutOfRange { .. }
            | LearnerError::WholeOutOfRange { .. }
            | LearnerError::CountStepAboveOne { .. } => "rlgrid::check::out_of_range",
        }
    }

    fn message(&self) -> String {
        match self {
            LearnerError::ReservedName => {
                String::from("`optimal` is reserved for the value-iteration optimum")
            }
            LearnerError::DuplicateLearner { name, .. } => {
                format!("learner `{name}` is declared twice")
            }
            LearnerError::DuplicateSetting { key, .. } => {
                format!("`{}` is given twice", key.name())
            }
            LearnerError::MissingAlgorithm { learner } => {
                format!("learner `{learner}` has no `algorithm`")
            }
            LearnerError::UnknownAlgorithm { name } => format!("unknown algorithm `{name}`"),
            LearnerError::UnknownOption { name, words, .. } => {
                format!("`{name}` has no option `{words}`")
            }
            LearnerError::NotForAlgorithm { key, algorithm } => match key {
                LearnerSetting::Exploration => {
                    format!("`{algorithm}` explores through its own softmax policy")
                }
                LearnerSetting::PolicyStepSize => format!("`{algorithm}` has no policy parameters"),
                _ => format!("`{algorithm}` does not read `{}`", key.name()),
            },
            LearnerError::UnknownExploration { name } => format!("unknown exploration `{name}`"),
            LearnerError::MissingValue { name, what } => format!("`{name}` needs {what}"),
            LearnerError::TakesNoValue { name } => format!("`{name}` takes no value"),
            LearnerError::TooManyRuns { runs } => {
                format!("{runs} runs is more than the limit of {MAX_RUNS}")
            }
            LearnerError::NegativeSeed => String::from("a seed must not be negative"),
            LearnerError::EmptyRange { low, high } => {
                format!("the range {} to {} is empty", literal(*low), literal(*high))
            }
            LearnerError::TolerancePositive => String::from("a tolerance must be positive"),
            LearnerError::OutOfRange { what, words, value } => {
                format!("{what} must be {words}, not {}", literal(*value))
            }
            LearnerError::UnknownTraces { name } => format!("unknown traces `{name}`"),
            LearnerError::MissingTries { name } => {
                format!("`{name}` needs a number of tries after its value")
            }
            LearnerError::NotTries { name } => format!("`{name}` takes no `until N tries`"),
            LearnerError::WholeOutOfRange {
                what, low, high, ..
            } => format!("{what} must be a whole number from {low} to {high}"),
            LearnerError::CountStepAboveOne { a, b } => format!(
                "the step size `{}/({} + N)` is above 1 at the first visit",
                literal(*a),
                literal(*b)
            ),
        }
    }

    fn label(&self) -> Option<String> {
        let label = match self {
            LearnerError::UnknownAlgorithm { .. } => "not an algorithm",
            LearnerError::UnknownExploration { .. } => "not an exploration policy",
            LearnerError::OutOfRange { .. }
            | LearnerError::WholeOutOfRange { .. }
            | LearnerError::CountStepAboveOne { .. } => "out of range",
            LearnerError::UnknownTraces { .. } => "not a kind of trace",
            _ => return None,
        };
        Some(label.to_owned())
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            LearnerError::ReservedName => String::from("give the learner another name."),
            LearnerError::DuplicateLearner { .. } => {
                String::from("give every learner its own name.")
            }
            LearnerError::DuplicateSetting { key, .. } => format!("keep one `{}`.", key.name()),
            LearnerError::MissingAlgorithm { .. } => format!(
                "add a line `algorithm NAME` with one of {}.",
                Algorithm::names().map(|a| format!("`{a}`")).join(", ")
            ),
            LearnerError::UnknownAlgorithm { name } => match Algorithm::alias(name) {
                Some(ours) => format!("did you mean `{ours}`?"),
                None => did_you_mean_or_list(name, &Algorithm::names(), "the algorithms are"),
            },
            LearnerError::UnknownOption { algorithm, .. } => algorithm.options_help().to_owned(),
            LearnerError::NotForAlgorithm { key, .. } => String::from(match key {
                LearnerSetting::Exploration => {
                    "remove `exploration`; tune `policy step size` instead."
                }
                LearnerSetting::PolicyStepSize => {
                    "`policy step size` is for `reinforce` and `actor-critic`."
                }
                _ => return Some(format!("`{}` is read by {}.", key.name(), key.read_by())),
            }),
            LearnerError::UnknownExploration { name } => {
                match suggest(name, ExplorationName::ALL.map(ExplorationName::name)) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => String::from(
                        "exploration is `greedy`, `epsilon-greedy E`, `softmax T`, `uniform`, `ucb C` or `optimistic R until N tries`.",
                    ),
                }
            }
            LearnerError::MissingValue { name, .. } => {
                if ExplorationName::from_name(name) == Some(ExplorationName::Optimistic) {
                    String::from("write e.g. `exploration optimistic 1 until 5 tries`.")
                } else {
                    format!("write e.g. `exploration {name} 0.1`.")
                }
            }
            LearnerError::TakesNoValue { .. } => String::from("remove the value."),
            LearnerError::TooManyRuns { .. } => String::from(
                "use fewer runs; their curves are averaged, so a few hundred are plenty.",
            ),
            LearnerError::NegativeSeed => String::from("use a whole number from 0 up."),
            LearnerError::EmptyRange { .. } => {
                String::from("write the lower bound first: `uniform -0.01 0.01`.")
            }
            LearnerError::TolerancePositive => String::from("write e.g. `1e-6`."),
            LearnerError::OutOfRange { what, words, .. } => format!("{what} is a number {words}."),
            LearnerError::UnknownTraces { .. } => {
                String::from("write `traces accumulating` or `traces replacing`.")
            }
            LearnerError::MissingTries { .. } => {
                String::from("write e.g. `exploration optimistic 1 until 5 tries`.")
            }
            LearnerError::NotTries { .. } => String::from(
                "`until N tries` is for `exploration optimistic R until N tries` (AIMA's exploration function).",
            ),
            LearnerError::WholeOutOfRange { low, high, .. } => {
                format!("write a whole number from {low} to {high}.")
            }
            LearnerError::CountStepAboveOne { b, .. } => format!(
                "make A at most B + 1, e.g. `{}/({} + N)`, so that the first step size is at most 1.",
                literal(b + 1.0),
                literal(*b)
            ),
        })
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            LearnerError::DuplicateLearner { first, .. } => {
                vec![(*first, String::from("first declared here"))]
            }
            LearnerError::DuplicateSetting { first, .. } => {
                vec![(*first, String::from("first given here"))]
            }
            _ => Vec::new(),
        }
    }
}
