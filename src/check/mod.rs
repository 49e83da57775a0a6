//! Checking: [`ast::File`] -> [`Scenario`], every semantic rule, all errors in one pass.
//!
//! The checker never stops at the first mistake: each statement is checked on its own and
//! contributes what it can, so a file with three mistakes gets three diagnostics. A
//! `Scenario` is only built when there are no errors, which is what makes it valid.

mod budget;
mod expect;
pub(crate) mod grid;
mod hints;
mod learner;
mod names;
mod settings;
mod snapshot;

pub use budget::{
    check_steps, fewest_steps, kept_bytes, model_bytes_without_outcomes, most_episodes,
    shortest_episode,
};
pub use expect::glyph;

use std::collections::{BTreeMap, BTreeSet};

use crate::ast::{self, File, Item, ItemKind, Span, Spanned};
use crate::diagnostic::{Diagnostic, suggest};
use crate::scenario::{
    Action, Cell, EntryReward, Reward, Scenario, SourceSpans, StartDistribution, Tile, TileKind,
};

/// The largest grid accepted unless the caller raises it (see `docs/language.md`).
pub const DEFAULT_MAX_CELLS: usize = 4_000_000;
/// The most environment steps of all the learners of a file: under three minutes of
/// training on one core at the slowest learner's speed (README "Limits").
pub const DEFAULT_MAX_STEPS: u64 = 2_000_000_000;
/// The most episodes all the learners of a file may record (each is kept in memory).
pub const DEFAULT_MAX_EPISODES: u64 = 20_000_000;
/// The most value-iteration sweeps a solve may make.
pub const DEFAULT_MAX_SWEEPS: u64 = crate::plan::DEFAULT_MAX_SWEEPS;
/// The largest file read, in bytes: a grid at the cell limit in any row form fits.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 50_000_000;
/// The most state updates (states x sweeps) of one value iteration or exact evaluation.
pub const DEFAULT_MAX_STATE_SWEEPS: u64 = crate::plan::DEFAULT_MAX_STATE_SWEEPS;
/// The most bytes the model and the kept tables may take.
pub const DEFAULT_MAX_MEMORY: u64 = 4_000_000_000;

/// Limits on what a file may ask for, so that bad input cannot exhaust memory or time.
/// Each is documented in `docs/language.md` ("Limits") and has a command-line flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Cells of the grid (`--max-cells`).
    pub max_cells: usize,
    /// Environment steps of all the learners together (`--max-steps`). A file whose
    /// learners certainly take more ([`check_steps`]) is refused; otherwise training
    /// stops at it (stop reason `work budget`).
    pub max_steps: u64,
    /// Recorded episodes of all the learners together ([`most_episodes`], `--max-episodes`).
    pub max_episodes: u64,
    /// Value-iteration sweeps (`--max-sweeps`); a solve that needs more is reported as
    /// not converged.
    pub max_sweeps: u64,
    /// Bytes of a scenario file (`--max-input-bytes`); reading stops one byte past it.
    pub max_input_bytes: u64,
    /// State updates (states x sweeps) of one value iteration (`--max-state-sweeps`),
    /// which caps its sweeps at `max_state_sweeps / states` ([`Limits::sweep_cap`]),
    /// and of one exact evaluation ([`crate::plan::evaluate_within`]).
    pub max_state_sweeps: u64,
    /// Bytes of the model and of the tables training keeps (`--max-memory`).
    pub max_memory: u64,
}

impl Limits {
    /// The most sweeps value iteration may make on `n_states` states: `max_sweeps`, and
    /// at most `max_state_sweeps / n_states`, so a large model gets fewer.
    #[must_use]
    pub fn sweep_cap(&self, n_states: usize) -> u64 {
        let states = u64::try_from(n_states.max(1)).unwrap_or(u64::MAX);
        self.max_sweeps.min(self.max_state_sweeps / states)
    }

