//! The checked scenario: the output of `check`, the input of `model`.
//!
//! Every value here has passed the checker, so later phases never re-validate:
//! probabilities are in [0, 1] and sum to 1, cells are inside the grid, names are
//! resolved to indices, and every learner setting is in range. Spans are kept only
//! where a later phase reports against the source (expectations, learner names).
//! The words a file writes for these types (names, parse forms, families) are in
//! [`crate::vocab`]; their glyphs in policy art are in [`crate::art`].

use crate::ast::Span;

mod sweep;
pub use sweep::{INTERIM_EPISODES, Sweep, SweepPoint, SweepWindows, same_value, sweeps_of};

/// A cell as `(row, col)`, row 0 at the top.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Cell {
    pub row: usize,
    pub col: usize,
}

/// How a file names its cells (`cells (x, y) from bottom left`); every cell the file
/// writes is read, and every cell a report, trace or diagnostic writes is named, this
/// way. Inside, cells are always `(row, col)` from the top left ([`Cell`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coords {
    /// `(row, col)`, row 0 at the top: the default.
    #[default]
    RowCol,
    /// `(x, y)`, x the column and y counted up from the bottom row (CS188, AIMA), in a
    /// grid of `rows` rows.
    XyFromBottom { rows: usize },
}

impl Coords {
    /// The cell a file writes as `(a, b)`, as `(row, col)` numbers (not yet checked to
    /// be inside the grid; a `y` above the top row gives a negative row).
    #[must_use]
    pub fn read(self, a: f64, b: f64) -> (f64, f64) {
        match self {
            Coords::RowCol => (a, b),
            Coords::XyFromBottom { rows } => (rows as f64 - 1.0 - b, a),
        }
    }

    /// The numbers a file writes for `c`.
    #[must_use]
    pub fn written(self, c: Cell) -> (usize, usize) {
        match self {
            Coords::RowCol => (c.row, c.col),
            Coords::XyFromBottom { rows } => (c.col, rows.saturating_sub(1 + c.row)),
        }
    }
}

/// One of the moves an agent can take. The scenario declares which ones exist and
/// in which order; that order is the action index everywhere (Q tables, JSON, art).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Action {
    Up,
    Right,
    Down,
    Left,
    UpRight,
    DownRight,
    DownLeft,
    UpLeft,
    Stay,
    /// CS188's exit: the only action on an exit cell, and only there.
    Exit,
    /// An action of a `states` block, by its name (interned once per process, so that an
    /// action stays `Copy` and names itself: [`Action::named`]). It has no direction.
    Named(&'static str),
}

impl Action {
    pub const ALL: [Action; 10] = [
        Action::Up,
        Action::Right,
        Action::Down,
        Action::Left,
        Action::UpRight,
        Action::DownRight,
        Action::DownLeft,
        Action::UpLeft,
        Action::Stay,
        Action::Exit,
    ];

    /// `(d_row, d_col)` of the move; `(0, 0)` for `stay` and `exit`.
    #[must_use]
    pub fn delta(self) -> (i64, i64) {
        match self {
            Action::Up => (-1, 0),
            Action::Right => (0, 1),
            Action::Down => (1, 0),
            Action::Left => (0, -1),
            Action::UpRight => (-1, 1),
            Action::DownRight => (1, 1),
            Action::DownLeft => (1, -1),
            Action::UpLeft => (-1, -1),
            Action::Stay | Action::Exit | Action::Named(_) => (0, 0),
        }
    }

    /// The move turned 90 degrees counter-clockwise (the agent's left).
    /// `stay` and `exit` turn into themselves.
    #[must_use]
    pub fn turn_left(self) -> Action {
        match self {
            Action::Up => Action::Left,
            Action::Left => Action::Down,
            Action::Down => Action::Right,
            Action::Right => Action::Up,
            Action::UpRight => Action::UpLeft,
            Action::UpLeft => Action::DownLeft,
            Action::DownLeft => Action::DownRight,
            Action::DownRight => Action::UpRight,
            Action::Stay => Action::Stay,
            Action::Exit => Action::Exit,
            Action::Named(name) => Action::Named(name),
        }
    }

