//! One replicate of a learner: the environment it steps, the one episode loop every
//! algorithm shares, and the stop rules.
//!
//! An episode starts in a state drawn from `mdp.initial` (one uniform draw, none
//! when there is a single start state). A step takes the outcome of `(s, a)` found
//! by one uniform draw against `Outcome::cum` (no draw when there is one outcome),
//! then samples a stochastic reward from `mdp.reward_dists` (normal: two draws,
//! choice: one). The episode ends when the outcome terminates or lands where no
//! action is allowed; it is truncated (not terminated: TD learners bootstrap) at
//! `mdp.episode_limit` steps, or at [`SAFETY_CAP`] steps when there is no limit.
//!
//! A changing environment (`grid after N steps`, [`Mdp::earlier`]): the run's steps are
//! counted across episodes, and a step is taken in the map of the steps taken before it
//! ([`Mdp::map_at`]), so the `N + 1`-th step is the first in the new map. The episode in
//! progress goes on from the same cell; when that cell is a wall or terminal in the new
//! map, the episode ends there: learners bootstrap from the cell as at a time limit, the
//! episode is recorded as ended without success (not truncated), and the next starts
//! from the start distribution, which every map shares. The
//! learner's tables are kept; they allow in each state the actions some map allows there
//! ([`Mdp::learner_view`]).
//!
//! The cumulative reward curve: when the learner stops `until N steps`, the run's total
//! reward so far is noted after every [`cumulative_every`]-th step.

use std::cell::{Cell, RefCell};
use std::sync::atomic::{AtomicU64, Ordering};

use super::record::Recording;
use super::table::Watch;
use super::{Episode, RunResult, StopReason};
use crate::limits::{CUMULATIVE_POINTS, SAFETY_CAP};
use crate::model::{Mdp, Outcome};
use crate::plan;
use crate::rng::Rng;
use crate::scenario::{Learner, Reward, StopRule};

/// A function told of every recorded episode, with the count `episodes_done` has reached,
/// for a front end that cannot watch the counter from another thread (the playground
/// trains on the one thread of its Web Worker). Set once by that front end; it only
/// observes, so results are the same with it or without it.
pub static EPISODE_OBSERVER: std::sync::OnceLock<fn(u64)> = std::sync::OnceLock::new();

pub(crate) struct Env<'a> {
    pub mdp: &'a Mdp,
    /// Incremented after each recorded episode, for progress display only.
    pub episodes_done: &'a AtomicU64,
    /// Cumulative start probabilities, parallel to `mdp.initial`.
    start_cum: Vec<f64>,
    pub limit: u64,
    /// Some state that is neither terminal nor a wall allows no action (so a step
    /// must check where it lands).
    dead_ends: bool,
    /// Where this replicate's tables are recorded (`rlscript watch`); it only reads them.
    record: Option<&'a Recording>,
    /// The model runs are reported on: `mdp` itself, or in a changing environment the
    /// final map, whose masks `mdp` (the learner's view) widens.
    pub reported: &'a Mdp,
    /// The map the next step is taken in (`mdp` itself without earlier maps).
    stepping: Cell<&'a Mdp>,
    /// The environment changes, or the cumulative reward is noted: steps are counted.
    counting: bool,
    /// Steps taken in this replicate, over its episodes.
    clock: Cell<u64>,
    /// The step count at which the map changes next (`u64::MAX`: never).
    next_change: Cell<u64>,
    /// The map changed at the last step.
    switched: Cell<bool>,
    /// Note the total reward after every `every`-th step (0: never).
    every: u64,
    total: Cell<f64>,
    points: RefCell<Vec<f64>>,
}

/// What one step did.
pub(crate) struct Step {
    pub next: usize,
    pub reward: f64,
    /// The episode is over: the outcome terminated or `next` allows no action.
    pub ends: bool,
    pub success: bool,
}

/// How a learner should treat a step's next state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Next {
    /// The episode goes on from it: choose the next action.
    Continue,
    /// The episode was cut short there (time limit or step budget): bootstrap from
    /// it, but no next action is taken.
    Truncated,
    /// The episode is over: no bootstrap.
    Ended,
}

