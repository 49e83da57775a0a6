//! The abstract syntax tree: what the file says, before any meaning is checked.
//!
//! Produced by [`crate::syntax`], consumed by [`crate::check`]. Every node carries a
//! [`Span`] of byte offsets into the source; lines and columns are computed only when
//! a diagnostic is rendered.

/// The comparisons of `expect` are the checked scenario's own: one type for both phases.
pub use crate::scenario::Comparison;

/// A half-open range of byte offsets into the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    #[must_use]
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    #[must_use]
    pub fn len(self) -> usize {
        self.end - self.start
    }

    #[must_use]
    pub fn is_empty(self) -> bool {
        self.start == self.end
    }

    /// The smallest span covering both.
    #[must_use]
    pub fn join(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

impl From<Span> for miette::SourceSpan {
    fn from(span: Span) -> Self {
        miette::SourceSpan::new(span.start.into(), span.len())
    }
}

/// A value with the span it was written at.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(value: T, span: Span) -> Spanned<T> {
        Spanned { value, span }
    }
}

/// A number as written: `0.5`, `-100`, `1e-6`, or a fraction `1/3`.
pub type Number = Spanned<f64>;

/// A whole `.rlgrid` file: its statements in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
}

/// One top-level statement. `keyword` spans the word(s) that name it.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub keyword: Span,
    pub span: Span,
    pub kind: ItemKind,
}

// Built once per statement and never copied in bulk: boxing would only add noise.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ItemKind {
    Scenario(Spanned<String>),
    Description(Spanned<String>),
    Grid(Block),
    /// `grid after N steps { ... }`: the map from a run's N-th step on.
    GridAfter(GridAfter),
    /// `states { ... }`: an explicit MDP instead of a grid.
    States(StatesBlock),
    /// `policy NAME { arrows }`: a policy for learners to `predict`.
    Policy(PolicyBlock),
    Tiles(Vec<TileEntry>),
    /// `legend frozen-lake` / `legend cs188`.
    Legend(Spanned<String>),
    /// `start { (r, c) p ... }`.
    Start(Vec<StartEntry>),
    StepReward(RewardExpr),
    BumpReward(RewardExpr),
    /// Action names, or the shorthands `compass` and `king`.
    Actions(Vec<Spanned<String>>),
    Dynamics(DynamicsExpr),
    StayProbability(Number),
    Wind(WindExpr),
    Discount(Number),
    /// `episode limit N steps`.
    EpisodeLimit(Number),
    /// `sweep windows first K last K`: what the sweep tables average.
    SweepWindows(SweepWindowsExpr),
    Learner(LearnerBlock),
    Expect(ExpectStmt),
    /// `Q((r, c), action) = v` for every learner.
    QEntry(QEntryExpr),
    /// `cells (x, y) from bottom left`: the four words, in order.
    Cells(Vec<Spanned<String>>),
}

/// `sweep windows first K last K`, either part left out when not written.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepWindowsExpr {
    /// The episodes of the interim window (`first K`).
    pub first: Option<Number>,
    /// The episodes of the asymptotic window (`last K`).
    pub last: Option<Number>,
}

/// `policy NAME { ... }`: a named policy drawn as policy art.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyBlock {
    pub name: Spanned<String>,
    pub art: Block,
}

/// The raw lines of a `grid { ... }` or policy-art block, cut into cells later.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// Each non-blank line, trimmed, with its span.
    pub lines: Vec<Spanned<String>>,
    /// From the opening `{` to the closing `}`.
    pub span: Span,
}

/// `grid after 1000 steps { ... }`: a later map of a changing environment.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAfter {
    /// The run's step count at which this map takes effect.
    pub after: Number,
    /// Its rows; the span runs from `grid` to the closing `}`.
    pub block: Block,
}

/// `states { ... }`: its lines in order, and its span from `states` to `}`.
#[derive(Debug, Clone, PartialEq)]
pub struct StatesBlock {
    pub lines: Vec<StateLine>,
    pub span: Span,
}

/// One line of a `states` block.
#[derive(Debug, Clone, PartialEq)]
pub enum StateLine {
    /// `A start 0.5`, `end terminal`, `G goal`.
    Declare {
        span: Span,
        name: Spanned<String>,
        flags: Vec<StateFlag>,
    },
    /// `A left -> B reward 0, ...`.
    Move {
        span: Span,
        state: Spanned<String>,
        action: Spanned<String>,
        outcomes: Vec<OutcomeExpr>,
    },
}

/// What a declaration line says about its state.
#[derive(Debug, Clone, PartialEq)]
pub enum StateFlag {
    /// `start`, with its probability when written.
    Start(Span, Option<Number>),
    Terminal(Span),
    Goal(Span),
}

/// `0.8 B reward 1`: one outcome of a state's action.
#[derive(Debug, Clone, PartialEq)]
pub struct OutcomeExpr {
    pub span: Span,
    pub probability: Option<Number>,
    pub next: Spanned<String>,
    pub reward: Option<RewardExpr>,
}