    #[must_use]
    pub fn turn_right(self) -> Action {
        self.turn_left().turn_left().turn_left()
    }

    #[must_use]
    pub fn reverse(self) -> Action {
        self.turn_left().turn_left()
    }
}

/// A reward: a constant or a distribution whose mean the planners use.
#[derive(Debug, Clone, PartialEq)]
pub enum Reward {
    Constant(f64),
    /// Normal with this mean and standard deviation (sd > 0).
    Normal {
        mean: f64,
        sd: f64,
    },
    /// A discrete choice of `(value, probability)`; probabilities sum to 1.
    Choice(Vec<(f64, f64)>),
}

impl Reward {
    #[must_use]
    pub fn mean(&self) -> f64 {
        match self {
            Reward::Constant(r) => *r,
            Reward::Normal { mean, .. } => *mean,
            Reward::Choice(items) => items.iter().map(|(v, p)| v * p).sum(),
        }
    }

    #[must_use]
    pub fn is_constant(&self) -> bool {
        matches!(self, Reward::Constant(_))
    }
}

/// How the reward of a move onto a tile relates to the step reward.
#[derive(Debug, Clone, PartialEq)]
pub enum EntryReward {
    /// Landing pays the step reward.
    Step,
    /// Landing pays this instead of the step reward (Gymnasium's cliff: -100, not -101).
    Instead(Reward),
    /// Landing pays this on top of the step reward (AIMA: -0.04 + 1 on the +1 terminal).
    PlusStep(Reward),
}

/// What a tile is. Every cell of the grid has exactly one.
#[derive(Debug, Clone, PartialEq)]
pub enum TileKind {
    Floor,
    /// A floor tile the episode may start on.
    Start,
    /// Never entered: a move into it leaves the agent where it was.
    Wall,
    /// Terminal, counted as success.
    Goal,
    /// Terminal, counted as failure.
    Hole,
    /// Pays its entry reward and sends the agent to a start tile; the episode goes on.
    Cliff,
    /// Every action taken on this tile pays `reward` (instead of the step reward)
    /// and moves the agent to `to` (Sutton & Barto's A -> A').
    Teleport {
        to: Cell,
        reward: Reward,
    },
    /// CS188 exit: the only action here is `exit`, which pays `reward` and ends the episode.
    /// `success` when the reward is positive (counted as reaching a goal).
    Exit {
        reward: Reward,
        success: bool,
    },
}

impl TileKind {
    #[must_use]
    pub fn is_terminal(&self) -> bool {
        matches!(self, TileKind::Goal | TileKind::Hole)
    }
}

/// One legend entry after checking.
#[derive(Debug, Clone, PartialEq)]
pub struct Tile {
    /// The token as written in the grid (`S`, `.`, `-100`).
    pub symbol: String,
    pub kind: TileKind,
    pub entry: EntryReward,
}

/// The intended move is replaced by one of these, relative to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Slip {
    Forward,
    Left,
    Right,
    Back,
    Stay,
}

/// Wind pushes every move by the wind of the row or column being left.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    /// Push per column, in cells, in the `direction` (Sutton & Barto: up per column).
    pub per_column: Option<(Action, Vec<i64>)>,
    /// Push per row, in cells.
    pub per_row: Option<(Action, Vec<i64>)>,
    /// Exercise 6.10: where the wind is non-zero, it is its value -1, +0 or +1 with 1/3 each.
    pub stochastic: bool,
}

/// How the intended move turns into an actual one.
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    /// `(slip, probability)` with probabilities summing to 1, in declared order.
    /// Deterministic is `[(Forward, 1.0)]`; CS188 noise p is forward 1-p, left p/2, right p/2;
    /// FrozenLake slip with success rate sr is forward sr, left (1-sr)/2, right (1-sr)/2.
    pub slips: Vec<(Slip, f64)>,
    /// Probability of staying in place before the slip table applies (0 = never).
    pub stay_probability: f64,
    pub wind: Option<Wind>,
    /// How the dynamics were declared, with the values as written: renderers say it in
    /// words (`render::show::declared`), the model reads only the fields above.
    pub declared: Declared,
}