impl<'a> Env<'a> {
    pub fn new(mdp: &'a Mdp, episodes_done: &'a AtomicU64) -> Env<'a> {
        let mut total = 0.0;
        let mut start_cum: Vec<f64> = mdp
            .initial
            .iter()
            .map(|&(_, p)| {
                total += p;
                total
            })
            .collect();
        if let Some(last) = start_cum.last_mut() {
            *last = f64::INFINITY;
        }
        Env {
            mdp,
            episodes_done,
            start_cum,
            limit: mdp.episode_limit.unwrap_or(SAFETY_CAP),
            dead_ends: std::iter::once(mdp)
                .chain(mdp.earlier.iter().map(|e| &e.mdp))
                .any(|m| {
                    (0..m.n_states).any(|s| m.allowed[s] == 0 && !m.terminal[s] && !m.wall[s])
                }),
            record: None,
            reported: mdp,
            stepping: Cell::new(mdp.map_at(0)),
            counting: !mdp.earlier.is_empty(),
            clock: Cell::new(0),
            next_change: Cell::new(mdp.earlier.first().map_or(u64::MAX, |e| e.until)),
            switched: Cell::new(false),
            every: 0,
            total: Cell::new(0.0),
            points: RefCell::new(Vec::new()),
        }
    }

    /// The same environment, noting the cumulative reward after every `every`-th step
    /// (0: never), for at most `budget` steps.
    pub fn cumulative(self, every: u64, budget: u64) -> Env<'a> {
        let points = budget.checked_div(every).unwrap_or(0);
        Env {
            counting: self.counting || every != 0,
            every,
            points: RefCell::new(Vec::with_capacity(
                usize::try_from(points.min(CUMULATIVE_POINTS)).unwrap_or(0),
            )),
            ..self
        }
    }

    /// The same environment, reporting runs on `model` (the final map of which `mdp` is
    /// the learner's view).
    pub fn reporting(self, model: &'a Mdp) -> Env<'a> {
        Env {
            reported: model,
            ..self
        }
    }

    /// The cumulative reward noted so far.
    pub fn take_points(&self) -> Vec<f64> {
        self.points.take()
    }

    /// After a step paying `reward`: counts it, notes the total, changes the map.
    #[cold]
    fn counted(&self, reward: f64) {
        let clock = self.clock.get() + 1;
        self.clock.set(clock);
        if self.every != 0 {
            let total = self.total.get() + reward;
            self.total.set(total);
            if clock.is_multiple_of(self.every) {
                self.points.borrow_mut().push(total);
            }
        }
        let switched = clock == self.next_change.get();
        self.switched.set(switched);
        if switched {
            self.stepping.set(self.mdp.map_at(clock));
            let next = self
                .mdp
                .earlier
                .iter()
                .map(|e| e.until)
                .find(|&u| u > clock);
            self.next_change.set(next.unwrap_or(u64::MAX));
        }
    }

    /// The map changed under the agent at the last step, which left it on a cell that is
    /// a wall or terminal in the new map: the episode is cut there.
    fn stranded(&self, next: usize) -> bool {
        let map = self.stepping.get();
        self.switched.get() && (map.wall[next] || map.terminal[next])
    }

    /// The same environment, recording the replicate's tables into `record`.
    pub fn recording(self, record: Option<&'a Recording>) -> Env<'a> {
        Env { record, ..self }
    }

    pub fn start(&self, rng: &mut Rng) -> usize {
        match self.mdp.initial.as_slice() {
            [] => 0,
            [(s, _)] => *s,
            starts => {
                let u = rng.uniform();
                let i = self.start_cum.partition_point(|&c| c <= u);
                starts[i.min(starts.len() - 1)].0
            }
        }
    }

    #[inline(always)]
    pub fn step(&self, s: usize, a: usize, rng: &mut Rng) -> Step {
        let map = self.stepping.get();
        let step = Self::step_in(map, self.dead_ends, s, a, rng);
        if self.counting {
            self.counted(step.reward);
        }
        step
    }

    #[inline(always)]
    fn step_in(map: &Mdp, dead_ends: bool, s: usize, a: usize, rng: &mut Rng) -> Step {
        // One outcome is certain: no draw.
        let Some(o) = map.outcomes(s, a).take(|| rng.uniform()) else {
            return Step {
                next: s,
                reward: 0.0,
                ends: true,
                success: false,
            };
        };
        let reward = if o.reward_dist == Outcome::CONSTANT_REWARD {
            o.reward
        } else {
            Self::sample_reward(map, o.reward_dist, o.reward, rng)
        };
        let next = o.next as usize;
        Step {
            next,
            reward,
            ends: o.terminated || (dead_ends && map.allowed[next] == 0),
            success: o.success,
        }
    }

    #[cold]
    fn sample_reward(map: &Mdp, dist: u32, mean: f64, rng: &mut Rng) -> f64 {
        match map.reward_dists.get(dist as usize) {
            Some(Reward::Constant(r)) => *r,
            Some(Reward::Normal { mean, sd }) => rng.normal(*mean, *sd),
            Some(Reward::Choice(items)) => {
                let mut u = rng.uniform();
                for &(value, p) in items {
                    u -= p;
                    if u < 0.0 {
                        return value;
                    }
                }
                items.last().map_or(mean, |&(value, _)| value)
            }
            None => mean,
        }
    }
}

/// A learning algorithm as the episode loop drives it.
pub(crate) trait Agent {
    fn begin_episode(&mut self, episode: u64);
    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize;
    /// Learns from `(s, a, step)`; returns the action to take in `step.next` (only
    /// read when `next` is [`Next::Continue`]).
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize;
    /// `complete` is false when the step budget cut the episode short.
    fn end_episode(&mut self, complete: bool);
    fn watch(&mut self) -> &mut Watch;
    /// The reported row of state `s` (what the greedy policy is read from).
    fn row(&self, s: usize, out: &mut [f64]);
    /// The reported table and, for learners with a state-value table, that table.
    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>);
}