/// Where an expectation looks: a cell of the grid, or a state of `states` by name.
#[derive(Debug, Clone, PartialEq)]
pub enum Place {
    Cell(Spanned<(Number, Number)>),
    Name(Spanned<String>),
}

impl Place {
    #[must_use]
    pub fn span(&self) -> Span {
        match self {
            Place::Cell(c) => c.span,
            Place::Name(n) => n.span,
        }
    }
}

/// `c cliff reward -100 then back to start`.
#[derive(Debug, Clone, PartialEq)]
pub struct TileEntry {
    pub span: Span,
    /// The symbol as written in the grid (quotes removed).
    pub symbol: Spanned<String>,
    /// `floor`, `start`, `wall`, `goal`, `hole`, `cliff`, `teleport`, `exit`.
    pub kind: Spanned<String>,
    /// `to (r, c)` (teleports).
    pub to: Option<Spanned<(Number, Number)>>,
    pub reward: Option<TileReward>,
    /// `then back to start` was written (cliffs always go back; allowed for reading aloud).
    pub back_to_start: Option<Span>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct TileReward {
    pub value: RewardExpr,
    /// `plus step reward`: paid on top of the step reward instead of replacing it.
    pub plus_step: Option<Span>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct StartEntry {
    pub span: Span,
    pub cell: Spanned<(Number, Number)>,
    pub probability: Number,
}

#[derive(Debug, Clone, PartialEq)]
pub enum RewardExprKind {
    Constant(f64),
    Normal {
        mean: Number,
        sd: Number,
    },
    /// `normal(drawn R, sd)`: a normal whose mean each run draws once from `R`, spanned from
    /// `drawn` to the end of `R`.
    DrawnNormal {
        mean: Box<RewardExpr>,
        sd: Number,
    },
    Choice(Vec<(Number, Number)>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct RewardExpr {
    pub span: Span,
    pub kind: RewardExprKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum DynamicsExpr {
    Deterministic(Span),
    /// CS188: `noise 0.2`.
    Noise(Number),
    /// Gymnasium FrozenLake: `slippery` or `slippery success rate 0.5`.
    Slippery {
        span: Span,
        success_rate: Option<Number>,
    },
    /// `forward 0.8 left 0.1 right 0.1` (also `back`, `stay`).
    Table(Vec<(Spanned<String>, Number)>),
}

/// `wind up per column 0 0 0 1 1 1 2 2 1 0 [stochastic]`.
#[derive(Debug, Clone, PartialEq)]
pub struct WindExpr {
    pub direction: Spanned<String>,
    /// `column` or `row`.
    pub per: Spanned<String>,
    pub strengths: Vec<Number>,
    pub stochastic: Option<Span>,
}

/// `learner NAME { settings }`.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnerBlock {
    pub name: Spanned<String>,
    pub settings: Vec<Setting>,
    /// `Q((r, c), action) = v` lines, in order.
    pub entries: Vec<QEntryExpr>,
    /// `experience ...` lines, in order.
    pub experiences: Vec<ExperienceExpr>,
}

/// `Q((2, 2), north) = 0.79`: a declared entry of the initial Q table.
#[derive(Debug, Clone, PartialEq)]
pub struct QEntryExpr {
    pub span: Span,
    pub cell: Spanned<(Number, Number)>,
    pub action: Spanned<String>,
    pub value: Number,
}

/// `experience (2, 2) north reward 0 to (2, 2)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperienceExpr {
    pub span: Span,
    pub state: Spanned<(Number, Number)>,
    pub action: Spanned<String>,
    pub reward: Number,
    pub next: Spanned<(Number, Number)>,
}

/// One line of a learner block.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The setting's key; the span covers its words as written.
    pub key: Spanned<crate::vocab::LearnerSetting>,
    pub span: Span,
    pub value: SettingValue,
    /// `0.1 to 1.0 by 0.1` or `0.1, 0.5`: the setting is swept. `value` then holds the
    /// first value written, so a block reads as one point of its sweep.
    pub sweep: Option<SweepExpr>,
}

/// The values of a swept setting, as written.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepExpr {
    /// The whole form, `0.1 to 1.0 by 0.1`.
    pub span: Span,
    pub values: SweepValues,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SweepValues {
    /// `FROM to TO by STEP`, both ends included. The texts are kept for the decimals
    /// the points are rounded to.
    Range {
        from: Spanned<(f64, String)>,
        to: Spanned<(f64, String)>,
        by: Spanned<(f64, String)>,
    },
    /// `0.1, 0.5, 1.0`, each with its text.
    List(Vec<Spanned<(f64, String)>>),
}

#[derive(Debug, Clone, PartialEq)]
pub enum SettingValue {
    /// `algorithm monte-carlo first-visit`, `exploration greedy`: words.
    Words(Vec<Spanned<String>>),
    /// A name followed by an optional schedule: `epsilon-greedy 0.1`,
    /// `softmax linear 2 to 0.1 over 300 episodes`.
    NamedSchedule(Spanned<String>, Option<ScheduleExpr>),
    Schedule(ScheduleExpr),
    /// `1/N`: the sample average.
    SampleAverage(Span),
    /// `uniform -0.01 0.01`.
    Uniform(Number, Number),
    /// `until converged within 1e-6 for 50 episodes`.
    Converged {
        tolerance: Number,
        episodes: Number,
    },
    /// `until success probability 0.7 [every 10 episodes]`.
    GoodEnough {
        level: Number,
        every: Option<Number>,
    },
    /// `until 100000 steps`.
    StepBudget(Number),
    /// `predict optimal epsilon-soft 0.1`: the policy a predicting learner evaluates.
    Predict {
        policy: Spanned<String>,
        epsilon_soft: Option<Number>,
    },
    /// `exploration optimistic R until N tries`: the name, R and N.
    NamedTries(Spanned<String>, Number, Number),
    /// `step size A/(B + N)`: the whole form, A and B.
    CountStep(Span, Number, Number),
    /// `step size 1/N^W`: the whole form and ω.
    PowerStep(Span, Number),
}

#[derive(Debug, Clone, PartialEq)]
pub enum ScheduleExpr {
    Constant(Number),
    Linear {
        span: Span,
        from: Number,
        to: Number,
        episodes: Number,
    },
    Exponential {
        span: Span,
        from: Number,
        rate: Number,
        floor: Option<Number>,
    },
}

/// `expect SUBJECT CLAIM [in at least P% of runs]`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectStmt {
    pub span: Span,
    pub subject: Spanned<String>,
    pub claim: ClaimExpr,
    pub in_runs: Option<Number>,
}

// One per `expect` statement, never copied in bulk: boxing would only add noise.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ClaimExpr {
    /// `policy { art }` or `policy snapshot { art }`.
    Policy {
        snapshot: bool,
        art: Block,
    },
    /// `policy is optimal`.
    Optimal(Span),
    /// `values snapshot { }`, `path snapshot { }` or `metrics snapshot { }`.
    Snapshot {
        kind: SnapshotOf,
        body: Block,
    },
    /// `action at (r, c) is up`.
    ActionAt {
        cell: Place,
        action: Spanned<String>,
    },
    PathReachesGoal(Span),
    PathLength(Spanned<Comparison>, Number),
    /// `path avoids cliff`: a tile kind or a symbol.
    PathAvoids(Spanned<String>),
    /// `path is "^>>>>>>>>>>>v"`.
    PathIs(Spanned<String>),
    Number {
        quantity: QuantityExpr,
        cmp: Spanned<Comparison>,
        rhs: Rhs,
    },
    /// `beats sarsa at every step size over last 100 episodes`.
    SweepBeats {
        other: Spanned<String>,
        /// The swept setting as written: `step size`, `epsilon`, ...
        setting: Spanned<String>,
        window: Spanned<WindowExpr>,
    },
}