/// The form of a `dynamics` statement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Declared {
    /// `dynamics deterministic`, or no `dynamics` statement.
    Deterministic,
    /// `dynamics noise P` (CS188).
    Noise(f64),
    /// `dynamics slippery [success rate P]` (Gymnasium FrozenLake; 1/3 when not given).
    Slippery { success_rate: f64 },
    /// `dynamics forward P left P ...`: the slip table is the declaration.
    Table,
}

/// A start distribution over cells, probabilities summing to 1, sorted by state.
#[derive(Debug, Clone, PartialEq)]
pub struct StartDistribution(pub Vec<(Cell, f64)>);

/// A value that can change with the episode number.
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    Constant(f64),
    /// From `from` to `to` linearly over `episodes` episodes, then `to`.
    Linear {
        from: f64,
        to: f64,
        episodes: u64,
    },
    /// `from * rate^episode`, never below `floor`.
    Exponential {
        from: f64,
        rate: f64,
        floor: f64,
    },
}

impl Schedule {
    /// The value in episode `episode` (0-based).
    #[must_use]
    pub fn at(&self, episode: u64) -> f64 {
        match *self {
            Schedule::Constant(v) => v,
            Schedule::Linear { from, to, episodes } => {
                if episode >= episodes || episodes == 0 {
                    to
                } else {
                    let t = episode as f64 / episodes as f64;
                    from + (to - from) * t
                }
            }
            Schedule::Exponential { from, rate, floor } => {
                let v = from * powi(rate, episode.min(i32::MAX as u64));
                v.max(floor)
            }
        }
    }
}

