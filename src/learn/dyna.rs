//! Dyna-Q and Dyna-Q+ (Sutton & Barto, §8.2 and §8.3): Q-learning that also learns a
//! model of the last outcome of each state-action and replays it.
//!
//! On each real step `(S, A, R, S')`:
//! 1. `Q(S, A) <- Q(S, A) + α [R + γ max_a Q(S', a) − Q(S, A)]` (no bootstrap when the
//!    episode ended at `S'`; a truncation bootstraps);
//! 2. `Model(S, A) <- R, S'` (and whether it ended);
//! 3. `planning steps` times: a state drawn uniformly from those visited so far, an action
//!    drawn uniformly from those tried there, `R, S' <- Model(S, A)` and the update of 1.
//!    Dyna-Q+ adds the bonus `κ √τ` to the model's reward, `τ` the real steps since
//!    `(S, A)` was last tried. As the book's footnote says, its model of a visited state
//!    includes the actions not tried there yet, leading back to the state with reward 0
//!    (last tried at step 0), so planning may draw them;
//! 4. the next action, from the updated values.
//!
//! Each draw is `Rng::below` on the run's own stream: the state, then the action. The
//! model is held in `Vec`s indexed by state-action, and the visited states and tried
//! actions in the order they were first met, so a seed replays a run exactly.
//!
//! The tracer is told the real update (as Q-learning's), then each planning update
//! (`trace::Update::Planned`, with Dyna-Q+'s bonus).

use super::Setup;
use super::explore::{Explore, row_max};
use super::run::{Agent, Next, Step};
use super::table::Watch;
use super::td::{AnyWidth, Core};
use super::trace::{Entry, NoTrace, Target, Tracer, Update, argmax};
use crate::rng::Rng;

/// The last outcome of each state-action, and what has been visited.
pub(super) struct Model {
    n_actions: usize,
    /// Per entry `s * n_actions + a`: known, next state, reward, ended, last real step.
    pub known: Vec<bool>,
    pub next: Vec<u32>,
    pub reward: Vec<f64>,
    pub ended: Vec<bool>,
    last: Vec<u64>,
    /// Visited states, in first-visit order.
    visited: Vec<u32>,
    /// Per state, its known actions in the order they were first known.
    tried: Vec<Vec<u8>>,
    /// Real steps so far in the run.
    pub time: u64,
}

impl Model {
    pub fn new(n_states: usize, n_actions: usize) -> Model {
        let len = n_states * n_actions;
        Model {
            n_actions,
            known: vec![false; len],
            next: vec![0; len],
            reward: vec![0.0; len],
            ended: vec![false; len],
            last: vec![0; len],
            visited: Vec::new(),
            tried: vec![Vec::new(); n_states],
            time: 0,
        }
    }

    fn know(&mut self, i: usize, next: usize, reward: f64, ended: bool) {
        let s = i / self.n_actions;
        if !self.known[i] {
            self.known[i] = true;
            // actions are fewer than 16 (`allowed` is a u16 mask)
            self.tried[s].push((i % self.n_actions) as u8);
        }
        // state numbers fit u32
        self.next[i] = next as u32;
        self.reward[i] = reward;
        self.ended[i] = ended;
    }

    /// Records a real step from entry `i`. With `untried`, a state visited for the first
    /// time also gets its other allowed actions (in action order), leading back to it
    /// with reward 0: Dyna-Q+'s model. Returns the previous next state of `i` when it
    /// was known.
    pub fn record(
        &mut self,
        i: usize,
        step: &Step,
        ended: bool,
        untried: Option<u16>,
    ) -> Option<u32> {
        let s = i / self.n_actions;
        self.time += 1;
        if self.tried[s].is_empty() {
            // state numbers fit u32
            self.visited.push(s as u32);
            if let Some(mask) = untried {
                for a in crate::plan::mask_actions(mask) {
                    self.know(s * self.n_actions + a, s, 0.0, false);
                }
            }
        }
        let before = self.known[i].then_some(self.next[i]);
        self.know(i, step.next, step.reward, ended);
        self.last[i] = self.time;
        before
    }

    /// A remembered entry: a visited state, then one of its known actions.
    pub fn draw(&self, rng: &mut Rng) -> usize {
        let s = self.visited[rng.below(self.visited.len())] as usize;
        let tried = &self.tried[s];
        s * self.n_actions + usize::from(tried[rng.below(tried.len())])
    }

    /// The real steps since entry `i` was last tried (all of them when never).
    pub fn since(&self, i: usize) -> u64 {
        self.time - self.last[i]
    }
}

