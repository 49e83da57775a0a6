//! The mistakes of the legend: `tiles { ... }` entries and `legend` (`check::settings`,
//! `check::names` and the legend checks of `check`).

use super::Render;
use crate::ast::Span;
use crate::check::names::{MAX_NAME_CHARS, MAX_SYMBOL_CHARS};
use crate::diagnostic::{did_you_mean_or_list, suggest};
use crate::vocab::{TileKindName, article};

#[derive(Debug, Clone, PartialEq)]
pub enum TileError {
    /// A symbol longer than [`MAX_SYMBOL_CHARS`]; `shown` is it shortened and made visible.
    SymbolTooLong {
        shown: String,
        length: usize,
    },
    SymbolControlCharacter {
        shown: String,
    },
    /// A learner name longer than [`MAX_NAME_CHARS`], shortened.
    NameTooLong {
        shown: String,
        length: usize,
    },
    UnknownLegend {
        name: String,
    },
    DuplicateTile {
        symbol: String,
        first: Span,
    },
    UnknownKind {
        name: String,
    },
    /// A teleport or exit without a reward.
    MissingReward {
        kind: TileKindName,
        symbol: String,
    },
    MissingTarget {
        symbol: String,
    },
    /// A teleport's `to` that is no cell (negative, fractional).
    TargetNotACell,
    /// `to (row, col)` on a tile that is no teleport.
    ToOnNonTeleport,
    /// `then back to start` on a tile that is no cliff.
    BackToStartOnNonCliff,
    WallReward,
    /// `plus step reward` on a teleport or exit.
    PlusStepOnPaying {
        kind: TileKindName,
    },
    /// A random tile reward added to a random step reward.
    TwoRandomRewards {
        symbol: String,
    },
}

impl Render for TileError {
    fn code(&self) -> &'static str {
        match self {
            TileError::SymbolTooLong { .. } | TileError::NameTooLong { .. } => {
                "rlgrid::check::too_long"
            }
            TileError::SymbolControlCharacter { .. } => "rlgrid::check::control_character",
            TileError::UnknownLegend { .. } => "rlgrid::check::unknown_legend",
            TileError::DuplicateTile { .. } => "rlgrid::check::duplicate_tile",
            TileError::UnknownKind { .. } => "rlgrid::check::unknown_tile_kind",
            TileError::MissingReward { .. } => "rlgrid::check::missing_reward",
            TileError::MissingTarget { .. } => "rlgrid::check::missing_target",
            TileError::TargetNotACell => "rlgrid::check::cell_outside",
            TileError::ToOnNonTeleport
            | TileError::BackToStartOnNonCliff
            | TileError::WallReward
            | TileError::PlusStepOnPaying { .. } => "rlgrid::check::misplaced",
            TileError::TwoRandomRewards { .. } => "rlgrid::check::two_random_rewards",
        }
    }

    fn message(&self) -> String {
        match self {
            TileError::SymbolTooLong { shown, length } => format!(
                "tile symbol `{shown}` is {length} characters long, more than {MAX_SYMBOL_CHARS}"
            ),
            TileError::SymbolControlCharacter { shown } => {
                format!("tile symbol `{shown}` has a control character")
            }
            TileError::NameTooLong { shown, length } => format!(
                "learner name `{shown}` is {length} characters long, more than {MAX_NAME_CHARS}"
            ),
            TileError::UnknownLegend { name } => format!("unknown legend `{name}`"),
            TileError::DuplicateTile { symbol, .. } => {
                format!("tile `{symbol}` is declared twice")
            }
            TileError::UnknownKind { name } => format!("unknown tile kind `{name}`"),
            TileError::MissingReward { kind, .. } => {
                format!(
                    "{} `{}` tile needs a reward",
                    article(kind.name()),
                    kind.name()
                )
            }
            TileError::MissingTarget { .. } => String::from("a `teleport` needs a target"),
            TileError::TargetNotACell => {
                String::from("a teleport target must be a cell (row, col) of the grid")
            }
            TileError::ToOnNonTeleport => String::from("only a `teleport` tile leads `to` a cell"),
            TileError::BackToStartOnNonCliff => {
                String::from("only a `cliff` tile sends the agent back to start")
            }
            TileError::WallReward => String::from("a wall is never entered, so it pays no reward"),
            TileError::PlusStepOnPaying { kind } => format!(
                "{} `{}` pays its reward instead of the step reward",
                article(kind.name()),
                kind.name()
            ),
            TileError::TwoRandomRewards { symbol } => {
                format!("tile `{symbol}` adds a random reward to a random step reward")
            }
        }
    }

    fn label(&self) -> Option<String> {
        let label = match self {
            TileError::SymbolTooLong { .. } | TileError::NameTooLong { .. } => "too long",
            TileError::SymbolControlCharacter { .. } => "invisible in the grid",
            TileError::UnknownLegend { .. } => "not a built-in legend",
            TileError::DuplicateTile { .. } => "declared again here",
            TileError::UnknownKind { .. } => "not a tile kind",
            TileError::TwoRandomRewards { .. } => "a random reward plus the step reward",
            _ => return None,
        };
        Some(label.to_owned())
    }

    fn help(&self) -> Option<String> {
        Some(match self {
            TileError::SymbolTooLong { .. } => {
                String::from("use a short symbol: it is drawn in every cell of the grid.")
            }
            TileError::SymbolControlCharacter { .. } => {
                String::from("use visible characters for a symbol.")
            }
            TileError::NameTooLong { .. } => {
                String::from("use a shorter name: it heads the learner's part of every report.")
            }
            TileError::UnknownLegend { name } => match suggest(name, ["frozen-lake", "cs188"]) {
                Some(s) => format!("did you mean `{s}`?"),
                None => String::from(
                    "the built-in legends are `frozen-lake` (S F H G) and `cs188` (`#`, `S`, numbered exits).",
                ),
            },
            TileError::DuplicateTile { .. } => String::from("give each symbol one meaning."),
            TileError::UnknownKind { name } => {
                let kinds = TileKindName::ALL.map(TileKindName::name);
                did_you_mean_or_list(name, &kinds, "tile kinds are")
            }
            TileError::MissingReward { kind, symbol } => {
                let to = if *kind == TileKindName::Teleport {
                    "to (0, 0) "
                } else {
                    ""
                };
                format!("write e.g. `{symbol} {} {to}reward 10`.", kind.name())
            }
            TileError::MissingTarget { symbol } => {
                format!("write e.g. `{symbol} teleport to (4, 1) reward 10`.")
            }
            TileError::TargetNotACell => return None,
            TileError::ToOnNonTeleport => {
                String::from("remove `to (row, col)`, or make the tile a `teleport`.")
            }
            TileError::BackToStartOnNonCliff => String::from(
                "use kind `cliff` for a tile that sends the agent back to a start tile.",
            ),
            TileError::WallReward => String::from(
                "a blocked move pays `bump reward` (or the step reward); remove this reward.",
            ),
            TileError::PlusStepOnPaying { .. } => String::from("remove `plus step reward`."),
            TileError::TwoRandomRewards { .. } => {
                String::from("make the step reward or the tile's reward a constant.")
            }
        })
    }

    fn related(&self) -> Vec<(Span, String)> {
        match self {
            TileError::DuplicateTile { first, .. } => {
                vec![(*first, String::from("first declared here"))]
            }
            _ => Vec::new(),
        }
    }
}
