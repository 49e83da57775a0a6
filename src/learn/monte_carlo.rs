//! Monte Carlo control (on-policy, Sutton & Barto §5.4, with a step size): an
//! episode is generated with the behaviour policy on the current Q, then, with the
//! return `G_t = R_{t+1} + γ G_{t+1}` (`G_T = 0`) computed backwards,
//! `Q(S_t, A_t) <- Q(S_t, A_t) + α [G_t - Q(S_t, A_t)]` for
//! - every visit: each step `t`;
//! - first visit: only the first `t` at which the pair `(S_t, A_t)` occurs.
//!
//! With `StepSize::SampleAverage` (α = 1/N(s, a)) Q is exactly the average of the
//! returns that were used. A truncated episode (episode limit or safety cap) is
//! learned from with its truncated returns; one cut short by the step budget is
//! discarded. Updates go backwards from the last step.

use super::Setup;
use super::explore::Explore;
use super::run::{Agent, Next, Step};
use super::table::{StepSizes, Watch, initial_table};
use super::trace::{Choice, Entry, NoTrace, Target, Tracer, Update, is_best};
use crate::model::Mdp;
use crate::rng::Rng;
use crate::scenario::Visit;

pub(crate) struct MonteCarlo<'a, E, T = NoTrace> {
    mdp: &'a Mdp,
    q: Vec<f64>,
    n_actions: usize,
    alpha: StepSizes,
    gamma: f64,
    watch: Watch,
    explore: E,
    visit: Visit,
    /// The episode so far: `(S_t, A_t, R_{t+1})`.
    trajectory: Vec<(u32, u32, f64)>,
    /// First-visit bookkeeping: `seen[s * n_actions + a]` is the number of the last
    /// episode that visited the pair, `first[t]` whether step `t` was its first visit.
    seen: Vec<u64>,
    first: Vec<bool>,
    episodes: u64,
    trace: T,
}

impl<'a, E: Explore> MonteCarlo<'a, E> {
    pub fn new(setup: &Setup<'a>, explore: E, visit: Visit, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, visit, rng, NoTrace)
    }
}

impl<'a, E: Explore, T: Tracer> MonteCarlo<'a, E, T> {
    pub fn traced(setup: &Setup<'a>, explore: E, visit: Visit, rng: &mut Rng, trace: T) -> Self {
        let mdp = setup.mdp;
        let len = mdp.n_states * mdp.n_actions;
        MonteCarlo {
            mdp,
            q: initial_table(mdp, setup.learner, rng, setup.spares),
            n_actions: mdp.n_actions,
            alpha: StepSizes::new(&setup.learner.step_size, len),
            gamma: setup.learner.discount,
            watch: Watch::new(setup.watch, mdp.n_states),
            explore,
            visit,
            trajectory: Vec::new(),
            seen: if visit == Visit::First {
                vec![0; len]
            } else {
                Vec::new()
            },
            first: Vec::new(),
            episodes: 0,
            trace,
        }
    }

    #[inline(always)]
    fn act(&mut self, s: usize, rng: &mut Rng) -> usize {
        let n = self.n_actions;
        let a = self
            .explore
            .choose(s, &self.q[s * n..(s + 1) * n], self.mdp.allowed[s], rng);
        if T::ON {
            let row = &self.q[s * n..(s + 1) * n];
            self.trace.choice(Choice {
                greedy: is_best(row, self.mdp.allowed[s], a),
                policy: self.explore.in_force(),
            });
        }
        a
    }

    fn mark_first_visits(&mut self) {
        self.episodes += 1;
        self.first.clear();
        for &(s, a, _) in &self.trajectory {
            let i = s as usize * self.n_actions + a as usize;
            self.first.push(self.seen[i] != self.episodes);
            self.seen[i] = self.episodes;
        }
    }

    fn learn(&mut self) {
        let first_only = self.visit == Visit::First;
        if first_only {
            self.mark_first_visits();
        }
        let mut g = 0.0;
        for t in (0..self.trajectory.len()).rev() {
            let (s, a, r) = self.trajectory[t];
            g = r + self.gamma * g;
            if first_only && !self.first[t] {
                continue;
            }
            let s = s as usize;
            let i = s * self.n_actions + a as usize;
            let (old, alpha) = (self.q[i], self.alpha.next(i));
            let delta = alpha * (g - old);
            self.q[i] += delta;
            self.watch.touch(s, delta);
            if T::ON {
                self.trace.update(Update::Value {
                    entry: Entry::Q {
                        state: s,
                        action: a as usize,
                    },
                    old,
                    alpha,
                    target: Target::Return { t: t as u64 + 1, g },
                    new: self.q[i],
                });
            }
        }
    }
}

impl<E: Explore, T: Tracer> Agent for MonteCarlo<'_, E, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.alpha.begin_episode(episode);
        self.explore.begin_episode(episode);
        self.trajectory.clear();
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.act(s, rng)
    }

    #[inline]
    // states and actions fit u32
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        self.trajectory.push((s as u32, a as u32, step.reward));
        if next == Next::Continue {
            self.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, complete: bool) {
        if complete {
            self.learn();
        }
        self.trajectory.clear();
    }

    fn watch(&mut self) -> &mut Watch {
        &mut self.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.q[s * self.n_actions..(s + 1) * self.n_actions]);
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        (self.q, None)
    }
}
