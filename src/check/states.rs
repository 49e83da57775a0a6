//! Checking a `states` block: [`ast::StatesBlock`] -> the one-row [`Grid`] the rest of the
//! checker reads, the [`Explicit`] outcomes the model compiles, the start distribution and
//! the actions (every name the block gives an action, in first-written order).
//!
//! State `s` is the `s`-th name the block writes (as the source of a line; a next state
//! does not declare one) and the cell `(0, s)`: a `start` cell when it is a start state,
//! a `goal` when it is declared `goal`, a `hole` (terminal, not a success) when `terminal`,
//! and a `floor` cell otherwise.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::error::StatesError;
use super::settings::{check_outcome_reward, probability};
use super::{Checker, Grid};
use crate::ast::{self, OutcomeExpr, Span, StateFlag, StateLine};
use crate::scenario::{
    Action, Cell, Coords, EntryReward, Explicit, ExplicitOutcome, Reward, StartDistribution, Tile,
    TileKind,
};

/// The most actions all states together may name: the width of the model's action masks.
pub const MAX_ACTIONS: usize = 16;

/// What a valid `states` block gives the checker.
pub(crate) struct States {
    pub grid: Grid,
    pub explicit: Explicit,
    pub start: StartDistribution,
    pub actions: Vec<Action>,
}

/// What the block says of one state.
#[derive(Default)]
struct Decl {
    first: Span,
    declared: Option<Span>,
    start: Option<(Span, Option<f64>)>,
    terminal: Option<Span>,
    goal: bool,
}

/// A `states` block's names, looked up by name in logarithmic time (a file of many states
/// and outcomes checks in time linear in its size), and shared by the unknown-name
/// diagnostics.
#[derive(Debug, Clone, Default)]
pub(crate) struct StateNames {
    list: Arc<[String]>,
    index: BTreeMap<String, usize>,
    /// Unknown names reported so far: the first [`LISTED_UNKNOWN`] get the list in
    /// their help.
    unknown: std::cell::Cell<usize>,
}

/// Unknown state names whose help suggests or lists the known ones.
const LISTED_UNKNOWN: usize = 50;

impl StateNames {
    fn new(names: &[String]) -> StateNames {
        StateNames {
            list: names.into(),
            index: names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), i))
                .collect(),
            unknown: std::cell::Cell::new(0),
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    pub(crate) fn get(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }

    /// The diagnostic for `name`, which is not a state.
    pub(crate) fn unknown(&self, name: &str) -> StatesError {
        let seen = self.unknown.get();
        self.unknown.set(seen + 1);
        let known = if seen < LISTED_UNKNOWN {
            Arc::clone(&self.list)
        } else {
            Arc::from(Vec::new())
        };
        StatesError::UnknownState {
            name: name.to_owned(),
            known,
        }
    }
}

/// Tile indices of the one-row grid.
const FLOOR: usize = 0;
const START: usize = 1;
const GOAL: usize = 2;
const TERMINAL: usize = 3;

