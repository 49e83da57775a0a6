//! The mistakes of the scenario's settings (statements given twice, actions, dynamics, wind,
//! rewards, the start) and of numbers anywhere (`check::settings`, the start checks of `check`).

use super::Render;
use crate::ast::Span;
use crate::diagnostic::suggest;
use crate::render::number::literal;
use crate::scenario::Action;

/// The directions of a dynamics table, relative to the intended move.
const SLIPS: [&str; 5] = ["forward", "left", "right", "back", "stay"];

#[derive(Debug, Clone, PartialEq)]
pub enum SettingError {
    /// A statement given a second time.
    DuplicateStatement {
        name: &'static str,
        first: Span,
    },
    UnknownAction {
        name: String,
    },
    DuplicateAction {
        action: Action,
    },
    MissingExit,
    NoMoves,
    WindDirection {
        direction: String,
    },
    WindPer {
        per: String,
    },
    /// `count` wind strengths for `n` rows or columns (`what`).
    WindSize {
        count: usize,
        n: usize,
        what: &'static str,
    },
    UnknownSlip {
        name: String,
    },
    DuplicateSlip {
        name: String,
    },
    /// Probabilities of `what` that do not sum to 1.
    ProbabilitiesSum {
        what: Sum,
        total: f64,
    },
    NonPositiveSd,
    /// A start cell on a tile the agent does not act on, of kind `kind` (with article).
    BadStart {
        symbol: String,
        kind: String,
    },
    DuplicateStart,
    EmptyStart,
    /// `drawn` misused: outside a `states` block's reward, nested, or drawing a constant.
    Drawn(DrawnMisuse),
}

/// How a `drawn` mean was misused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DrawnMisuse {
    /// In a grid's reward (a tile, the step or bump reward): those are the same every run.
    OutsideStates,
    /// `drawn normal(drawn ..., sd)`.
    Nested,
    /// `drawn 3`: a number is not a distribution to draw from.
    Constant,
}

/// What a sum of probabilities is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sum {
    Dynamics,
    Choice,
    Start,
}

