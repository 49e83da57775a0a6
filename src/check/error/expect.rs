//! The mistakes of `expect` statements (`check::expect`, `check::snapshot`).

use super::Render;
use crate::diagnostic::did_you_mean_or_list;
use crate::render::number::literal;

#[derive(Debug, Clone, PartialEq)]
pub enum ExpectError {
    /// No learner of this name; `known` are the subjects there are (`optimal` last).
    UnknownLearner {
        name: String,
        known: Vec<String>,
    },
    /// `in at least P% of runs` with P outside 0..=100.
    BadShare {
        percent: f64,
    },
    /// `in at least P% of runs` about the optimum.
    OptimumHasNoRuns,
    EmptyPolicy,
    /// An action asked about on a cell where none is taken.
    NoActionOn {
        symbol: String,
    },
    /// `path avoids X` where no tile is `X`.
    NoSuchTile {
        name: String,
    },
    NegativeTolerance,
    /// An action this scenario does not have; `actions` are the ones it has.
    NotAnAction {
        word: String,
        actions: Vec<String>,
    },
    BadPath {
        word: String,
    },
    PolicyShape {
        rows: usize,
        cols: usize,
        grid_rows: usize,
        grid_cols: usize,
    },
    /// A cell of hand-drawn art that is not an action here: `tile` is the symbol of a cell
    /// without a choice, `glyphs` the actions' glyphs.
    BadPolicyCell {
        token: String,
        tile: Option<String>,
        glyphs: Vec<char>,
    },
    /// A cell of a snapshot body that is no policy art at all.
    UnreadableSnapshotCell {
        token: String,
    },
    /// A window of episodes asked of the optimum.
    OptimumHasNoEpisodes,
    EmptyWindow {
        first: u64,
        last: u64,
    },
    WindowTooLong {
        last: u64,
        learner: String,
        episodes: u64,
    },
    /// The value of a wall cell.
    WallHasNoValue {
        symbol: String,
    },
    /// `episodes to converge` of the optimum.
    OptimumNotTrained,
    /// `episodes to converge` of a learner without a convergence rule.
    NoConvergenceRule {
        learner: String,
    },
    /// A cell of a `values snapshot` that is neither a number, `?` nor a tile symbol.
    BadValueCell {
        token: String,
    },
    /// A cell of a `path snapshot` that is neither an arrow, `?` nor a tile symbol.
    BadPathCell {
        token: String,
    },
    /// A line of a `metrics snapshot` that names no metric; `known` are the names.
    UnknownMetric {
        name: String,
        known: Vec<String>,
    },
    /// A line of a `metrics snapshot` that is not `NAME VALUE ± TOLERANCE` after its name:
    /// what was expected at the span.
    BadMetricLine {
        expected: &'static str,
    },
    /// A metric written twice in one `metrics snapshot`.
    DuplicateMetric {
        name: String,
    },
}