impl Checker {
    pub(crate) fn check_states(&mut self, block: &ast::StatesBlock) -> Option<States> {
        let mut index: BTreeMap<&str, usize> = BTreeMap::new();
        let mut decls: Vec<Decl> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        let mut ok = true;
        // First every state, so that an outcome may lead to a state written below it.
        for line in &block.lines {
            let (StateLine::Declare { name, .. } | StateLine::Move { state: name, .. }) = line;
            let s = *index.entry(name.value.as_str()).or_insert_with(|| {
                names.push(name.value.clone());
                decls.push(Decl {
                    first: name.span,
                    ..Decl::default()
                });
                decls.len() - 1
            });
            if let StateLine::Declare { name, flags, .. } = line {
                ok &= self.declare(&mut decls[s], name, flags);
            }
        }
        if names.is_empty() {
            self.report(StatesError::NoStates, block.span);
            return None;
        }
        let lookup = StateNames::new(&names);
        let mut actions: Vec<&str> = Vec::new();
        let mut moves: Vec<Vec<(usize, Vec<ExplicitOutcome>, Span)>> =
            (0..names.len()).map(|_| Vec::new()).collect();
        for line in &block.lines {
            let StateLine::Move {
                state,
                action,
                outcomes,
                ..
            } = line
            else {
                continue;
            };
            // Every source state was named in the first pass.
            let s = index.get(state.value.as_str()).copied().unwrap_or(0);
            if let Some(declared) = decls[s].terminal {
                let state = state.value.clone();
                self.report(
                    StatesError::ActionOfTerminal { state, declared },
                    action.span,
                );
                ok = false;
                continue;
            }
            let a = match actions.iter().position(|n| *n == action.value) {
                Some(a) => a,
                None => {
                    actions.push(&action.value);
                    actions.len() - 1
                }
            };
            if let Some((_, _, first)) = moves[s].iter().find(|(b, _, _)| *b == a) {
                let first = *first;
                let dup = StatesError::DuplicateAction {
                    state: state.value.clone(),
                    action: action.value.clone(),
                    first,
                };
                self.report(dup, action.span);
                ok = false;
                continue;
            }
            match self.outcomes(outcomes, &lookup) {
                Some(list) => moves[s].push((a, list, action.span)),
                // Kept, empty, so that a second line of the action is still reported.
                None => {
                    moves[s].push((a, Vec::new(), action.span));
                    ok = false;
                }
            }
        }
        if actions.len() > MAX_ACTIONS {
            let count = actions.len();
            self.report(
                StatesError::TooManyActions {
                    count,
                    max: MAX_ACTIONS,
                },
                block.span,
            );
            return None;
        }
        for (s, decl) in decls.iter().enumerate() {
            if decl.terminal.is_none() && moves[s].is_empty() && ok {
                let state = names[s].clone();
                self.report(StatesError::NoActions { state }, decl.first);
                ok = false;
            }
        }
        let start = self.explicit_start(&decls, block.span)?;
        if !ok {
            return None;
        }
        let Some(actions) = actions
            .into_iter()
            .map(Action::named)
            .collect::<Option<Vec<Action>>>()
        else {
            self.report(
                StatesError::TooManyNames {
                    bytes: crate::vocab::NAME_BYTES,
                },
                Span::new(block.span.start, block.span.start + "states".len()),
            );
            return None;
        };
        let moves: Vec<Vec<Vec<ExplicitOutcome>>> = moves
            .into_iter()
            .map(|list| {
                let mut per_action = vec![Vec::new(); actions.len()];
                for (a, outcomes, _) in list {
                    per_action[a] = outcomes;
                }
                per_action
            })
            .collect();
        if !self.all_reachable(&moves, &start, &names, &decls) {
            return None;
        }
        let cells = decls
            .iter()
            .map(|d| match (d.start, d.goal, d.terminal) {
                (Some(_), ..) => START,
                (None, true, _) => GOAL,
                (None, false, Some(_)) => TERMINAL,
                (None, false, None) => FLOOR,
            })
            .collect();
        let grid = Grid {
            rows: 1,
            cols: names.len(),
            tiles: state_tiles(),
            cells,
            spans: decls.iter().map(|d| d.first).collect(),
            coords: Coords::RowCol,
            names: lookup,
        };
        Some(States {
            grid,
            explicit: Explicit { names, moves },
            start,
            actions,
        })
    }

    /// Record a declaration line's flags; false when it has a mistake (reported).
    fn declare(
        &mut self,
        decl: &mut Decl,
        name: &ast::Spanned<String>,
        flags: &[StateFlag],
    ) -> bool {
        if let Some(first) = decl.declared {
            let dup = StatesError::DuplicateState {
                name: name.value.clone(),
                first,
            };
            self.report(dup, name.span);
            return false;
        }
        decl.declared = Some(name.span);
        let mut ok = true;
        for flag in flags {
            match flag {
                StateFlag::Start(span, p) => {
                    if decl.start.is_some() {
                        self.report(StatesError::DuplicateFlag { flag: "start" }, *span);
                        ok = false;
                        continue;
                    }
                    let p = match p {
                        Some(p) => match probability(self, p) {
                            Some(v) => Some(v),
                            None => {
                                ok = false;
                                continue;
                            }
                        },
                        None => None,
                    };
                    decl.start = Some((*span, p));
                }
                StateFlag::Terminal(span) | StateFlag::Goal(span) => {
                    if decl.terminal.is_some() {
                        let flag = if matches!(flag, StateFlag::Goal(_)) {
                            "goal"
                        } else {
                            "terminal"
                        };
                        self.report(StatesError::DuplicateFlag { flag }, *span);
                        ok = false;
                        continue;
                    }
                    decl.terminal = Some(*span);
                    decl.goal = matches!(flag, StateFlag::Goal(_));
                }
            }
        }
        if let (Some((span, _)), Some(_)) = (decl.start, decl.terminal) {
            let state = name.value.clone();
            self.report(StatesError::StartTerminal { state }, span);
            ok = false;
        }
        ok
    }