/// What a `values`, `path` or `metrics` snapshot draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnapshotOf {
    /// The learned value of each cell, at the precision written.
    Values,
    /// The greedy path drawn on the map.
    Path,
    /// The exact evaluation of the greedy policy, one figure a line.
    Metrics,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Rhs {
    Value {
        value: Number,
        tolerance: Option<Number>,
    },
    Other {
        subject: Spanned<String>,
        quantity: QuantityExpr,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub enum WindowExpr {
    Last(Number),
    First(Number),
    /// `episodes 401..500`, 1-based inclusive.
    Range(Number, Number),
}

#[derive(Debug, Clone, PartialEq)]
pub enum QuantityKind {
    MeanReturn(Spanned<WindowExpr>),
    MeanLength(Spanned<WindowExpr>),
    SuccessRate(Spanned<WindowExpr>),
    SuccessProbability,
    ExpectedReturn,
    Value(Place),
    EpisodesToConverge,
    GapToOptimum,
    /// `rms error over WINDOW` (a predicting learner).
    RmsError(Spanned<WindowExpr>),
    /// `cumulative reward at step N` or `over steps A..B`.
    CumulativeReward(Spanned<StepsExpr>),
    /// `rate of ACTION at PLACE over WINDOW`.
    ActionRate {
        action: Spanned<String>,
        at: Place,
        window: Spanned<WindowExpr>,
    },
    /// `optimal action rate over WINDOW`.
    OptimalActionRate(Spanned<WindowExpr>),
}

/// The steps of a `cumulative reward` quantity, as written.
#[derive(Debug, Clone, PartialEq)]
pub enum StepsExpr {
    /// `at step N`: from the run's start to its N-th step.
    At(Number),
    /// `over steps A..B`: gained after step A up to step B.
    Range(Number, Number),
}

#[derive(Debug, Clone, PartialEq)]
pub struct QuantityExpr {
    pub span: Span,
    pub kind: QuantityKind,
}
