//! Checking: [`ast::File`] -> [`Scenario`], every semantic rule, all errors in one pass.
//!
//! The checker never stops at the first mistake: each statement is checked on its own and
//! contributes what it can, so a file with three mistakes gets three diagnostics. A
//! `Scenario` is only built when there are no errors, which is what makes it valid.

mod algorithm_params;
mod bodies;
mod budget;
mod error;
mod expect;
pub(crate) mod grid;
mod hints;
pub(crate) mod learner;
mod names;
mod phases;
mod policies;
mod predict;
mod settings;
mod snapshot;
mod states;
mod sweep;
mod tables;

pub use budget::{
    check_steps, fewest_steps, kept_bytes, model_bytes_without_outcomes, most_episodes,
    shortest_episode,
};
pub use error::{
    CheckError, CheckErrorKind, DrawnMisuse, ExpectError, GridError, LearnerError, NumberError,
    SettingError, StatesError, Sum, SweepError, TileError,
};
pub use grid::{CellToken, cut_rows};
use std::collections::{BTreeMap, BTreeSet};

use crate::ast::{self, File, Item, ItemKind, Span, Spanned};
use crate::diagnostic::Diagnostic;
use crate::limits::Limits;
use crate::scenario::{
    Action, Cell, Coords, EntryReward, Reward, Scenario, SourceSpans, StartDistribution, Tile,
    TileKind,
};

/// Check a parsed file. `default_name` names the scenario when the file does not.
///
/// Returns the scenario (when there are no errors) and every diagnostic.
#[must_use]
pub fn check(
    file: &File,
    source: &str,
    default_name: &str,
    limits: Limits,
) -> (Option<Scenario>, Vec<Diagnostic>) {
    let (scenario, errors) = check_errors(file, source, default_name, limits);
    let diagnostics = errors.into_iter().map(CheckError::into_diagnostic);
    (scenario, diagnostics.collect())
}

/// As [`check`], with the errors as data, in source order.
#[must_use]
pub fn check_errors(
    file: &File,
    source: &str,
    default_name: &str,
    limits: Limits,
) -> (Option<Scenario>, Vec<CheckError>) {
    let mut cx = Checker {
        errors: Vec::new(),
        seen: Vec::new(),
        policy_names: Vec::new(),
    };
    let scenario = cx.check_file(file, source, default_name, limits);
    hints::refine(&mut cx.errors, file, source);
    cx.errors.sort_by_key(|e| e.span.start);
    // Every error of the checker is an error: none is a warning.
    let failed = !cx.errors.is_empty();
    (if failed { None } else { scenario }, cx.errors)
}

pub(crate) struct Checker {
    pub(crate) errors: Vec<CheckError>,
    /// Statements seen so far, to report one given twice.
    seen: Vec<(&'static str, Span)>,
    /// The names of the file's `policy NAME { }` blocks, for `predict NAME`.
    pub(crate) policy_names: Vec<String>,
}

impl Checker {
    pub(crate) fn error(&mut self, diagnostic: Diagnostic) {
        self.errors.push(diagnostic.into());
    }

    /// Report a mistake of kind `kind` at `span`.
    pub(crate) fn report(&mut self, kind: impl Into<CheckErrorKind>, span: Span) {
        self.errors.push(CheckError::new(kind, span));
    }

    /// Report a statement given a second time; true when it is the first.
    pub(crate) fn first(&mut self, name: &'static str, span: Span) -> bool {
        if let Some((_, first)) = self.seen.iter().find(|(n, _)| *n == name) {
            let first = *first;
            self.report(SettingError::DuplicateStatement { name, first }, span);
            return false;
        }
        self.seen.push((name, span));
        true
    }