    /// Whether the state-sweep budget, not `max_sweeps`, sets [`Limits::sweep_cap`]
    /// (which flag raises the cap).
    #[must_use]
    pub fn sweeps_capped_by_work(&self, n_states: usize) -> bool {
        self.sweep_cap(n_states) < self.max_sweeps
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cells: DEFAULT_MAX_CELLS,
            max_steps: DEFAULT_MAX_STEPS,
            max_episodes: DEFAULT_MAX_EPISODES,
            max_sweeps: DEFAULT_MAX_SWEEPS,
            max_input_bytes: DEFAULT_MAX_INPUT_BYTES,
            max_state_sweeps: DEFAULT_MAX_STATE_SWEEPS,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }
}

/// Check a parsed file. `default_name` names the scenario when the file does not.
///
/// Returns the scenario (when there are no errors) and every diagnostic, warnings included.
#[must_use]
pub fn check(
    file: &File,
    source: &str,
    default_name: &str,
    limits: Limits,
) -> (Option<Scenario>, Vec<Diagnostic>) {
    let mut cx = Checker {
        errors: Vec::new(),
        seen: Vec::new(),
    };
    let scenario = cx.check_file(file, source, default_name, limits);
    hints::refine(&mut cx.errors, file, source);
    cx.errors.sort_by_key(|d| d.span.start);
    let failed = cx.errors.iter().any(Diagnostic::is_error);
    (if failed { None } else { scenario }, cx.errors)
}

pub(crate) struct Checker {
    pub(crate) errors: Vec<Diagnostic>,
    /// Statements seen so far, to report one given twice.
    seen: Vec<(&'static str, Span)>,
}

impl Checker {
    pub(crate) fn error(&mut self, diagnostic: Diagnostic) {
        self.errors.push(diagnostic);
    }

    /// Report a statement given a second time; true when it is the first.
    pub(crate) fn first(&mut self, name: &'static str, span: Span) -> bool {
        if let Some((_, first)) = self.seen.iter().find(|(n, _)| *n == name) {
            let first = *first;
            self.error(
                Diagnostic::error(
                    "rlgrid::check::duplicate",
                    format!("`{name}` is given twice"),
                    span,
                )
                .with_label("given again here")
                .with_related(first, "first given here")
                .with_help(format!("keep one `{name}`.")),
            );
            return false;
        }
        self.seen.push((name, span));
        true
    }

