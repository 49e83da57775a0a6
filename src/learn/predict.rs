//! Prediction: a learner that follows a fixed policy and estimates its state values
//! (Sutton & Barto chapters 5–7 and 12; AIMA's passive agents), scored after every episode
//! against the policy's exact values.
//!
//! The target policy `π` is the learner's [`TargetPolicy`] made ε-soft:
//! `π(a | s) = (1 − ε) π₀(a | s) + ε / |A(s)|` over the allowed actions. Each step draws its
//! action with one uniform draw against the cumulative probabilities (no draw when one
//! action has all of it), then steps the model as every learner does (`run`).
//!
//! Updates, `V(terminal) = 0` and never bootstrapped from where the episode ended:
//! - n-step TD (`steps n`, TD(0) when n = 1), online as in S&B §7.1:
//!   `G = R_{τ+1} + γ R_{τ+2} + … + γ^{n−1} R_{τ+n} + γ^n V(S_{τ+n})`, cut at the episode's end
//!   `T` (bootstrapping from `S_T` when the episode was truncated, not terminated), then
//!   `V(S_τ) ← V(S_τ) + α [G − V(S_τ)]`;
//! - TD(λ) (`lambda λ`, S&B §12.2): `δ = R + γ V(S') − V(S)`, `e ← γλ e`, then
//!   `e(S) ← e(S) + 1` (accumulating traces) or `e(S) ← 1` (`traces replacing`), then
//!   `V ← V + α δ e` for every state with a trace;
//! - Monte Carlo (S&B §5.1): after the episode, backwards from `G_T = 0`,
//!   `G_t = R_{t+1} + γ G_{t+1}` and `V(S_t) ← V(S_t) + α [G_t − V(S_t)]`, for every visit
//!   or only for the first visit of `S_t` in the episode.
//!
//! The error of a run after an episode is the root mean square of `V(s) − v_π(s)` over
//! the states with an allowed action and a defined value; the curve is its mean over the
//! runs that have the episode.

use std::sync::atomic::{AtomicU64, Ordering};

use super::run::{Env, Next};
use super::table::{StepSizes, initial_v};
use super::trace::{Entry, NoTrace, Tail, Target, Tracer, Update};
use super::{Episode, RunResult, StopReason};
use crate::model::Mdp;
use crate::plan::{self, Policy, Sweeps};
use crate::rng::Rng;
use crate::scenario::{Learner, PredictMethod, Prediction, TargetPolicy, Traces, Visit};

/// What a predicting learner's training adds to its [`super::TrainResult`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PredictionResult {
    /// `π(a | s)`, flat `s * n_actions + a` (0 where not allowed).
    #[serde(with = "crate::exact::vec")]
    pub policy: Vec<f64>,
    /// The exact `v_π` with the learner's discount; `None` where undefined (a loop that
    /// may never end at discount 1). With a new problem per run, the average problem's:
    /// each run's error is against its own problem's `v_π`.
    #[serde(with = "crate::exact::vec_option")]
    pub truth: Vec<Option<f64>>,
    /// Per episode, the mean over the runs that have it of their RMS error.
    #[serde(with = "crate::exact::vec")]
    pub rms_error: Vec<f64>,
    /// Per run, its RMS error after each of its episodes.
    #[serde(with = "crate::exact::vec_vec")]
    pub run_errors: Vec<Vec<f64>>,
}

/// The target policy's probabilities on `mdp`.
#[must_use]
pub fn target_probabilities(mdp: &Mdp, prediction: &Prediction) -> Vec<f64> {
    let n = mdp.n_actions;
    let greedy = match &prediction.target {
        TargetPolicy::Random => None,
        TargetPolicy::Optimal => {
            Some(plan::value_iteration(mdp, mdp.discount, Sweeps::default()).policy)
        }
        TargetPolicy::Declared { actions, .. } => Some(actions.clone()),
    };
    let eps = prediction.epsilon_soft;
    let mut probs = vec![0.0; mdp.n_states * n];
    for s in 0..mdp.n_states {
        let allowed: Vec<usize> = plan::mask_actions(mdp.allowed[s]).collect();
        if allowed.is_empty() {
            continue;
        }
        // counts of actions fit f64 exactly
        let share = 1.0 / allowed.len() as f64;
        // A drawn action that is not allowed here (an arrow on a cell the checker let
        // through) leaves the state uniform, as `?` does.
        let chosen = greedy
            .as_ref()
            .and_then(|g| g.get(s).copied().flatten())
            .filter(|a| allowed.contains(a));
        for &a in &allowed {
            probs[s * n + a] = match chosen {
                None => share,
                Some(best) => eps * share + if a == best { 1.0 - eps } else { 0.0 },
            };
        }
    }
    probs
}