impl Render for SettingError {
    fn code(&self) -> &'static str {
        match self {
            SettingError::DuplicateStatement { .. }
            | SettingError::DuplicateAction { .. }
            | SettingError::DuplicateSlip { .. }
            | SettingError::DuplicateStart => "rlgrid::check::duplicate",
            SettingError::UnknownAction { .. } => "rlgrid::check::unknown_action",
            SettingError::MissingExit => "rlgrid::check::missing_exit",
            SettingError::NoMoves => "rlgrid::check::no_moves",
            SettingError::WindDirection { .. } | SettingError::WindPer { .. } => {
                "rlgrid::check::bad_wind"
            }
            SettingError::WindSize { .. } => "rlgrid::check::wind_size",
            SettingError::UnknownSlip { .. } => "rlgrid::check::unknown_slip",
            SettingError::ProbabilitiesSum { .. } => "rlgrid::check::probabilities_sum",
            SettingError::NonPositiveSd => "rlgrid::check::out_of_range",
            SettingError::BadStart { .. } => "rlgrid::check::bad_start",
            SettingError::EmptyStart => "rlgrid::check::empty_start",
            SettingError::Drawn(_) => "rlgrid::check::drawn_reward",
        }
    }

    fn message(&self) -> String {
        match self {
            SettingError::DuplicateStatement { name, .. } => format!("`{name}` is given twice"),
            SettingError::UnknownAction { name } => format!("unknown action `{name}`"),
            SettingError::DuplicateAction { action } => {
                format!("action `{}` is listed twice", action.name())
            }
            SettingError::MissingExit => {
                String::from("the grid has exit tiles but `exit` is not an action")
            }
            SettingError::NoMoves => String::from("no move action is declared"),
            SettingError::WindDirection { direction } => {
                format!("wind cannot blow `{direction}`")
            }
            SettingError::WindPer { per } => format!("wind per `{per}`?"),
            SettingError::WindSize { count, n, what } => {
                format!("{count} wind strengths for {n} {what}s")
            }
            SettingError::UnknownSlip { name } => {
                format!("unknown direction `{name}` in the dynamics table")
            }
            SettingError::DuplicateSlip { name } => {
                format!("`{name}` is given twice in the dynamics table")
            }
            SettingError::ProbabilitiesSum { what, total } => match what {
                Sum::Dynamics => format!(
                    "the dynamics probabilities sum to {}, not 1",
                    literal(*total)
                ),
                Sum::Choice => format!(
                    "the choice's probabilities sum to {}, not 1",
                    literal(*total)
                ),
                Sum::Start => format!("start probabilities sum to {}, not 1", literal(*total)),
            },
            SettingError::NonPositiveSd => String::from("a standard deviation must be positive"),
            SettingError::BadStart { symbol, .. } => {
                format!("cannot start on a `{symbol}` tile")
            }
            SettingError::DuplicateStart => String::from("this start cell is listed twice"),
            SettingError::EmptyStart => String::from("the `start` block lists no cells"),
            SettingError::Drawn(DrawnMisuse::OutsideStates) => {
                String::from("a `drawn` mean is allowed only in a `states` block's rewards")
            }
            SettingError::Drawn(DrawnMisuse::Nested) => {
                String::from("a `drawn` mean cannot itself have a `drawn` mean")
            }
            SettingError::Drawn(DrawnMisuse::Constant) => {
                String::from("`drawn` needs a distribution to draw from, not a number")
            }
        }
    }

    fn label(&self) -> Option<String> {
        Some(match self {
            SettingError::DuplicateStatement { .. } => String::from("given again here"),
            SettingError::UnknownAction { .. } => String::from("not an action"),
            SettingError::BadStart { kind, .. } => format!("{kind} tile"),
            SettingError::Drawn(_) => String::from("drawn here"),
            _ => return None,
        })
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            SettingError::DuplicateStatement { name, .. } => format!("keep one `{name}`."),
            SettingError::UnknownAction { name } => unknown_action_help(name),
            SettingError::DuplicateAction { .. } => String::from("list each action once."),
            SettingError::MissingExit => {
                String::from("add `exit` to the actions: on an exit tile it is the only action.")
            }
            SettingError::NoMoves => {
                String::from("declare moves such as `actions up right down left`.")
            }
            SettingError::WindDirection { .. } => {
                String::from("the wind blows `up`, `down`, `left` or `right`.")
            }
            SettingError::WindPer { .. } => String::from(
                "write `wind up per column ...` (one strength per column) or `wind right per row ...` (one per row).",
            ),
            SettingError::WindSize { n, what, .. } => {
                format!("give one strength per {what}, {n} in all.")
            }
            SettingError::UnknownSlip { name } => match suggest(name, SLIPS) {
                Some(s) => format!("did you mean `{s}`?"),
                None => String::from(
                    "the directions, relative to the intended move, are `forward`, `left`, `right`, `back` and `stay`.",
                ),
            },
            SettingError::DuplicateSlip { .. } => String::from("give each direction once."),
            SettingError::ProbabilitiesSum { what, .. } => String::from(match what {
                Sum::Dynamics => "make `forward`, `left`, `right`, `back` and `stay` add up to 1.",
                Sum::Choice => "make the probabilities after `with` add up to 1.",
                Sum::Start => "make the probabilities of the start cells add up to 1.",
            }),
            SettingError::NonPositiveSd => {
                String::from("use a number above 0, or a constant reward.")
            }
            SettingError::Drawn(DrawnMisuse::OutsideStates) => String::from(
                "a grid's rewards are the same in every run: write the mean as a number, or \
                 write the problem as a `states` block (a bandit: `bandit arm1 -> done reward \
                 normal(drawn normal(0, 1), 1)`).",
            ),
            SettingError::Drawn(DrawnMisuse::Nested) => String::from(
                "draw the mean from a plain distribution: `normal(drawn normal(0, 1), 1)`.",
            ),
            SettingError::Drawn(DrawnMisuse::Constant) => String::from(
                "write the mean itself, `normal(3, 1)`, or draw it: `normal(drawn normal(3, 1), 1)`.",
            ),
            SettingError::BadStart { .. } => String::from(
                "start cells must be tiles the agent acts on: not a wall, cliff, goal, hole or exit.",
            ),
            SettingError::DuplicateStart => String::from("list each start cell once."),
            SettingError::EmptyStart => String::from(
                "list start cells as `(row, col) probability`, one per line, or remove the block to start uniformly on the start tiles.",
            ),
        })
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            SettingError::DuplicateStatement { first, .. } => {
                vec![(*first, String::from("first given here"))]
            }
            _ => Vec::new(),
        }
    }
}

