//! The vocabulary of the language: every word a file writes for a tile kind, an action, an
//! algorithm, an exploration policy or a learner setting, with its parse forms (aliases
//! included), its family and a one-line meaning, as methods on the types.
//!
//! The types themselves are the checked scenario's ([`crate::scenario`]); their words live
//! here, in one file, so that the parser, the checker, the renderers and the front ends
//! (hover, completion) read the same list, and a new word is added in one place. The
//! glyphs of policy art are in [`crate::art`], the one module that reads and writes it.
//! Nothing here formats a number.

use crate::check::learner::{
    DEFAULT_KAPPA, DEFAULT_LAMBDA, DEFAULT_PLANNING_STEPS, DEFAULT_STEPS, DEFAULT_THETA,
};
use crate::scenario::{Action, Algorithm, Exploration, TileKind, Traces, Visit};

/// A tile kind as the legend names it, without the data some kinds carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum TileKindName {
    Floor,
    Start,
    Wall,
    Goal,
    Hole,
    Cliff,
    Teleport,
    Exit,
}

impl TileKindName {
    /// Every kind, in the order the docs and the diagnostics list them.
    pub const ALL: [TileKindName; 8] = [
        TileKindName::Floor,
        TileKindName::Start,
        TileKindName::Wall,
        TileKindName::Goal,
        TileKindName::Hole,
        TileKindName::Cliff,
        TileKindName::Teleport,
        TileKindName::Exit,
    ];

    /// The kind as written in `tiles { ... }`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            TileKindName::Floor => "floor",
            TileKindName::Start => "start",
            TileKindName::Wall => "wall",
            TileKindName::Goal => "goal",
            TileKindName::Hole => "hole",
            TileKindName::Cliff => "cliff",
            TileKindName::Teleport => "teleport",
            TileKindName::Exit => "exit",
        }
    }

    /// The parse form: the kind a legend entry names.
    #[must_use]
    pub fn from_name(name: &str) -> Option<TileKindName> {
        TileKindName::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The name with its article, as diagnostics say it: `an exit`, `a wall`.
    #[must_use]
    pub fn with_article(self) -> String {
        format!("{} {}", article(self.name()), self.name())
    }

    /// What the kind does, in one line (for hover and docs).
    #[must_use]
    pub fn meaning(self) -> &'static str {
        match self {
            TileKindName::Floor => "a cell the agent moves on",
            TileKindName::Start => "a floor cell an episode may start on",
            TileKindName::Wall => "never entered: a move into it leaves the agent in place",
            TileKindName::Goal => "ends the episode, counted as a success",
            TileKindName::Hole => "ends the episode, counted as a failure",
            TileKindName::Cliff => {
                "landing pays its reward and sends the agent back to the start distribution; the episode goes on"
            }
            TileKindName::Teleport => {
                "`teleport to (row, col) reward R`: every action on it pays R and moves the agent to (row, col)"
            }
            TileKindName::Exit => {
                "`exit reward R`: the only action on it is `exit`, which pays R and ends the episode (CS188)"
            }
        }
    }

    /// Whether a legend entry of this kind must give a reward.
    #[must_use]
    pub fn needs_reward(self) -> bool {
        matches!(self, TileKindName::Teleport | TileKindName::Exit)
    }
}

impl TileKind {
    /// The kind's name, without its data.
    #[must_use]
    pub fn kind_name(&self) -> TileKindName {
        match self {
            TileKind::Floor => TileKindName::Floor,
            TileKind::Start => TileKindName::Start,
            TileKind::Wall => TileKindName::Wall,
            TileKind::Goal => TileKindName::Goal,
            TileKind::Hole => TileKindName::Hole,
            TileKind::Cliff => TileKindName::Cliff,
            TileKind::Teleport { .. } => TileKindName::Teleport,
            TileKind::Exit { .. } => TileKindName::Exit,
        }
    }

    /// The kind as written in `tiles { ... }`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        self.kind_name().name()
    }

    /// The family of cells the agent is in and acts on: not a wall, goal or hole.
    #[must_use]
    pub fn is_state(&self) -> bool {
        !matches!(self, TileKind::Wall) && !self.is_terminal()
    }

    /// Cells where the agent has nothing to choose (walls, goals, holes, exits, cliffs):
    /// policy art draws them as their tile, not as an arrow.
    #[must_use]
    pub fn has_no_choice(&self) -> bool {
        !self.is_state() || matches!(self, TileKind::Exit { .. } | TileKind::Cliff)
    }
}

/// "a" or "an" before a word, by its first letter (enough for our own names).
#[must_use]
pub fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

impl Action {
    /// The four compass moves, the default actions.
    pub const COMPASS: [Action; 4] = [Action::Up, Action::Right, Action::Down, Action::Left];

