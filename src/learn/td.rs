//! One-step temporal-difference control: Q-learning, SARSA, Expected SARSA and
//! Double Q-learning, all acting with a behaviour policy ([`Explore`]) on their
//! action values.
//!
//! Each updates after every step `(S, A, R, S')` with step size α (see `table`):
//! `Q(S, A) <- Q(S, A) + α [target - Q(S, A)]`, where `target = R` when the
//! episode ended at `S'` (never bootstrapped), and otherwise (including when it was
//! truncated at `S'`)
//! - Q-learning: `R + γ max_a Q(S', a)`;
//! - SARSA: `R + γ Q(S', A')`, with `A'` chosen by the behaviour policy before the
//!   update and then taken (when the episode goes on);
//! - Expected SARSA: `R + γ sum_a π(a | S') Q(S', a)` under the behaviour policy of
//!   the current episode;
//! - Double Q: one uniform draw `u`; if `u < 1/2`,
//!   `Q1(S, A) += α [R + γ Q2(S', argmax_a Q1(S', a)) - Q1(S, A)]`, else the same
//!   with Q1 and Q2 swapped (argmax ties broken uniformly at random). It acts on
//!   `Q1 + Q2` and reports `(Q1 + Q2) / 2`; both tables start from the initial
//!   values (drawn independently, Q1 first).
//!
//! Q-learning, Expected SARSA and Double Q choose the next action after the update.
//! Each describes its update to its tracer (`trace`), which costs nothing in training.

use super::Setup;
use super::explore::{Explore, MAX_ACTIONS, greedy, row_max};
use super::run::{Agent, Next, Step};
use super::table::{StepSizes, Watch, initial_table};
use super::trace::{Choice, Entry, NoTrace, Target, Tracer, Update, argmax, is_best};
use crate::model::Mdp;
use crate::rng::Rng;

/// The number of actions, a row of the table: fixed at compile time for the common
/// four ([`Four`]), so the per-step scans of a row are unrolled and need no bounds
/// checks; any other number is [`AnyWidth`]. Both compute the same thing.
pub(crate) trait Width: Copy {
    fn get(self) -> usize;
}

#[derive(Clone, Copy)]
pub(crate) struct Four;

impl Width for Four {
    #[inline(always)]
    fn get(self) -> usize {
        4
    }
}

#[derive(Clone, Copy)]
pub(crate) struct AnyWidth(pub usize);

impl Width for AnyWidth {
    #[inline(always)]
    fn get(self) -> usize {
        self.0
    }
}

/// The part all four share (and the multi-step and planning learners): one table, its
/// step sizes, the behaviour policy and the tracer (`trace`; [`NoTrace`] in training).
pub(super) struct Core<'a, E, W, T> {
    pub mdp: &'a Mdp,
    pub q: Vec<f64>,
    pub width: W,
    pub alpha: StepSizes,
    pub gamma: f64,
    pub watch: Watch,
    pub explore: E,
    pub trace: T,
}

/// What [`Core::update`] did, for the trace.
#[derive(Clone, Copy)]
pub(super) struct Change {
    pub old: f64,
    pub alpha: f64,
    pub new: f64,
}

impl<'a, E: Explore, W: Width, T: Tracer> Core<'a, E, W, T> {
    pub fn new(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng, trace: T) -> Self {
        let mdp = setup.mdp;
        debug_assert_eq!(width.get(), mdp.n_actions);
        let len = mdp.n_states * mdp.n_actions;
        Core {
            mdp,
            q: initial_table(mdp, setup.learner, rng, setup.spares),
            width,
            alpha: StepSizes::new(&setup.learner.step_size, len),
            gamma: setup.learner.discount,
            watch: Watch::new(setup.watch, mdp.n_states),
            explore,
            trace,
        }
    }

    #[inline(always)]
    pub fn row(&self, s: usize) -> &[f64] {
        let n = self.width.get();
        &self.q[s * n..][..n]
    }

    #[inline(always)]
    pub fn act(&mut self, s: usize, rng: &mut Rng) -> usize {
        let n = self.width.get();
        let row = &self.q[s * n..][..n];
        let a = self.explore.choose(s, row, self.mdp.allowed[s], rng);
        if T::ON {
            self.trace.choice(Choice {
                greedy: is_best(self.row(s), self.mdp.allowed[s], a),
                policy: self.explore.in_force(),
            });
        }
        a
    }

    #[inline(always)]
    pub fn update(&mut self, s: usize, a: usize, target: f64) -> Change {
        let i = s * self.width.get() + a;
        let old = self.q[i];
        let alpha = self.alpha.next(i);
        let delta = alpha * (target - old);
        self.q[i] += delta;
        self.watch.touch(s, delta);
        Change {
            old,
            alpha,
            new: self.q[i],
        }
    }

