//! The mistakes of a `states` block (`check::states`) and of the places expectations name
//! in it.

use super::Render;
use crate::ast::Span;
use crate::diagnostic::did_you_mean_or_list;
use crate::render::number::literal;

#[derive(Debug, Clone, PartialEq)]
pub enum StatesError {
    /// A file with both `grid` and `states`.
    GridAndStates { grid: Span },
    /// `states { }` with no state.
    NoStates,
    /// A state declared on two lines.
    DuplicateState { name: String, first: Span },
    /// The same action of a state written twice.
    DuplicateAction {
        state: String,
        action: String,
        first: Span,
    },
    /// A flag written twice on one line, or `terminal` with `goal`.
    DuplicateFlag { flag: &'static str },
    /// An outcome's next state that no line declares.
    /// `known` lists the states for the help; empty past the first few unknown names, so
    /// that many of them do not each copy and scan a long list.
    UnknownState {
        name: String,
        known: std::sync::Arc<[String]>,
    },
    /// An action of a terminal state.
    ActionOfTerminal { state: String, declared: Span },
    /// A start state that is terminal.
    StartTerminal { state: String },
    /// A non-terminal state without actions.
    NoActions { state: String },
    /// No `start` flag in the block.
    NoStart,
    /// Some start states with a probability and some without.
    MixedStart,
    /// Several outcomes, one without its probability.
    MissingProbability,
    /// The same next state and reward twice in one action's outcomes.
    DuplicateOutcome { name: String },
    /// Outcome probabilities (`outcomes`) or start probabilities that do not sum to 1.
    Sum { total: f64, start: bool },
    /// More distinct action names than the model's action masks hold.
    TooManyActions { count: usize, max: usize },
    /// This process has kept as many bytes of distinct action names as it keeps.
    TooManyNames { bytes: usize },
    /// A state no start can reach.
    Unreachable { state: String },
    /// A cell `(r, c)` in a file of named states.
    CellInStates,
    /// A state's name in a grid file.
    NameInGrid { name: String },
    /// An expectation form that needs a grid (art, paths, snapshots of the map).
    NeedsGrid { form: &'static str },
}

impl Render for StatesError {
    fn code(&self) -> &'static str {
        match self {
            StatesError::GridAndStates { .. } => "rlgrid::check::grid_and_states",
            StatesError::NoStates => "rlgrid::check::no_states",
            StatesError::DuplicateState { .. }
            | StatesError::DuplicateAction { .. }
            | StatesError::DuplicateFlag { .. }
            | StatesError::DuplicateOutcome { .. } => "rlgrid::check::duplicate",
            StatesError::UnknownState { .. } => "rlgrid::check::unknown_state",
            StatesError::ActionOfTerminal { .. } | StatesError::StartTerminal { .. } => {
                "rlgrid::check::terminal_state"
            }
            StatesError::NoActions { .. } => "rlgrid::check::no_actions",
            StatesError::NoStart | StatesError::MixedStart => "rlgrid::check::no_start",
            StatesError::MissingProbability => "rlgrid::check::missing_probability",
            StatesError::Sum { .. } => "rlgrid::check::probabilities_sum",
            StatesError::TooManyActions { .. } | StatesError::TooManyNames { .. } => {
                "rlgrid::check::limit"
            }
            StatesError::Unreachable { .. } => "rlgrid::check::unreachable_state",
            StatesError::CellInStates | StatesError::NameInGrid { .. } => {
                "rlgrid::check::bad_place"
            }
            StatesError::NeedsGrid { .. } => "rlgrid::check::needs_grid",
        }
    }

    fn message(&self) -> String {
        match self {
            StatesError::GridAndStates { .. } => {
                String::from("a file has either a `grid` or a `states` block, not both")
            }
            StatesError::NoStates => String::from("the `states` block declares no state"),
            StatesError::DuplicateState { name, .. } => {
                format!("state `{name}` is declared twice")
            }
            StatesError::DuplicateAction { state, action, .. } => {
                format!("state `{state}` has action `{action}` twice")
            }
            StatesError::DuplicateFlag { flag } => format!("`{flag}` is written twice"),
            StatesError::UnknownState { name, .. } => format!("unknown state `{name}`"),
            StatesError::ActionOfTerminal { state, .. } => {
                format!("state `{state}` is terminal: it has no actions")
            }
            StatesError::StartTerminal { state } => {
                format!("state `{state}` is terminal: an episode cannot start there")
            }
            StatesError::NoActions { state } => {
                format!("state `{state}` has no actions and is not terminal")
            }
            StatesError::NoStart => String::from("no state is a start state"),
            StatesError::MixedStart => {
                String::from("some start states have a probability and some do not")
            }
            StatesError::MissingProbability => {
                String::from("an outcome among several needs its probability")
            }
            StatesError::DuplicateOutcome { name } => {
                format!("the outcome `{name}` is written twice")
            }
            StatesError::Sum { total, start } => {
                let what = if *start { "start" } else { "outcome" };
                format!("the {what} probabilities sum to {}, not 1", literal(*total))
            }
            StatesError::TooManyActions { count, max } => {
                format!("the states have {count} distinct actions, at most {max} are allowed")
            }
            StatesError::TooManyNames { bytes } => format!(
                "this process has kept {} MiB of distinct action names, the most it keeps",
                bytes >> 20
            ),
            StatesError::Unreachable { state } => {
                format!("state `{state}` cannot be reached from a start state")
            }
            StatesError::CellInStates => String::from("this file has named states, not cells"),
            StatesError::NameInGrid { name } => {
                format!("`{name}` is not a cell: this file has a grid")
            }
            StatesError::NeedsGrid { form } => {
                format!("`{form}` needs a grid, and this file has named states")
            }
        }
    }

    fn label(&self) -> Option<String> {
        let label = match self {
            StatesError::UnknownState { .. } => "unknown state",
            StatesError::Unreachable { .. } => "never reached",
            _ => return None,
        };
        Some(label.to_owned())
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            StatesError::GridAndStates { .. } => String::from(
                "keep the `grid` (with `tiles`) for a gridworld, or the `states` block for a bandit or a small explicit MDP.",
            ),
            StatesError::NoStates => String::from(
                "write one line per action, `A left -> B reward 0`, and declare the terminal and start states: `end terminal`, `A start`.",
            ),
            StatesError::DuplicateState { .. } => {
                String::from("write each state's `start`, `terminal` or `goal` on one line.")
            }
            StatesError::DuplicateAction { .. } => String::from(
                "write all of an action's outcomes on one line, separated by commas: `A go -> 0.5 B, 0.5 C`.",
            ),
            StatesError::DuplicateFlag { .. } => String::from(
                "write each of `start`, `terminal` and `goal` once (`goal` is terminal).",
            ),
            StatesError::UnknownState { name, known } => {
                let known: Vec<&str> = known.iter().map(String::as_str).collect();
                let d = if known.is_empty() {
                    String::new()
                } else {
                    did_you_mean_or_list(name, &known, "the states are") + " "
                };
                format!(
                    "{d}A state is declared by a line of its own (`{name} terminal`) or by one of its actions."
                )
            }
            StatesError::ActionOfTerminal { .. } => {
                String::from("remove `terminal` (or `goal`) from the state, or remove its actions.")
            }
            StatesError::StartTerminal { .. } => String::from("start in a state with actions."),
            StatesError::NoActions { state } => format!(
                "give it an action (`{state} go -> ...`), or declare it `{state} terminal`."
            ),
            StatesError::NoStart => {
                String::from("mark where episodes start with a line such as `A start`.")
            }
            StatesError::MixedStart => String::from(
                "give every start state its probability (`A start 0.5`), or none for a uniform start.",
            ),
            StatesError::MissingProbability => String::from(
                "write each outcome as `PROBABILITY STATE [reward R]`: `0.8 B reward 1, 0.2 C`.",
            ),
            StatesError::DuplicateOutcome { .. } => {
                String::from("add the two probabilities into one outcome.")
            }
            StatesError::Sum { start: false, .. } => {
                String::from("make the probabilities of the action's outcomes add up to 1.")
            }
            StatesError::Sum { start: true, .. } => {
                String::from("make the probabilities of the start states add up to 1.")
            }
            StatesError::TooManyActions { .. } => String::from(
                "a state's actions are its own, but all states together name at most 16: reuse names across states (`a1`, `a2`, ...).",
            ),
            StatesError::TooManyNames { .. } => String::from(
                "action names are kept for the life of the process (the language server): restart it.",
            ),
            StatesError::Unreachable { .. } => String::from(
                "remove the state, or add an outcome that leads to it (or make it a start state).",
            ),
            StatesError::CellInStates => {
                String::from("name the state instead: `value at A`, `action at A is left`.")
            }
            StatesError::NameInGrid { .. } => String::from("write the cell as `(row, col)`."),
            StatesError::NeedsGrid { .. } => String::from(
                "for named states, ask about one state at a time: `value at A`, `action at A is left`.",
            ),
        })
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            StatesError::GridAndStates { grid } => vec![(*grid, String::from("the grid"))],
            StatesError::DuplicateState { first, .. } => {
                vec![(*first, String::from("first declared here"))]
            }
            StatesError::DuplicateAction { first, .. } => {
                vec![(*first, String::from("first written here"))]
            }
            StatesError::ActionOfTerminal { declared, .. } => {
                vec![(*declared, String::from("declared terminal here"))]
            }
            _ => Vec::new(),
        }
    }
}
