//! The grid drawings of the text report: the greedy policy as arrows (walls, goals, holes,
//! cliffs and exits drawn as their tiles) next to the state values. With colour, the values
//! are a heat map (ANSI 256-colour background shades from the lowest to the highest value
//! of the grid) and the tiles are tinted; without, the same text with no escape codes.

use crate::model::Mdp;
use crate::render::number::{abbreviated, fixed};
use crate::scenario::{Scenario, TileKind};

/// Grids wider than this are summarised instead of drawn.
const MAX_DRAWN_COLS: usize = 40;
const MAX_DRAWN_ROWS: usize = 40;

/// Background shades from low to high (a dark-purple to yellow ramp of the 256-colour
/// palette); the first half takes white text, the rest black.
const SHADES: [u8; 12] = [53, 54, 55, 61, 25, 31, 37, 36, 72, 107, 149, 185];
const RESET: &str = "\x1b[0m";

/// The policy as arrows and the values: one line per grid row, the values beside the
/// arrows. Within `width` columns (none: unlimited), the values go below the arrows when
/// they do not fit beside them, with fewer decimals, then abbreviated, until they fit.
#[must_use]
pub fn lines(
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
    v: &[f64],
    color: bool,
    width: Option<usize>,
) -> Vec<String> {
    marked_lines(scenario, mdp, policy, &[], v, color, width)
}

/// As [`lines`], with `?` instead of the arrow in the states `marked` (for a learner of
/// several runs: the states where no action has more than half of the runs).
#[must_use]
pub fn marked_lines(
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
    marked: &[bool],
    v: &[f64],
    color: bool,
    width: Option<usize>,
) -> Vec<String> {
    if let Some(explicit) = &scenario.explicit {
        return super::states::lines(scenario, explicit, mdp, policy, marked, v);
    }
    if scenario.rows > MAX_DRAWN_ROWS || scenario.cols > MAX_DRAWN_COLS {
        return vec![format!(
            "  ({} x {} grid: too large to draw; use --format json)",
            scenario.rows, scenario.cols
        )];
    }
    let arrows = policy_rows(scenario, mdp, policy, marked);
    let arrow_width = arrows
        .iter()
        .flatten()
        .map(|(s, _)| s.chars().count())
        .max()
        .unwrap_or(1);
    let left: Vec<String> = arrows
        .iter()
        .map(|row| {
            let cells: Vec<String> = row
                .iter()
                .map(|(a, kind)| tint(&pad(a, arrow_width), *kind, color))
                .collect();
            format!("  {}", cells.join(" "))
        })
        .collect();
    let left_width = left.first().map_or(0, |l| visible_width(l));
    let fits = |w: usize| width.is_none_or(|limit| w <= limit);
    let (beside, right) = match Numbers::ALL
        .iter()
        .enumerate()
        .map(|(i, &numbers)| (i == 0, value_rows(scenario, v, color, numbers)))
        .find(|(beside, right)| {
            let w = right.first().map_or(0, |r| visible_width(r));
            if *beside {
                fits(left_width + 4 + w)
            } else {
                fits(2 + w)
            }
        }) {
        Some(found) => found,
        None => (false, value_rows(scenario, v, color, Numbers::Abbreviated)),
    };
    if beside {
        left.iter()
            .zip(&right)
            .map(|(l, r)| format!("{l}    {r}"))
            .collect()
    } else {
        left.into_iter()
            .chain(right.iter().map(|r| format!("  {r}")))
            .collect()
    }
}

/// How the values are written: fixed decimals, or abbreviated (`-1.2k`) to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Numbers {
    Fixed(usize),
    Abbreviated,
}

impl Numbers {
    /// In order of preference: the first beside the arrows, the others below them.
    const ALL: [Numbers; 5] = [
        Numbers::Fixed(2),
        Numbers::Fixed(2),
        Numbers::Fixed(1),
        Numbers::Fixed(0),
        Numbers::Abbreviated,
    ];

    fn format(self, x: f64) -> String {
        match self {
            Numbers::Fixed(d) => fixed(x, d),
            Numbers::Abbreviated => abbreviated(x),
        }
    }
}