/// Trains every run of a predicting learner; `share` is each run's work budget.
pub(crate) fn train(
    mdp: &Mdp,
    learner: &Learner,
    prediction: &Prediction,
    runner: &crate::parallel::Runner,
    episodes_done: &AtomicU64,
    share: u64,
) -> (Vec<RunResult>, PredictionResult) {
    let policy = target_probabilities(mdp, prediction);
    let evaluation = plan::evaluate(mdp, learner.discount, Policy::Stochastic(&policy));
    let truth = evaluation.values;
    let n = learner.runs.max(1) as usize;
    let done: Vec<(RunResult, Vec<f64>)> = runner.map(0..n, |i| {
        // replicate indices come from a u32 count of runs
        let i = i as u32;
        // A new problem per run (`Mdp::problem`): the run learns in its own problem and
        // its error is measured against that problem's true values.
        let problem = mdp.problem(learner.seed, i);
        let own_truth = problem
            .as_ref()
            .map(|m| plan::evaluate(m, learner.discount, Policy::Stochastic(&policy)).values);
        let env = Env::new(problem.as_ref().unwrap_or(mdp), episodes_done);
        let (run, errors, _) = replicate(
            &env,
            learner,
            (prediction.method, &policy),
            own_truth.as_deref().unwrap_or(&truth),
            i,
            share,
            NoTrace,
        );
        (run, errors)
    });
    let longest = done.iter().map(|(_, e)| e.len()).max().unwrap_or(0);
    let rms_error = (0..longest)
        .map(|e| {
            let have: Vec<f64> = done.iter().filter_map(|(_, r)| r.get(e).copied()).collect();
            // counts of runs fit f64 exactly
            have.iter().sum::<f64>() / have.len().max(1) as f64
        })
        .collect();
    let (runs, run_errors) = done.into_iter().unzip();
    let result = PredictionResult {
        policy,
        truth,
        rms_error,
        run_errors,
    };
    (runs, result)
}

/// Replicate `replicate` of a predicting learner within `max_steps` steps, told to
/// `tracer` (`rlscript trace`): the same run as [`train`]'s replicate, bit for bit, and
/// its reported table.
pub(crate) fn traced<T: Tracer>(
    mdp: &Mdp,
    learner: &Learner,
    prediction: &Prediction,
    replicate_index: u32,
    tracer: T,
    max_steps: u64,
) -> (RunResult, Vec<f64>) {
    let policy = target_probabilities(mdp, prediction);
    let truth = plan::evaluate(mdp, learner.discount, Policy::Stochastic(&policy)).values;
    let done = AtomicU64::new(0);
    let env = Env::new(mdp, &done);
    let method = (prediction.method, policy.as_slice());
    let (run, _, q) = replicate(
        &env,
        learner,
        method,
        &truth,
        replicate_index,
        max_steps,
        tracer,
    );
    (run, q)
}

/// The states the error is measured on: those with an action and a defined true value.
fn scored(mdp: &Mdp, truth: &[Option<f64>]) -> Vec<(usize, f64)> {
    (0..mdp.n_states)
        .filter(|&s| mdp.allowed[s] != 0)
        .filter_map(|s| truth[s].map(|t| (s, t)))
        .collect()
}

/// The root mean square of `v − truth` over `scored` states (0 when there are none).
#[must_use]
pub(crate) fn rms(v: &[f64], scored: &[(usize, f64)]) -> f64 {
    if scored.is_empty() {
        return 0.0;
    }
    let sum: f64 = scored.iter().map(|&(s, t)| (v[s] - t) * (v[s] - t)).sum();
    // state counts fit f64 exactly
    (sum / scored.len() as f64).sqrt()
}

/// An action of `π(· | s)`, with one uniform draw unless one action has all of it.
fn act(mdp: &Mdp, policy: &[f64], s: usize, rng: &mut Rng) -> usize {
    let n = mdp.n_actions;
    let row = &policy[s * n..(s + 1) * n];
    let mut positive = row.iter().enumerate().filter(|(_, p)| **p > 0.0);
    let first = positive.next().map_or(0, |(a, _)| a);
    if positive.next().is_none() {
        return first;
    }
    let u = rng.uniform();
    let mut cum = 0.0;
    let mut last = first;
    for (a, &p) in row.iter().enumerate().filter(|(_, p)| **p > 0.0) {
        cum += p;
        last = a;
        if u < cum {
            return a;
        }
    }
    last
}

/// One episode's trajectory: `states[t]` is `S_t`, `rewards[t]` is `R_{t+1}`.
struct Trajectory {
    states: Vec<usize>,
    rewards: Vec<f64>,
    /// The episode terminated (no bootstrap from its last state).
    ended: bool,
}