/// `x` to the power `n` by squaring and multiplying, in the order LLVM's `powi` runtime
/// (`__powidf2`) uses, written out so that every target computes the same bits: the
/// intrinsic may be folded or lowered differently from one target to the next.
fn powi(mut x: f64, mut n: u64) -> f64 {
    let mut product = 1.0;
    loop {
        if n & 1 != 0 {
            product *= x;
        }
        n >>= 1;
        if n == 0 {
            return product;
        }
        x *= x;
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Exploration {
    Greedy,
    EpsilonGreedy(Schedule),
    /// Boltzmann with this temperature (> 0).
    Softmax(Schedule),
    /// Uniformly random behaviour, whatever the values.
    Uniform,
    /// UCB1 with this constant c (≥ 0), per state.
    Ucb(Schedule),
    /// AIMA's exploration function: `reward` (R⁺) until an action was tried `tries` (Nₑ)
    /// times in the state.
    Optimistic {
        reward: f64,
        tries: u64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub enum StepSize {
    Schedule(Schedule),
    /// 1 / N(s, a): the sample average.
    SampleAverage,
    /// `a / (b + N(s, a))`, such as aima-python's `60/(59 + N)`.
    Count {
        a: f64,
        b: f64,
    },
    /// `1 / N(s, a)^ω`.
    Power(f64),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Visit {
    First,
    Every,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Algorithm {
    QLearning,
    Sarsa,
    ExpectedSarsa,
    DoubleQ,
    MonteCarlo {
        visit: Visit,
    },
    Reinforce {
        baseline: bool,
    },
    ActorCritic,
    /// Temporal-difference prediction of a fixed policy's state values (with `predict`).
    Td,
    // Multi-step and planning control (S&B chapters 7, 8 and 12): their parameters are
    // learner settings, kept here so that a learner is still one `Algorithm`.
    NStepSarsa {
        steps: u32,
    },
    NStepExpectedSarsa {
        steps: u32,
    },
    SarsaLambda {
        lambda: f64,
        traces: Traces,
    },
    WatkinsQ {
        lambda: f64,
        traces: Traces,
    },
    DynaQ {
        planning: u32,
    },
    DynaQPlus {
        planning: u32,
        kappa: f64,
    },
    PrioritizedSweeping {
        planning: u32,
        theta: f64,
    },
}

/// How an eligibility trace grows when its state-action is visited.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Traces {
    /// `z(S, A) ← z(S, A) + 1`.
    Accumulating,
    /// `z(S, A) ← 1`.
    Replacing,
}

#[derive(Debug, Clone, PartialEq)]
pub enum InitialValues {
    Constant(f64),
    /// Uniform in `[low, high)`, drawn from the run's PRNG.
    Uniform {
        low: f64,
        high: f64,
    },
}

/// When a learner stops. Training always stops at `max_episodes` at the latest.
#[derive(Debug, Clone, PartialEq)]
pub enum StopRule {
    Episodes,
    /// A budget of total environment steps (per run).
    Steps(u64),
    /// Greedy policy unchanged for `episodes` episodes and max |dQ| over the last episode below `tolerance`.
    Converged {
        tolerance: f64,
        episodes: u64,
    },
    /// The exact success probability of the greedy policy reaches `level` (checked every `every` episodes).
    GoodEnough {
        level: f64,
        every: u64,
    },
}

/// A checked learner block.
#[derive(Debug, Clone, PartialEq)]
pub struct Learner {
    pub name: String,
    pub name_span: Span,
    pub algorithm: Algorithm,
    pub exploration: Exploration,
    /// The step size of the value table (the critic for actor-critic and REINFORCE's baseline).
    pub step_size: StepSize,
    /// The step size of the policy parameters (REINFORCE, actor-critic).
    pub policy_step_size: Schedule,
    /// The discount the learner uses: its own when the block sets one, else the
    /// scenario's (resolved once, by the checker).
    pub discount: f64,
    /// The block's own `discount`, as written; `None` when it uses the scenario's.
    pub own_discount: Option<f64>,
    pub initial: InitialValues,
    pub max_episodes: u64,
    pub stop: StopRule,
    pub runs: u32,
    pub seed: u64,
    /// Declared entries `Q((r, c), action) = v`, one per pair in pair order (the file's,
    /// then the learner's, a later one winning), set on top of `initial`.
    pub initial_entries: Vec<QEntry>,
    /// A fixed list of experiences the learner is fed instead of acting; empty when it acts.
    pub experiences: Vec<Experience>,
    /// Set when the learner predicts a given policy's values instead of learning control.
    pub prediction: Option<Prediction>,
    /// Set when the learner is one point of a sweep (`sarsa[step size=0.5]`).
    pub point: Option<SweepPoint>,
}

/// What a predicting learner estimates, and how (`docs/learners.md`, "Prediction").
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub method: PredictMethod,
    pub target: TargetPolicy,
    /// The probability of a uniformly random allowed action instead of the target's (ε-soft).
    pub epsilon_soft: f64,
}

/// A prediction algorithm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PredictMethod {
    /// n-step TD; `steps: 1` is TD(0).
    Td { steps: u32 },
    /// TD(λ) with accumulating or replacing traces.
    TdLambda { lambda: f64, traces: Traces },
    /// Monte Carlo prediction from whole episodes' returns.
    MonteCarlo { visit: Visit },
}

/// The policy a predicting learner follows and evaluates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TargetPolicy {
    /// Every allowed action alike.
    Random,
    /// The value-iteration optimum's greedy policy.
    Optimal,
    /// A `policy NAME { }` block: per state the index (into `Scenario::actions`) of its
    /// action, `None` where the art says any action (`?`, every allowed action alike) or
    /// the cell has no choice.
    Declared {
        name: String,
        actions: Vec<Option<usize>>,
    },
}

/// A declared entry of a learner's initial Q table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QEntry {
    pub state: usize,
    pub action: usize,
    pub value: f64,
}

/// One experience `(state, action, reward, next state)` of a fixed list.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experience {
    pub state: usize,
    pub action: usize,
    pub reward: f64,
    pub next: usize,
}