impl Render for ExpectError {
    fn code(&self) -> &'static str {
        match self {
            ExpectError::UnknownLearner { .. } => "rlgrid::check::unknown_learner",
            ExpectError::BadShare { .. }
            | ExpectError::NegativeTolerance
            | ExpectError::EmptyWindow { .. }
            | ExpectError::WindowTooLong { .. } => "rlgrid::check::out_of_range",
            ExpectError::OptimumHasNoRuns
            | ExpectError::OptimumHasNoEpisodes
            | ExpectError::OptimumNotTrained
            | ExpectError::NoConvergenceRule { .. } => "rlgrid::check::misplaced",
            ExpectError::EmptyPolicy => "rlgrid::check::empty_policy",
            ExpectError::NoActionOn { .. } | ExpectError::WallHasNoValue { .. } => {
                "rlgrid::check::not_a_state"
            }
            ExpectError::NoSuchTile { .. } => "rlgrid::check::unknown_tile",
            ExpectError::NotAnAction { .. } => "rlgrid::check::unknown_action",
            ExpectError::BadPath { .. } => "rlgrid::check::bad_path",
            ExpectError::PolicyShape { .. } => "rlgrid::check::policy_shape",
            ExpectError::BadPolicyCell { .. } | ExpectError::UnreadableSnapshotCell { .. } => {
                "rlgrid::check::bad_policy_cell"
            }
            ExpectError::BadValueCell { .. } => "rlgrid::check::bad_value_cell",
            ExpectError::BadPathCell { .. } => "rlgrid::check::bad_path_cell",
            ExpectError::UnknownMetric { .. } => "rlgrid::check::unknown_metric",
            ExpectError::BadMetricLine { .. } | ExpectError::DuplicateMetric { .. } => {
                "rlgrid::check::bad_metric_line"
            }
        }
    }

    fn message(&self) -> String {
        match self {
            ExpectError::UnknownLearner { name, .. } => format!("no learner is called `{name}`"),
            ExpectError::BadShare { percent } => {
                format!("{}% is not a share of runs", literal(*percent))
            }
            ExpectError::OptimumHasNoRuns => String::from("the optimum has no runs"),
            ExpectError::EmptyPolicy => String::from("the expected policy is empty"),
            ExpectError::NoActionOn { symbol } => {
                format!("no action is taken on a `{symbol}` tile")
            }
            ExpectError::NoSuchTile { name } => format!("no tile is `{name}`"),
            ExpectError::NegativeTolerance => String::from("a tolerance must not be negative"),
            ExpectError::NotAnAction { word, .. } => {
                format!("`{word}` is not an action of this scenario")
            }
            ExpectError::BadPath { word } => format!("`{word}` is not a move of this scenario"),
            ExpectError::BadValueCell { token } => format!("`{token}` is not a value"),
            ExpectError::BadPathCell { token } => format!("`{token}` is not a cell of a path"),
            ExpectError::UnknownMetric { name, .. } => format!("`{name}` is not a metric"),
            ExpectError::BadMetricLine { expected } => format!("expected {expected}"),
            ExpectError::DuplicateMetric { name } => format!("`{name}` is written twice"),
            ExpectError::PolicyShape {
                rows,
                cols,
                grid_rows,
                grid_cols,
            } => format!("the policy is {rows} x {cols}, the grid is {grid_rows} x {grid_cols}"),
            ExpectError::BadPolicyCell { token, .. }
            | ExpectError::UnreadableSnapshotCell { token } => {
                format!("`{token}` is not an action here")
            }
            ExpectError::OptimumHasNoEpisodes => {
                String::from("the optimum is not trained, so it has no episodes")
            }
            ExpectError::EmptyWindow { first, last } => {
                format!("episodes {first}..{last} is empty")
            }
            ExpectError::WindowTooLong {
                last,
                learner,
                episodes,
            } => {
                format!("the window reaches episode {last}, but `{learner}` trains for {episodes}")
            }
            ExpectError::WallHasNoValue { symbol } => {
                format!("a `{symbol}` tile is a wall: it has no value")
            }
            ExpectError::OptimumNotTrained => String::from("the optimum is not trained"),
            ExpectError::NoConvergenceRule { learner } => {
                format!("`{learner}` has no convergence rule to meet")
            }
        }
    }

    fn label(&self) -> Option<String> {
        let label = match self {
            ExpectError::UnknownLearner { .. } => "unknown learner",
            ExpectError::NoConvergenceRule { .. } => "never measured",
            _ => return None,
        };
        Some(label.to_owned())
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            ExpectError::UnknownLearner { name, known } => {
                let known: Vec<&str> = known.iter().map(String::as_str).collect();
                did_you_mean_or_list(name, &known, "expectations are about")
            }
            ExpectError::BadShare { .. } => String::from("write a percentage from 0% to 100%."),
            ExpectError::OptimumHasNoRuns => {
                String::from("`in at least P% of runs` is for learners.")
            }
            ExpectError::EmptyPolicy => String::from(
                "draw the policy as arrows, or write `policy snapshot { }` and run `rlscript test --update` to fill it in.",
            ),
            ExpectError::NoActionOn { .. } => String::from("pick a cell the agent can act in."),
            ExpectError::NoSuchTile { .. } => String::from(
                "name a tile kind such as `cliff` or `hole`, or a symbol of the legend.",
            ),
            ExpectError::NegativeTolerance => String::from("write e.g. `within 0.01`."),
            ExpectError::NotAnAction { word, actions } => {
                let actions: Vec<&str> = actions.iter().map(String::as_str).collect();
                did_you_mean_or_list(word, &actions, "the actions are")
            }
            ExpectError::BadPath { .. } => String::from(
                "write the path as arrows `^ > v <` (diagonals `↗ ↘ ↙ ↖`, `o` for stay), or as action names separated by spaces.",
            ),
            ExpectError::PolicyShape { .. } => {
                String::from("draw one arrow per cell, in rows and columns like the grid.")
            }
            ExpectError::BadPolicyCell {
                tile: Some(symbol), ..
            } => format!(
                "this cell is a `{symbol}` tile, where there is no choice: draw it as `{symbol}` or `?`."
            ),
            ExpectError::BadPolicyCell {
                tile: None, glyphs, ..
            } => format!(
                "draw the action as one of {} (or `?` for any).",
                glyphs
                    .iter()
                    .map(|g| format!("`{g}`"))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            ExpectError::UnreadableSnapshotCell { .. } => String::from(
                "draw an arrow, `?` for any action, or the tile's symbol where there is no choice; or empty the snapshot and run `rlscript test --update`.",
            ),
            ExpectError::BadValueCell { .. } => String::from(
                "write a number with the decimals it must hold to (`0.8100`), `?` for any value, or the tile's symbol where there is no choice; or empty the snapshot and run `rlscript test --update`.",
            ),
            ExpectError::BadPathCell { .. } => String::from(
                "draw an arrow where the path takes that action, the tile's symbol elsewhere; or empty the snapshot and run `rlscript test --update`.",
            ),
            ExpectError::UnknownMetric { name, known } => {
                let known: Vec<&str> = known.iter().map(String::as_str).collect();
                did_you_mean_or_list(name, &known, "the metrics are")
            }
            ExpectError::BadMetricLine { .. } => String::from(
                "write one metric a line, as `expected return -13.0000 ± 0.0001` (`+-` for `±`, `undefined` for a figure without a value).",
            ),
            ExpectError::DuplicateMetric { .. } => String::from("keep one line for each metric."),
            ExpectError::OptimumHasNoEpisodes => String::from("measure episodes of a learner."),
            ExpectError::EmptyWindow { .. } => {
                String::from("write the first episode first; episodes count from 1.")
            }
            ExpectError::WindowTooLong { .. } => {
                String::from("measure within the learner's episodes, or train it for more.")
            }
            ExpectError::WallHasNoValue { .. } => String::from("pick a cell the agent can be in."),
            ExpectError::OptimumNotTrained => {
                String::from("`episodes to converge` is about a learner.")
            }
            ExpectError::NoConvergenceRule { learner } => format!(
                "give `{learner}` a rule such as `until converged within 1e-6 for 100 episodes`."
            ),
        })
    }
}