    /// The name used in files, JSON and `export`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Action::Up => "up",
            Action::Right => "right",
            Action::Down => "down",
            Action::Left => "left",
            Action::UpRight => "up-right",
            Action::DownRight => "down-right",
            Action::DownLeft => "down-left",
            Action::UpLeft => "up-left",
            Action::Stay => "stay",
            Action::Exit => "exit",
            Action::Named(name) => name,
        }
    }

    /// The action of a `states` block named `name`. Names are interned once per process,
    /// in a set that only grows (so an action stays `Copy` and names itself): a long-lived
    /// process (the language server) keeps each distinct name it has seen, at most
    /// [`NAME_BYTES`] of them in all. `None` once a new name would pass that: the checker
    /// says so, and a new process starts afresh.
    #[must_use]
    pub fn named(name: &str) -> Option<Action> {
        use std::sync::{Mutex, PoisonError};
        static NAMES: Mutex<Names> = Mutex::new(Names::new());
        let mut names = NAMES.lock().unwrap_or_else(PoisonError::into_inner);
        names.intern(name, NAME_BYTES).map(Action::Named)
    }

    /// The parse form: the action of a name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Action> {
        Action::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Names of actions in other tools (compass points), mapped to ours: accepted where an
    /// action is asked about, suggested where actions are declared.
    #[must_use]
    pub fn from_alias(word: &str) -> Option<Action> {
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

    /// The families an `actions` statement may name at once: `compass` (the four moves)
    /// and `king` (the eight, diagonals included).
    #[must_use]
    pub fn family(word: &str) -> Option<&'static [Action]> {
        match word {
            "compass" => Some(&Action::COMPASS),
            "king" => Some(&Action::ALL[..8]),
            _ => None,
        }
    }
}

/// What a learner learns from, for the settings that apply to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlgorithmFamily {
    /// One-step temporal-difference control of a Q table.
    TemporalDifference,
    /// Monte Carlo control: the returns of whole episodes.
    MonteCarlo,
    /// A softmax policy of its own: it explores through it and has a policy step size.
    PolicyGradient,
    /// n-step SARSA and n-step Expected SARSA: the rewards of `steps` steps, then a bootstrap.
    MultiStep,
    /// SARSA(λ) and Watkins's Q(λ): eligibility traces over the visited state-actions.
    EligibilityTraces,
    /// Dyna-Q, Dyna-Q+ and prioritized sweeping: a learned model replayed between steps.
    Planning,
}

impl Algorithm {
    /// Every algorithm, its options at their defaults, in the order the docs list them.
    pub const ALL: [Algorithm; 15] = [
        Algorithm::QLearning,
        Algorithm::Sarsa,
        Algorithm::ExpectedSarsa,
        Algorithm::DoubleQ,
        Algorithm::MonteCarlo {
            visit: Visit::First,
        },
        Algorithm::Reinforce { baseline: false },
        Algorithm::ActorCritic,
        Algorithm::NStepSarsa {
            steps: DEFAULT_STEPS,
        },
        Algorithm::NStepExpectedSarsa {
            steps: DEFAULT_STEPS,
        },
        Algorithm::SarsaLambda {
            lambda: DEFAULT_LAMBDA,
            traces: Traces::Accumulating,
        },
        Algorithm::WatkinsQ {
            lambda: DEFAULT_LAMBDA,
            traces: Traces::Accumulating,
        },
        Algorithm::DynaQ {
            planning: DEFAULT_PLANNING_STEPS,
        },
        Algorithm::DynaQPlus {
            planning: DEFAULT_PLANNING_STEPS,
            kappa: DEFAULT_KAPPA,
        },
        Algorithm::PrioritizedSweeping {
            planning: DEFAULT_PLANNING_STEPS,
            theta: DEFAULT_THETA,
        },
        Algorithm::Td,
    ];