/// The whole checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: Option<String>,
    pub rows: usize,
    pub cols: usize,
    /// The legend, in declaration order; `cells` index into it.
    pub tiles: Vec<Tile>,
    /// Row-major, `rows * cols` entries, each an index into `tiles`.
    pub cells: Vec<usize>,
    pub start: StartDistribution,
    pub actions: Vec<Action>,
    pub step_reward: Reward,
    /// Paid for a move that is blocked by a wall or the edge; `None`: as landing on the current tile.
    pub bump_reward: Option<Reward>,
    pub dynamics: Dynamics,
    pub discount: f64,
    /// Time limit in steps: truncates, never terminates.
    pub episode_limit: Option<u64>,
    /// What the sweep tables average (`sweep windows`).
    pub sweep_windows: SweepWindows,
    pub learners: Vec<Learner>,
    pub expectations: Vec<Expectation>,
    /// Expectations left out of this run, in file order; only command-line overrides
    /// leave any out (the checker makes none).
    pub skipped: Vec<Skipped>,
    /// Where things were written, for diagnostics of later phases.
    pub spans: SourceSpans,
    /// How cells are named (`cells (x, y) from bottom left`).
    pub coords: Coords,
    /// A changing environment (`grid after N steps`): the maps a run steps in before the
    /// final one, in order; empty when the file has one grid. `cells` is the final map,
    /// the one planners, renderers and expectations about a policy refer to.
    pub earlier: Vec<EarlierMap>,
    /// A `states` block's MDP, when the file has one instead of a grid. The grid is then
    /// one row of one cell per state (`(0, s)`): a floor, start, goal or hole cell as the
    /// state is declared, so that what reads tiles (terminal, success, starts) reads it.
    pub explicit: Option<Explicit>,
}

/// One map of a changing environment before the final one (`docs/language.md`,
/// "Changing environments").
#[derive(Debug, Clone, PartialEq)]
pub struct EarlierMap {
    /// Row-major, as [`Scenario::cells`].
    pub cells: Vec<usize>,
    /// The run's step count at which the next map takes effect: this map is stepped in
    /// for the steps before it.
    pub until: u64,
}

/// The states of a `states` block, and every outcome of their actions.
#[derive(Debug, Clone, PartialEq)]
pub struct Explicit {
    /// State `s`'s name, in the order the block first writes them.
    pub names: Vec<String>,
    /// Per state, per action index (of [`Scenario::actions`]): its outcomes, empty when the
    /// state does not have that action.
    pub moves: Vec<Vec<Vec<ExplicitOutcome>>>,
}

/// One outcome of an explicit state's action: `P[s][a]`'s `(p, s', r)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplicitOutcome {
    pub prob: f64,
    pub next: usize,
    /// The reward of the average problem: with a drawn mean, the normal about `drawn`'s mean.
    pub reward: Reward,
    /// `normal(drawn R, sd)`: `R`, the distribution each run draws this reward's mean from
    /// ([`crate::model::Draw`]); `None` when the reward is the same in every run.
    pub drawn: Option<Reward>,
}

impl Explicit {
    /// How many rewards have a mean each run draws (`normal(drawn R, sd)`).
    #[must_use]
    pub fn drawn(&self) -> usize {
        self.moves
            .iter()
            .flatten()
            .flatten()
            .filter(|o| o.drawn.is_some())
            .count()
    }