/// The n-step TD update of `V(S_τ)` (module doc), described to `tracer`.
fn n_step_update<T: Tracer>(
    v: &mut [f64],
    tr: &Trajectory,
    (tau, n): (usize, usize),
    (gamma, alpha): (f64, f64),
    tracer: T,
) {
    let big_t = tr.rewards.len();
    let end = (tau + n).min(big_t);
    let mut g = 0.0;
    let mut discount = 1.0;
    for r in &tr.rewards[tau..end] {
        g += discount * r;
        discount *= gamma;
    }
    let sum = g;
    let bootstrap = (end < big_t || !tr.ended).then(|| v[tr.states[end]]);
    if let Some(b) = bootstrap {
        g += discount * b;
    }
    let s = tr.states[tau];
    let old = v[s];
    v[s] += alpha * (g - v[s]);
    if T::ON {
        let next = tr.states[end];
        let target = match (n, bootstrap) {
            (1, None) => Target::Reward { reward: sum },
            (1, Some(value)) => Target::Bootstrap {
                reward: sum,
                gamma,
                next,
                value,
            },
            (_, tail) => Target::NStep {
                t: tau as u64 + 1,
                // at most n rewards, and n came from a u32
                rewards: (end - tau) as u32,
                sum,
                discount,
                tail: tail.map(|value| Tail {
                    next,
                    action: None,
                    value,
                    state_value: true,
                }),
            },
        };
        let entry = Entry::V { state: s };
        let new = v[s];
        tracer.update(Update::Value {
            entry,
            old,
            alpha,
            target,
            new,
        });
    }
}

