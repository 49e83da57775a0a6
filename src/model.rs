//! The compiled model: `Scenario` -> `Mdp`, the single source of the dynamics.
//!
//! States are numbered row-major, `row * cols + col`, row 0 at the top; a wall is a
//! state that is never entered. For every state and action the outcomes are stored in
//! flat arrays (compressed rows indexed by `state * n_actions + action`, 8 bytes an
//! outcome: `store`) with their cumulative probabilities, so learners sample a step with
//! one uniform draw and a short scan: no allocation, hashing or dispatch per step.
//!
//! # The rules of the language
//!
//! [`compile`] turns a checked scenario into its exact MDP by these rules:
//!
//! - **Walls** have no outcomes and allow no action. **Goal** and **hole** cells are
//!   terminal: no outcomes, no action.
//! - **Exit** cells (CS188) allow only `exit`. Its single outcome stays in the cell with
//!   probability 1, pays the tile's exit reward (not the step reward) and terminates;
//!   it counts as a success when the tile says so. `exit` is allowed nowhere else.
//! - **Teleport** cells (Sutton & Barto's A and B): every declared move action (all
//!   actions but `exit`) moves to the tile's target with probability 1 and pays the
//!   teleport reward instead of the step reward; the target's entry reward is not paid.
//!   The outcome terminates when the target is a goal or hole (success on a goal).
//! - **Every other cell**, for each declared move action `a`:
//!   1. with probability `stay_probability` q the agent stays on its cell (a stay, not
//!      a bump); with 1 - q the slip table applies;
//!   2. a slip `(slip, p)` replaces `a` by `b`: forward `a`, left `a.turn_left()`, right
//!      `a.turn_right()`, back `a.reverse()`, stay `stay` (all slips of `stay` are `stay`);
//!   3. wind pushes the move by the wind of the column being left (`per_column`) plus
//!      the wind of the row being left (`per_row`), each its strength times its
//!      direction. Stochastic wind (Sutton & Barto Exercise 6.10) makes every non-zero
//!      strength w one of w - 1, w, w + 1 with probability 1/3 each; all combinations
//!      are enumerated;
//!   4. the target is the current cell plus `delta(b)` plus the push, clipped into the
//!      grid once (move and wind together, as in Sutton & Barto). A wall target leaves
//!      the agent where it was;
//!   5. a **bump** is a non-zero `delta(b)` + push that ends on the current cell. It pays
//!      the scenario's bump reward when there is one, otherwise the landing reward of
//!      the current tile (Gymnasium rewards by the tile landed on);
//!   6. the **landing reward** of a tile: its entry reward `step` pays the step reward,
//!      `instead r` pays r, `plus r` pays the step reward + r (a stochastic one shifted
//!      by the other's constant);
//!   7. landing on a **cliff** pays its landing reward (Gymnasium: -100, not -101) and
//!      sends the agent to the start distribution, one outcome per start cell with the
//!      product probability, not terminated; landing on a **goal** or **hole** ends the
//!      episode there (success on a goal); landing on anything else (exit and teleport
//!      cells included) is an ordinary step, their special action comes next.
//! - **Stochastic rewards**: an outcome's `reward` is the mean; `reward_dist` indexes
//!   [`Mdp::reward_dists`], identical distributions shared, in first-seen order. A `states`
//!   block's reward with a mean drawn per run has a distribution of its own and a [`Draw`]
//!   (`model::draws`): this model is the average problem, [`Mdp::problem`] a run's.
//! - Outcomes with the same next state, reward, reward distribution, termination and
//!   success are merged, then sorted by (next, terminated, reward); `cum` is cumulative
//!   with the last one exactly 1.
//!
//! Compiling is linear in the number of outcomes: per-tile rewards are resolved once,
//! and one scratch buffer is reused for every state and action.

use crate::scenario::{Action, EntryReward, Reward, Scenario, Slip, TileKind};

mod bound;
mod draws;
mod explicit;
mod phases;
mod reach;
mod store;