    /// The name used in files and JSON.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::QLearning => "q-learning",
            Algorithm::Sarsa => "sarsa",
            Algorithm::ExpectedSarsa => "expected-sarsa",
            Algorithm::DoubleQ => "double-q",
            Algorithm::MonteCarlo { .. } => "monte-carlo",
            Algorithm::Reinforce { .. } => "reinforce",
            Algorithm::ActorCritic => "actor-critic",
            Algorithm::NStepSarsa { .. } => "n-step-sarsa",
            Algorithm::NStepExpectedSarsa { .. } => "n-step-expected-sarsa",
            Algorithm::SarsaLambda { .. } => "sarsa-lambda",
            Algorithm::WatkinsQ { .. } => "q-lambda",
            Algorithm::DynaQ { .. } => "dyna-q",
            Algorithm::DynaQPlus { .. } => "dyna-q-plus",
            Algorithm::PrioritizedSweeping { .. } => "prioritized-sweeping",
            Algorithm::Td => "td",
        }
    }

    /// Every algorithm's name, as [`Algorithm::ALL`] orders them.
    #[must_use]
    pub fn names() -> [&'static str; 15] {
        Algorithm::ALL.map(|a| a.name())
    }

    /// The parse form: the algorithm of a name (options at their defaults), including the
    /// spellings a learner's name may have (`q`, `qlearning`, `double-q-learning`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Algorithm> {
        match name {
            "qlearning" | "q" => Some(Algorithm::QLearning),
            "double-q-learning" => Some(Algorithm::DoubleQ),
            _ => Algorithm::ALL.into_iter().find(|a| a.name() == name),
        }
    }

    /// Our name for an algorithm as textbooks and other tools write it (`REINFORCE`, `mc`).
    #[must_use]
    pub fn alias(name: &str) -> Option<&'static str> {
        let lower = name.to_lowercase().replace('_', "-");
        if let Some(ours) = Algorithm::ALL.iter().find(|a| a.name() == lower) {
            return Some(ours.name());
        }
        Some(match lower.as_str() {
            "policy-gradient" | "pg" | "vpg" | "vanilla-policy-gradient" => "reinforce",
            "mc" | "montecarlo" | "mc-control" => "monte-carlo",
            "ac" | "a2c" | "actorcritic" => "actor-critic",
            "doubleq" => "double-q",
            "expectedsarsa" => "expected-sarsa",
            "nstep-sarsa" | "n-step" => "n-step-sarsa",
            "nstep-expected-sarsa" => "n-step-expected-sarsa",
            "sarsa-λ" | "sarsa(λ)" | "sarsa(lambda)" | "sarsalambda" => "sarsa-lambda",
            "watkins-q" | "watkins" | "q(λ)" | "q(lambda)" | "watkins-q-lambda" | "q-λ" => {
                "q-lambda"
            }
            "dyna" | "dynaq" => "dyna-q",
            "dyna-q+" | "dynaq-plus" | "dynaqplus" => "dyna-q-plus",
            "prioritised-sweeping" | "ps" => "prioritized-sweeping",
            _ => return None,
        })
    }

    /// The algorithm with the options it was given, from the words after its name; `None`
    /// when it has no such option.
    #[must_use]
    pub fn with_options(&self, words: &[&str]) -> Option<Algorithm> {
        match (self, words) {
            (a, []) => Some(a.clone()),
            (Algorithm::MonteCarlo { .. }, ["first-visit"]) => Some(Algorithm::MonteCarlo {
                visit: Visit::First,
            }),
            (Algorithm::MonteCarlo { .. }, ["every-visit"]) => Some(Algorithm::MonteCarlo {
                visit: Visit::Every,
            }),
            (Algorithm::Reinforce { .. }, ["with", "baseline"]) => {
                Some(Algorithm::Reinforce { baseline: true })
            }
            _ => None,
        }
    }

    /// The options the algorithm takes, as a help sentence.
    #[must_use]
    pub fn options_help(&self) -> &'static str {
        match self {
            Algorithm::MonteCarlo { .. } => {
                "`monte-carlo` takes `first-visit` (the default) or `every-visit`."
            }
            Algorithm::Reinforce { .. } => "`reinforce` takes `with baseline`.",
            Algorithm::NStepSarsa { .. } | Algorithm::NStepExpectedSarsa { .. } => {
                "its n is the setting `steps N`, on a line of its own."
            }
            Algorithm::SarsaLambda { .. } | Algorithm::WatkinsQ { .. } => {
                "its parameters are the settings `lambda L` and `traces accumulating|replacing`, each on a line of its own."
            }
            Algorithm::DynaQ { .. } => {
                "its n is the setting `planning steps N`, on a line of its own."
            }
            Algorithm::DynaQPlus { .. } => {
                "its parameters are the settings `planning steps N` and `kappa K`, each on a line of its own."
            }
            Algorithm::PrioritizedSweeping { .. } => {
                "its parameters are the settings `planning steps N` and `theta T`, each on a line of its own."
            }
            _ => "this algorithm takes no options.",
        }
    }

    /// The algorithm as a file writes it, options included (`reinforce with baseline`).
    #[must_use]
    pub fn written(&self) -> &'static str {
        match self {
            Algorithm::MonteCarlo {
                visit: Visit::Every,
            } => "monte-carlo every-visit",
            Algorithm::Reinforce { baseline: true } => "reinforce with baseline",
            a => a.name(),
        }
    }

    #[must_use]
    pub fn family(&self) -> AlgorithmFamily {
        match self {
            Algorithm::QLearning | Algorithm::Sarsa | Algorithm::ExpectedSarsa => {
                AlgorithmFamily::TemporalDifference
            }
            Algorithm::DoubleQ | Algorithm::Td => AlgorithmFamily::TemporalDifference,
            Algorithm::MonteCarlo { .. } => AlgorithmFamily::MonteCarlo,
            Algorithm::Reinforce { .. } | Algorithm::ActorCritic => AlgorithmFamily::PolicyGradient,
            Algorithm::NStepSarsa { .. } | Algorithm::NStepExpectedSarsa { .. } => {
                AlgorithmFamily::MultiStep
            }
            Algorithm::SarsaLambda { .. } | Algorithm::WatkinsQ { .. } => {
                AlgorithmFamily::EligibilityTraces
            }
            Algorithm::DynaQ { .. }
            | Algorithm::DynaQPlus { .. }
            | Algorithm::PrioritizedSweeping { .. } => AlgorithmFamily::Planning,
        }
    }

    /// REINFORCE and actor-critic: a softmax policy of their own, so no `exploration` and a
    /// `policy step size`.
    #[must_use]
    pub fn is_policy_gradient(&self) -> bool {
        self.family() == AlgorithmFamily::PolicyGradient
    }

    /// The update rule in one line (`docs/learners.md` has them in full).
    #[must_use]
    pub fn update_rule(&self) -> &'static str {
        match self {
            Algorithm::QLearning => "Q(S, A) ← Q(S, A) + α [R + γ max_a Q(S', a) − Q(S, A)]",
            Algorithm::Sarsa => {
                "Q(S, A) ← Q(S, A) + α [R + γ Q(S', A') − Q(S, A)], A' the action taken next"
            }
            Algorithm::ExpectedSarsa => {
                "Q(S, A) ← Q(S, A) + α [R + γ Σ_a π(a | S') Q(S', a) − Q(S, A)]"
            }
            Algorithm::DoubleQ => {
                "Q1(S, A) ← Q1(S, A) + α [R + γ Q2(S', argmax_a Q1(S', a)) − Q1(S, A)], or the same with Q1 and Q2 exchanged, each with probability 1/2"
            }
            Algorithm::MonteCarlo { .. } => {
                "Q(S_t, A_t) ← Q(S_t, A_t) + α [G_t − Q(S_t, A_t)] after each episode"
            }
            Algorithm::Reinforce { .. } => {
                "θ(S_t, b) ← θ(S_t, b) + β γ^t (G_t − b(S_t)) (1[b = A_t] − π(b | S_t)) after each episode, the baseline b(S_t) being v(S_t) `with baseline` and 0 without"
            }
            Algorithm::ActorCritic => {
                "δ = R + γ v(S') − v(S); v(S) ← v(S) + α δ; θ(S, b) ← θ(S, b) + β I δ (1[b = A] − π(b | S))"
            }
            Algorithm::Td => {
                "V(S_τ) ← V(S_τ) + α [G − V(S_τ)], G the n-step return (TD(0): R + γ V(S')), or TD(λ) with traces"
            }
            Algorithm::NStepSarsa { .. } => {
                "Q(S_τ, A_τ) ← Q(S_τ, A_τ) + α [G − Q(S_τ, A_τ)], G = Σ_{i=τ+1}^{min(τ+n, T)} γ^{i−τ−1} R_i + γ^n Q(S_{τ+n}, A_{τ+n}) (the last term only when τ + n < T)"
            }
            Algorithm::NStepExpectedSarsa { .. } => {
                "as n-step SARSA, with the bootstrap γ^n Σ_a π(a | S_{τ+n}) Q(S_{τ+n}, a)"
            }
            Algorithm::SarsaLambda { .. } => {
                "δ = R + γ Q(S', A') − Q(S, A); z(S, A) ← z(S, A) + 1 (replacing: 1); for all s, a: Q(s, a) ← Q(s, a) + α δ z(s, a), z(s, a) ← γ λ z(s, a)"
            }
            Algorithm::WatkinsQ { .. } => {
                "δ = R + γ max_a Q(S', a) − Q(S, A); z(S, A) ← z(S, A) + 1 (replacing: 1); for all s, a: Q(s, a) ← Q(s, a) + α δ z(s, a), z(s, a) ← γ λ z(s, a) if A' is greedy, else 0"
            }
            Algorithm::DynaQ { .. } => {
                "Q-learning's update on each real step, Model(S, A) ← R, S', then n times on a remembered S, A: Q(S, A) ← Q(S, A) + α [R + γ max_a Q(S', a) − Q(S, A)] with R, S' ← Model(S, A)"
            }
            Algorithm::DynaQPlus { .. } => {
                "as Dyna-Q, planning with the reward R + κ √τ, τ the steps since S, A was last tried"
            }
            Algorithm::PrioritizedSweeping { .. } => {
                "P = |R + γ max_a Q(S', a) − Q(S, A)| queues S, A when P > θ; then up to n times: the first pair of the queue is updated from the model and its predecessors are queued by the same rule"
            }
        }
    }
}

