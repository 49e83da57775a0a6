//! Tracing one replicate: every step a learner takes and every update it makes, with
//! the numbers it used, as data ([`Trace`]) for `rlscript trace` to render.
//!
//! The learners are generic over a [`Tracer`]; the default, [`NoTrace`], has empty
//! methods and `ON = false`, so the training loop compiles to what it was without
//! tracing (each `if T::ON` vanishes). [`Recorder`] keeps at most a given number of
//! steps; past it the run goes on untraced, so the trace is the same run as
//! `rlscript run` with the same seed, bit for bit (the tracer only reads).
//!
//! Each algorithm describes its own update where it makes it ([`Update`]); the episode
//! loop's side of a step (state, action, reward, next state) is recorded by [`Traced`],
//! a wrapper that works for every [`Agent`]. A learner that describes no update still
//! traces its steps.

// The fields are the lecture's symbols (state, action, α, γ, ...); each type's doc says
// what its fields hold.
#![allow(missing_docs)]

use std::cell::RefCell;

use serde::Serialize;

use super::run::{Agent, Next, Step};
use super::table::Watch;
use crate::rng::Rng;

/// How the action of a step was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Choice {
    /// The action is one of the best of its row when it was chosen (for ε-greedy, an
    /// exploratory draw that lands on a best action counts as greedy).
    pub greedy: bool,
    /// The behaviour policy and its parameter in force.
    pub policy: Policy,
}

/// A behaviour policy with the parameter in force at a choice.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", content = "value", rename_all = "snake_case")]
pub enum Policy {
    Greedy,
    /// ε-greedy with this ε.
    EpsilonGreedy(f64),
    /// Softmax over the action values with this temperature.
    Softmax(f64),
    Uniform,
    /// UCB1 with this `c`.
    Ucb(f64),
    /// AIMA's exploration function: `reward` (`R⁺`) until an action was tried `tries`
    /// times in the state.
    Optimistic {
        reward: f64,
        tries: u64,
    },
    /// Softmax over the preferences θ (policy-gradient learners): the chosen action's
    /// probability.
    Preferences(f64),
    /// Taken from the learner's list of experiences, not chosen.
    Given,
    /// A policy that does not describe itself.
    Other,
}

/// The table entry an update changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Entry {
    /// `Q(s, a)`.
    Q { state: usize, action: usize },
    /// Double Q's `Q1(s, a)` (`table` 1) or `Q2(s, a)` (`table` 2).
    Double {
        table: u8,
        state: usize,
        action: usize,
    },
    /// A state value `V(s)` (a critic or a baseline).
    V { state: usize },
}

/// What an update moves its entry towards.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Target {
    /// The episode ended: the reward alone.
    Reward { reward: f64 },
    /// Q-learning: `r + γ max_a Q(s', a)`, the maximum shown with its action.
    Max {
        reward: f64,
        gamma: f64,
        next: usize,
        action: usize,
        value: f64,
    },
    /// SARSA: `r + γ Q(s', a')` with the next action `a'`.
    Next {
        reward: f64,
        gamma: f64,
        next: usize,
        action: usize,
        value: f64,
    },
    /// Expected SARSA: `r + γ Σ_a π(a|s') Q(s', a)`.
    Expected {
        reward: f64,
        gamma: f64,
        next: usize,
        value: f64,
    },
    /// Double Q: `r + γ Q_other(s', argmax_a Q_this(s', a))`; `table` is the other one.
    Double {
        reward: f64,
        gamma: f64,
        next: usize,
        table: u8,
        action: usize,
        value: f64,
    },
    /// A critic: `r + γ V(s')`.
    Bootstrap {
        reward: f64,
        gamma: f64,
        next: usize,
        value: f64,
    },
    /// Monte Carlo and REINFORCE: the return `G_t` of step `t` (1-based).
    Return { t: u64, g: f64 },
    /// n-step SARSA and Expected SARSA: the return of the pair of step `t` (1-based),
    /// `sum` = `Σ_{i<rewards} γ^i R_{t+i}`, then `discount` (`γ^rewards`) times the
    /// `tail` when the episode did not end within the `rewards`.
    NStep {
        t: u64,
        rewards: u32,
        sum: f64,
        discount: f64,
        tail: Option<Tail>,
    },
}

