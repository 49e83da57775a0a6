//! The mistakes of sweeps (`check::sweep`) and of the expectations that name them.

use super::Render;
use crate::limits::MAX_SWEEP_POINTS;
use crate::render::number::literal;

#[derive(Debug, Clone, PartialEq)]
pub enum SweepError {
    /// `FROM to TO by STEP` with a step that is not positive.
    StepNotPositive { by: f64 },
    /// `FROM to TO by STEP` with TO below FROM.
    Backwards { from: f64, to: f64 },
    /// The step does not divide TO − FROM: `last` is the last point it reaches.
    DoesNotDivide { to: f64, by: f64, last: f64 },
    /// More points than [`MAX_SWEEP_POINTS`].
    TooManyPoints { points: u64 },
    /// A value listed twice.
    DuplicateValue { value: f64 },
    /// A second swept setting in one learner.
    SecondSweep { first: &'static str },
    /// A swept setting whose value is not a plain number here (`exploration greedy`).
    NotSweepable { setting: String },
    /// A subject `NAME[...]` where `NAME` is a learner that sweeps nothing.
    NotSwept { name: String },
    /// A subject `NAME[setting=value]` that names no point; `nearest` is the closest one.
    UnknownPoint { name: String, nearest: String },
    /// A swept learner named without a point, in a claim about one learner.
    NeedsPoint { name: String, example: String },
    /// `beats B at every SETTING` where a side sweeps another setting or other values.
    Mismatch { detail: String },
    /// `in at least P% of runs` on a claim about whole sweeps.
    WholeSweepInRuns,
}

impl Render for SweepError {
    fn code(&self) -> &'static str {
        match self {
            SweepError::StepNotPositive { .. }
            | SweepError::Backwards { .. }
            | SweepError::DoesNotDivide { .. }
            | SweepError::TooManyPoints { .. }
            | SweepError::DuplicateValue { .. } => "rlgrid::check::bad_sweep",
            SweepError::SecondSweep { .. } | SweepError::NotSweepable { .. } => {
                "rlgrid::check::misplaced_sweep"
            }
            SweepError::NotSwept { .. }
            | SweepError::UnknownPoint { .. }
            | SweepError::NeedsPoint { .. } => "rlgrid::check::unknown_point",
            SweepError::Mismatch { .. } | SweepError::WholeSweepInRuns => {
                "rlgrid::check::sweep_mismatch"
            }
        }
    }

    fn message(&self) -> String {
        match self {
            SweepError::StepNotPositive { by } => {
                format!("a sweep's step must be above 0, not {}", literal(*by))
            }
            SweepError::Backwards { from, to } => format!(
                "the sweep runs from {} down to {}",
                literal(*from),
                literal(*to)
            ),
            SweepError::DoesNotDivide { to, by, .. } => format!(
                "steps of {} do not reach {} exactly",
                literal(*by),
                literal(*to)
            ),
            SweepError::TooManyPoints { points } => {
                format!("the sweep has {points} points, more than {MAX_SWEEP_POINTS}")
            }
            SweepError::DuplicateValue { value } => {
                format!("the value {} is listed twice", literal(*value))
            }
            SweepError::SecondSweep { first } => {
                format!("this learner already sweeps `{first}`")
            }
            SweepError::NotSweepable { setting } => {
                format!("`{setting}` takes no value to sweep here")
            }
            SweepError::NotSwept { name } => format!("learner `{name}` sweeps no setting"),
            SweepError::UnknownPoint { name, .. } => format!("no sweep point is called `{name}`"),
            SweepError::NeedsPoint { name, .. } => {
                format!("learner `{name}` is a sweep, not one learner")
            }
            SweepError::Mismatch { detail } => format!("the sweeps cannot be compared: {detail}"),
            SweepError::WholeSweepInRuns => {
                String::from("a claim about whole sweeps is judged on the mean over runs")
            }
        }
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            SweepError::StepNotPositive { .. } | SweepError::Backwards { .. } => {
                String::from("write the sweep low to high: `0.1 to 1.0 by 0.1`.")
            }
            SweepError::DoesNotDivide { last, .. } => format!(
                "end the sweep on a multiple of the step, such as `to {}`.",
                literal(*last)
            ),
            SweepError::TooManyPoints { .. } => {
                String::from("take a larger step, or split the sweep into several files.")
            }
            SweepError::DuplicateValue { .. } => String::from("keep each value once."),
            SweepError::SecondSweep { .. } => String::from(
                "a learner sweeps one setting; declare a second learner for the other sweep.",
            ),
            SweepError::NotSweepable { .. } => String::from(
                "sweep a number: `step size 0.1 to 1.0 by 0.1`, `exploration epsilon-greedy 0.05, 0.1`, `lambda`, `steps` or `planning steps`.",
            ),
            SweepError::NotSwept { name } => format!("name the learner alone: `{name}`."),
            SweepError::UnknownPoint { nearest, .. } => format!("the nearest is `{nearest}`."),
            SweepError::NeedsPoint { example, .. } => format!(
                "name one point, like `{example}`, or compare whole sweeps with `beats ... at every ...`."
            ),
            SweepError::Mismatch { .. } => {
                String::from("both learners must sweep the same setting over the same values.")
            }
            SweepError::WholeSweepInRuns => String::from("remove `in at least P% of runs`."),
        })
    }
}