    fn check_file(
        &mut self,
        file: &File,
        source: &str,
        default_name: &str,
        limits: Limits,
    ) -> Option<Scenario> {
        let mut name = None;
        let mut description = None;
        let mut grid_block = None;
        let mut tile_entries: &[ast::TileEntry] = &[];
        let mut legend = None;
        let mut starts = None;
        let mut learners = Vec::new();
        let mut expects = Vec::new();
        let mut top = settings::TopSettings::default();
        for item in &file.items {
            let Item {
                keyword,
                span,
                kind,
            } = item;
            match kind {
                ItemKind::Scenario(s) => {
                    if self.first("scenario", *keyword) {
                        name = Some(s.value.clone());
                    }
                }
                ItemKind::Description(s) => {
                    if self.first("description", *keyword) {
                        description = Some(s.value.clone());
                    }
                }
                ItemKind::Grid(block) => {
                    if self.first("grid", *keyword) {
                        grid_block = Some(block);
                    }
                }
                ItemKind::Tiles(entries) => {
                    if self.first("tiles", *keyword) {
                        tile_entries = entries;
                    }
                }
                ItemKind::Legend(word) => {
                    if self.first("legend", *keyword) {
                        legend = self.check_legend_name(word);
                    }
                }
                ItemKind::Start(entries) => {
                    if self.first("start", *keyword) {
                        starts = Some((entries.as_slice(), *span));
                    }
                }
                ItemKind::Learner(block) => learners.push(block),
                ItemKind::Expect(stmt) => expects.push(stmt),
                other => self.check_setting(&mut top, other, *keyword, *span),
            }
        }
        let (tiles, failed) = self.check_tiles(tile_entries, legend);
        let (learners, invalid_learners) = learner::check_learners(self, &learners);
        let step_reward = top.step_reward.clone().unwrap_or(Reward::Constant(0.0));
        self.check_plus_step(&tiles, &step_reward);
        if grid_block.is_none() {
            self.error(
                Diagnostic::error(
                    "rlgrid::check::no_grid",
                    "the scenario has no `grid`",
                    Span::new(0, 0),
                )
                .with_label("expected a grid in this file")
                .with_help("declare the map as `grid {`, one row of cells per line, then `}`."),
            );
        }
        // Without a valid grid, everything that does not need it is still checked, so a
        // bad grid does not hide the file's other mistakes.
        let grid = grid_block.and_then(|block| {
            self.check_grid(block, tiles, &failed, legend == Some(Legend::Cs188), limits)
        });
        let actions = match &grid {
            Some(grid) => self.check_actions(&top, grid),
            None => Some(
                top.actions
                    .as_ref()
                    .map_or_else(|| Action::ALL.to_vec(), |(actions, _)| actions.clone()),
            ),
        };
        let size = grid.as_ref().zip(actions.as_ref()).zip(grid_block);
        let size =
            size.map(|((g, a), block)| ((g.rows * g.cols) as u64, a.len() as u64, block.span));
        budget::check_work(self, &learners, size, limits);
        let dynamics = self.check_dynamics(&top, grid.as_ref());
        let start = match (&grid, grid_block) {
            (Some(grid), Some(block)) => self.check_start(starts, grid, block.span, source),
            _ => {
                for entry in starts.map_or(&[][..], |(entries, _)| entries) {
                    settings::probability(self, &entry.probability);
                }
                None
            }
        };
        let expectations = expect::check_expectations(
            self,
            &expects,
            grid.as_ref(),
            &actions,
            (&learners, &invalid_learners),
            source,
        );
        let (grid, block) = (grid?, grid_block?);
        let goal_cells = grid
            .cells
            .iter()
            .enumerate()
            .filter(|&(_, &t)| {
                matches!(
                    grid.tiles[t].kind,
                    TileKind::Goal | TileKind::Exit { success: true, .. }
                )
            })
            .map(|(s, _)| (s, grid.spans[s]))
            .collect();
        Some(Scenario {
            name: name.unwrap_or_else(|| default_name.to_owned()),
            description,
            rows: grid.rows,
            cols: grid.cols,
            tiles: grid.tiles,
            cells: grid.cells,
            start: start?,
            actions: actions?,
            step_reward,
            bump_reward: top.bump_reward,
            dynamics: dynamics?,
            discount: top.discount.as_ref().map_or(1.0, |d| d.value),
            episode_limit: top.episode_limit,
            learners,
            expectations,
            skipped: Vec::new(),
            spans: SourceSpans {
                grid: block.span,
                discount: top.discount.as_ref().map(|d| d.span),
                goal_cells,
            },
        })
    }

    fn check_legend_name(&mut self, word: &Spanned<String>) -> Option<Legend> {
        match word.value.as_str() {
            "frozen-lake" | "frozen_lake" | "frozenlake" => Some(Legend::FrozenLake),
            "cs188" => Some(Legend::Cs188),
            other => {
                let mut d = Diagnostic::error("rlgrid::check::unknown_legend", format!("unknown legend `{other}`"), word.span)
                    .with_label("not a built-in legend")
                    .with_help("the built-in legends are `frozen-lake` (S F H G) and `cs188` (`#`, `S`, numbered exits).");
                if let Some(s) = suggest(other, ["frozen-lake", "cs188"]) {
                    d = d.with_help(format!("did you mean `{s}`?"));
                }
                self.error(d);
                None
            }
        }
    }