/// An exploration policy as `exploration` names it, without its schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExplorationName {
    Greedy,
    EpsilonGreedy,
    Softmax,
    Uniform,
    Ucb,
    Optimistic,
}

impl ExplorationName {
    pub const ALL: [ExplorationName; 6] = [
        ExplorationName::Greedy,
        ExplorationName::EpsilonGreedy,
        ExplorationName::Softmax,
        ExplorationName::Uniform,
        ExplorationName::Ucb,
        ExplorationName::Optimistic,
    ];

    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ExplorationName::Greedy => "greedy",
            ExplorationName::EpsilonGreedy => "epsilon-greedy",
            ExplorationName::Softmax => "softmax",
            ExplorationName::Uniform => "uniform",
            ExplorationName::Ucb => "ucb",
            ExplorationName::Optimistic => "optimistic",
        }
    }

    /// The parse form, aliases included (`random`, `boltzmann`).
    #[must_use]
    pub fn from_name(name: &str) -> Option<ExplorationName> {
        match name {
            "random" => Some(ExplorationName::Uniform),
            "boltzmann" => Some(ExplorationName::Softmax),
            "ucb1" => Some(ExplorationName::Ucb),
            "exploration-function" => Some(ExplorationName::Optimistic),
            _ => ExplorationName::ALL.into_iter().find(|e| e.name() == name),
        }
    }

    /// What its value is, when it takes one: `an epsilon`, `a temperature`.
    #[must_use]
    pub fn value(self) -> Option<&'static str> {
        match self {
            ExplorationName::EpsilonGreedy => Some("an epsilon"),
            ExplorationName::Softmax => Some("a temperature"),
            ExplorationName::Ucb => Some("a constant c"),
            ExplorationName::Optimistic => {
                Some("an optimistic value and a number of tries (`R until N tries`)")
            }
            ExplorationName::Greedy | ExplorationName::Uniform => None,
        }
    }

    /// How it picks the action, in one line.
    #[must_use]
    pub fn rule(self) -> &'static str {
        match self {
            ExplorationName::Greedy => {
                "an action of maximal value; exact ties broken uniformly at random"
            }
            ExplorationName::EpsilonGreedy => {
                "with probability ε a uniformly random allowed action, otherwise a greedy one"
            }
            ExplorationName::Softmax => "an allowed action a with probability ∝ exp(Q(S, a) / T)",
            ExplorationName::Uniform => "a uniformly random allowed action, whatever the values",
            ExplorationName::Ucb => {
                "UCB1 per state: an action not chosen there yet, else one maximizing Q(S, a) + c √(ln t / N(S, a)), t the choices made in S"
            }
            ExplorationName::Optimistic => {
                "AIMA's exploration function: greedy on f(Q(S, a), N(S, a)), which is R⁺ while a was chosen fewer than Nₑ times in S and Q(S, a) after"
            }
        }
    }
}