    /// Tells the tracer of the update `change` of `Q(s, a)` towards `target`.
    #[inline(always)]
    pub fn record(&self, s: usize, a: usize, change: Change, target: Target) {
        self.trace.update(Update::Value {
            entry: Entry::Q {
                state: s,
                action: a,
            },
            old: change.old,
            alpha: change.alpha,
            target,
            new: change.new,
        });
    }

    pub fn begin_episode(&mut self, episode: u64) {
        self.alpha.begin_episode(episode);
        self.explore.begin_episode(episode);
    }
}

/// Implements the `Agent` methods that only forward to `Core`.
macro_rules! core_agent {
    () => {
        fn begin_episode(&mut self, episode: u64) {
            self.0.begin_episode(episode);
        }

        fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
            self.0.act(s, rng)
        }

        fn end_episode(&mut self, _complete: bool) {}

        fn watch(&mut self) -> &mut Watch {
            &mut self.0.watch
        }

        fn row(&self, s: usize, out: &mut [f64]) {
            out.copy_from_slice(self.0.row(s));
        }

        fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
            (self.0.q, None)
        }
    };
}

pub(crate) struct QLearning<'a, E, W, T = NoTrace>(Core<'a, E, W, T>);

impl<'a, E: Explore, W: Width> QLearning<'a, E, W> {
    pub fn new(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, width, rng, NoTrace)
    }
}

impl<'a, E: Explore, W: Width, T: Tracer> QLearning<'a, E, W, T> {
    pub fn traced(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng, trace: T) -> Self {
        QLearning(Core::new(setup, explore, width, rng, trace))
    }
}

impl<E: Explore, W: Width, T: Tracer> Agent for QLearning<'_, E, W, T> {
    core_agent!();

    #[inline(always)]
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let c = &mut self.0;
        let (target, shown) = if next == Next::Ended {
            (
                step.reward,
                Target::Reward {
                    reward: step.reward,
                },
            )
        } else {
            let value = row_max(c.row(step.next));
            let shown = if T::ON {
                Target::Max {
                    reward: step.reward,
                    gamma: c.gamma,
                    next: step.next,
                    action: argmax(c.row(step.next), c.mdp.allowed[step.next]),
                    value,
                }
            } else {
                Target::Reward { reward: 0.0 }
            };
            (step.reward + c.gamma * value, shown)
        };
        let change = c.update(s, a, target);
        if T::ON {
            c.record(s, a, change, shown);
        }
        if next == Next::Continue {
            c.act(step.next, rng)
        } else {
            0
        }
    }
}

pub(crate) struct Sarsa<'a, E, W, T = NoTrace>(Core<'a, E, W, T>);

impl<'a, E: Explore, W: Width> Sarsa<'a, E, W> {
    pub fn new(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, width, rng, NoTrace)
    }
}

impl<'a, E: Explore, W: Width, T: Tracer> Sarsa<'a, E, W, T> {
    pub fn traced(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng, trace: T) -> Self {
        Sarsa(Core::new(setup, explore, width, rng, trace))
    }
}

impl<E: Explore, W: Width, T: Tracer> Agent for Sarsa<'_, E, W, T> {
    core_agent!();

    #[inline(always)]
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let c = &mut self.0;
        if next == Next::Ended {
            let change = c.update(s, a, step.reward);
            if T::ON {
                c.record(
                    s,
                    a,
                    change,
                    Target::Reward {
                        reward: step.reward,
                    },
                );
            }
            return 0;
        }
        let chosen = c.act(step.next, rng);
        let value = c.q[step.next * c.width.get() + chosen];
        let target = step.reward + c.gamma * value;
        let change = c.update(s, a, target);
        if T::ON {
            let shown = Target::Next {
                reward: step.reward,
                gamma: c.gamma,
                next: step.next,
                action: chosen,
                value,
            };
            c.record(s, a, change, shown);
        }
        chosen
    }
}

pub(crate) struct ExpectedSarsa<'a, E, W, T = NoTrace>(Core<'a, E, W, T>);

impl<'a, E: Explore, W: Width> ExpectedSarsa<'a, E, W> {
    pub fn new(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, width, rng, NoTrace)
    }
}

impl<'a, E: Explore, W: Width, T: Tracer> ExpectedSarsa<'a, E, W, T> {
    pub fn traced(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng, trace: T) -> Self {
        ExpectedSarsa(Core::new(setup, explore, width, rng, trace))
    }
}