    /// The user's legend entries, then the built-in legend's, each symbol once.
    fn check_tiles(
        &mut self,
        entries: &[ast::TileEntry],
        legend: Option<Legend>,
    ) -> (Vec<(Tile, Option<Span>)>, BTreeSet<String>) {
        let mut tiles: Vec<(Tile, Option<Span>)> = Vec::new();
        // Where each symbol was first declared: one lookup per entry keeps this n log n.
        let mut declared: BTreeMap<&str, Span> = BTreeMap::new();
        let mut failed = BTreeSet::new();
        for entry in entries {
            if let Some(d) = names::symbol_problem(&entry.symbol) {
                self.error(d);
                failed.insert(entry.symbol.value.clone());
                continue;
            }
            if let Some(&first) = declared.get(entry.symbol.value.as_str()) {
                self.error(
                    Diagnostic::error(
                        "rlgrid::check::duplicate_tile",
                        format!("tile `{}` is declared twice", entry.symbol.value),
                        entry.symbol.span,
                    )
                    .with_label("declared again here")
                    .with_related(first, "first declared here")
                    .with_help("give each symbol one meaning."),
                );
                continue;
            }
            match settings::check_tile(self, entry) {
                Some(tile) => {
                    declared.insert(&entry.symbol.value, entry.symbol.span);
                    tiles.push((tile, Some(entry.symbol.span)));
                }
                // Remembered so that its cells are not also "not in the legend".
                None => {
                    failed.insert(entry.symbol.value.clone());
                }
            }
        }
        if let Some(legend) = legend {
            for tile in legend.tiles() {
                if !declared.contains_key(tile.symbol.as_str()) {
                    tiles.push((tile, None));
                }
            }
        }
        (tiles, failed)
    }
}

/// The built-in legends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Legend {
    /// Gymnasium FrozenLake: `S` start, `F` frozen, `H` hole, `G` goal paying 1.
    FrozenLake,
    /// CS188 gridworld: `' '`, `.` or `_` empty, `#` wall, `S` start; numbers are exits.
    Cs188,
}

impl Legend {
    fn tiles(self) -> Vec<Tile> {
        let tile = |symbol: &str, kind, entry| Tile {
            symbol: symbol.to_owned(),
            kind,
            entry,
        };
        match self {
            Legend::FrozenLake => vec![
                tile("S", TileKind::Start, EntryReward::Step),
                tile("F", TileKind::Floor, EntryReward::Step),
                tile("H", TileKind::Hole, EntryReward::Step),
                tile(
                    "G",
                    TileKind::Goal,
                    EntryReward::Instead(Reward::Constant(1.0)),
                ),
            ],
            Legend::Cs188 => vec![
                tile(" ", TileKind::Floor, EntryReward::Step),
                tile(".", TileKind::Floor, EntryReward::Step),
                tile("_", TileKind::Floor, EntryReward::Step),
                tile("#", TileKind::Wall, EntryReward::Step),
                tile("S", TileKind::Start, EntryReward::Step),
            ],
        }
    }
}

/// The grid after checking: cells resolved to tiles.
pub(crate) struct Grid {
    pub rows: usize,
    pub cols: usize,
    pub tiles: Vec<Tile>,
    pub cells: Vec<usize>,
    /// The span of every cell as written, row-major.
    pub spans: Vec<Span>,
}

impl Grid {
    pub fn tile(&self, cell: Cell) -> &Tile {
        &self.tiles[self.cells[cell.row * self.cols + cell.col]]
    }

    pub fn contains(&self, row: f64, col: f64) -> Option<Cell> {
        let ok = |v: f64, n: usize| v.fract() == 0.0 && v >= 0.0 && v < n as f64;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        (ok(row, self.rows) && ok(col, self.cols)).then_some(Cell {
            row: row as usize,
            col: col as usize,
        })
    }