/// What an n-step return bootstraps from: `Q(next, action)` (SARSA), or with no action
/// `Σ_a π(a|next) Q(next, a)` (Expected SARSA).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tail {
    pub next: usize,
    pub action: Option<usize>,
    pub value: f64,
    /// n-step TD: the tail is the state value `V(next)` (`action` is `None`).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub state_value: bool,
}

/// One update, written out the way the lecture writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Update {
    /// `entry ← old + α·[target − old] = new`.
    Value {
        entry: Entry,
        old: f64,
        alpha: f64,
        target: Target,
        new: f64,
    },
    /// A softmax preference: `θ(s,a) ← old + β·weight·signal·(1 − π(a|s)) = new`; the
    /// other allowed actions `b` move by `−β·weight·signal·π(b|s)`. `weight` is `γ^t`
    /// (REINFORCE) or `I` (actor-critic); `signal` is `G_t` or `G_t − b(s)`
    /// (REINFORCE) or `δ` (actor-critic).
    Preference {
        state: usize,
        action: usize,
        old: f64,
        beta: f64,
        weight: f64,
        signal: f64,
        prob: f64,
        new: f64,
    },
    /// SARSA(λ) and Q(λ): the step's TD error `δ = target − old` for its pair `entry`,
    /// whose trace is now `trace`; `alpha` is that pair's step size.
    TdError {
        entry: Entry,
        old: f64,
        target: Target,
        delta: f64,
        alpha: f64,
        trace: f64,
    },
    /// SARSA(λ) and Q(λ): a pair moved by the TD error in proportion to its trace,
    /// `entry ← old + α·δ·trace = new`.
    Eligible {
        entry: Entry,
        old: f64,
        alpha: f64,
        delta: f64,
        trace: f64,
        new: f64,
    },
    /// SARSA(λ) and Q(λ): the traces after the step, decayed by `decay` (`γλ`) with
    /// `pairs` still not 0, or all cut to 0 (`cut`: the episode ended, or Watkins's
    /// Q(λ) took an exploratory action).
    Traces { decay: f64, cut: bool, pairs: u32 },
    /// Dyna and prioritized sweeping: an update from the model, `entry ← old +
    /// α·[target + bonus − old] = new` (`bonus` is Dyna-Q+'s `κ√τ`, else 0).
    Planned {
        entry: Entry,
        old: f64,
        alpha: f64,
        target: Target,
        bonus: f64,
        new: f64,
    },
    /// Prioritized sweeping: `entry` queued with priority `priority`.
    Queued { entry: Entry, priority: f64 },
}

/// One step of the episode loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceStep {
    /// 1-based.
    pub episode: u64,
    /// 1-based within the episode.
    pub t: u64,
    pub state: usize,
    pub action: usize,
    /// `None` when the learner does not say how it chose.
    pub choice: Option<Choice>,
    pub reward: f64,
    pub next: usize,
    pub end: StepEnd,
    /// The updates made at this step, in order.
    pub updates: Vec<Update>,
}

/// How a step left the episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StepEnd {
    Continues,
    /// Cut at the episode limit (or the end of a list of experiences): bootstrapped.
    Truncated,
    Ended,
}

/// A line of the trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TraceLine {
    Step(TraceStep),
    /// The updates made when episode `episode` (1-based) ended (Monte Carlo, REINFORCE).
    EpisodeEnd {
        episode: u64,
        updates: Vec<Update>,
    },
}

/// What a traced replicate recorded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TraceLog {
    pub lines: Vec<TraceLine>,
    /// Steps recorded (at most the recorder's limit).
    pub steps: u64,
    /// The run took more steps than were recorded.
    pub cut: bool,
    /// The choice of the next step's action, made before that step is recorded.
    pending: Option<Choice>,
    episode: u64,
    t: u64,
}

/// Told of what a learner does. Every method is a no-op for [`NoTrace`].
pub(crate) trait Tracer: Copy {
    /// False when nothing is recorded: learners skip describing their updates.
    const ON: bool;
    fn begin_episode(self, episode: u64);
    fn step(self, s: usize, a: usize, step: &Step, next: Next);
    fn choice(self, choice: Choice);
    fn update(self, update: Update);
    fn end_episode(self);
}

/// The tracer of ordinary training: records nothing, costs nothing.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NoTrace;