impl Exploration {
    #[must_use]
    pub fn kind_name(&self) -> ExplorationName {
        match self {
            Exploration::Greedy => ExplorationName::Greedy,
            Exploration::EpsilonGreedy(_) => ExplorationName::EpsilonGreedy,
            Exploration::Softmax(_) => ExplorationName::Softmax,
            Exploration::Uniform => ExplorationName::Uniform,
            Exploration::Ucb(_) => ExplorationName::Ucb,
            Exploration::Optimistic { .. } => ExplorationName::Optimistic,
        }
    }

    /// The name as `exploration` writes it.
    #[must_use]
    pub fn name(&self) -> &'static str {
        self.kind_name().name()
    }
}

/// A setting of a learner block, by its key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LearnerSetting {
    Algorithm,
    Exploration,
    StepSize,
    PolicyStepSize,
    Discount,
    InitialValues,
    Episodes,
    Runs,
    Seed,
    Until,
    // The settings of the multi-step and planning learners.
    Steps,
    Lambda,
    Traces,
    PlanningSteps,
    Kappa,
    Theta,
    /// `predict POLICY`: the learner estimates that policy's values (`docs/learners.md`).
    Predict,
}

impl LearnerSetting {
    /// Every setting, in the order the docs and diagnostics list them.
    pub const ALL: [LearnerSetting; 17] = [
        LearnerSetting::Algorithm,
        LearnerSetting::Exploration,
        LearnerSetting::StepSize,
        LearnerSetting::PolicyStepSize,
        LearnerSetting::Discount,
        LearnerSetting::InitialValues,
        LearnerSetting::Episodes,
        LearnerSetting::Runs,
        LearnerSetting::Seed,
        LearnerSetting::Until,
        LearnerSetting::Steps,
        LearnerSetting::Lambda,
        LearnerSetting::Traces,
        LearnerSetting::PlanningSteps,
        LearnerSetting::Kappa,
        LearnerSetting::Theta,
        LearnerSetting::Predict,
    ];