/// Runs one episode of at most `budget` steps; the bool is true when the budget
/// (not the episode) ended it.
fn episode<A: Agent>(env: &Env<'_>, agent: &mut A, rng: &mut Rng, budget: u64) -> (Episode, bool) {
    let allowed = &env.mdp.allowed;
    let mut s = env.start(rng);
    let mut ep = Episode::starting(s);
    if allowed.get(s).is_none_or(|&m| m == 0) || env.limit == 0 {
        ep.truncated = env.limit == 0;
        agent.end_episode(true);
        return (ep, false);
    }
    let mut a = agent.first_action(s, rng);
    // At most 16 actions: the index fits.
    ep.first = u16::try_from(a).unwrap_or(Episode::NO_ACTION);
    let mut cut = false;
    let stop_at = env.limit.min(budget);
    loop {
        let step = env.step(s, a, rng);
        ep.length += 1;
        ep.ret += step.reward;
        let next = if step.ends {
            Next::Ended
        } else if ep.length >= stop_at || (env.counting && env.stranded(step.next)) {
            Next::Truncated
        } else {
            Next::Continue
        };
        let chosen = agent.step(s, a, &step, next, rng);
        match next {
            Next::Continue => {
                s = step.next;
                a = chosen;
            }
            Next::Ended => {
                ep.success = step.success;
                break;
            }
            Next::Truncated => {
                // The step budget cut it (it is not recorded), or the time limit did (it
                // is truncated), or a change of map did: recorded as ended, no success.
                let limited = ep.length >= stop_at;
                cut = limited && ep.length < env.limit;
                ep.truncated = limited && !cut;
                break;
            }
        }
    }
    agent.end_episode(!cut);
    (ep, cut)
}

/// The greedy policy of the agent's reported rows.
fn greedy_now<A: Agent>(mdp: &Mdp, agent: &A) -> Vec<Option<usize>> {
    let mut row = [0.0; super::explore::MAX_ACTIONS];
    let n = mdp.n_actions;
    (0..mdp.n_states)
        .map(|s| greedy_of(mdp, agent, s, &mut row[..n]))
        .collect()
}

fn greedy_of<A: Agent>(mdp: &Mdp, agent: &A, s: usize, row: &mut [f64]) -> Option<usize> {
    if mdp.terminal[s] || mdp.wall[s] {
        return None;
    }
    agent.row(s, row);
    plan::greedy_action(row, mdp.allowed[s])
}

/// `converged`: the greedy policy unchanged for `episodes` episodes in a row and the
/// largest change of the last episode below `tolerance`.
struct Convergence {
    greedy: Vec<Option<usize>>,
    stable: u64,
}

impl Convergence {
    /// Updates the greedy actions of the states changed this episode; true when the
    /// rule holds.
    fn check<A: Agent>(&mut self, mdp: &Mdp, agent: &mut A, tolerance: f64, episodes: u64) -> bool {
        let dirty = std::mem::take(&mut agent.watch().dirty);
        let max_delta = agent.watch().max_delta;
        let mut row = [0.0; super::explore::MAX_ACTIONS];
        let mut changed = false;
        for &s in &dirty {
            let s = s as usize;
            let g = greedy_of(mdp, agent, s, &mut row[..mdp.n_actions]);
            if g != self.greedy[s] {
                self.greedy[s] = g;
                changed = true;
            }
        }
        let watch = agent.watch();
        watch.dirty = dirty;
        watch.reset();
        self.stable = if changed { 0 } else { self.stable + 1 };
        self.stable >= episodes && max_delta < tolerance
    }
}