impl Tracer for NoTrace {
    const ON: bool = false;
    #[inline(always)]
    fn begin_episode(self, _: u64) {}
    #[inline(always)]
    fn step(self, _: usize, _: usize, _: &Step, _: Next) {}
    #[inline(always)]
    fn choice(self, _: Choice) {}
    #[inline(always)]
    fn update(self, _: Update) {}
    #[inline(always)]
    fn end_episode(self) {}
}

/// Records at most `limit` steps (and the updates of the episodes they are in).
pub(crate) struct Recorder {
    log: RefCell<TraceLog>,
    limit: u64,
}

impl Recorder {
    pub fn new(limit: u64) -> Recorder {
        Recorder {
            log: RefCell::new(TraceLog::default()),
            limit,
        }
    }

    pub fn finish(self) -> TraceLog {
        self.log.into_inner()
    }
}

impl Tracer for &Recorder {
    const ON: bool = true;

    fn begin_episode(self, episode: u64) {
        let mut log = self.log.borrow_mut();
        log.episode = episode + 1;
        log.t = 0;
        log.pending = None;
    }

    fn step(self, s: usize, a: usize, step: &Step, next: Next) {
        let mut log = self.log.borrow_mut();
        log.t += 1;
        let choice = log.pending.take();
        if log.steps >= self.limit {
            log.cut = true;
            return;
        }
        log.steps += 1;
        let line = TraceStep {
            episode: log.episode,
            t: log.t,
            state: s,
            action: a,
            choice,
            reward: step.reward,
            next: step.next,
            end: match next {
                Next::Continue => StepEnd::Continues,
                Next::Truncated => StepEnd::Truncated,
                Next::Ended => StepEnd::Ended,
            },
            updates: Vec::new(),
        };
        log.lines.push(TraceLine::Step(line));
    }

    fn choice(self, choice: Choice) {
        self.log.borrow_mut().pending = Some(choice);
    }

    fn update(self, update: Update) {
        let mut log = self.log.borrow_mut();
        if log.cut {
            return;
        }
        match log.lines.last_mut() {
            Some(TraceLine::Step(step)) => step.updates.push(update),
            Some(TraceLine::EpisodeEnd { updates, .. }) => updates.push(update),
            None => {}
        }
    }

    fn end_episode(self) {
        let mut log = self.log.borrow_mut();
        if !log.cut {
            let episode = log.episode;
            log.lines.push(TraceLine::EpisodeEnd {
                episode,
                updates: Vec::new(),
            });
        }
    }
}

/// Drops the episode-end lines that no update filled (every learner but Monte Carlo
/// and REINFORCE).
pub(crate) fn tidy(mut log: TraceLog) -> TraceLog {
    log.lines
        .retain(|l| !matches!(l, TraceLine::EpisodeEnd { updates, .. } if updates.is_empty()));
    log
}

/// Any agent, with the loop's side of each step told to the tracer.
pub(crate) struct Traced<A, T> {
    pub agent: A,
    pub tracer: T,
}

impl<A: Agent, T: Tracer> Agent for Traced<A, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.tracer.begin_episode(episode);
        self.agent.begin_episode(episode);
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.agent.first_action(s, rng)
    }

    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        self.tracer.step(s, a, step, next);
        self.agent.step(s, a, step, next, rng)
    }

    fn end_episode(&mut self, complete: bool) {
        self.tracer.end_episode();
        self.agent.end_episode(complete);
    }

    fn watch(&mut self) -> &mut Watch {
        self.agent.watch()
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        self.agent.row(s, out);
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        self.agent.finish()
    }
}

/// Whether `a` is one of the best allowed actions of `row`.
pub(crate) fn is_best(row: &[f64], mask: u16, a: usize) -> bool {
    let best = crate::plan::mask_actions(mask)
        .map(|b| row[b])
        .fold(f64::NEG_INFINITY, f64::max);
    row.get(a).is_some_and(|&x| x >= best)
}

/// The allowed action of largest value (the first of equals), for showing a maximum.
pub(crate) fn argmax(row: &[f64], mask: u16) -> usize {
    let mut best = None;
    for b in crate::plan::mask_actions(mask) {
        if best.is_none_or(|a: usize| row[b] > row[a]) {
            best = Some(b);
        }
    }
    best.unwrap_or(0)
}