    /// Report a cell outside the grid; the cell when it is inside.
    pub fn cell(
        &self,
        cx: &mut Checker,
        cell: &Spanned<(ast::Number, ast::Number)>,
    ) -> Option<Cell> {
        let (row, col) = &cell.value;
        let found = self.contains(row.value, col.value);
        if found.is_none() {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::cell_outside",
                    format!("cell ({}, {}) is not in the grid", row.value, col.value),
                    cell.span,
                )
                .with_label("outside the grid")
                .with_help(format!(
                    "cells are (row, col) counted from 0 at the top left; this grid has rows 0 to {} and columns 0 to {}.",
                    self.rows.saturating_sub(1),
                    self.cols.saturating_sub(1)
                )),
            );
        }
        found
    }
}

impl Checker {
    fn check_grid(
        &mut self,
        block: &ast::Block,
        tiles: Vec<(Tile, Option<Span>)>,
        failed: &BTreeSet<String>,
        numbered_exits: bool,
        limits: Limits,
    ) -> Option<Grid> {
        let rows = grid::cut_rows(&block.lines, &mut self.errors);
        if rows.is_empty() || rows.iter().all(Vec::is_empty) {
            self.error(
                Diagnostic::error(
                    "rlgrid::check::empty_grid",
                    "the grid has no cells",
                    block.span,
                )
                .with_label("empty grid")
                .with_help("write one row of cells per line between `{` and `}`."),
            );
            return None;
        }
        let cols = rows[0].len();
        let mut ragged = false;
        for (i, row) in rows.iter().enumerate().skip(1) {
            if row.len() != cols {
                ragged = true;
                let span = row.first().map_or(block.lines[i].span, |f| {
                    f.span.join(row[row.len() - 1].span)
                });
                self.error(
                    Diagnostic::error(
                        "rlgrid::check::ragged_grid",
                        format!("row {i} has {} cells, but row 0 has {cols}", row.len()),
                        span,
                    )
                    .with_label(format!("{} cells", row.len()))
                    .with_related(block.lines[0].span, format!("{cols} cells"))
                    .with_help("every row of the grid must have the same number of cells."),
                );
            }
        }
        let n = rows.len().saturating_mul(cols);
        if n > limits.max_cells {
            self.error(
                Diagnostic::error(
                    "rlgrid::check::grid_too_large",
                    format!(
                        "the grid has {n} cells, more than the limit of {}",
                        limits.max_cells
                    ),
                    block.span,
                )
                .with_help("raise the limit with `--max-cells` if you mean it."),
            );
            return None;
        }
        if ragged {
            return None;
        }
        let tile_list: Vec<Tile> = tiles.iter().map(|(t, _)| t.clone()).collect();
        // Each symbol's tile index (legend entries first, then CS188 exits as they appear):
        // lookups keep a large grid with a large legend n log n.
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        for (i, t) in tile_list.iter().enumerate() {
            index.entry(t.symbol.clone()).or_insert(i);
        }
        let mut extra: Vec<Tile> = Vec::new();
        let mut cells = Vec::with_capacity(n);
        let mut spans = Vec::with_capacity(n);
        let mut unknown: BTreeSet<&str> = BTreeSet::new();
        for token in rows.iter().flatten() {
            spans.push(token.span);
            if let Some(&i) = index.get(&token.value) {
                cells.push(i);
            } else if let Some(exit) = numbered_exits.then(|| cs188_exit(&token.value)).flatten() {
                if let TileKind::Exit {
                    reward: Reward::Constant(v),
                    ..
                } = exit.kind
                {
                    settings::within_magnitude(self, v, token.span, "an exit's reward");
                }
                let i = tile_list.len() + extra.len();
                index.insert(token.value.clone(), i);
                cells.push(i);
                extra.push(exit);
            } else {
                cells.push(0);
                if unknown.insert(&token.value) && !failed.contains(&token.value) {
                    self.unknown_tile(token, &tile_list);
                }
            }
        }
        if !unknown.is_empty() {
            return None;
        }
        let mut all = tile_list;
        all.extend(extra);
        let grid = Grid {
            rows: rows.len(),
            cols,
            tiles: all,
            cells,
            spans,
        };
        self.check_teleports(&grid, &tiles);
        Some(grid)
    }