/// The value rows of the grid: walls as `#`, tiles without a value as `.`.
fn value_rows(scenario: &Scenario, v: &[f64], color: bool, numbers: Numbers) -> Vec<String> {
    let n = scenario.rows * scenario.cols;
    let has_value = |s: usize| !no_value(&scenario.tile_at(scenario.cell_of(s)).kind);
    let values: Vec<String> = (0..n)
        .map(|s| match scenario.tile_at(scenario.cell_of(s)).kind {
            TileKind::Wall => String::from("#"),
            _ if !has_value(s) => String::from("."),
            _ => numbers.format(v[s]),
        })
        .collect();
    let (lo, hi) = (0..n)
        .filter(|&s| has_value(s) && v[s].is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(v[s]), hi.max(v[s]))
        });
    let width = values.iter().map(|s| s.chars().count()).max().unwrap_or(1);
    (0..scenario.rows)
        .map(|r| {
            let cells = (0..scenario.cols).map(|c| {
                let s = r * scenario.cols + c;
                let text = pad(&values[s], width);
                if !color {
                    text
                } else if has_value(s) && v[s].is_finite() {
                    // Shaded cells touch, so the map reads as one surface.
                    shade(&format!(" {text} "), v[s], lo, hi)
                } else {
                    format!(" {text} ")
                }
            });
            if color {
                cells.collect::<String>()
            } else {
                cells.collect::<Vec<_>>().join(" ")
            }
        })
        .collect()
}

/// Tiles without a value of their own (terminal or no choice).
fn no_value(kind: &TileKind) -> bool {
    matches!(kind, TileKind::Goal | TileKind::Hole | TileKind::Cliff)
}

/// The colour group of a cell in the policy drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Arrow,
    Good,
    Bad,
    Wall,
}

/// Arrow art of a policy, each cell with its colour group.
fn policy_rows(
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
    marked: &[bool],
) -> Vec<Vec<(String, Kind)>> {
    (0..scenario.rows)
        .map(|r| {
            (0..scenario.cols)
                .map(|c| {
                    let s = r * scenario.cols + c;
                    let tile = scenario.tile_at(scenario.cell_of(s));
                    let kind = match &tile.kind {
                        TileKind::Wall => Kind::Wall,
                        TileKind::Goal => Kind::Good,
                        TileKind::Exit { success, .. } => {
                            if *success {
                                Kind::Good
                            } else {
                                Kind::Bad
                            }
                        }
                        TileKind::Hole | TileKind::Cliff => Kind::Bad,
                        _ => Kind::Arrow,
                    };
                    match policy[s] {
                        Some(_) if kind == Kind::Arrow && marked.get(s) == Some(&true) => {
                            (String::from(crate::art::ANY), kind)
                        }
                        Some(a) if kind == Kind::Arrow => {
                            (mdp.actions[a].glyph().to_string(), kind)
                        }
                        _ => (tile.symbol.clone(), kind),
                    }
                })
                .collect()
        })
        .collect()
}

fn tint(text: &str, kind: Kind, color: bool) -> String {
    let code = match kind {
        _ if !color => return text.to_owned(),
        Kind::Arrow => return text.to_owned(),
        Kind::Good => "1;32",
        Kind::Bad => "1;31",
        Kind::Wall => "2",
    };
    format!("\x1b[{code}m{text}{RESET}")
}

/// `text` on the shade of `x` between `lo` and `hi`.
fn shade(text: &str, x: f64, lo: f64, hi: f64) -> String {
    let (bg, fg) = shade_of(x, lo, hi);
    format!("\x1b[48;5;{bg};38;5;{fg}m{text}{RESET}")
}

/// The 256-colour background of `x` between `lo` and `hi`, and the text colour on it
/// (also the terminal views' heat map).
pub(crate) fn shade_of(x: f64, lo: f64, hi: f64) -> (u8, u8) {
    let t = if hi > lo { (x - lo) / (hi - lo) } else { 1.0 };
    let last = SHADES.len() - 1;
    let i = ((t * last as f64).round() as usize).min(last);
    let fg = if i < SHADES.len() / 2 { 255 } else { 16 };
    (SHADES[i], fg)
}

fn pad(s: &str, width: usize) -> String {
    let n = s.chars().count();
    format!("{}{s}", " ".repeat(width.saturating_sub(n)))
}

/// How many columns `s` takes on a terminal: its characters, not counting ANSI escapes.
#[must_use]
pub fn visible_width(s: &str) -> usize {
    let mut n = 0;
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c == '\x1b' {
            // CSI: ESC [ parameters final-byte (a letter).
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            n += 1;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_take_no_columns() {
        assert_eq!(visible_width("\x1b[48;5;53;38;5;255m 0.90\x1b[0m"), 5);
        assert_eq!(visible_width("ε-greedy ▁█"), 11);
    }

    #[test]
    fn shades_run_from_the_first_to_the_last() {
        assert!(shade("x", 0.0, 0.0, 1.0).contains("48;5;53;"));
        assert!(shade("x", 1.0, 0.0, 1.0).contains("48;5;185;"));
        assert!(shade("x", 5.0, 5.0, 5.0).contains("48;5;185;"));
    }
}
