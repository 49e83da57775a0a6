//! The mistakes of predicting learners (`check::predict`).

use super::Render;
use crate::vocab::LearnerSetting;

#[derive(Debug, Clone, PartialEq)]
pub enum PredictError {
    /// A `td` learner without `predict`.
    MissingPolicy,
    /// `predict` on a control algorithm.
    NotAPredictor { algorithm: &'static str },
    /// `predict` followed by something other than `random` or `optimal`.
    UnknownPolicy { name: String, declared: Vec<String> },
    /// Both `steps` and `lambda` on a `td` learner.
    StepsAndLambda,
    /// `traces` on a `td` learner without `lambda`: n-step TD has no traces.
    TracesWithoutLambda,
    /// `exploration` or `until` on a predicting learner.
    NotWhenPredicting { key: LearnerSetting },
    /// Declared Q entries or experiences on a predicting learner.
    EntriesWhenPredicting,
    /// `rms error` about a subject that predicts nothing.
    NoPrediction { learner: String },
    /// A `policy` block named `random` or `optimal`, which `predict` reads itself.
    BuiltInPolicyName { name: String },
    /// Two `policy` blocks of one name.
    DuplicatePolicy {
        name: String,
        first: crate::ast::Span,
    },
}

impl Render for PredictError {
    fn code(&self) -> &'static str {
        match self {
            PredictError::MissingPolicy => "rlgrid::check::missing_policy",
            PredictError::UnknownPolicy { .. } => "rlgrid::check::unknown_policy",
            PredictError::NoPrediction { .. } => "rlgrid::check::no_prediction",
            PredictError::BuiltInPolicyName { .. } | PredictError::DuplicatePolicy { .. } => {
                "rlgrid::check::policy_name"
            }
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
            PredictError::UnknownPolicy { name, .. } => format!("unknown policy `{name}`"),
            PredictError::StepsAndLambda => {
                String::from("`steps` and `lambda` are two different algorithms for `td`")
            }
            PredictError::TracesWithoutLambda => {
                String::from("`traces` is read by TD(λ), and this `td` learner has no `lambda`")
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
            PredictError::BuiltInPolicyName { name } => {
                format!("`{name}` is a built-in policy of `predict`, not a name to declare")
            }
            PredictError::DuplicatePolicy { name, .. } => {
                format!("the policy `{name}` is declared twice")
            }
        }
    }

    fn label(&self) -> Option<String> {
        Some(
            match self {
                PredictError::UnknownPolicy { .. } => "not a policy",
                PredictError::MissingPolicy => "this learner",
                PredictError::DuplicatePolicy { .. } => "declared again here",
                _ => return None,
            }
            .to_owned(),
        )
    }

    fn help(&self) -> Option<String> {
        if let PredictError::UnknownPolicy { declared, .. } = self {
            if !declared.is_empty() {
                let names: Vec<String> = declared.iter().map(|n| format!("`{n}`")).collect();
                return Some(format!(
                    "the policy is `random`, `optimal` or a drawn one: {}.",
                    names.join(", ")
                ));
            }
        }
        Some(String::from(match self {
            PredictError::MissingPolicy => {
                "add a line `predict random` or `predict optimal` (optionally `epsilon-soft E`)."
            }
            PredictError::NotAPredictor { .. } => {
                "prediction is `algorithm td` (with `steps N` or `lambda L`) or `algorithm monte-carlo`."
            }
            PredictError::UnknownPolicy { .. } => {
                "the policy is `random`, `optimal`, or one drawn in a `policy NAME { }` block, e.g. `predict optimal epsilon-soft 0.1`."
            }
            PredictError::StepsAndLambda => "keep `steps N` for n-step TD or `lambda L` for TD(λ).",
            PredictError::TracesWithoutLambda => {
                "add `lambda L` for TD(λ), or remove the `traces` line."
            }
            PredictError::NotWhenPredicting { .. } => "remove the line.",
            PredictError::EntriesWhenPredicting => {
                "remove the `Q(...)` and `experience` lines, or the `predict` line."
            }
            PredictError::NoPrediction { .. } => {
                "`rms error` is about a learner with a `predict` line; compare its values with `value at (r, c)` instead."
            }
            PredictError::BuiltInPolicyName { .. } => "give the drawn policy another name.",
            PredictError::DuplicatePolicy { .. } => {
                "rename one of them, or remove the one that is not meant."
            }
        }))
    }

    fn related(&self) -> Vec<(crate::ast::Span, String)> {
        match self {
            PredictError::DuplicatePolicy { first, .. } => {
                vec![(*first, String::from("first declared here"))]
            }
            _ => Vec::new(),
        }
    }
}