pub use bound::outcome_bound;
pub use draws::Draw;
pub use phases::EarlierMdp;
pub use store::{Iter as OutcomeIter, OutcomeList, Outcomes};

/// One possible result of taking an action in a state, as it is read (the model keeps it
/// in 8 bytes: `store`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub prob: f64,
    /// Cumulative probability up to and including this outcome (the last one is exactly 1).
    pub cum: f64,
    /// The expected reward (the mean of `reward_dist` when that is stochastic).
    pub reward: f64,
    pub next: u32,
    /// Index into `Mdp::reward_dists`; `u32::MAX` when the reward is the constant `reward`.
    pub reward_dist: u32,
    pub terminated: bool,
    /// The transition reaches a goal (a goal tile, or a CS188 exit with a positive reward).
    pub success: bool,
}

impl Outcome {
    pub const CONSTANT_REWARD: u32 = u32::MAX;
}

/// The exact MDP of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Mdp {
    pub rows: usize,
    pub cols: usize,
    pub n_states: usize,
    pub n_actions: usize,
    /// Declared action order: action index `a` is `actions[a]`.
    pub actions: Vec<Action>,
    /// `(state, probability)` sorted by state; probabilities sum to 1.
    pub initial: Vec<(usize, f64)>,
    /// Per state: the episode ends on entering it; it has no outcomes.
    pub terminal: Vec<bool>,
    /// Per state: a wall, never entered, never started in; it has no outcomes.
    pub wall: Vec<bool>,
    /// Per state: bit `a` set when action `a` may be taken there. Terminal and wall
    /// states allow nothing; a CS188 exit cell allows only `exit`.
    pub allowed: Vec<u16>,
    /// `offsets[s * n_actions + a] .. offsets[s * n_actions + a + 1]` indexes `outcomes`.
    pub offsets: Vec<u32>,
    pub outcomes: Outcomes,
    /// Distributions of stochastic rewards, sampled by learners.
    pub reward_dists: Vec<Reward>,
    /// Per `s * n_actions + a`: the cell the intended move enters (no slip, the wind at its
    /// nominal strength), before a cliff sends the agent back; a teleport's target; `s`
    /// itself for `exit`. [`Mdp::NO_CELL`] where the action is not allowed. This is what
    /// the greedy path of an expectation walks along.
    pub intended: Vec<u32>,
    pub discount: f64,
    pub episode_limit: Option<u64>,
    /// A changing environment (`grid after N steps`): the maps a run steps in before
    /// this one, each until the run's step count reaches its `until` (`model::phases`).
    /// This model is the final map; empty when the scenario has one grid.
    pub earlier: Vec<EarlierMdp>,
    /// The rewards whose mean each run draws (`normal(drawn R, sd)`, a `states` block's
    /// only); this model pays their average problem's means ([`Mdp::problem`]).
    pub draws: Vec<Draw>,
}

impl Mdp {
    pub const NO_CELL: u32 = u32::MAX;

    /// The outcomes of action `a` in state `s` (empty when `a` is not allowed there).
    #[inline]
    #[must_use]
    pub fn outcomes(&self, s: usize, a: usize) -> OutcomeList<'_> {
        let i = s * self.n_actions + a;
        self.outcomes
            .list(self.offsets[i] as usize..self.offsets[i + 1] as usize)
    }

    #[inline]
    #[must_use]
    pub fn is_allowed(&self, s: usize, a: usize) -> bool {
        self.allowed[s] & (1 << a) != 0
    }

    /// The allowed actions of `s`, in declared order.
    pub fn allowed_actions(&self, s: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.n_actions).filter(move |&a| self.is_allowed(s, a))
    }
}

/// The most bytes one outcome of `scenario`'s model takes, for the memory limit: a grid's
/// outcomes share the few probabilities and rewards its tiles make, so theirs are the
/// packed 16; a `states` block may give every outcome numbers of its own.
#[must_use]
pub fn outcome_bytes(scenario: &Scenario) -> u64 {
    let bytes = if scenario.explicit.is_some() {
        Outcomes::WORST_BYTES
    } else {
        Outcomes::PACKED_BYTES
    };
    bytes as u64
}