    /// The key as written, words joined by one space (`step size`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LearnerSetting::Algorithm => "algorithm",
            LearnerSetting::Exploration => "exploration",
            LearnerSetting::StepSize => "step size",
            LearnerSetting::PolicyStepSize => "policy step size",
            LearnerSetting::Discount => "discount",
            LearnerSetting::InitialValues => "initial values",
            LearnerSetting::Episodes => "episodes",
            LearnerSetting::Runs => "runs",
            LearnerSetting::Seed => "seed",
            LearnerSetting::Until => "until",
            LearnerSetting::Steps => "steps",
            LearnerSetting::Lambda => "lambda",
            LearnerSetting::Traces => "traces",
            LearnerSetting::PlanningSteps => "planning steps",
            LearnerSetting::Kappa => "kappa",
            LearnerSetting::Theta => "theta",
            LearnerSetting::Predict => "predict",
        }
    }

    /// The parse form: a key as written, whatever its spaces (`stepsize`, `step  size`).
    #[must_use]
    pub fn from_name(key: &str) -> Option<LearnerSetting> {
        let squash = |k: &str| k.split_whitespace().collect::<String>();
        let key = squash(key);
        LearnerSetting::ALL
            .into_iter()
            .find(|s| squash(s.name()) == key)
    }

    /// The default when the block does not give it (`docs/learners.md`, "Settings").
    #[must_use]
    pub fn default_value(self) -> &'static str {
        match self {
            LearnerSetting::Algorithm => "from the learner's name",
            LearnerSetting::Exploration => "`epsilon-greedy 0.1`",
            LearnerSetting::StepSize => "0.1 (`monte-carlo`: `1/N`)",
            LearnerSetting::PolicyStepSize => "0.1",
            LearnerSetting::Discount => "the scenario's",
            LearnerSetting::InitialValues => "0",
            LearnerSetting::Episodes => "500",
            LearnerSetting::Runs => "1",
            LearnerSetting::Seed => "0",
            LearnerSetting::Until => "all episodes",
            LearnerSetting::Steps => "4 (`td`: 1, TD(0))",
            LearnerSetting::Lambda => "0.9 (`td`: none, n-step TD)",
            LearnerSetting::Traces => "`accumulating`",
            LearnerSetting::PlanningSteps => "5",
            LearnerSetting::Kappa => "0.001",
            LearnerSetting::Theta => "0.0001",
            LearnerSetting::Predict => "control: the learner improves its own policy",
        }
    }

    /// The values it accepts, in words.
    #[must_use]
    pub fn range(self) -> &'static str {
        match self {
            LearnerSetting::Algorithm => "one of the algorithms, with its options",
            LearnerSetting::Exploration => {
                "`greedy`, `epsilon-greedy E` (E in [0, 1]), `softmax T` (T > 0), `uniform`, `ucb C` (C ≥ 0) or `optimistic R until N tries`"
            }
            LearnerSetting::StepSize => "a schedule in (0, 1], or `1/N`",
            LearnerSetting::PolicyStepSize => "a schedule above 0",
            LearnerSetting::Discount => "a number from 0 to 1",
            LearnerSetting::InitialValues => {
                "a number, or `uniform LOW HIGH`, at most 1e12 in size"
            }
            LearnerSetting::Episodes => "a whole number of at least 1",
            LearnerSetting::Runs => "a whole number from 1 to 100000",
            LearnerSetting::Seed => "a whole number from 0 up",
            LearnerSetting::Until => {
                "`N steps`, `converged within TOL for N episodes` or `success probability P [every N episodes]`"
            }
            LearnerSetting::Steps => "a whole number from 1 to 1000",
            LearnerSetting::Lambda => "a number from 0 to 1",
            LearnerSetting::Traces => "`accumulating` or `replacing`",
            LearnerSetting::PlanningSteps => {
                "a whole number from 0 to 10000 (from 1 for `prioritized-sweeping`)"
            }
            LearnerSetting::Kappa | LearnerSetting::Theta => "a number from 0 up",
            LearnerSetting::Predict => {
                "`random` or `optimal`, optionally followed by `epsilon-soft E` (E in [0, 1])"
            }
        }
    }

    /// What the setting means, in one line (for hover and docs).
    #[must_use]
    pub fn meaning(self) -> &'static str {
        match self {
            LearnerSetting::Algorithm => "the learning algorithm and its options",
            LearnerSetting::Exploration => {
                "the behaviour policy of value-based learners while they train"
            }
            LearnerSetting::StepSize => {
                "α, the step size of the value table (the critic or baseline for policy-gradient learners)"
            }
            LearnerSetting::PolicyStepSize => {
                "β, the step size of the softmax preferences (REINFORCE, actor-critic)"
            }
            LearnerSetting::Discount => "γ for this learner: overrides the scenario's `discount`",
            LearnerSetting::InitialValues => "the values every table entry starts from",
            LearnerSetting::Episodes => "the most episodes a run trains, whatever the stop rule",
            LearnerSetting::Runs => "independent replicates, each with its own random stream",
            LearnerSetting::Seed => "the seed of replicate 0; a seed reproduces a run bit for bit",
            LearnerSetting::Until => "a rule that stops training before the last episode",
            LearnerSetting::Steps => {
                "n, the steps of reward an n-step learner sums before it bootstraps"
            }
            LearnerSetting::Lambda => "λ, the decay of the eligibility traces (with γ)",
            LearnerSetting::Traces => {
                "how a visit grows its trace: `accumulating` adds 1, `replacing` sets 1"
            }
            LearnerSetting::PlanningSteps => {
                "n, the updates from the learned model after each real step (Dyna, prioritized sweeping)"
            }
            LearnerSetting::Kappa => "κ, Dyna-Q+'s exploration bonus κ √τ on simulated rewards",
            LearnerSetting::Theta => {
                "θ, the priority a pair must exceed to enter prioritized sweeping's queue"
            }
            LearnerSetting::Predict => {
                "the fixed policy whose state values a `td` or `monte-carlo` learner estimates"
            }
        }
    }

    /// Whether the algorithm reads this setting: `exploration` is not for policy-gradient
    /// learners, `policy step size` only for them.
    #[must_use]
    pub fn applies_to(self, algorithm: &Algorithm) -> bool {
        match self {
            LearnerSetting::Exploration => !algorithm.is_policy_gradient(),
            LearnerSetting::PolicyStepSize => algorithm.is_policy_gradient(),
            // `td` reads `steps` for n-step TD and `lambda`, `traces` for TD(λ).
            LearnerSetting::Steps => {
                algorithm.family() == AlgorithmFamily::MultiStep || *algorithm == Algorithm::Td
            }
            LearnerSetting::Lambda | LearnerSetting::Traces => {
                algorithm.family() == AlgorithmFamily::EligibilityTraces
                    || *algorithm == Algorithm::Td
            }
            LearnerSetting::PlanningSteps => algorithm.family() == AlgorithmFamily::Planning,
            LearnerSetting::Kappa => matches!(algorithm, Algorithm::DynaQPlus { .. }),
            LearnerSetting::Theta => matches!(algorithm, Algorithm::PrioritizedSweeping { .. }),
            _ => true,
        }
    }

    /// The algorithms that read this setting, in words, for a diagnostic's help.
    #[must_use]
    pub fn read_by(self) -> &'static str {
        match self {
            LearnerSetting::Exploration => "the value-based learners",
            LearnerSetting::PolicyStepSize => "`reinforce` and `actor-critic`",
            LearnerSetting::Steps => "`n-step-sarsa`, `n-step-expected-sarsa` and `td`",
            LearnerSetting::Lambda | LearnerSetting::Traces => {
                "`sarsa-lambda`, `q-lambda` and `td`"
            }
            LearnerSetting::PlanningSteps => "`dyna-q`, `dyna-q-plus` and `prioritized-sweeping`",
            LearnerSetting::Kappa => "`dyna-q-plus`",
            LearnerSetting::Theta => "`prioritized-sweeping`",
            _ => "every learner",
        }
    }
}