/// Whether the run's stop rule holds after `done` episodes.
fn rule_holds<A: Agent>(
    mdp: &Mdp,
    learner: &Learner,
    agent: &mut A,
    convergence: Option<&mut Convergence>,
    success: &mut Vec<f64>,
    done: u64,
) -> Option<StopReason> {
    match (&learner.stop, convergence) {
        (
            StopRule::Converged {
                tolerance,
                episodes,
            },
            Some(c),
        ) => c
            .check(mdp, agent, *tolerance, *episodes)
            .then_some(StopReason::Converged { episode: done }),
        (StopRule::GoodEnough { level, every }, _) => (done.is_multiple_of((*every).max(1))
            && plan::success_in_episode_from(mdp, &greedy_now(mdp, agent), success) >= *level)
            .then_some(StopReason::GoodEnough { episode: done }),
        _ => None,
    }
}

/// Runs one replicate to its stop rule, or until it has taken `max_steps` steps (its
/// share of the work budget); gives the run and its final table.
pub(crate) fn drive<A: Agent>(
    env: &Env<'_>,
    learner: &Learner,
    mut agent: A,
    rng: &mut Rng,
    max_steps: u64,
) -> (RunResult, Vec<f64>) {
    let mdp = env.mdp;
    let until = match learner.stop {
        StopRule::Steps(n) => n,
        _ => u64::MAX,
    };
    // The learner's own budget names the stop when both are equal.
    let (budget, out_of_steps) = if until <= max_steps {
        (until, StopReason::StepBudget)
    } else {
        (max_steps, StopReason::WorkBudget)
    };
    let mut convergence = match learner.stop {
        StopRule::Converged { .. } => Some(Convergence {
            greedy: greedy_now(mdp, &agent),
            stable: 0,
        }),
        _ => None,
    };
    // The last `good-enough` check's success probabilities, where the next one starts.
    let mut success = Vec::new();
    let capacity = usize::try_from(learner.max_episodes.min(1 << 16)).unwrap_or(1 << 16);
    let mut episodes = Vec::with_capacity(capacity);
    let mut steps = 0u64;
    let mut stop = StopReason::Episodes;
    if let Some(record) = env.record {
        record.episode_done(mdp, &agent, 0);
    }
    for index in 0..learner.max_episodes {
        if steps >= budget {
            stop = out_of_steps;
            break;
        }
        agent.begin_episode(index);
        let (ep, cut) = episode(env, &mut agent, rng, budget - steps);
        steps += ep.length;
        if cut {
            stop = out_of_steps;
            break;
        }
        episodes.push(ep);
        let done = env.episodes_done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(observe) = EPISODE_OBSERVER.get() {
            observe(done);
        }
        if let Some(record) = env.record {
            record.episode_done(mdp, &agent, episodes.len() as u64);
        }
        let convergence = convergence.as_mut();
        if let Some(reason) = rule_holds(
            mdp,
            learner,
            &mut agent,
            convergence,
            &mut success,
            index + 1,
        ) {
            stop = reason;
            break;
        }
    }
    let (mut q, v) = agent.finish();
    if let Some(record) = env.record {
        record.finished(episodes.len() as u64, &q);
    }
    let reported = env.reported;
    if !std::ptr::eq(reported, mdp) {
        // A changing environment's tables are reported on the final map: what its walls
        // and terminals do not allow is `-inf`, as in any table.
        for (s, &mask) in reported.allowed.iter().enumerate() {
            for a in 0..reported.n_actions {
                if mask & (1 << a) == 0 {
                    q[s * reported.n_actions + a] = f64::NEG_INFINITY;
                }
            }
        }
    }
    let mut run = RunResult::from_table(reported, &q, v, episodes, steps, stop);
    run.cumulative = env.take_points();
    (run, q)
}

/// How often a learner's run notes its cumulative reward: every step when its step budget
/// (`until N steps`) has at most [`CUMULATIVE_POINTS`] steps, else every `N / points`-th
/// step rounded up; 0 (never) for other stop rules.
#[must_use]
pub(crate) fn cumulative_every(learner: &Learner) -> u64 {
    match learner.stop {
        StopRule::Steps(n) => n.div_ceil(CUMULATIVE_POINTS).max(1),
        _ => 0,
    }
}
