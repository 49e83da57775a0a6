//! The mistakes of predicting learners (`check::predict`).

use super::Render;
use crate::vocab::LearnerSetting;

#[derive(Debug, Clone, PartialEq)]
pub enum PredictError {
    /// A `td` learner without `predict`.
    MissingPolicy,
    /// `predict` on a control algorithm.
    NotAPredictor {
        algorithm: &'static str,
    },
    /// `predict` followed by something other than `random` or `optimal`.
    UnknownPolicy {
        name: String,
    },
    /// `steps` or `trace decay` on a learner that is not a predicting `td`.
    OnlyForTd {
        key: LearnerSetting,
    },
    /// Both `steps` and `trace decay`.
    StepsAndDecay,
    /// `exploration` or `until` on a predicting learner.
    NotWhenPredicting {
        key: LearnerSetting,
    },
    /// Declared Q entries or experiences on a predicting learner.
    EntriesWhenPredicting,
    TooManySteps,
    /// `rms error` about a subject that predicts nothing.
    NoPrediction {
        learner: String,
    },
}

impl Render for PredictError {
    fn code(&self) -> &'static str {
        match self {
            PredictError::MissingPolicy => "rlgrid::check::missing_policy",
            PredictError::UnknownPolicy { .. } => "rlgrid::check::unknown_policy",
            PredictError::TooManySteps => "rlgrid::check::out_of_range",
            PredictError::NoPrediction { .. } => "rlgrid::check::no_prediction",
            _ => "rlgrid::check::misplaced",
        }
    }

    fn message(&self) -> String {
        match self {
            PredictError::MissingPolicy => {
                String::from("`td` predicts the values of a given policy, and none is given")
            }
            PredictError::NotAPredictor { algorithm } => {
                format!("`{algorithm}` learns control; it cannot predict a given policy")
            }
            PredictError::UnknownPolicy { name } => format!("unknown policy `{name}`"),
            PredictError::OnlyForTd { key } => {
                format!("`{}` is for a predicting `td` learner", key.name())
            }
            PredictError::StepsAndDecay => {
                String::from("`steps` and `trace decay` are two different algorithms")
            }
            PredictError::NotWhenPredicting { key } => format!(
                "a predicting learner follows its `predict` policy; `{}` does not apply",
                key.name()
            ),
            PredictError::EntriesWhenPredicting => {
                String::from("a predicting learner learns state values from its own episodes")
            }
            PredictError::NoPrediction { learner } => {
                format!("`{learner}` predicts no policy's values, so it has no rms error")
            }
            PredictError::TooManySteps => format!(
                "n-step TD looks at most {} steps ahead",
                super::super::predict::MAX_STEPS
            ),
        }
    }

    fn label(&self) -> Option<String> {
        Some(
            match self {
                PredictError::UnknownPolicy { .. } => "not a policy",
                PredictError::MissingPolicy => "this learner",
                _ => return None,
            }
            .to_owned(),
        )
    }

    fn help(&self) -> Option<String> {
        Some(String::from(match self {
            PredictError::MissingPolicy => {
                "add a line `predict random` or `predict optimal` (optionally `epsilon-soft E`)."
            }
            PredictError::NotAPredictor { .. } => {
                "prediction is `algorithm td` (with `steps N` or `trace decay L`) or `algorithm monte-carlo`."
            }
            PredictError::UnknownPolicy { .. } => {
                "the policy is `random` or `optimal`, e.g. `predict optimal epsilon-soft 0.1`."
            }
            PredictError::OnlyForTd { .. } => {
                "add `algorithm td` and a `predict` line, or remove the setting."
            }
            PredictError::StepsAndDecay => {
                "keep `steps N` for n-step TD or `trace decay L` for TD(λ)."
            }
            PredictError::NotWhenPredicting { .. } => "remove the line.",
            PredictError::EntriesWhenPredicting => {
                "remove the `Q(...)` and `experience` lines, or the `predict` line."
            }
            PredictError::TooManySteps => {
                "use fewer steps; Monte Carlo is `algorithm monte-carlo`."
            }
            PredictError::NoPrediction { .. } => {
                "`rms error` is about a learner with a `predict` line; compare its values with `value at (r, c)` instead."
            }
        }))
    }
}