/// Compile a checked scenario into its exact MDP (the rules are in the module doc).
#[must_use]
pub fn compile(scenario: &Scenario) -> Mdp {
    // Invariant: without a cap on the outcomes, compiling cannot fail.
    compile_within(scenario, u64::MAX).expect("no cap on the outcomes")
}

/// The model has more outcomes than [`compile_within`] was allowed: at least `outcomes`
/// after `states` of its states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooLarge {
    pub outcomes: u64,
    pub states: usize,
}

/// As [`compile`], giving up with [`TooLarge`] as soon as the model has more than
/// `max_outcomes` outcomes (at most `u32::MAX - 1`, what the row offsets can index), so a
/// model too large for memory is refused before it is allocated.
///
/// # Errors
/// [`TooLarge`] when the outcomes pass `max_outcomes`.
pub fn compile_within(scenario: &Scenario, max_outcomes: u64) -> Result<Mdp, TooLarge> {
    let mut mdp = compile_map(scenario, max_outcomes)?;
    mdp.earlier = phases::compile_earlier(scenario, max_outcomes, mdp.outcomes.len() as u64)?;
    Ok(mdp)
}

/// The model of the scenario's map `scenario.cells` alone.
fn compile_map(scenario: &Scenario, max_outcomes: u64) -> Result<Mdp, TooLarge> {
    let max_outcomes =
        usize::try_from(max_outcomes.min(u64::from(u32::MAX - 1))).unwrap_or(usize::MAX);
    if let Some(explicit) = &scenario.explicit {
        return explicit::compile(scenario, explicit, max_outcomes);
    }
    let n_states = scenario.rows * scenario.cols;
    let n_actions = scenario.actions.len();
    let mut rewards = RewardTable::new(scenario);
    let builder = Builder::new(scenario);

    let raw_per_action = builder.raw_outcome_bound();
    let mut mdp = Mdp {
        rows: scenario.rows,
        cols: scenario.cols,
        n_states,
        n_actions,
        actions: scenario.actions.clone(),
        initial: builder.starts.clone(),
        terminal: Vec::with_capacity(n_states),
        wall: Vec::with_capacity(n_states),
        allowed: Vec::with_capacity(n_states),
        offsets: Vec::with_capacity(n_states * n_actions + 1),
        // An upper bound before merging (cliff fan-out aside), within the cap; untouched
        // capacity costs no memory on the platforms we ship.
        outcomes: Outcomes::with_capacity(
            n_states
                .saturating_mul(n_actions)
                .saturating_mul(raw_per_action)
                .min(max_outcomes),
        ),
        reward_dists: Vec::new(),
        intended: Vec::with_capacity(n_states * n_actions),
        discount: scenario.discount,
        episode_limit: scenario.episode_limit,
        earlier: Vec::new(),
        draws: Vec::new(),
    };
    mdp.initial.sort_by_key(|&(s, _)| s);
    mdp.offsets.push(0);

    let mut scratch: Vec<Raw> = Vec::with_capacity(raw_per_action.max(builder.starts.len()));
    let mut merged: Vec<Outcome> = Vec::with_capacity(scratch.capacity());
    for s in 0..n_states {
        let kind = &builder.kinds[s];
        mdp.wall.push(matches!(kind, TileKind::Wall));
        mdp.terminal.push(kind.is_terminal());
        let mut allowed = 0u16;
        for (a, &action) in scenario.actions.iter().enumerate() {
            scratch.clear();
            let takes = builder.outcomes(s, action, &mut rewards, &mut scratch);
            mdp.intended.push(if takes {
                state_u32(builder.intended(s, action))
            } else {
                Mdp::NO_CELL
            });
            if takes {
                // At most ten distinct actions exist, so the shift never overflows.
                allowed |= 1u16
                    .checked_shl(u32::try_from(a).unwrap_or(u32::MAX))
                    .unwrap_or(0);
            }
            if mdp.outcomes.len() + scratch.len() > max_outcomes {
                return Err(TooLarge {
                    outcomes: (mdp.outcomes.len() + scratch.len()) as u64,
                    states: s,
                });
            }
            push_merged(&mut scratch, &mut merged, &mut mdp.outcomes);
            mdp.offsets.push(offset(mdp.outcomes.len()));
        }
        mdp.allowed.push(allowed);
    }
    mdp.reward_dists = rewards.dists;
    Ok(mdp)
}