/// The most bytes of distinct action names one process keeps ([`Action::named`]): far
/// more than any editing session types (a million names of 16 letters), and a bound on a
/// language server that never stops.
pub const NAME_BYTES: usize = 16 << 20;

/// The interned action names of a process, and their bytes.
struct Names {
    set: std::collections::BTreeSet<&'static str>,
    bytes: usize,
}

impl Names {
    const fn new() -> Names {
        Names {
            set: std::collections::BTreeSet::new(),
            bytes: 0,
        }
    }

    /// `name`, kept for the life of the process; `None` when a new name would take the
    /// names past `budget` bytes.
    fn intern(&mut self, name: &str, budget: usize) -> Option<&'static str> {
        if let Some(&known) = self.set.get(name) {
            return Some(known);
        }
        let bytes = self
            .bytes
            .checked_add(name.len())
            .filter(|&b| b <= budget)?;
        let leaked: &'static str = Box::leak(name.to_owned().into_boxed_str());
        self.set.insert(leaked);
        self.bytes = bytes;
        Some(leaked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interned_names_stop_at_their_byte_budget_and_known_names_still_intern() {
        let mut names = Names::new();
        let first = names.intern("left", 10).expect("4 of 10 bytes");
        assert_eq!(first, "left");
        // The same name again costs nothing and is the same string.
        assert!(std::ptr::eq(names.intern("left", 10).unwrap(), first));
        assert_eq!(names.intern("right", 10), Some("right"));
        // 9 bytes kept: a new name of 2 would pass 10.
        assert_eq!(names.intern("up", 10), None);
        assert_eq!(names.intern("u", 10), Some("u"));
        assert_eq!(names.intern("right", 10), Some("right"));
        assert_eq!(names.bytes, 10);
    }
    use crate::check::learner::{
        DEFAULT_EPISODES, DEFAULT_EPSILON, DEFAULT_POLICY_STEP_SIZE, DEFAULT_STEP_SIZE,
    };
    use crate::render::number::literal;

    #[test]
    fn every_name_parses_back() {
        for k in TileKindName::ALL {
            assert_eq!(TileKindName::from_name(k.name()), Some(k));
        }
        for a in Action::ALL {
            assert_eq!(Action::from_name(a.name()), Some(a));
        }
        for a in Algorithm::ALL {
            assert_eq!(Algorithm::from_name(a.name()), Some(a.clone()));
            assert_eq!(Algorithm::alias(&a.name().to_uppercase()), Some(a.name()));
        }
        for e in ExplorationName::ALL {
            assert_eq!(ExplorationName::from_name(e.name()), Some(e));
        }
        for s in LearnerSetting::ALL {
            assert_eq!(LearnerSetting::from_name(s.name()), Some(s));
        }
        assert_eq!(
            LearnerSetting::from_name("stepsize"),
            Some(LearnerSetting::StepSize)
        );
    }

    /// Whether `all` holds each variant once, in the order `position` gives them.
    fn lists_in_order<T>(all: &[T], position: impl Fn(&T) -> usize) -> bool {
        all.iter().map(position).eq(0..all.len())
    }

    /// Each `ALL` lists every variant once, in order. The matches are exhaustive, so a new
    /// variant does not compile until it is given its position here, next to its `ALL`.
    #[test]
    fn every_list_holds_every_variant() {
        use ExplorationName as E;
        use LearnerSetting as S;
        use TileKindName as K;
        assert!(lists_in_order(&K::ALL, |k| match k {
            K::Floor => 0,
            K::Start => 1,
            K::Wall => 2,
            K::Goal => 3,
            K::Hole => 4,
            K::Cliff => 5,
            K::Teleport => 6,
            K::Exit => 7,
        }));
        assert!(lists_in_order(&Algorithm::ALL, |a| match a {
            Algorithm::QLearning => 0,
            Algorithm::Sarsa => 1,
            Algorithm::ExpectedSarsa => 2,
            Algorithm::DoubleQ => 3,
            Algorithm::MonteCarlo { .. } => 4,
            Algorithm::Reinforce { .. } => 5,
            Algorithm::ActorCritic => 6,
            Algorithm::NStepSarsa { .. } => 7,
            Algorithm::NStepExpectedSarsa { .. } => 8,
            Algorithm::SarsaLambda { .. } => 9,
            Algorithm::WatkinsQ { .. } => 10,
            Algorithm::DynaQ { .. } => 11,
            Algorithm::DynaQPlus { .. } => 12,
            Algorithm::PrioritizedSweeping { .. } => 13,
            Algorithm::Td => 14,
        }));
        assert!(lists_in_order(&E::ALL, |e| match e {
            E::Greedy => 0,
            E::EpsilonGreedy => 1,
            E::Softmax => 2,
            E::Uniform => 3,
            E::Ucb => 4,
            E::Optimistic => 5,
        }));
        assert!(lists_in_order(&S::ALL, |s| match s {
            S::Algorithm => 0,
            S::Exploration => 1,
            S::StepSize => 2,
            S::PolicyStepSize => 3,
            S::Discount => 4,
            S::InitialValues => 5,
            S::Episodes => 6,
            S::Runs => 7,
            S::Seed => 8,
            S::Until => 9,
            S::Steps => 10,
            S::Lambda => 11,
            S::Traces => 12,
            S::PlanningSteps => 13,
            S::Kappa => 14,
            S::Theta => 15,
            S::Predict => 16,
        }));
        assert!(!lists_in_order(&[K::Floor, K::Floor], |&k| k as usize));
    }

    #[test]
    fn written_algorithms_read_back_with_their_options() {
        for written in [
            "monte-carlo every-visit",
            "reinforce with baseline",
            "sarsa",
        ] {
            let mut words = written.split(' ');
            let base = Algorithm::from_name(words.next().unwrap()).unwrap();
            let rest: Vec<&str> = words.collect();
            assert_eq!(base.with_options(&rest).unwrap().written(), written);
        }
        assert_eq!(Algorithm::Sarsa.with_options(&["every-visit"]), None);
    }

    #[test]
    fn only_policy_gradient_learners_take_a_policy_step_size() {
        let pg: Vec<&str> = Algorithm::ALL
            .iter()
            .filter(|a| LearnerSetting::PolicyStepSize.applies_to(a))
            .map(Algorithm::name)
            .collect();
        assert_eq!(pg, ["reinforce", "actor-critic"]);
        assert!(
            Algorithm::ALL
                .iter()
                .all(|a| LearnerSetting::Exploration.applies_to(a) != a.is_policy_gradient())
        );
    }

    #[test]
    fn the_defaults_in_words_are_the_checker_s() {
        let d = LearnerSetting::default_value;
        assert!(d(LearnerSetting::StepSize).starts_with(&literal(DEFAULT_STEP_SIZE)));
        assert_eq!(
            d(LearnerSetting::PolicyStepSize),
            literal(DEFAULT_POLICY_STEP_SIZE)
        );
        assert_eq!(
            d(LearnerSetting::Exploration),
            format!("`epsilon-greedy {}`", literal(DEFAULT_EPSILON))
        );
        assert_eq!(d(LearnerSetting::Episodes), DEFAULT_EPISODES.to_string());
        // `td` reads both with other defaults, said after the control learners' ones.
        assert!(d(LearnerSetting::Steps).starts_with(&format!("{DEFAULT_STEPS} (")));
        assert!(d(LearnerSetting::Lambda).starts_with(&format!("{} (", literal(DEFAULT_LAMBDA))));
        assert_eq!(
            d(LearnerSetting::PlanningSteps),
            DEFAULT_PLANNING_STEPS.to_string()
        );
        assert_eq!(d(LearnerSetting::Kappa), literal(DEFAULT_KAPPA));
        assert_eq!(d(LearnerSetting::Theta), literal(DEFAULT_THETA));
    }

    #[test]
    fn no_choice_cells_are_walls_terminals_exits_and_cliffs() {
        let no_choice: Vec<&str> = [
            TileKind::Floor,
            TileKind::Start,
            TileKind::Wall,
            TileKind::Goal,
            TileKind::Hole,
            TileKind::Cliff,
        ]
        .iter()
        .filter(|k| k.has_no_choice())
        .map(TileKind::name)
        .collect();
        assert_eq!(no_choice, ["wall", "goal", "hole", "cliff"]);
        assert_eq!(TileKindName::Exit.with_article(), "an exit");
    }
}