    /// The state named `name`.
    #[must_use]
    pub fn state(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Places in the source that later phases report against.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SourceSpans {
    /// The block of the grid the model is compiled from: the last `grid after`, if any.
    pub grid: Span,
    pub discount: Option<Span>,
    /// The numbers of `sweep windows first K last K`, as written: what a lint about a
    /// window longer than a point's episodes points at.
    pub sweep_first: Option<Span>,
    pub sweep_last: Option<Span>,
    /// `(state, span of its cell)` for every goal and success exit (one paying more than
    /// 0), in state order: the cells a lint warns about when they cannot be reached.
    pub goal_cells: Vec<(usize, Span)>,
}

impl Scenario {
    #[must_use]
    pub fn tile_at(&self, cell: Cell) -> &Tile {
        &self.tiles[self.cells[cell.row * self.cols + cell.col]]
    }

    /// How the file names `cell`: `(r, c)` as `cells` says, or a `states` block's name.
    #[must_use]
    pub fn place_name(&self, cell: Cell) -> String {
        match &self.explicit {
            Some(explicit) => explicit
                .names
                .get(cell.col)
                .cloned()
                .unwrap_or_else(|| String::from("?")),
            None => {
                let (a, b) = self.coords.written(cell);
                format!("({a}, {b})")
            }
        }
    }

    #[must_use]
    pub fn state_of(&self, cell: Cell) -> usize {
        cell.row * self.cols + cell.col
    }

    #[must_use]
    pub fn cell_of(&self, state: usize) -> Cell {
        Cell {
            row: state / self.cols,
            col: state % self.cols,
        }
    }
}

/// Who an expectation is about: a learner of the file (by index) or the value-iteration optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    Learner(usize),
    Optimal,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl Comparison {
    pub const ALL: [Comparison; 6] = [
        Comparison::Eq,
        Comparison::Ne,
        Comparison::Lt,
        Comparison::Le,
        Comparison::Gt,
        Comparison::Ge,
    ];

    /// The symbol as written in files and reports.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::Eq => "==",
            Comparison::Ne => "!=",
            Comparison::Lt => "<",
            Comparison::Le => "<=",
            Comparison::Gt => ">",
            Comparison::Ge => ">=",
        }
    }

    /// The parse form: the comparison written as `symbol` (`<=`).
    #[must_use]
    pub fn from_symbol(symbol: &str) -> Option<Comparison> {
        Comparison::ALL.into_iter().find(|c| c.symbol() == symbol)
    }
}

/// A window of training episodes (0-based, end exclusive, as checked against the learner).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// `episodes A..B` as written: 1-based, inclusive.
    Range {
        first: u64,
        last: u64,
    },
    Last(u64),
    First(u64),
}

/// A number that can be measured on a trained learner (or the optimum).
#[derive(Debug, Clone, PartialEq)]
pub enum Quantity {
    /// Mean over runs and over the window of the online return per episode.
    MeanReturn(Window),
    /// Mean episode length over the window.
    MeanLength(Window),
    /// Fraction of episodes in the window that reached a goal.
    SuccessRate(Window),
    /// Exact probability that the greedy policy reaches a goal from the start distribution.
    SuccessProbability,
    /// Exact expected discounted return of the greedy policy from the start distribution.
    ExpectedReturn,
    /// Learned V(cell) = max_a Q(cell, a).
    Value(Cell),
    /// Episodes until the learner's convergence rule held (its stop episode).
    EpisodesToConverge,
    /// V*(start) - V^greedy(start), from the start distribution.
    GapToOptimum,
    /// Mean over runs and over the window of a predicting learner's RMS error per episode.
    RmsError(Window),
    /// The reward a run collected after its step `from` up to its step `to` (`from` 0:
    /// from the start), averaged over runs; a learner stopped `until N steps` records it.
    CumulativeReward { from: u64, to: u64 },
    /// The share of the window's episodes started in `state` whose first action was
    /// `action`.
    ActionRate {
        action: Action,
        state: Cell,
        window: Window,
    },
    /// The share of the window's episodes whose first action was one of the optimum's
    /// best actions in their start state.
    OptimalActionRate(Window),
}

/// A predicate over the greedy path from the start (most likely start cell, argmax moves).
#[derive(Debug, Clone, PartialEq)]
pub enum PathCheck {
    ReachesGoal,
    Length(Comparison, u64),
    /// Never enters a tile of these legend entries (indices into `Scenario::tiles`).
    Avoids {
        tiles: Vec<usize>,
        name: String,
    },
    /// The moves as a string of arrows or action names.
    Moves(Vec<Action>),
}