fn offset(len: usize) -> u32 {
    // Invariant: `compile_within` caps the outcomes below `u32::MAX`.
    u32::try_from(len).expect("outcome count fits in u32")
}

fn state_u32(s: usize) -> u32 {
    // Invariant: `offsets` holds one u32 entry per state and action, so a state index
    // that did not fit would already have failed in `offset`.
    u32::try_from(s).expect("state index fits in u32")
}

/// An outcome before merging.
#[derive(Debug, Clone, Copy)]
struct Raw {
    prob: f64,
    reward: f64,
    dist: u32,
    next: u32,
    terminated: bool,
    success: bool,
}

impl Raw {
    fn same(&self, other: &Raw) -> bool {
        self.next == other.next
            && self.reward.to_bits() == other.reward.to_bits()
            && self.dist == other.dist
            && self.terminated == other.terminated
            && self.success == other.success
    }
}

/// Sort the raw outcomes canonically, merge identical ones and append them to `out`
/// (through `merged`, a buffer reused for every state and action).
fn push_merged(scratch: &mut [Raw], merged: &mut Vec<Outcome>, out: &mut Outcomes) {
    // Most actions of large deterministic grids have one outcome: it is certain.
    if let [only] = scratch {
        out.push(Outcome {
            prob: 1.0,
            cum: 1.0,
            reward: only.reward,
            next: only.next,
            reward_dist: only.dist,
            terminated: only.terminated,
            success: only.success,
        });
        return;
    }
    // The key holds every merged field, so identical outcomes end up adjacent and the
    // order does not depend on the sort's stability.
    scratch.sort_unstable_by(|x, y| {
        x.next
            .cmp(&y.next)
            .then(x.terminated.cmp(&y.terminated))
            .then(x.reward.total_cmp(&y.reward))
            .then(x.dist.cmp(&y.dist))
            .then(x.success.cmp(&y.success))
    });
    merged.clear();
    let mut cum = 0.0;
    let mut i = 0;
    while i < scratch.len() {
        let head = scratch[i];
        let mut prob = head.prob;
        i += 1;
        while i < scratch.len() && scratch[i].same(&head) {
            prob += scratch[i].prob;
            i += 1;
        }
        cum += prob;
        merged.push(Outcome {
            prob,
            cum,
            reward: head.reward,
            next: head.next,
            reward_dist: head.dist,
            terminated: head.terminated,
            success: head.success,
        });
    }
    // The slip table sums to 1, so a lone outcome is certain; rounding in the sum of
    // its parts (0.6 + 0.1 + ...) must not make it 0.9999999999999999.
    if let [only] = merged.as_mut_slice() {
        only.prob = 1.0;
    }
    if let Some(last) = merged.last_mut() {
        last.cum = 1.0;
    }
    for &o in merged.iter() {
        out.push(o);
    }
}

/// A resolved reward: the mean and the index of its distribution.
#[derive(Debug, Clone, Copy)]
struct Pay {
    mean: f64,
    dist: u32,
}

/// Not yet interned into `dists`.
const UNSEEN: u32 = u32::MAX - 1;

/// Every reward an outcome can pay, resolved once per tile. Distributions are interned
/// the first time an outcome uses them, so `reward_dists` is in first-seen order.
struct RewardTable {
    /// Slot `t`: landing on tile `t`; slot `n_tiles + t`: the exit or teleport reward
    /// of tile `t`; slot `2 * n_tiles`: the bump reward.
    rewards: Vec<Reward>,
    means: Vec<f64>,
    index: Vec<u32>,
    dists: Vec<Reward>,
    n_tiles: usize,
    has_bump: bool,
}

