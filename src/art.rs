//! Policy art, read and written in one place: the glyph of each action, `?` (and `*`) for
//! any action, and a tile's own symbol where there is no choice (walls, goals, holes, exits,
//! cliffs).
//!
//! The checker reads `policy { }` bodies and path strings with [`Action::from_glyph`] and
//! [`read_cell`]; `--update`, the text report and `rlscript test` draw with
//! [`Action::glyph`], [`cell_token`] and [`art_rows`], so what is drawn reads back.

use crate::scenario::{Action, ArtCell, Scenario, Tile};

/// The cell drawn where any action passes (and written where runs disagree).
pub const ANY: &str = "?";

/// Whether a drawn cell stands for any action: `?`, or `*` as some write it.
#[must_use]
pub fn is_any(token: &str) -> bool {
    token == ANY || token == "*"
}

impl Action {
    /// The glyph of the action in policy art and path strings.
    #[must_use]
    pub fn glyph(self) -> char {
        match self {
            Action::Up => '^',
            Action::Right => '>',
            Action::Down => 'v',
            Action::Left => '<',
            Action::UpRight => '↗',
            Action::DownRight => '↘',
            Action::DownLeft => '↙',
            Action::UpLeft => '↖',
            Action::Stay => 'o',
            Action::Exit => 'x',
            // Named actions are drawn by name, never in art (a `states` file has none).
            Action::Named(_) => '?',
        }
    }

    /// The action a drawn glyph stands for: [`Action::glyph`], and the Unicode arrows
    /// `↑ → ↓ ←` for the compass moves.
    #[must_use]
    pub fn from_glyph(token: &str) -> Option<Action> {
        let alternative = match token {
            "↑" => Some(Action::Up),
            "→" => Some(Action::Right),
            "↓" => Some(Action::Down),
            "←" => Some(Action::Left),
            _ => None,
        };
        let mut chars = token.chars();
        let one = chars.next().filter(|_| chars.next().is_none())?;
        alternative.or_else(|| Action::ALL.into_iter().find(|a| a.glyph() == one))
    }
}

/// The glyph of an action (as [`Action::glyph`]), for callers that map over actions.
#[must_use]
pub fn glyph(action: Action) -> char {
    action.glyph()
}

/// The cell a token of hand-drawn art stands for on `tile`, among `actions`; `None` when
/// it is none of them (a glyph of another action, or not the tile where there is no choice).
#[must_use]
pub fn read_cell(token: &str, tile: &Tile, actions: &[Action]) -> Option<ArtCell> {
    if is_any(token) {
        Some(ArtCell::Any)
    } else if tile.kind.has_no_choice() {
        (token == tile.symbol).then_some(ArtCell::Tile)
    } else {
        Action::from_glyph(token)
            .filter(|a| actions.contains(a))
            .map(ArtCell::Action)
    }
}

/// The token drawn for state `s`: its tile where there is no choice, the action's glyph
/// otherwise, and [`ANY`] where there is no action or the symbol would not read back.
#[must_use]
pub fn cell_token(scenario: &Scenario, s: usize, action: Option<Action>) -> String {
    let tile = &scenario.tiles[scenario.cells[s]];
    if tile.kind.has_no_choice() {
        if symbol_reads_back(&tile.symbol, scenario.cols) {
            tile.symbol.clone()
        } else {
            String::from(ANY)
        }
    } else {
        action.map_or_else(|| String::from(ANY), |a| a.glyph().to_string())
    }
}

/// Whether a tile symbol, written as a cell of token-mode art, is read back as that cell:
/// it must be one token and must not look like a quoted or list row or a closing `}`.
/// A one-column grid is read in character mode, where a cell is one character.
fn symbol_reads_back(symbol: &str, cols: usize) -> bool {
    !symbol.is_empty()
        && !symbol.chars().any(char::is_whitespace)
        && !symbol.starts_with(['"', '[', '}', '?', '*'])
        && (cols > 1 || symbol.chars().count() == 1)
}

/// The rows of a policy (an action or none per state) as policy-art tokens.
#[must_use]
pub fn art_rows(scenario: &Scenario, actions: &[Option<Action>]) -> Vec<Vec<String>> {
    (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| {
                    let s = r * scenario.cols + c;
                    cell_token(scenario, s, actions.get(s).copied().flatten())
                })
                .collect()
        })
        .collect()
}

/// The rows of a greedy path drawn on the map, as a `path snapshot` body: the glyph of
/// the action taken on each cell the path acts in (`drawn`, per state), the tile's symbol
/// everywhere else ([`ANY`] where the symbol would not read back).
#[must_use]
pub fn path_rows(scenario: &Scenario, drawn: &[Option<Action>]) -> Vec<Vec<String>> {
    (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| {
                    let s = r * scenario.cols + c;
                    let symbol = &scenario.tiles[scenario.cells[s]].symbol;
                    match drawn.get(s).copied().flatten() {
                        Some(a) => a.glyph().to_string(),
                        None if symbol_reads_back(symbol, scenario.cols) => symbol.clone(),
                        None => String::from(ANY),
                    }
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{EntryReward, TileKind};

    #[test]
    fn every_glyph_reads_back_as_its_action() {
        for a in Action::ALL {
            assert_eq!(Action::from_glyph(&a.glyph().to_string()), Some(a));
        }
        assert_eq!(Action::from_glyph("→"), Some(Action::Right));
        assert_eq!(Action::from_glyph("^^"), None);
        assert_eq!(Action::from_glyph("/"), None);
    }

    #[test]
    fn a_cell_without_a_choice_reads_only_as_its_tile_or_any() {
        let wall = Tile {
            symbol: String::from("#"),
            kind: TileKind::Wall,
            entry: EntryReward::Step,
        };
        let actions = [Action::Up, Action::Right];
        assert_eq!(read_cell("#", &wall, &actions), Some(ArtCell::Tile));
        assert_eq!(read_cell("*", &wall, &actions), Some(ArtCell::Any));
        assert_eq!(read_cell("^", &wall, &actions), None);
        let floor = Tile {
            kind: TileKind::Floor,
            ..wall
        };
        assert_eq!(
            read_cell("^", &floor, &actions),
            Some(ArtCell::Action(Action::Up))
        );
        assert_eq!(read_cell("v", &floor, &actions), None);
    }

    #[test]
    fn symbols_that_would_not_read_back_are_wildcards() {
        assert!(symbol_reads_back("-100", 3));
        assert!(!symbol_reads_back("-100", 1));
        assert!(!symbol_reads_back(" ", 3));
        assert!(!symbol_reads_back("[", 3));
    }
}