/// One cell of expected policy art.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArtCell {
    /// `?`: any action.
    Any,
    Action(Action),
    /// A cell without a choice (wall, goal, hole, exit) drawn as its tile.
    Tile,
}

/// Arrow art expected for the greedy policy: one entry per cell, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyArt {
    pub cells: Vec<ArtCell>,
    /// Set when a `policy snapshot` body no longer fits the map (the grid or the actions
    /// changed since it was written): the expectation fails, and `--update` rewrites it.
    pub misfit: Option<Misfit>,
}

/// Why a snapshot body does not fit the map, and the body as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Misfit {
    /// "the snapshot has 3 rows, the grid 4".
    pub reason: String,
    /// The body's cells as written, row by row, for the side-by-side view.
    pub drawn: Vec<Vec<String>>,
    /// The states whose drawn cell does not fit (empty when the size is wrong).
    pub cells: Vec<usize>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Claim {
    /// The greedy policy matches the art. `snapshot`: `--update` may rewrite the body.
    Policy {
        art: Option<PolicyArt>,
        snapshot: bool,
        body_span: Span,
    },
    ActionAt {
        cell: Cell,
        action: Action,
    },
    Path(PathCheck),
    Number {
        quantity: Quantity,
        cmp: Comparison,
        value: f64,
        tolerance: f64,
    },
    /// `quantity` of the subject compared with the same (or another) quantity of another subject.
    Versus {
        quantity: Quantity,
        cmp: Comparison,
        other: Subject,
        other_quantity: Quantity,
    },
    /// The greedy policy equals the value-iteration policy (ties allowed).
    Optimal,
    /// `beats B at every SETTING over WINDOW`: at each swept value the subject's point has
    /// a higher mean return over the window (mean over runs) than B's point of that value.
    SweepBeats {
        /// The subject's points, value by value (`Scenario::learners` indices).
        mine: Vec<usize>,
        /// The other learner's points, value by value.
        theirs: Vec<usize>,
        /// The swept values.
        values: Vec<f64>,
        /// The swept setting, as the points name it.
        setting: &'static str,
        window: Window,
    },
    /// `values snapshot { }`: the learned values match the grid of numbers, each within
    /// its written precision. `None`: the body is empty.
    Values {
        art: Option<ValuesArt>,
        body_span: Span,
    },
    /// `path snapshot { }`: the greedy path is the one drawn on the map.
    PathSnapshot {
        art: Option<PolicyArt>,
        body_span: Span,
    },
    /// `metrics snapshot { }`: each figure of the greedy policy's exact evaluation within
    /// its tolerance. `None`: the body is empty.
    Metrics {
        lines: Option<Vec<MetricLine>>,
        body_span: Span,
    },
}

/// One cell of a `values snapshot` body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ValueCell {
    /// `?`: any value.
    Any,
    /// A cell without a choice (wall, goal, hole, exit, cliff) drawn as its tile.
    Tile,
    /// A number and the decimals it was written with: it holds within `10^-decimals`.
    Value { value: f64, decimals: u32 },
}

impl ValueCell {
    /// Whether `v` is within the written precision (always for `?` and tiles).
    #[must_use]
    pub fn holds(self, v: f64) -> bool {
        match self {
            ValueCell::Any | ValueCell::Tile => true,
            ValueCell::Value { value, decimals } => {
                // A little slack for a number that sits on the edge in binary.
                (v - value).abs() <= precision(decimals) * (1.0 + 1e-9)
            }
        }
    }
}

/// One unit in the last of `decimals` decimals: `0.0001` for 4.
#[must_use]
pub fn precision(decimals: u32) -> f64 {
    10f64.powi(-i32::try_from(decimals.min(300)).unwrap_or(300))
}