impl RewardTable {
    fn new(scenario: &Scenario) -> RewardTable {
        let n_tiles = scenario.tiles.len();
        let step = &scenario.step_reward;
        let mut rewards = Vec::with_capacity(2 * n_tiles + 1);
        for tile in &scenario.tiles {
            rewards.push(match &tile.entry {
                EntryReward::Step => step.clone(),
                EntryReward::Instead(r) => r.clone(),
                EntryReward::PlusStep(r) => plus(step, r),
            });
        }
        for tile in &scenario.tiles {
            rewards.push(match &tile.kind {
                TileKind::Exit { reward, .. } | TileKind::Teleport { reward, .. } => reward.clone(),
                _ => Reward::Constant(0.0),
            });
        }
        let has_bump = scenario.bump_reward.is_some();
        rewards.push(
            scenario
                .bump_reward
                .clone()
                .unwrap_or(Reward::Constant(0.0)),
        );
        let means = rewards.iter().map(Reward::mean).collect();
        let index = rewards
            .iter()
            .map(|r| {
                if r.is_constant() {
                    Outcome::CONSTANT_REWARD
                } else {
                    UNSEEN
                }
            })
            .collect();
        RewardTable {
            rewards,
            means,
            index,
            dists: Vec::new(),
            n_tiles,
            has_bump,
        }
    }

    fn slot(&mut self, slot: usize) -> Pay {
        if self.index[slot] == UNSEEN {
            let reward = &self.rewards[slot];
            let found = self.dists.iter().position(|d| d == reward);
            let i = found.unwrap_or_else(|| {
                self.dists.push(reward.clone());
                self.dists.len() - 1
            });
            // Invariant: at most 2 * tiles + 1 distributions exist.
            self.index[slot] = u32::try_from(i).expect("few reward distributions");
        }
        Pay {
            mean: self.means[slot],
            dist: self.index[slot],
        }
    }

    fn landing(&mut self, tile: usize) -> Pay {
        self.slot(tile)
    }

    fn special(&mut self, tile: usize) -> Pay {
        self.slot(self.n_tiles + tile)
    }

    fn bump(&mut self, tile: usize) -> Pay {
        if self.has_bump {
            self.slot(2 * self.n_tiles)
        } else {
            self.landing(tile)
        }
    }
}

/// `step + extra` as one distribution. The checker forbids both being stochastic;
/// should it happen anyway, the stochastic part of `extra` is kept and shifted by the
/// step's mean, so the mean is still exact.
fn plus(step: &Reward, extra: &Reward) -> Reward {
    match (step, extra) {
        (Reward::Constant(a), Reward::Constant(b)) => Reward::Constant(a + b),
        (Reward::Constant(c), r) | (r, Reward::Constant(c)) => shift(r, *c),
        (s, r) => shift(r, s.mean()),
    }
}

fn shift(reward: &Reward, c: f64) -> Reward {
    match reward {
        Reward::Constant(r) => Reward::Constant(r + c),
        Reward::Normal { mean, sd } => Reward::Normal {
            mean: mean + c,
            sd: *sd,
        },
        Reward::Choice(items) => Reward::Choice(items.iter().map(|&(v, p)| (v + c, p)).collect()),
    }
}

/// Up to three `(strength, probability)` choices of one wind component.
#[derive(Debug, Clone, Copy)]
struct Gusts {
    items: [(i64, f64); 3],
    len: usize,
    /// The declared strength, before any gust.
    nominal: i64,
}

impl Gusts {
    const CALM: Gusts = Gusts {
        items: [(0, 1.0); 3],
        len: 1,
        nominal: 0,
    };

    fn new(strength: i64, stochastic: bool) -> Gusts {
        if strength != 0 && stochastic {
            let third = 1.0 / 3.0;
            Gusts {
                items: [
                    (strength - 1, third),
                    (strength, third),
                    (strength + 1, third),
                ],
                len: 3,
                nominal: strength,
            }
        } else {
            Gusts {
                items: [(strength, 1.0); 3],
                len: 1,
                nominal: strength,
            }
        }
    }