    /// The file's statements by topic, each top-level one at most once (a repeat is
    /// reported); the scenario's own settings are checked on the way.
    fn statements<'f>(&mut self, file: &'f File) -> Statements<'f> {
        let mut st = Statements::default();
        for item in &file.items {
            let Item {
                keyword,
                span,
                kind,
            } = item;
            match kind {
                ItemKind::Scenario(s) => {
                    if self.first("scenario", *keyword) {
                        st.name = Some(s.value.clone());
                    }
                }
                ItemKind::Description(s) => {
                    if self.first("description", *keyword) {
                        st.description = Some(s.value.clone());
                    }
                }
                ItemKind::Grid(block) => {
                    if self.first("grid", *keyword) {
                        st.grid_block = Some(block);
                    }
                }
                ItemKind::States(block) => {
                    if self.first("states", *keyword) {
                        st.states_block = Some((block, *keyword));
                    }
                }
                ItemKind::Tiles(entries) => {
                    if self.first("tiles", *keyword) {
                        st.tile_entries = entries;
                    }
                }
                ItemKind::Legend(word) => {
                    if self.first("legend", *keyword) {
                        st.legend = self.check_legend_name(word);
                    }
                }
                ItemKind::Start(entries) => {
                    if self.first("start", *keyword) {
                        st.starts = Some((entries.as_slice(), *span));
                    }
                }
                ItemKind::GridAfter(g) => st.later_grids.push(g),
                ItemKind::Policy(block) => st.policies.push(block),
                ItemKind::Learner(block) => st.learners.push(block),
                ItemKind::Expect(stmt) => st.expects.push(stmt),
                ItemKind::QEntry(e) => st.q_entries.push(e),
                ItemKind::Cells(words) => {
                    if self.first("cells", *keyword) {
                        st.xy = tables::check_cells(self, words, *span);
                    }
                }
                other => self.check_setting(&mut st.top, other, *keyword, *span),
            }
        }
        st
    }

    fn check_file(
        &mut self,
        file: &File,
        source: &str,
        default_name: &str,
        limits: Limits,
    ) -> Option<Scenario> {
        let st = self.statements(file);
        let (grid_block, legend, top) = (st.grid_block, st.legend, &st.top);
        let (tiles, failed) = self.check_tiles(st.tile_entries, legend);
        let discount = top.discount.as_ref().map_or(1.0, |d| d.value);
        self.policy_names = policies::declared_names(self, &st.policies);
        let (mut learners, invalid_learners) =
            learner::check_learners(self, &st.learners, discount);
        let step_reward = top.step_reward.clone().unwrap_or(Reward::Constant(0.0));
        self.check_plus_step(&tiles, &step_reward);
        let states_block = st.states_block;
        if let (Some(block), Some((_, keyword))) = (grid_block, states_block) {
            self.report(StatesError::GridAndStates { grid: block.span }, keyword);
        }
        if grid_block.is_none() && states_block.is_none() {
            self.report(GridError::NoGrid, Span::new(0, 0));
        }
        // A `states` block is checked into a one-row grid; its own spans stand in for the
        // grid block's.
        let states = states_block
            .filter(|_| grid_block.is_none())
            .and_then(|(block, _)| self.check_states(block));
        let states_span = states_block.map(|(block, _)| ast::Block {
            lines: Vec::new(),
            span: block.span,
        });
        let grid_block = grid_block.or(states_span.as_ref());
        // Without a valid grid, everything that does not need it is still checked, so a
        // bad grid does not hide the file's other mistakes.
        let (mut grid, explicit, explicit_start, explicit_actions) = match states {
            Some(states) => (
                Some(states.grid),
                Some(states.explicit),
                Some(states.start),
                Some(states.actions),
            ),
            None if states_block.is_some() => (None, None, None, None),
            None => (
                grid_block.and_then(|block| {
                    let exits = legend == Some(Legend::Cs188);
                    self.check_grid(block, tiles, &failed, (exits, st.xy), limits)
                }),
                None,
                None,
                None,
            ),
        };
        // A changing environment: from here on `grid` holds the final map. A `states`
        // file has one model: a later grid is a grid beside its states.
        if let (Some((_, keyword)), Some(later)) = (states_block, st.later_grids.first()) {
            let both = StatesError::GridAndStates {
                grid: later.block.span,
            };
            self.report(both, keyword);
        }
        let earlier = match (grid.as_mut(), grid_block) {
            // A states file has no earlier maps (a later grid was reported above).
            (Some(_), _) if states_block.is_some() => Some(Vec::new()),
            (Some(grid), Some(block)) => self.later_grids(grid, block, &st.later_grids, &failed),
            _ => None,
        };
        let actions = match &grid {
            Some(_) if explicit_actions.is_some() => explicit_actions,
            Some(grid) => self.check_actions(top, grid),
            // Without a grid, expectations are checked against the actions as declared.
            None => Some(
                top.actions
                    .as_ref()
                    .map_or_else(|| Action::ALL.to_vec(), |(actions, _)| actions.clone()),
            ),
        };
        let size = grid.as_ref().zip(actions.as_ref()).zip(grid_block);
        let size = size.map(|((g, a), b)| ((g.rows * g.cols) as u64, a.len() as u64, b.span));
        budget::check_work(self, &learners, size, limits);
        // After the budget: each learner's entries are bounded by the table it keeps.
        let tables = (grid.as_ref(), actions.as_deref());
        tables::check_tables(
            self,
            &st.q_entries,
            &st.learners,
            tables.0,
            tables.1,
            &mut learners,
        );
        policies::resolve(
            self,
            &st.policies,
            grid.as_ref(),
            actions.as_deref(),
            &mut learners,
        );
        let dynamics = self.check_dynamics(top, grid.as_ref());
        let start = match explicit_start {
            Some(start) => Some(start),
            None => self.start_of(st.starts, grid.as_ref().zip(grid_block), source),
        };
        let expectations = expect::check_expectations(
            self,
            &st.expects,
            grid.as_ref(),
            &actions,
            (&learners, &invalid_learners),
            source,
        );
        let (grid, block) = (grid?, grid_block?);
        let earlier = earlier?;
        if !self.earlier_starts(&grid, &earlier, start.as_ref()?) {
            return None;
        }
        let goal_cells = goal_cells(&grid);
        Some(Scenario {
            name: st.name.unwrap_or_else(|| default_name.to_owned()),
            description: st.description,
            rows: grid.rows,
            cols: grid.cols,
            tiles: grid.tiles,
            cells: grid.cells,
            start: start?,
            actions: actions?,
            step_reward,
            bump_reward: top.bump_reward.clone(),
            dynamics: dynamics?,
            discount,
            episode_limit: top.episode_limit,
            sweep_windows: top.sweep_windows,
            learners,
            expectations,
            skipped: Vec::new(),
            spans: SourceSpans {
                // The final map's block: the model is compiled from it.
                grid: st
                    .later_grids
                    .last()
                    .map_or(block.span, |later| later.block.span),
                discount: top.discount.as_ref().map(|d| d.span),
                sweep_first: top.sweep_spans.0,
                sweep_last: top.sweep_spans.1,
                goal_cells,
            },
            coords: grid.coords,
            earlier: earlier.into_iter().map(|e| e.map).collect(),
            explicit,
        })
    }

    /// The start distribution on a valid grid (and its block); without one, only the
    /// probabilities of a `start` block can be checked.
    fn start_of(
        &mut self,
        starts: Option<(&[ast::StartEntry], Span)>,
        grid: Option<(&Grid, &ast::Block)>,
        source: &str,
    ) -> Option<StartDistribution> {
        if let Some((grid, block)) = grid {
            return self.check_start(starts, grid, block.span, source);
        }
        for entry in starts.map_or(&[][..], |(entries, _)| entries) {
            settings::probability(self, &entry.probability);
        }
        None
    }

    fn check_legend_name(&mut self, word: &Spanned<String>) -> Option<Legend> {
        match word.value.as_str() {
            "frozen-lake" | "frozen_lake" | "frozenlake" => Some(Legend::FrozenLake),
            "cs188" => Some(Legend::Cs188),
            other => {
                let name = other.to_owned();
                self.report(TileError::UnknownLegend { name }, word.span);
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
            if let Some(problem) = names::symbol_problem(&entry.symbol) {
                self.report(problem, entry.symbol.span);
                failed.insert(entry.symbol.value.clone());
                continue;
            }
            if let Some(&first) = declared.get(entry.symbol.value.as_str()) {
                let symbol = entry.symbol.value.clone();
                self.report(
                    TileError::DuplicateTile { symbol, first },
                    entry.symbol.span,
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

/// The statements of a file by topic, as [`Checker::statements`] gathers them.
#[derive(Default)]
struct Statements<'f> {
    name: Option<String>,
    description: Option<String>,
    grid_block: Option<&'f ast::Block>,
    /// `grid after N steps { }` blocks, in file order.
    later_grids: Vec<&'f ast::GridAfter>,
    /// `states { }` and its keyword.
    states_block: Option<(&'f ast::StatesBlock, Span)>,
    tile_entries: &'f [ast::TileEntry],
    legend: Option<Legend>,
    starts: Option<(&'f [ast::StartEntry], Span)>,
    learners: Vec<&'f ast::LearnerBlock>,
    /// `policy NAME { }` blocks, for predicting learners.
    policies: Vec<&'f ast::PolicyBlock>,
    expects: Vec<&'f ast::ExpectStmt>,
    top: settings::TopSettings,
    /// `Q((r, c), action) = v` statements, for every learner.
    q_entries: Vec<&'f ast::QEntryExpr>,
    /// `cells (x, y) from bottom left` was declared.
    xy: bool,
}

/// Every goal and success exit with the span of its cell, in state order.
fn goal_cells(grid: &Grid) -> Vec<(usize, Span)> {
    grid.cells
        .iter()
        .enumerate()
        .filter(|&(_, &t)| {
            matches!(
                grid.tiles[t].kind,
                TileKind::Goal | TileKind::Exit { success: true, .. }
            )
        })
        .map(|(s, _)| (s, grid.spans[s]))
        .collect()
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
    /// How the file names cells: [`Grid::cell`] reads them so.
    pub coords: Coords,
    /// A `states` block's state names, state `s` the cell `(0, s)`; empty for a grid.
    pub names: states::StateNames,
}

impl Grid {
    pub fn tile(&self, cell: Cell) -> &Tile {
        &self.tiles[self.cells[cell.row * self.cols + cell.col]]
    }

    pub fn contains(&self, row: f64, col: f64) -> Option<Cell> {
        let ok = |v: f64, n: usize| v.fract() == 0.0 && v >= 0.0 && v < n as f64;
        (ok(row, self.rows) && ok(col, self.cols)).then_some(Cell {
            row: row as usize,
            col: col as usize,
        })
    }

    /// The cell an expectation names: `(r, c)` in a grid, a state's name in a `states`
    /// file (the other form reported).
    pub fn place(&self, cx: &mut Checker, place: &ast::Place) -> Option<Cell> {
        match (place, self.names.is_empty()) {
            (ast::Place::Cell(cell), true) => self.cell(cx, cell),
            (ast::Place::Name(name), false) => {
                let found = self.names.get(&name.value);
                if found.is_none() {
                    cx.report(self.names.unknown(&name.value), name.span);
                }
                found.map(|col| Cell { row: 0, col })
            }
            (ast::Place::Cell(cell), false) => {
                cx.report(StatesError::CellInStates, cell.span);
                None
            }
            (ast::Place::Name(name), true) => {
                let name = name.value.clone();
                cx.report(StatesError::NameInGrid { name }, place.span());
                None
            }
        }
    }

    /// Report a cell outside the grid; the cell when it is inside.
    pub fn cell(
        &self,
        cx: &mut Checker,
        cell: &Spanned<(ast::Number, ast::Number)>,
    ) -> Option<Cell> {
        let (a, b) = &cell.value;
        let (row, col) = self.coords.read(a.value, b.value);
        let found = self.contains(row, col);
        if found.is_none() {
            let outside = GridError::CellOutside {
                row: a.value,
                col: b.value,
                rows: self.rows,
                cols: self.cols,
                coords: self.coords,
            };
            cx.report(outside, cell.span);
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
        (numbered_exits, xy): (bool, bool),
        limits: Limits,
    ) -> Option<Grid> {
        let rows = grid::cut_rows(&block.lines, &mut self.errors);
        if rows.is_empty() || rows.iter().all(Vec::is_empty) {
            self.report(GridError::EmptyGrid, block.span);
            return None;
        }
        let cols = rows[0].len();
        let ragged = self.ragged_rows(block, &rows);
        let n = rows.len().saturating_mul(cols);
        if n > limits.max_cells {
            let too_large = GridError::TooLarge {
                cells: n,
                limit: limits.max_cells,
            };
            self.report(too_large, block.span);
            return None;
        }
        if ragged {
            return None;
        }
        let coords = if xy {
            Coords::XyFromBottom { rows: rows.len() }
        } else {
            Coords::RowCol
        };
        let tile_list: Vec<Tile> = tiles.iter().map(|(t, _)| t.clone()).collect();
        let (cells, extra) = self.resolve_cells(&rows, &tile_list, failed, numbered_exits)?;
        let mut all = tile_list;
        all.extend(extra);
        let mut grid = Grid {
            rows: rows.len(),
            cols,
            tiles: all,
            cells,
            spans: rows.iter().flatten().map(|t| t.span).collect(),
            coords,
            names: states::StateNames::default(),
        };
        self.check_teleports(&grid, &tiles);
        tables::teleports_to_rows(&mut grid.tiles, coords);
        Some(grid)
    }

    /// Report every row whose length differs from the first's; true when there is one.
    fn ragged_rows(&mut self, block: &ast::Block, rows: &[Vec<grid::CellToken>]) -> bool {
        let cols = rows[0].len();
        let mut ragged = false;
        for (i, row) in rows.iter().enumerate().skip(1) {
            if row.len() != cols {
                ragged = true;
                let span = row.first().map_or(block.lines[i].span, |f| {
                    f.span.join(row[row.len() - 1].span)
                });
                let ragged_row = GridError::Ragged {
                    row: i,
                    cells: row.len(),
                    cols,
                    first_row: block.lines[0].span,
                };
                self.report(ragged_row, span);
            }
        }
        ragged
    }

    /// Each cell's index into the tiles, and the CS188 exits the cells add to them;
    /// `None` when a cell is not in the legend (reported).
    fn resolve_cells(
        &mut self,
        rows: &[Vec<grid::CellToken>],
        tile_list: &[Tile],
        failed: &BTreeSet<String>,
        numbered_exits: bool,
    ) -> Option<(Vec<usize>, Vec<Tile>)> {
        // Each symbol's tile index (legend entries first, then CS188 exits as they appear):
        // lookups keep a large grid with a large legend n log n.
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        for (i, t) in tile_list.iter().enumerate() {
            index.entry(t.symbol.clone()).or_insert(i);
        }
        let mut extra: Vec<Tile> = Vec::new();
        let mut cells = Vec::with_capacity(rows.len() * rows[0].len());
        let mut unknown: BTreeSet<&str> = BTreeSet::new();
        for token in rows.iter().flatten() {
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
                    self.unknown_tile(token, tile_list);
                }
            }
        }
        unknown.is_empty().then_some((cells, extra))
    }

    fn unknown_tile(&mut self, token: &grid::CellToken, tiles: &[Tile]) {
        let unknown = GridError::UnknownTile {
            symbol: token.value.clone(),
            legend: tiles.iter().map(|t| t.symbol.clone()).collect(),
        };
        self.report(unknown, token.span);
    }

    fn check_teleports(&mut self, grid: &Grid, tiles: &[(Tile, Option<Span>)]) {
        for (tile, span) in tiles {
            if let TileKind::Teleport { to, .. } = &tile.kind {
                let (row, col) = grid.coords.read(to.row as f64, to.col as f64);
                let Some(to) = grid.contains(row, col) else {
                    let outside = GridError::TeleportOutside {
                        symbol: tile.symbol.clone(),
                        row: to.row,
                        col: to.col,
                        rows: grid.rows,
                        cols: grid.cols,
                        coords: grid.coords,
                    };
                    self.report(outside, span.unwrap_or_default());
                    continue;
                };
                let target = grid.tile(to);
                if matches!(
                    target.kind,
                    TileKind::Wall
                        | TileKind::Cliff
                        | TileKind::Teleport { .. }
                        | TileKind::Exit { .. }
                ) {
                    let bad = GridError::BadTeleport {
                        symbol: tile.symbol.clone(),
                        target: target.symbol.clone(),
                    };
                    self.report(bad, span.unwrap_or_default());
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
                    let symbol = tile.symbol.clone();
                    self.report(
                        TileError::TwoRandomRewards { symbol },
                        span.unwrap_or_default(),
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
            return self.start_block(entries, span, grid, source);
        }
        let cells: Vec<Cell> = (0..grid.rows * grid.cols)
            .filter(|&s| grid.tiles[grid.cells[s]].kind == TileKind::Start)
            .map(|s| Cell {
                row: s / grid.cols,
                col: s % grid.cols,
            })
            .collect();
        if cells.is_empty() {
            self.report(GridError::NoStart, grid_span);
            return None;
        }
        let p = 1.0 / cells.len() as f64;
        Some(StartDistribution(
            cells.into_iter().map(|c| (c, p)).collect(),
        ))
    }

    /// The distribution of a `start { (row, col) probability ... }` block.
    fn start_block(
        &mut self,
        entries: &[ast::StartEntry],
        span: Span,
        grid: &Grid,
        source: &str,
    ) -> Option<StartDistribution> {
        let mut dist: Vec<(Cell, f64)> = Vec::new();
        let mut ok = true;
        for entry in entries {
            let p = settings::probability(self, &entry.probability);
            let Some(cell) = grid.cell(self, &entry.cell) else {
                ok = false;
                continue;
            };
            let tile = grid.tile(cell);
            if !tile.kind.is_state() || matches!(tile.kind, TileKind::Cliff) {
                ok = false;
                let bad = SettingError::BadStart {
                    symbol: tile.symbol.clone(),
                    kind: tile.kind.kind_name().with_article(),
                };
                self.report(bad, entry.cell.span);
            }
            if dist.iter().any(|(c, _)| *c == cell) {
                ok = false;
                self.report(SettingError::DuplicateStart, entry.cell.span);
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
                self.report(SettingError::EmptyStart, span);
            }
            return None;
        }
        let total: f64 = dist.iter().map(|(_, p)| p).sum();
        if ok && (total - 1.0).abs() > 1e-9 {
            let what = Sum::Start;
            self.report(SettingError::ProbabilitiesSum { what, total }, span);
            ok = false;
        }
        dist.retain(|(_, p)| *p > 0.0);
        dist.sort_by_key(|(c, _)| *c);
        ok.then_some(StartDistribution(dist))
    }
}