/// The numbers of a `values snapshot` body: one cell per grid cell, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct ValuesArt {
    /// Empty when the body no longer fits the map's size.
    pub cells: Vec<ValueCell>,
    /// Set when the body no longer fits the map: the expectation fails.
    pub misfit: Option<Misfit>,
}

/// A figure of the exact evaluation of a greedy policy, named as the report names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    SuccessProbability,
    ExpectedReturn,
    ExpectedLength,
    GapToOptimum,
}

impl Metric {
    /// Every metric, in the order the report and `--update` write them.
    pub const ALL: [Metric; 4] = [
        Metric::SuccessProbability,
        Metric::ExpectedReturn,
        Metric::ExpectedLength,
        Metric::GapToOptimum,
    ];

    /// The name in a `metrics snapshot` body and in the report's table.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Metric::SuccessProbability => "success probability",
            Metric::ExpectedReturn => "expected return",
            Metric::ExpectedLength => "expected length",
            Metric::GapToOptimum => "gap to optimum",
        }
    }
}

/// One line of a `metrics snapshot` body: `expected return -13.0000 ± 0.0001`.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricLine {
    pub metric: Metric,
    /// `None`: written `undefined` (it holds when the figure has no value).
    pub value: Option<f64>,
    /// The decimals the value was written with.
    pub decimals: u32,
    pub tolerance: f64,
    /// The tolerance as written, kept by `--update`.
    pub tolerance_text: String,
}

impl MetricLine {
    /// Whether the figure (`None`: no value) is the written one within the tolerance.
    #[must_use]
    pub fn holds(&self, figure: Option<f64>) -> bool {
        match (self.value, figure) {
            (None, None) => true,
            (Some(v), Some(x)) => (x - v).abs() <= self.tolerance,
            _ => false,
        }
    }
}

impl Claim {
    /// The span of the claim's `{ }` body, from `{` to `}`: policy art and snapshots.
    #[must_use]
    pub fn body_span(&self) -> Option<Span> {
        match self {
            Claim::Policy { body_span, .. }
            | Claim::Values { body_span, .. }
            | Claim::PathSnapshot { body_span, .. }
            | Claim::Metrics { body_span, .. } => Some(*body_span),
            _ => None,
        }
    }

    /// Whether `rlscript test --update` may rewrite the claim's body.
    #[must_use]
    pub fn is_snapshot(&self) -> bool {
        matches!(
            self,
            Claim::Policy { snapshot: true, .. }
                | Claim::Values { .. }
                | Claim::PathSnapshot { .. }
                | Claim::Metrics { .. }
        )
    }
}

/// An `expect` statement that a run does not evaluate, and why: `--episodes` below its
/// window, or a learner it is about not picked with `--learner`.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    pub span: Span,
    /// The statement as written, for reports.
    pub text: String,
    pub reason: String,
}

/// A checked `expect` statement.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    pub span: Span,
    /// The statement as written, for reports.
    pub text: String,
    pub subject: Subject,
    /// `in at least P% of runs`: evaluated per run, holds when the fraction of runs is at least this.
    pub in_runs: Option<f64>,
    pub claim: Claim,
}

#[cfg(test)]
mod powi_tests {
    /// The written-out power gives the intrinsic's bits on this target: decay schedules
    /// are unchanged by it. The intrinsic's arguments go through `black_box`: an
    /// optimised build folds `powi` of constants at compile time, with bits of its own, and
    /// the test would compare with that instead of the intrinsic's run-time bits.
    #[test]
    fn powi_is_the_intrinsic_s_square_and_multiply() {
        use std::hint::black_box;
        for x in [0.99, 0.999, 0.5, 1.0001, 0.123_456_789, 3.0] {
            for n in [0u64, 1, 2, 3, 7, 100, 1023, 4096, 65_535, 1_000_000] {
                let n32 = i32::try_from(n).unwrap();
                assert_eq!(
                    super::powi(x, n).to_bits(),
                    black_box(x).powi(black_box(n32)).to_bits(),
                    "{x}^{n}"
                );
            }
        }
    }
}