    fn iter(&self) -> impl Iterator<Item = (i64, f64)> + '_ {
        self.items[..self.len].iter().copied()
    }
}

/// What `compile` needs of a scenario, laid out for the per-state loop.
struct Builder<'a> {
    scenario: &'a Scenario,
    /// Per state: the tile index and kind.
    tile_of: &'a [usize],
    kinds: Vec<&'a TileKind>,
    starts: Vec<(usize, f64)>,
    /// Per column and per row: the gusts and the direction's delta.
    column_wind: Vec<Gusts>,
    column_dir: (i64, i64),
    row_wind: Vec<Gusts>,
    row_dir: (i64, i64),
}

impl<'a> Builder<'a> {
    fn new(scenario: &'a Scenario) -> Builder<'a> {
        let kinds = scenario
            .cells
            .iter()
            .map(|&t| &scenario.tiles[t].kind)
            .collect();
        let starts = scenario
            .start
            .0
            .iter()
            .map(|&(cell, p)| (scenario.state_of(cell), p))
            .collect();
        let wind = scenario.dynamics.wind.as_ref();
        let stochastic = wind.is_some_and(|w| w.stochastic);
        let gusts = |per: Option<&(Action, Vec<i64>)>, n: usize| -> (Vec<Gusts>, (i64, i64)) {
            match per {
                Some((dir, strengths)) => (
                    (0..n)
                        .map(|i| {
                            strengths
                                .get(i)
                                .map_or(Gusts::CALM, |&w| Gusts::new(w, stochastic))
                        })
                        .collect(),
                    dir.delta(),
                ),
                None => (vec![Gusts::CALM; n], (0, 0)),
            }
        };
        let (column_wind, column_dir) =
            gusts(wind.and_then(|w| w.per_column.as_ref()), scenario.cols);
        let (row_wind, row_dir) = gusts(wind.and_then(|w| w.per_row.as_ref()), scenario.rows);
        Builder {
            scenario,
            tile_of: &scenario.cells,
            kinds,
            starts,
            column_wind,
            column_dir,
            row_wind,
            row_dir,
        }
    }

    /// The cell that `action` in `s` enters as intended (see [`Mdp::intended`]).
    fn intended(&self, s: usize, action: Action) -> usize {
        match self.kinds[s] {
            TileKind::Teleport { to, .. } => return self.scenario.state_of(*to),
            TileKind::Exit { .. } => return s,
            _ => {}
        }
        let (rows, cols) = (self.scenario.rows, self.scenario.cols);
        let (row, col) = (s / cols, s % cols);
        let (dr, dc) = action.delta();
        let (wc, wr) = (self.column_wind[col].nominal, self.row_wind[row].nominal);
        let move_r = dr + self.column_dir.0 * wc + self.row_dir.0 * wr;
        let move_c = dc + self.column_dir.1 * wc + self.row_dir.1 * wr;
        let target = clip(row, move_r, rows) * cols + clip(col, move_c, cols);
        if matches!(self.kinds[target], TileKind::Wall) {
            s
        } else {
            target
        }
    }

    /// How many raw outcomes one action can have before merging, cliffs aside.
    fn raw_outcome_bound(&self) -> usize {
        let most = |g: &[Gusts]| g.iter().map(|g| g.len).max().unwrap_or(1);
        1 + self.scenario.dynamics.slips.len() * most(&self.column_wind) * most(&self.row_wind)
    }

    /// Push the raw outcomes of `action` in `s`; whether the action is allowed there.
    fn outcomes(
        &self,
        s: usize,
        action: Action,
        rewards: &mut RewardTable,
        out: &mut Vec<Raw>,
    ) -> bool {
        let tile = self.tile_of[s];
        match self.kinds[s] {
            TileKind::Wall | TileKind::Goal | TileKind::Hole => false,
            TileKind::Exit { success, .. } => {
                if action != Action::Exit {
                    return false;
                }
                let pay = rewards.special(tile);
                out.push(Raw {
                    prob: 1.0,
                    reward: pay.mean,
                    dist: pay.dist,
                    next: state_u32(s),
                    terminated: true,
                    success: *success,
                });
                true
            }
            _ if action == Action::Exit => false,
            TileKind::Teleport { to, .. } => {
                let next = self.scenario.state_of(*to);
                let pay = rewards.special(tile);
                let kind = self.kinds.get(next).copied();
                out.push(Raw {
                    prob: 1.0,
                    reward: pay.mean,
                    dist: pay.dist,
                    next: state_u32(next),
                    terminated: kind.is_some_and(TileKind::is_terminal),
                    success: matches!(kind, Some(TileKind::Goal)),
                });
                true
            }
            TileKind::Floor | TileKind::Start | TileKind::Cliff => {
                self.moves(s, action, rewards, out);
                true
            }
        }
    }

    /// The raw outcomes of a move action on an ordinary cell.
    fn moves(&self, s: usize, action: Action, rewards: &mut RewardTable, out: &mut Vec<Raw>) {
        let dynamics = &self.scenario.dynamics;
        let q = dynamics.stay_probability;
        if q > 0.0 {
            self.land(s, s, q, false, rewards, out);
        }
        let (rows, cols) = (self.scenario.rows, self.scenario.cols);
        let (row, col) = (s / cols, s % cols);
        for &(slip, p) in &dynamics.slips {
            let prob = (1.0 - q) * p;
            if prob <= 0.0 {
                continue;
            }
            let (dr, dc) = actual(action, slip).delta();
            for (wc, pc) in self.column_wind[col].iter() {
                for (wr, pr) in self.row_wind[row].iter() {
                    let move_r = dr + self.column_dir.0 * wc + self.row_dir.0 * wr;
                    let move_c = dc + self.column_dir.1 * wc + self.row_dir.1 * wr;
                    let target = clip(row, move_r, rows) * cols + clip(col, move_c, cols);
                    let target = if matches!(self.kinds[target], TileKind::Wall) {
                        s
                    } else {
                        target
                    };
                    let bump = (move_r, move_c) != (0, 0) && target == s;
                    self.land(s, target, prob * pc * pr, bump, rewards, out);
                }
            }
        }
    }

    /// Land on `target` from `s` with probability `prob`.
    #[inline]
    fn land(
        &self,
        s: usize,
        target: usize,
        prob: f64,
        bump: bool,
        rewards: &mut RewardTable,
        out: &mut Vec<Raw>,
    ) {
        let tile = self.tile_of[target];
        let pay = if bump {
            rewards.bump(self.tile_of[s])
        } else {
            rewards.landing(tile)
        };
        let raw = |next: usize, prob: f64, terminated: bool, success: bool| Raw {
            prob,
            reward: pay.mean,
            dist: pay.dist,
            next: state_u32(next),
            terminated,
            success,
        };
        match self.kinds[target] {
            TileKind::Cliff => {
                out.extend(
                    self.starts
                        .iter()
                        .map(|&(start, p)| raw(start, prob * p, false, false)),
                );
            }
            TileKind::Goal => out.push(raw(target, prob, true, true)),
            TileKind::Hole => out.push(raw(target, prob, true, false)),
            _ => out.push(raw(target, prob, false, false)),
        }
    }
}

/// The move actually made when `slip` replaces the intended `action`.
fn actual(action: Action, slip: Slip) -> Action {
    match slip {
        Slip::Forward => action,
        Slip::Left => action.turn_left(),
        Slip::Right => action.turn_right(),
        Slip::Back => action.reverse(),
        Slip::Stay => Action::Stay,
    }
}

/// `at + delta` clipped into `0..n`.
fn clip(at: usize, delta: i64, n: usize) -> usize {
    let at = i64::try_from(at).unwrap_or(i64::MAX);
    let max = i64::try_from(n).unwrap_or(i64::MAX) - 1;
    // Clamped into 0..n, so the conversion back cannot fail.
    usize::try_from(at.saturating_add(delta).clamp(0, max.max(0))).unwrap_or(0)
}