    fn unknown_tile(&mut self, token: &grid::CellToken, tiles: &[Tile]) {
        let mut d = Diagnostic::error(
            "rlgrid::check::unknown_tile",
            format!("`{}` has no entry in the legend", token.value),
            token.span,
        )
        .with_label("unknown tile");
        let symbols: Vec<&str> = tiles.iter().map(|t| t.symbol.as_str()).collect();
        d = match suggest(&token.value, symbols.iter().copied()) {
            Some(s) if token.value.chars().count() > 1 => {
                d.with_help(format!("did you mean `{s}`?"))
            }
            _ if symbols.is_empty() => d.with_help(format!(
                "declare it in `tiles {{ ... }}`, e.g. `{} floor`, or use a built-in `legend`.",
                token.value
            )),
            _ => d.with_help(format!(
                "declare it in `tiles {{ ... }}`; the legend has {}.",
                symbols
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        };
        self.error(d);
    }

    fn check_teleports(&mut self, grid: &Grid, tiles: &[(Tile, Option<Span>)]) {
        for (tile, span) in tiles {
            if let TileKind::Teleport { to, .. } = &tile.kind {
                if to.row >= grid.rows || to.col >= grid.cols {
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::cell_outside",
                            format!("teleport `{}` leads to ({}, {}), outside the grid", tile.symbol, to.row, to.col),
                            span.unwrap_or_default(),
                        )
                        .with_help(format!(
                            "cells are (row, col) counted from 0 at the top left; this grid has rows 0 to {} and columns 0 to {}.",
                            grid.rows - 1,
                            grid.cols - 1
                        )),
                    );
                    continue;
                }
                let target = grid.tile(*to);
                if matches!(
                    target.kind,
                    TileKind::Wall
                        | TileKind::Cliff
                        | TileKind::Teleport { .. }
                        | TileKind::Exit { .. }
                ) {
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::bad_teleport",
                            format!(
                                "teleport `{}` leads to a `{}` tile",
                                tile.symbol, target.symbol
                            ),
                            span.unwrap_or_default(),
                        )
                        .with_help("a teleport must lead to a floor, start, goal or hole tile."),
                    );
                }
            }
        }
    }

    fn check_plus_step(&mut self, tiles: &[(Tile, Option<Span>)], step: &Reward) {
        if step.is_constant() {
            return;
        }
        for (tile, span) in tiles {
            if let EntryReward::PlusStep(r) = &tile.entry {
                if !r.is_constant() {
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::two_random_rewards",
                            format!(
                                "tile `{}` adds a random reward to a random step reward",
                                tile.symbol
                            ),
                            span.unwrap_or_default(),
                        )
                        .with_label("a random reward plus the step reward")
                        .with_help("make the step reward or the tile's reward a constant."),
                    );
                }
            }
        }
    }
}

/// CS188's numbered exits: a number token that the legend does not name is an exit
/// paying that number (when the `cs188` legend is in use).
fn cs188_exit(token: &str) -> Option<Tile> {
    if !names::symbol_fits(token) {
        return None;
    }
    let value: f64 = token.strip_prefix('+').unwrap_or(token).parse().ok()?;
    value.is_finite().then(|| Tile {
        symbol: token.to_owned(),
        kind: TileKind::Exit {
            reward: Reward::Constant(value),
            success: value > 0.0,
        },
        entry: EntryReward::Step,
    })
}

/// Names of actions in other tools, mapped to ours.
pub(crate) fn action_alias(word: &str) -> Option<Action> {
    match word {
        "north" | "n" => Some(Action::Up),
        "east" | "e" => Some(Action::Right),
        "south" | "s" => Some(Action::Down),
        "west" | "w" => Some(Action::Left),
        "northeast" | "north-east" => Some(Action::UpRight),
        "southeast" | "south-east" => Some(Action::DownRight),
        "southwest" | "south-west" => Some(Action::DownLeft),
        "northwest" | "north-west" => Some(Action::UpLeft),
        _ => None,
    }
}