fn unknown_action_help(name: &str) -> String {
    let names = Action::ALL.map(Action::name);
    match Action::from_alias(name) {
        Some(a) => format!("`{name}` is called `{}` here.", a.name()),
        None => match suggest(name, names) {
            Some(s) => format!("did you mean `{s}`?"),
            None => format!(
                "actions are {}, or `compass` and `king` for the four and eight moves.",
                names.map(|n| format!("`{n}`")).join(", ")
            ),
        },
    }
}

/// A number that is not what its place asks for; `what` names the place (`a reward`).
#[derive(Debug, Clone, PartialEq)]
pub enum NumberError {
    /// Larger in size than `MAX_MAGNITUDE` (1e12).
    TooLarge {
        what: &'static str,
        value: f64,
    },
    NotFinite {
        what: &'static str,
    },
    NotProbability {
        what: &'static str,
        value: f64,
    },
    /// A whole number beyond 2^53.
    BeyondExact {
        what: &'static str,
    },
    NotInteger {
        what: &'static str,
        value: f64,
    },
    BelowOne {
        what: &'static str,
        value: i64,
    },
}

impl Render for NumberError {
    fn code(&self) -> &'static str {
        match self {
            NumberError::TooLarge { .. } => "rlgrid::check::too_large",
            NumberError::NotFinite { .. } => "rlgrid::check::bad_number",
            NumberError::NotInteger { .. } => "rlgrid::check::not_integer",
            NumberError::NotProbability { .. }
            | NumberError::BeyondExact { .. }
            | NumberError::BelowOne { .. } => "rlgrid::check::out_of_range",
        }
    }

    fn message(&self) -> String {
        match self {
            NumberError::TooLarge { what, value } => {
                format!(
                    "{what} must be between -1e12 and 1e12, not {}",
                    literal(*value)
                )
            }
            NumberError::NotFinite { what } => format!("{what} must be a finite number"),
            NumberError::NotProbability { what, value } => {
                format!("{what} must be between 0 and 1, not {}", literal(*value))
            }
            NumberError::BeyondExact { what } => format!("{what} is too large"),
            NumberError::NotInteger { what, value } => {
                format!("{what} must be a whole number, not {}", literal(*value))
            }
            NumberError::BelowOne { what, value } => {
                format!("{what} must be at least 1, not {value}")
            }
        }
    }

    fn label(&self) -> Option<String> {
        let label = match self {
            NumberError::TooLarge { .. } => "too large",
            NumberError::NotFinite { .. } => "too large or not a number",
            NumberError::NotProbability { .. } => "outside [0, 1]",
            NumberError::BeyondExact { .. } => "more than 2^53",
            NumberError::BelowOne { .. } => "zero or negative",
            NumberError::NotInteger { .. } => return None,
        };
        Some(label.to_owned())
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            NumberError::TooLarge { .. } => String::from(
                "rewards, initial values and settings are at most 1e12 in size, so that returns and their means stay finite and exact; scale the numbers down.",
            ),
            NumberError::NotFinite { .. } => String::from(
                "write a number within about ±1.8e308; fractions like `1/3` need a non-zero denominator.",
            ),
            NumberError::NotProbability { what, .. } => format!("{what} is a number from 0 to 1."),
            NumberError::BeyondExact { .. } => String::from(
                "whole numbers go up to 9007199254740992 (2^53), beyond which they are not exact.",
            ),
            NumberError::NotInteger { .. } => String::from("write a whole number such as `3`."),
            NumberError::BelowOne { what, .. } => {
                format!("{what} is a whole number of at least 1.")
            }
        })
    }
}
