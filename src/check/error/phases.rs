//! The mistakes of a changing environment's later grids (`grid after N steps`,
//! `check::phases`).

use super::Render;
use crate::ast::Span;

#[derive(Debug, Clone, PartialEq)]
pub enum PhaseError {
    /// `grid after N steps` where N is not a whole number of at least 1.
    BadStep { value: f64 },
    /// A change step not after the one before it (`previous`, at `before`).
    NotIncreasing {
        step: u64,
        previous: u64,
        before: Span,
    },
    /// A later grid of another size than the first (`first`).
    OtherSize {
        rows: usize,
        cols: usize,
        first_rows: usize,
        first_cols: usize,
        first: Span,
    },
    /// A start tile of a later grid where the first grid has none, or none where it has
    /// one: every map starts episodes on the same cells.
    StartMoved { row: usize, col: usize },
    /// A cell of the start distribution that is a wall, goal or hole in this later grid.
    StartBlocked {
        row: usize,
        col: usize,
        kind: String,
    },
    /// A cell that is a CS188 exit in one map and not the same exit in another (an exit
    /// allows other actions than a move).
    ExitChanged { row: usize, col: usize },
    /// `cumulative reward` of the optimum, which takes no steps.
    CumulativeOfOptimum,
    /// `cumulative reward` of a learner that does not stop `until N steps`.
    NoStepBudget { learner: String },
    /// A step of `cumulative reward` that is not a whole number, past the learner's
    /// `steps`, or not a point of its curve (every `every` steps).
    BadCurveStep {
        step: f64,
        learner: String,
        steps: u64,
        every: u64,
    },
    /// `over steps A..B` with B not after A.
    EmptySteps { from: u64, to: u64 },
}

impl Render for PhaseError {
    fn code(&self) -> &'static str {
        match self {
            PhaseError::BadStep { .. } => "rlgrid::check::bad_change_step",
            PhaseError::NotIncreasing { .. } => "rlgrid::check::change_not_increasing",
            PhaseError::OtherSize { .. } => "rlgrid::check::change_size",
            PhaseError::StartMoved { .. } | PhaseError::StartBlocked { .. } => {
                "rlgrid::check::change_start"
            }
            PhaseError::ExitChanged { .. } => "rlgrid::check::change_exit",
            PhaseError::CumulativeOfOptimum
            | PhaseError::NoStepBudget { .. }
            | PhaseError::BadCurveStep { .. }
            | PhaseError::EmptySteps { .. } => "rlgrid::check::bad_cumulative",
        }
    }

    fn message(&self) -> String {
        match self {
            PhaseError::BadStep { value } => {
                format!("a map cannot change after {value} steps")
            }
            PhaseError::NotIncreasing { step, previous, .. } => format!(
                "this grid takes effect after {step} steps, not after the one before it ({previous} steps)"
            ),
            PhaseError::OtherSize {
                rows,
                cols,
                first_rows,
                first_cols,
                ..
            } => format!(
                "this grid is {rows} x {cols}, but the first grid is {first_rows} x {first_cols}"
            ),
            PhaseError::StartMoved { row, col } => {
                format!("the start tiles differ from the first grid's at ({row}, {col})")
            }
            PhaseError::StartBlocked { row, col, kind } => {
                format!("episodes start at ({row}, {col}), which is {kind} in this grid")
            }
            PhaseError::ExitChanged { row, col } => {
                format!("the exit at ({row}, {col}) differs from the first grid's")
            }
            PhaseError::CumulativeOfOptimum => {
                String::from("the optimum takes no steps to collect a cumulative reward")
            }
            PhaseError::NoStepBudget { learner } => {
                format!("`{learner}` does not record its cumulative reward")
            }
            PhaseError::BadCurveStep { step, learner, .. } => {
                format!("`{learner}` has no cumulative reward at step {step}")
            }
            PhaseError::EmptySteps { from, to } => {
                format!("steps {from}..{to} are empty: the second must come after the first")
            }
        }
    }

    fn label(&self) -> Option<String> {
        Some(match self {
            PhaseError::BadStep { .. } => String::from("not a whole number of steps of at least 1"),
            PhaseError::NotIncreasing { .. } => String::from("not later than the grid before"),
            PhaseError::OtherSize { .. } => String::from("another size"),
            PhaseError::StartMoved { .. } => String::from("start differs"),
            PhaseError::StartBlocked { .. } => String::from("an episode cannot start here"),
            PhaseError::ExitChanged { .. } => String::from("exit differs"),
            PhaseError::CumulativeOfOptimum => String::from("not a learner"),
            PhaseError::NoStepBudget { .. } => String::from("no `until N steps`"),
            PhaseError::BadCurveStep { .. } => String::from("not a point of the curve"),
            PhaseError::EmptySteps { .. } => String::from("empty"),
        })
    }

    fn help(&self) -> Option<String> {
        if let PhaseError::BadCurveStep { steps, every, .. } = self {
            return Some(if *every == 1 {
                format!("name a whole step from 0 to {steps}, the learner's `until {steps} steps`.")
            } else {
                format!(
                    "the curve is noted every {every} steps up to {steps}: name a multiple of {every}."
                )
            });
        }
        Some(String::from(match self {
            PhaseError::BadStep { .. } => {
                "write `grid after N steps {` with N a whole number: the map takes effect when a run has taken N steps."
            }
            PhaseError::NotIncreasing { .. } => {
                "list the later grids in the order they take effect, each after more steps than the one before."
            }
            PhaseError::OtherSize { .. } => {
                "every map of a changing environment has the size of the first grid: the cells are the same states."
            }
            PhaseError::StartMoved { .. } | PhaseError::StartBlocked { .. } => {
                "every map starts episodes on the same cells: keep the start tiles where the first grid has them, on cells an agent can stand on."
            }
            PhaseError::ExitChanged { .. } => {
                "an exit allows only `exit`, so it stays the same exit in every map: change walls and floors instead."
            }
            PhaseError::CumulativeOfOptimum => {
                "name a learner: `expect NAME cumulative reward at step N ...`."
            }
            PhaseError::NoStepBudget { .. } => {
                "a learner notes its cumulative reward when it runs a fixed number of steps: add `until N steps` to its block."
            }
            PhaseError::EmptySteps { .. } => {
                "write `over steps A..B` with A < B: the reward gained after step A up to step B."
            }
            PhaseError::BadCurveStep { .. } => "",
        }))
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            PhaseError::NotIncreasing { before, .. } => {
                vec![(*before, String::from("the grid before"))]
            }
            PhaseError::OtherSize {
                first_rows,
                first_cols,
                first,
                ..
            } => vec![(*first, format!("{first_rows} x {first_cols}"))],
            _ => Vec::new(),
        }
    }
}