    /// One action's outcomes, checked: known states, probabilities in [0, 1] that sum to 1.
    fn outcomes(
        &mut self,
        outcomes: &[OutcomeExpr],
        names: &StateNames,
    ) -> Option<Vec<ExplicitOutcome>> {
        let mut list: Vec<ExplicitOutcome> = Vec::new();
        let mut ok = true;
        let alone = outcomes.len() == 1;
        let mut total = 0.0;
        for o in outcomes {
            let next = names.get(&o.next.value);
            if next.is_none() {
                self.report(names.unknown(&o.next.value), o.next.span);
                ok = false;
            }
            let prob = match &o.probability {
                Some(p) => probability(self, p),
                None if alone => Some(1.0),
                None => {
                    self.report(StatesError::MissingProbability, o.span);
                    None
                }
            };
            let reward = match &o.reward {
                Some(r) => check_outcome_reward(self, r),
                None => Some((Reward::Constant(0.0), None)),
            };
            let (Some(next), Some(prob), Some((reward, drawn))) = (next, prob, reward) else {
                ok = false;
                continue;
            };
            if list
                .iter()
                .any(|x| x.next == next && x.reward == reward && x.drawn == drawn)
            {
                let name = o.next.value.clone();
                self.report(StatesError::DuplicateOutcome { name }, o.span);
                ok = false;
                continue;
            }
            total += prob;
            list.push(ExplicitOutcome {
                prob,
                next,
                reward,
                drawn,
            });
        }
        if !ok {
            return None;
        }
        if (total - 1.0).abs() > 1e-9 {
            let span = outcomes
                .first()
                .zip(outcomes.last())
                .map_or(Span::new(0, 0), |(a, b)| a.span.join(b.span));
            self.report(
                StatesError::Sum {
                    total,
                    start: false,
                },
                span,
            );
            return None;
        }
        Some(list)
    }

    /// The start distribution: as the `start` flags give it, uniform when none has a
    /// probability.
    fn explicit_start(&mut self, decls: &[Decl], block: Span) -> Option<StartDistribution> {
        let starts: Vec<(usize, Span, Option<f64>)> = decls
            .iter()
            .enumerate()
            .filter_map(|(s, d)| d.start.map(|(span, p)| (s, span, p)))
            .collect();
        let Some(&(_, first_span, _)) = starts.first() else {
            self.report(StatesError::NoStart, block);
            return None;
        };
        let given = starts.iter().filter(|(_, _, p)| p.is_some()).count();
        let cell = |s: usize| Cell { row: 0, col: s };
        if given == 0 {
            let p = 1.0 / starts.len() as f64;
            return Some(StartDistribution(
                starts.iter().map(|&(s, _, _)| (cell(s), p)).collect(),
            ));
        }
        if given < starts.len() {
            let at = starts
                .iter()
                .find(|(_, _, p)| p.is_none())
                .map_or(first_span, |&(_, span, _)| span);
            self.report(StatesError::MixedStart, at);
            return None;
        }
        let total: f64 = starts.iter().filter_map(|(_, _, p)| *p).sum();
        if (total - 1.0).abs() > 1e-9 {
            self.report(StatesError::Sum { total, start: true }, first_span);
            return None;
        }
        Some(StartDistribution(
            starts
                .iter()
                .map(|&(s, _, p)| (cell(s), p.unwrap_or(0.0)))
                .collect(),
        ))
    }

    /// Report every state no start reaches (with positive probability); true when none.
    fn all_reachable(
        &mut self,
        moves: &[Vec<Vec<ExplicitOutcome>>],
        start: &StartDistribution,
        names: &[String],
        decls: &[Decl],
    ) -> bool {
        let mut seen = vec![false; names.len()];
        let mut stack: Vec<usize> = start
            .0
            .iter()
            .filter(|(_, p)| *p > 0.0)
            .map(|(c, _)| c.col)
            .collect();
        while let Some(s) = stack.pop() {
            if std::mem::replace(&mut seen[s], true) {
                continue;
            }
            for o in moves[s].iter().flatten() {
                if o.prob > 0.0 && !seen[o.next] {
                    stack.push(o.next);
                }
            }
        }
        let mut ok = true;
        for (s, reached) in seen.iter().enumerate() {
            if !reached {
                let state = names[s].clone();
                self.report(StatesError::Unreachable { state }, decls[s].first);
                ok = false;
            }
        }
        ok
    }
}

/// The four tiles of a one-row states grid, indexed by [`FLOOR`], [`START`], [`GOAL`] and
/// [`TERMINAL`].
fn state_tiles() -> Vec<Tile> {
    let tile = |symbol: &str, kind| Tile {
        symbol: symbol.to_owned(),
        kind,
        entry: EntryReward::Step,
    };
    vec![
        tile("state", TileKind::Floor),
        tile("start", TileKind::Start),
        tile("goal", TileKind::Goal),
        tile("terminal", TileKind::Hole),
    ]
}
