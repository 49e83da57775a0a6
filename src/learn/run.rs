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

use std::sync::atomic::{AtomicU64, Ordering};

use super::record::Recording;
use super::table::Watch;
use super::{Episode, RunResult, StopReason};
use crate::limits::SAFETY_CAP;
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
            dead_ends: (0..mdp.n_states)
                .any(|s| mdp.allowed[s] == 0 && !mdp.terminal[s] && !mdp.wall[s]),
            record: None,
        }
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
        let outcomes = self.mdp.outcomes(s, a);
        let o = match outcomes {
            [] => {
                return Step {
                    next: s,
                    reward: 0.0,
                    ends: true,
                    success: false,
                };
            }
            [o] => o,
            [.., last] => {
                let u = rng.uniform();
                outcomes.iter().find(|o| u < o.cum).unwrap_or(last)
            }
        };
        let reward = if o.reward_dist == Outcome::CONSTANT_REWARD {
            o.reward
        } else {
            self.sample_reward(o, rng)
        };
        let next = o.next as usize;
        Step {
            next,
            reward,
            ends: o.terminated || (self.dead_ends && self.mdp.allowed[next] == 0),
            success: o.success,
        }
    }

    #[cold]
    fn sample_reward(&self, o: &Outcome, rng: &mut Rng) -> f64 {
        match self.mdp.reward_dists.get(o.reward_dist as usize) {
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
                items.last().map_or(o.reward, |&(value, _)| value)
            }
            None => o.reward,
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
        } else if ep.length >= stop_at {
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
                cut = ep.length < env.limit;
                ep.truncated = !cut;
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
    let (q, v) = agent.finish();
    if let Some(record) = env.record {
        record.finished(episodes.len() as u64, &q);
    }
    let run = RunResult::from_table(mdp, &q, v, episodes, steps, stop);
    (run, q)
}