impl<E: Explore, W: Width, T: Tracer> Agent for ExpectedSarsa<'_, E, W, T> {
    core_agent!();

    #[inline(always)]
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let c = &mut self.0;
        let (target, shown) = if next == Next::Ended {
            (
                step.reward,
                Target::Reward {
                    reward: step.reward,
                },
            )
        } else {
            let mask = c.mdp.allowed[step.next];
            let value = c.explore.expected_in(step.next, c.row(step.next), mask);
            let shown = Target::Expected {
                reward: step.reward,
                gamma: c.gamma,
                next: step.next,
                value,
            };
            (step.reward + c.gamma * value, shown)
        };
        let change = c.update(s, a, target);
        if T::ON {
            c.record(s, a, change, shown);
        }
        if next == Next::Continue {
            c.act(step.next, rng)
        } else {
            0
        }
    }
}

/// Double Q: `Core::q` is Q1; `q2` the second table with its own step-size counts.
pub(crate) struct DoubleQ<'a, E, W, T = NoTrace> {
    core: Core<'a, E, W, T>,
    q2: Vec<f64>,
    alpha2: StepSizes,
}

impl<'a, E: Explore, W: Width> DoubleQ<'a, E, W> {
    pub fn new(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, width, rng, NoTrace)
    }
}

impl<'a, E: Explore, W: Width, T: Tracer> DoubleQ<'a, E, W, T> {
    pub fn traced(setup: &Setup<'a>, explore: E, width: W, rng: &mut Rng, trace: T) -> Self {
        let core = Core::new(setup, explore, width, rng, trace);
        let q2 = initial_table(setup.mdp, setup.learner, rng, setup.spares);
        let alpha2 = StepSizes::new(&setup.learner.step_size, q2.len());
        DoubleQ { core, q2, alpha2 }
    }

    /// `Q1 + Q2` of state `s`.
    #[inline]
    fn sum_row(&self, s: usize, out: &mut [f64; MAX_ACTIONS]) -> usize {
        let n = self.core.width.get();
        let (q1, q2) = (
            &self.core.q[s * n..(s + 1) * n],
            &self.q2[s * n..(s + 1) * n],
        );
        for ((o, x), y) in out.iter_mut().zip(q1).zip(q2) {
            *o = x + y;
        }
        n
    }

    #[inline(always)]
    fn act(&mut self, s: usize, rng: &mut Rng) -> usize {
        let mut row = [0.0; MAX_ACTIONS];
        let n = self.sum_row(s, &mut row);
        let mask = self.core.mdp.allowed[s];
        let a = self.core.explore.choose(s, &row[..n], mask, rng);
        if T::ON {
            self.core.trace.choice(Choice {
                greedy: is_best(&row[..n], mask, a),
                policy: self.core.explore.in_force(),
            });
        }
        a
    }
}

impl<E: Explore, W: Width, T: Tracer> Agent for DoubleQ<'_, E, W, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.core.begin_episode(episode);
        self.alpha2.begin_episode(episode);
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.act(s, rng)
    }

    #[inline(always)]
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let n = self.core.width.get();
        let first = rng.uniform() < 0.5;
        let (learn, judge, alpha) = if first {
            (&mut self.core.q, &self.q2, &mut self.core.alpha)
        } else {
            (&mut self.q2, &self.core.q, &mut self.alpha2)
        };
        let (table, other) = if first { (1, 2) } else { (2, 1) };
        let (target, shown) = if next == Next::Ended {
            (
                step.reward,
                Target::Reward {
                    reward: step.reward,
                },
            )
        } else {
            let from = step.next * n;
            let best = greedy(
                &learn[from..from + n],
                self.core.mdp.allowed[step.next],
                rng,
            );
            let value = judge[from + best];
            let shown = Target::Double {
                reward: step.reward,
                gamma: self.core.gamma,
                next: step.next,
                table: other,
                action: best,
                value,
            };
            (step.reward + self.core.gamma * value, shown)
        };
        let i = s * n + a;
        let (old, step_size) = (learn[i], alpha.next(i));
        let delta = step_size * (target - old);
        learn[i] += delta;
        let new = learn[i];
        self.core.watch.touch(s, delta / 2.0);
        if T::ON {
            self.core.trace.update(Update::Value {
                entry: Entry::Double {
                    table,
                    state: s,
                    action: a,
                },
                old,
                alpha: step_size,
                target: shown,
                new,
            });
        }
        if next == Next::Continue {
            self.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, _complete: bool) {}

    fn watch(&mut self) -> &mut Watch {
        &mut self.core.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        let mut row = [0.0; MAX_ACTIONS];
        let n = self.sum_row(s, &mut row);
        for (o, x) in out.iter_mut().zip(&row[..n]) {
            *o = x / 2.0;
        }
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        let q = self
            .core
            .q
            .iter()
            .zip(&self.q2)
            .map(|(x, y)| (x + y) / 2.0)
            .collect();
        (q, None)
    }
}