/// One replicate: its run, its error after each recorded episode and its reported table
/// (the target policy).
fn replicate<T: Tracer>(
    env: &Env<'_>,
    learner: &Learner,
    (method, policy): (PredictMethod, &[f64]),
    truth: &[Option<f64>],
    replicate: u32,
    share: u64,
    tracer: T,
) -> (RunResult, Vec<f64>, Vec<f64>) {
    let mdp = env.mdp;
    let mut rng = Rng::replicate(learner.seed, replicate);
    let rng = &mut rng;
    let mut v = initial_v(mdp, &learner.initial, rng);
    let mut alphas = StepSizes::new(&learner.step_size, mdp.n_states);
    let scored = scored(mdp, truth);
    let gamma = learner.discount;
    let mut traces = vec![0.0; mdp.n_states];
    let mut episodes = Vec::new();
    let mut errors = Vec::new();
    let mut steps = 0u64;
    let mut stop = StopReason::Episodes;
    for index in 0..learner.max_episodes {
        if steps >= share {
            stop = StopReason::WorkBudget;
            break;
        }
        alphas.begin_episode(index);
        tracer.begin_episode(index);
        let budget = share - steps;
        let tables = (&mut v, &mut traces);
        let (ep, cut) = episode(
            env,
            (method, policy),
            tables,
            (&mut alphas, gamma),
            rng,
            budget,
            tracer,
        );
        steps += ep.length;
        if cut {
            stop = StopReason::WorkBudget;
            break;
        }
        episodes.push(ep);
        errors.push(rms(&v, &scored));
        env.episodes_done.fetch_add(1, Ordering::Relaxed);
    }
    // The reported table is the target policy (`-inf` where not allowed), so the run's
    // "greedy policy" is the target's likeliest action.
    let n = mdp.n_actions;
    let q: Vec<f64> = (0..mdp.n_states * n)
        .map(|i| {
            if mdp.is_allowed(i / n, i % n) {
                policy[i]
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect();
    let run = RunResult::from_table(mdp, &q, Some(v), episodes, steps, stop);
    (run, errors, q)
}

/// Runs one episode of at most `budget` steps and learns from it; the bool is true when
/// the budget (not the episode) cut it.
fn episode<T: Tracer>(
    env: &Env<'_>,
    (method, policy): (PredictMethod, &[f64]),
    (v, traces): (&mut Vec<f64>, &mut Vec<f64>),
    (alphas, gamma): (&mut StepSizes, f64),
    rng: &mut Rng,
    budget: u64,
    tracer: T,
) -> (Episode, bool) {
    let mdp = env.mdp;
    let mut s = env.start(rng);
    let mut ep = Episode::starting(s);
    let mut tr = Trajectory {
        states: vec![s],
        rewards: Vec::new(),
        ended: false,
    };
    let mut traced: Vec<usize> = Vec::new();
    if mdp.allowed.get(s).is_none_or(|&m| m == 0) || env.limit == 0 {
        ep.truncated = env.limit == 0;
        return (ep, false);
    }
    let stop_at = env.limit.min(budget);
    let n = match method {
        PredictMethod::Td { steps } => steps as usize,
        _ => 0,
    };
    loop {
        let a = act(mdp, policy, s, rng);
        let step = env.step(s, a, rng);
        ep.length += 1;
        ep.ret += step.reward;
        tr.states.push(step.next);
        tr.rewards.push(step.reward);
        tr.ended = step.ends;
        let over = step.ends || ep.length >= stop_at;
        let next = match (step.ends, over) {
            (true, _) => Next::Ended,
            (false, true) => Next::Truncated,
            (false, false) => Next::Continue,
        };
        tracer.step(s, a, &step, next);
        match method {
            PredictMethod::Td { .. } => {
                // τ = t + 1 − n, with t the index of this step
                if tr.rewards.len() >= n {
                    let tau = tr.rewards.len() - n;
                    let alpha = alphas.next(tr.states[tau]);
                    n_step_update(v, &tr, (tau, n), (gamma, alpha), tracer);
                }
            }
            PredictMethod::TdLambda {
                lambda,
                traces: kind,
            } => {
                let next = if step.ends { 0.0 } else { v[step.next] };
                let delta = step.reward + gamma * next - v[s];
                for &x in &traced {
                    traces[x] *= gamma * lambda;
                }
                // A trace that decayed to exactly 0 (λ = 0, or underflow) leaves the list,
                // so that a state is never in it twice and updated twice.
                traced.retain(|&x| traces[x] != 0.0);
                if traces[s] == 0.0 {
                    traced.push(s);
                }
                traces[s] = match kind {
                    Traces::Accumulating => traces[s] + 1.0,
                    Traces::Replacing => 1.0,
                };
                let alpha = alphas.next(s);
                if T::ON {
                    let target = if step.ends {
                        Target::Reward {
                            reward: step.reward,
                        }
                    } else {
                        Target::Bootstrap {
                            reward: step.reward,
                            gamma,
                            next: step.next,
                            value: next,
                        }
                    };
                    tracer.update(Update::TdError {
                        entry: Entry::V { state: s },
                        old: v[s],
                        target,
                        delta,
                        alpha,
                        trace: traces[s],
                    });
                }
                for &x in &traced {
                    let old = v[x];
                    v[x] += alpha * delta * traces[x];
                    if T::ON {
                        tracer.update(Update::Eligible {
                            entry: Entry::V { state: x },
                            old,
                            alpha,
                            delta,
                            trace: traces[x],
                            new: v[x],
                        });
                    }
                }
            }
            PredictMethod::MonteCarlo { .. } => {}
        }
        if over {
            if step.ends {
                ep.success = step.success;
            } else {
                ep.truncated = ep.length >= env.limit;
            }
            break;
        }
        s = step.next;
    }
    let cut = !tr.ended && ep.length < env.limit;
    tracer.end_episode();
    for &x in &traced {
        traces[x] = 0.0;
    }
    if cut {
        return (ep, true);
    }
    match method {
        PredictMethod::Td { .. } => {
            let big_t = tr.rewards.len();
            for tau in big_t.saturating_sub(n - 1).min(big_t)..big_t {
                // the updates the episode's end leaves: τ from T − n + 1 to T − 1
                if tau + n > big_t {
                    let alpha = alphas.next(tr.states[tau]);
                    n_step_update(v, &tr, (tau, n), (gamma, alpha), tracer);
                }
            }
        }
        PredictMethod::MonteCarlo { visit } => {
            monte_carlo(v, &tr, visit, (alphas, gamma), tracer);
        }
        PredictMethod::TdLambda { .. } => {}
    }
    (ep, false)
}

/// Monte Carlo prediction from one whole episode, backwards (module doc).
fn monte_carlo<T: Tracer>(
    v: &mut [f64],
    tr: &Trajectory,
    visit: Visit,
    (alphas, gamma): (&mut StepSizes, f64),
    tracer: T,
) {
    let big_t = tr.rewards.len();
    // A truncated episode is learned from with its truncated returns, as in control.
    let mut g = 0.0;
    // The first step at which each state occurs, for first visit.
    let mut first = vec![usize::MAX; v.len()];
    for (t, &s) in tr.states[..big_t].iter().enumerate() {
        first[s] = first[s].min(t);
    }
    for t in (0..big_t).rev() {
        g = tr.rewards[t] + gamma * g;
        let s = tr.states[t];
        if visit == Visit::First && first[s] < t {
            continue;
        }
        let alpha = alphas.next(s);
        let old = v[s];
        v[s] += alpha * (g - v[s]);
        if T::ON {
            tracer.update(Update::Value {
                entry: Entry::V { state: s },
                old,
                alpha,
                // t is below the episode's length, a u64
                target: Target::Return { t: t as u64 + 1, g },
                new: v[s],
            });
        }
    }
}

#[cfg(test)]
mod tests;