/// The one-step target of a model entry: `R + γ max_a Q(S', a)`, or `R` when it ended.
pub(super) fn model_target<E: Explore, T: Tracer>(
    core: &Core<'_, E, AnyWidth, T>,
    model: &Model,
    i: usize,
    bonus: f64,
) -> f64 {
    let r = model.reward[i] + bonus;
    if model.ended[i] {
        r
    } else {
        r + core.gamma * row_max(core.row(model.next[i] as usize))
    }
}

/// [`model_target`] without the bonus, as the trace shows it.
pub(super) fn model_shown<E: Explore, T: Tracer>(
    core: &Core<'_, E, AnyWidth, T>,
    model: &Model,
    i: usize,
) -> Target {
    let reward = model.reward[i];
    if model.ended[i] {
        return Target::Reward { reward };
    }
    let next = model.next[i] as usize;
    Target::Max {
        reward,
        gamma: core.gamma,
        next,
        action: argmax(core.row(next), core.mdp.allowed[next]),
        value: row_max(core.row(next)),
    }
}

/// The update `change` of entry `i` from the model, for the tracer.
pub(super) fn planned(
    i: usize,
    n: usize,
    change: super::td::Change,
    target: Target,
    bonus: f64,
) -> Update {
    Update::Planned {
        entry: Entry::Q {
            state: i / n,
            action: i % n,
        },
        old: change.old,
        alpha: change.alpha,
        target,
        bonus,
        new: change.new,
    }
}

pub(crate) struct Dyna<'a, E, T = NoTrace> {
    core: Core<'a, E, AnyWidth, T>,
    model: Model,
    planning: u32,
    /// Dyna-Q+'s κ; `None` for Dyna-Q.
    kappa: Option<f64>,
}

impl<'a, E: Explore> Dyna<'a, E> {
    pub fn new(
        setup: &Setup<'a>,
        explore: E,
        planning: u32,
        kappa: Option<f64>,
        rng: &mut Rng,
    ) -> Self {
        Self::traced(setup, explore, planning, kappa, rng, NoTrace)
    }
}

impl<'a, E: Explore, T: Tracer> Dyna<'a, E, T> {
    /// [`Dyna::new`], telling `trace` of every update.
    pub fn traced(
        setup: &Setup<'a>,
        explore: E,
        planning: u32,
        kappa: Option<f64>,
        rng: &mut Rng,
        trace: T,
    ) -> Self {
        let mdp = setup.mdp;
        Dyna {
            core: Core::new(setup, explore, AnyWidth(mdp.n_actions), rng, trace),
            model: Model::new(mdp.n_states, mdp.n_actions),
            planning,
            kappa,
        }
    }

    /// Steps 1 to 3 of the box for the real step `(s, a, step)`.
    fn learn(&mut self, s: usize, a: usize, step: &Step, ended: bool, rng: &mut Rng) {
        let n = self.core.mdp.n_actions;
        let i = s * n + a;
        let untried = self.kappa.map(|_| self.core.mdp.allowed[s]);
        self.model.record(i, step, ended, untried);
        let shown = if T::ON {
            model_shown(&self.core, &self.model, i)
        } else {
            Target::Reward { reward: 0.0 }
        };
        let target = model_target(&self.core, &self.model, i, 0.0);
        let change = self.core.update(s, a, target);
        if T::ON {
            self.core.record(s, a, change, shown);
        }
        for _ in 0..self.planning {
            let j = self.model.draw(rng);
            // exact below 2^53 steps
            let bonus = self
                .kappa
                .map_or(0.0, |k| k * (self.model.since(j) as f64).sqrt());
            let shown = if T::ON {
                model_shown(&self.core, &self.model, j)
            } else {
                Target::Reward { reward: 0.0 }
            };
            let target = model_target(&self.core, &self.model, j, bonus);
            let change = self.core.update(j / n, j % n, target);
            if T::ON {
                self.core.trace.update(planned(j, n, change, shown, bonus));
            }
        }
    }
}

impl<E: Explore, T: Tracer> Agent for Dyna<'_, E, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.core.begin_episode(episode);
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.core.act(s, rng)
    }

    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        self.learn(s, a, step, next == Next::Ended, rng);
        if next == Next::Continue {
            self.core.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, _complete: bool) {}

    fn watch(&mut self) -> &mut Watch {
        &mut self.core.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        out.copy_from_slice(self.core.row(s));
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        (self.core.q, None)
    }
}