pub(crate) fn is_state(tile: &Tile) -> bool {
    !matches!(tile.kind, TileKind::Wall) && !tile.kind.is_terminal()
}

/// A start distribution: the block's entries, or uniform over start tiles.
impl Checker {
    fn check_start(
        &mut self,
        starts: Option<(&[ast::StartEntry], Span)>,
        grid: &Grid,
        grid_span: Span,
        source: &str,
    ) -> Option<StartDistribution> {
        if let Some((entries, span)) = starts {
            let mut dist: Vec<(Cell, f64)> = Vec::new();
            let mut ok = true;
            for entry in entries {
                let p = settings::probability(self, &entry.probability);
                let Some(cell) = grid.cell(self, &entry.cell) else {
                    ok = false;
                    continue;
                };
                let tile = grid.tile(cell);
                if !is_state(tile) || matches!(tile.kind, TileKind::Cliff) {
                    ok = false;
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::bad_start",
                            format!("cannot start on a `{}` tile", tile.symbol),
                            entry.cell.span,
                        )
                        .with_label({
                            let kind = expect::kind_name(&tile.kind);
                            format!("{} {kind} tile", settings::article(kind))
                        })
                        .with_help("start cells must be tiles the agent acts on: not a wall, cliff, goal, hole or exit."),
                    );
                }
                if dist.iter().any(|(c, _)| *c == cell) {
                    ok = false;
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::duplicate",
                            "this start cell is listed twice",
                            entry.cell.span,
                        )
                        .with_help("list each start cell once."),
                    );
                }
                match p {
                    Some(p) => dist.push((cell, p)),
                    None => ok = false,
                }
            }
            if entries.is_empty() {
                // A block whose lines did not parse has its syntax errors already.
                // Only `start {`, `}`, blanks and comments: nothing was written.
                let text = source.get(span.start..span.end).unwrap_or_default();
                let written = text.lines().skip(1).any(|line| {
                    let line = line.split('#').next().unwrap_or_default().trim();
                    !line.is_empty() && line != "}"
                });
                if !written {
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::empty_start",
                            "the `start` block lists no cells",
                            span,
                        )
                        .with_help("list start cells as `(row, col) probability`, one per line, or remove the block to start uniformly on the start tiles."),
                    );
                }
                return None;
            }
            let total: f64 = dist.iter().map(|(_, p)| p).sum();
            if ok && (total - 1.0).abs() > 1e-9 {
                self.error(
                    Diagnostic::error(
                        "rlgrid::check::probabilities_sum",
                        format!("start probabilities sum to {total}, not 1"),
                        span,
                    )
                    .with_help("make the probabilities of the start cells add up to 1."),
                );
                ok = false;
            }
            dist.retain(|(_, p)| *p > 0.0);
            dist.sort_by_key(|(c, _)| *c);
            return ok.then_some(StartDistribution(dist));
        }
        let cells: Vec<Cell> = (0..grid.rows * grid.cols)
            .filter(|&s| grid.tiles[grid.cells[s]].kind == TileKind::Start)
            .map(|s| Cell {
                row: s / grid.cols,
                col: s % grid.cols,
            })
            .collect();
        if cells.is_empty() {
            self.error(
                Diagnostic::error("rlgrid::check::no_start", "the grid has no start tile", grid_span)
                    .with_label("no start tile in this grid")
                    .with_help("mark a cell with a tile of kind `start` (e.g. `S start` in `tiles`), or give a `start { (row, col) probability }` block."),
            );
            return None;
        }
        #[allow(clippy::cast_precision_loss)]
        let p = 1.0 / cells.len() as f64;
        Some(StartDistribution(
            cells.into_iter().map(|c| (c, p)).collect(),
        ))
    }
}
