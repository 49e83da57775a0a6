//! Tabular learning: a checked [`Learner`] trained on a compiled [`Mdp`] gives a
//! [`TrainResult`], plain data (training formats and prints nothing).
//!
//! One file per family: `td` (Q-learning, SARSA, Expected SARSA, Double Q),
//! `monte_carlo`, `policy_gradient` (REINFORCE, actor-critic), `nstep` (n-step SARSA and
//! Expected SARSA), `traces` (SARSA(λ), Watkins's Q(λ)), `dyna` (Dyna-Q, Dyna-Q+) and
//! `sweeping` (prioritized sweeping). They share one
//! episode loop and the stop rules (`run`), one exploration type (`explore`) and
//! their tables' step sizes and initial values (`table`). `docs/learners.md` writes
//! every rule out.
//!
//! Replicates: run `i` (0-based) draws from [`Rng::replicate`]`(seed, i)` and nothing
//! else, so runs are independent; they execute in parallel on rayon (feature
//! `parallel`) and are collected in replicate order, so a result is bit-identical
//! whatever the number of threads ([`Parallelism`]), and without the feature.
//!
//! Reported numbers:
//! - an episode's return is the undiscounted sum of its rewards, as in Sutton &
//!   Barto's Figure 6.4, whatever the discount the learner uses;
//! - curves average over the runs that have that episode: a run that stopped
//!   earlier (a stop rule) does not contribute to later episodes;
//! - each run keeps its own greedy policy ([`crate::plan::greedy_policy`]'s tie rule), its
//!   best actions and its state values `v` (the table's maximum over allowed actions,
//!   or for policy-gradient learners the run's critic or baseline), not its table
//!   (`runs`);
//! - over runs: the [`Majority`] of the greedy policies, the mean of the runs' `v`
//!   (`mean_v`), and the entrywise mean of the runs' tables (`mean_q`), a statistic
//!   only: no policy is read from it. For policy-gradient learners the tables are the
//!   softmax preferences.
//!
//! The discount is `learner.discount`, which the checker resolved (the learner's own or
//! the scenario's).

mod dyna;
mod explore;
mod majority;
mod monte_carlo;
mod nstep;
mod policy_gradient;
pub mod predict;
mod record;
mod run;
mod runs;
mod sweeping;
mod table;
mod tables;
mod td;
mod trace;
mod traces;

#[cfg(test)]
mod changing_tests;
#[cfg(test)]
mod hand_tests;
#[cfg(test)]
mod speed;
#[cfg(test)]
pub(crate) mod testkit;
#[cfg(test)]
mod tests;

pub use majority::Majority;
pub use record::{Recording, TableSnapshot};
pub use run::EPISODE_OBSERVER;
pub(crate) use runs::best_actions;
pub use trace::{
    Choice, Entry, Policy, StepEnd, Tail, Target, TraceLine, TraceLog, TraceStep, Update,
};

use crate::limits::CHUNK;
use crate::model::Mdp;
use crate::parallel::Runner;
use crate::rng::Rng;
use crate::scenario::{Algorithm, Exploration, Learner, StopRule};
pub(crate) use run::cumulative_every;
use run::{Env, drive};
use serde::{Deserialize, Serialize};
use std::sync::atomic::AtomicU64;
use tables::{Spares, Sum, add_into};

/// One training episode as it happened (behaviour policy, online).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The undiscounted sum of the episode's rewards.
    #[serde(with = "crate::exact")]
    pub ret: f64,
    /// Steps taken.
    pub length: u64,
    /// The episode ended by reaching a goal.
    pub success: bool,
    /// The episode was cut at the episode limit (or [`crate::limits::SAFETY_CAP`]), not terminated.
    pub truncated: bool,
    /// The state the episode started in.
    pub start: u32,
    /// The first action it took there ([`Episode::NO_ACTION`] when it took none, or when
    /// a predicting learner followed its policy): a bandit's pull, Example 6.7's `left`.
    pub first: u16,
}

impl Episode {
    /// [`Episode::first`] of an episode that took no action of its own.
    pub const NO_ACTION: u16 = u16::MAX;

    /// An episode starting in `start` before its first step.
    #[must_use]
    pub fn starting(start: usize) -> Episode {
        Episode {
            ret: 0.0,
            length: 0,
            success: false,
            truncated: false,
            start: u32::try_from(start).unwrap_or(u32::MAX),
            first: Episode::NO_ACTION,
        }
    }
}

/// Why a run stopped. Episodes are counted from 1: `Converged { episode: 40 }` means
/// the rule held after the 40th episode, which was the last one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// `max_episodes` episodes were run.
    Episodes,
    /// The step budget ran out. An episode cut short by it is not recorded (its
    /// steps count in `steps`; Monte Carlo and REINFORCE do not learn from it).
    StepBudget,
    /// The run's share of the work budget ([`train_within`]'s `max_steps`, the
    /// `--max-steps` limit) ran out before its own stop rule held; as with
    /// [`StopReason::StepBudget`], the episode it cut short is not recorded.
    WorkBudget,
    /// The learner's `until converged` stop rule held.
    Converged {
        /// The episode after which it held (1-based).
        episode: u64,
    },
    /// The learner's `until return` stop rule held.
    GoodEnough {
        /// The episode after which it held (1-based).
        episode: u64,
    },
}

/// What the reported tables hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TableKind {
    /// Action values Q(s, a).
    ActionValues,
    /// Softmax preferences θ(s, a) of a policy-gradient learner.
    Preferences,
    /// The probabilities π(a | s) of a predicting learner's target policy.
    TargetPolicy,
}

/// One replicate, as it is kept after training (its table is folded into
/// [`TrainResult::mean_q`] and dropped).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Per state; 0 on terminal and wall states.
    #[serde(with = "crate::exact::vec")]
    pub v: Vec<f64>,
    /// The greedy policy of the run's final table; `None` on terminal and wall states.
    pub policy: Vec<Option<usize>>,
    /// Per state, a mask of the allowed actions whose value ties with the best
    /// ([`crate::plan::ties`]; bit `a` for action `a`).
    pub best: Vec<u16>,
    /// The recorded episodes, in order.
    pub episodes: Vec<Episode>,
    /// Environment steps, including those of an episode cut by the step budget.
    pub steps: u64,
    /// Why the run stopped.
    pub stop: StopReason,
    /// The run's total reward after steps `every`, `2 * every`, ... of it
    /// ([`Cumulative::every`]); empty unless the learner stops `until N steps`.
    #[serde(with = "crate::exact::vec")]
    pub cumulative: Vec<f64>,
    /// Per state, the mask of the best actions of the run's own problem when the model
    /// draws its rewards' means per run ([`Mdp::problem`]); empty otherwise, when the
    /// optimum's best actions are the run's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub optimal: Vec<u16>,
}

/// The cumulative reward over steps, averaged over runs (Sutton & Barto's Figures 8.4
/// and 8.5): point `i` is step `(i + 1) * every` of the runs that reached it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Cumulative {
    /// Steps between points; 0 when nothing was noted (a learner without `until N steps`).
    pub every: u64,
    /// How many runs reached the point's step.
    pub runs: Vec<u32>,
    /// Their mean total reward at that step.
    #[serde(with = "crate::exact::vec")]
    pub mean: Vec<f64>,
}

impl Cumulative {
    /// The mean over runs of the cumulative reward at `step` (0 at step 0); `None` when it
    /// is not a point of the curve or no run reached it.
    #[must_use]
    pub fn at(&self, step: u64) -> Option<f64> {
        if step == 0 {
            return Some(0.0);
        }
        if self.every == 0 || !step.is_multiple_of(self.every) {
            return None;
        }
        let i = usize::try_from(step / self.every - 1).ok()?;
        self.mean.get(i).copied()
    }

    fn of(runs: &[RunResult], every: u64) -> Cumulative {
        let longest = runs.iter().map(|r| r.cumulative.len()).max().unwrap_or(0);
        let mut c = Cumulative {
            every,
            runs: Vec::with_capacity(longest),
            mean: Vec::with_capacity(longest),
        };
        for i in 0..longest {
            let mut n = 0u32;
            let mut sum = 0.0;
            for x in runs.iter().filter_map(|r| r.cumulative.get(i)) {
                n += 1;
                sum += x;
            }
            c.runs.push(n);
            c.mean.push(sum / f64::from(n.max(1)));
        }
        c
    }
}

/// Per-episode statistics over runs; index `e` is episode `e + 1`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Curves {
    /// How many runs have this episode.
    pub runs: Vec<u32>,
    /// Mean return of the episode over those runs.
    #[serde(with = "crate::exact::vec")]
    pub return_mean: Vec<f64>,
    /// Sample standard deviation (divisor `n - 1`); 0 when one run has the episode.
    #[serde(with = "crate::exact::vec")]
    pub return_sd: Vec<f64>,
    /// Mean length of the episode in steps.
    #[serde(with = "crate::exact::vec")]
    pub length_mean: Vec<f64>,
    /// Sample standard deviation of the length (divisor `n - 1`).
    #[serde(with = "crate::exact::vec")]
    pub length_sd: Vec<f64>,
    /// Fraction of those runs whose episode reached a goal.
    #[serde(with = "crate::exact::vec")]
    pub success_rate: Vec<f64>,
}

/// The result of training one learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainResult {
    /// What the reported tables hold.
    pub table: TableKind,
    /// The discount the learner used.
    #[serde(with = "crate::exact")]
    pub discount: f64,
    /// A statistic: the entrywise mean over runs of the runs' final tables (flat
    /// `s * n_actions + a`, `-inf` where the action is not allowed; Double Q's table is
    /// `(Q1 + Q2) / 2`). With one run, that run's table. No policy is read from it.
    #[serde(with = "crate::exact::vec")]
    pub mean_q: Vec<f64>,
    /// The mean over runs of the runs' state values ([`RunResult::v`]).
    #[serde(with = "crate::exact::vec")]
    pub mean_v: Vec<f64>,
    /// The runs' greedy policies summed up per state.
    pub majority: Majority,
    /// In replicate order.
    pub runs: Vec<RunResult>,
    /// Per-episode statistics over the runs.
    pub curves: Curves,
    /// The cumulative reward over steps, averaged over the runs.
    pub cumulative: Cumulative,
    /// Environment steps over all runs.
    pub total_steps: u64,
    /// Set for a predicting learner: its target policy, the policy's exact values and the
    /// error curve ([`predict::PredictionResult`]).
    pub prediction: Option<predict::PredictionResult>,
    /// Wall-clock seconds of training; varies from run to run, never snapshot it. Always 0
    /// on `wasm32-unknown-unknown`, which has no clock.
    #[serde(with = "crate::exact")]
    pub wall_time: f64,
}

/// How replicates are spread over threads. The result is the same for all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// Rayon's global pool.
    #[default]
    Auto,
    /// One after the other on the calling thread.
    Serial,
    /// A dedicated pool of this many threads.
    Threads(usize),
    // Without the `parallel` feature `Auto` and `Threads` run serially too
    // (`crate::parallel`, the one place that decides).
}

/// Trains `learner` on `mdp` with [`Parallelism::Auto`].
#[must_use]
pub fn train(mdp: &Mdp, learner: &Learner) -> TrainResult {
    train_with(mdp, learner, Parallelism::Auto)
}

/// Trains `learner` on `mdp`, spreading the runs as `parallelism` says.
#[must_use]
pub fn train_with(mdp: &Mdp, learner: &Learner, parallelism: Parallelism) -> TrainResult {
    train_observed(mdp, learner, parallelism, &AtomicU64::new(0))
}

/// As [`train_with`], adding 1 to `episodes_done` after every episode of every run (a
/// relaxed atomic add, so a caller can draw progress from another thread). The count is
/// only observed: the result is bit-identical to [`train_with`]'s.
#[must_use]
pub fn train_observed(
    mdp: &Mdp,
    learner: &Learner,
    parallelism: Parallelism,
    episodes_done: &AtomicU64,
) -> TrainResult {
    train_within(mdp, learner, parallelism, episodes_done, u64::MAX)
}

/// As [`train_observed`], within a work budget of `max_steps` environment steps over
/// all runs. Each run gets the same share, `max_steps / runs`, fixed before any run
/// starts (a budget shared while running would make the result depend on the threads),
/// and stops with [`StopReason::WorkBudget`] when its share runs out, keeping what it
/// learned and recorded so far.
#[must_use]
pub fn train_within(
    mdp: &Mdp,
    learner: &Learner,
    parallelism: Parallelism,
    episodes_done: &AtomicU64,
    max_steps: u64,
) -> TrainResult {
    train_recording(mdp, learner, parallelism, episodes_done, max_steps, None)
}

/// As [`train_within`], recording replicate 0's tables into `record` when given
/// ([`Recording`]); the result is bit-identical to [`train_within`]'s.
#[must_use]
pub fn train_recording(
    mdp: &Mdp,
    learner: &Learner,
    parallelism: Parallelism,
    episodes_done: &AtomicU64,
    max_steps: u64,
    record: Option<&Recording>,
) -> TrainResult {
    let started = Stopwatch::start();
    let n = learner.runs.max(1);
    let share = max_steps / u64::from(n);
    if let Some(p) = &learner.prediction {
        let runner = Runner::new(parallelism);
        let (runs, prediction) = predict::train(mdp, learner, p, &runner, episodes_done, share);
        return result_of(learner, runs, Vec::new(), Some(prediction), started);
    }
    // Each run's table is folded into the sum as soon as every earlier run's is, and its
    // buffer then serves a later run (`tables`): on one thread, two buffers serve all runs.
    let spares = Spares::default();
    let sum = Sum::new(&spares);
    let one = |i: u32| {
        let record = record.filter(|_| i == 0);
        let (run, q) = run_replicate(mdp, learner, i, episodes_done, share, record, &spares);
        sum.add(i, q);
        run
    };
    let runner = Runner::new(parallelism);
    // Replicate indices are `u32`, so each index of the range fits back into one.
    let chunk = |from: u32, to: u32| -> Vec<RunResult> {
        runner.map(from as usize..to as usize, |i| one(i as u32))
    };
    // The full tables of at most one chunk of runs exist at once.
    let mut runs: Vec<RunResult> = Vec::with_capacity(n as usize);
    for from in (0..n).step_by(CHUNK as usize) {
        runs.extend(chunk(from, n.min(from.saturating_add(CHUNK))));
    }
    let q_sum = sum.total();
    result_of(learner, runs, q_sum, None, started)
}

/// The training result of these runs (`q_sum`: their tables summed in run order).
fn result_of(
    learner: &Learner,
    runs: Vec<RunResult>,
    q_sum: Vec<f64>,
    prediction: Option<predict::PredictionResult>,
    started: Stopwatch,
) -> TrainResult {
    let table = match (&learner.algorithm, &prediction) {
        (_, Some(_)) => TableKind::TargetPolicy,
        (Algorithm::Reinforce { .. } | Algorithm::ActorCritic, None) => TableKind::Preferences,
        _ => TableKind::ActionValues,
    };
    let mut mean_v = Vec::new();
    for r in &runs {
        add_into(&mut mean_v, &r.v);
    }
    // A predicting learner's table is its target policy, the same in every run.
    let mean_q = match &prediction {
        Some(p) => p.policy.clone(),
        None => divided(q_sum, runs.len()),
    };
    TrainResult {
        table,
        discount: learner.discount,
        mean_q,
        mean_v: divided(mean_v, runs.len()),
        majority: Majority::of(&runs),
        curves: curves(&runs),
        cumulative: Cumulative::of(&runs, run::cumulative_every(learner)),
        total_steps: runs.iter().map(|r| r.steps).sum(),
        runs,
        prediction,
        wall_time: started.seconds(),
    }
}

/// Wall-clock time since it started. `wasm32-unknown-unknown` has no clock
/// (`Instant::now` panics there), so there it reads 0.
struct Stopwatch {
    #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
    started: std::time::Instant,
}

impl Stopwatch {
    fn start() -> Stopwatch {
        Stopwatch {
            #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
            started: std::time::Instant::now(),
        }
    }

    fn seconds(&self) -> f64 {
        #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
        return self.started.elapsed().as_secs_f64();
        #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
        0.0
    }
}

/// What every learner is built from.
pub(crate) struct Setup<'a> {
    pub mdp: &'a Mdp,
    pub learner: &'a Learner,
    /// The stop rule reads the change watch.
    pub watch: bool,
    /// Buffers of finished runs' tables, which new tables are filled in.
    pub spares: &'a Spares,
}

/// Expands `$body` once per exploration type, with `$e` bound to the explorer.
macro_rules! with_explorer {
    ($exploration:expr, $e:ident => $body:expr) => {
        match $exploration {
            Exploration::Greedy => {
                let $e = explore::Greedy;
                $body
            }
            Exploration::EpsilonGreedy(s) => {
                let $e = explore::EpsilonGreedy::new(s);
                $body
            }
            Exploration::Softmax(s) => {
                let $e = explore::Softmax::new(s);
                $body
            }
            Exploration::Uniform => {
                let $e = explore::Uniform;
                $body
            }
            Exploration::Ucb(s) => {
                let $e = explore::Ucb::new(s);
                $body
            }
            Exploration::Optimistic { reward, tries } => {
                let $e = explore::Optimistic::new(*reward, *tries);
                $body
            }
        }
    };
}

/// Expands `$body` for four actions and for any other number ([`td::Width`]).
macro_rules! with_width {
    ($mdp:expr, $w:ident => $body:expr) => {
        if $mdp.n_actions == 4 {
            let $w = td::Four;
            $body
        } else {
            let $w = td::AnyWidth($mdp.n_actions);
            $body
        }
    };
}

// Uses the macros above.
mod feed;
pub use feed::can_be_fed;

/// A traced replicate: what it recorded, and the run as `train` would keep it with its
/// final table (bit-identical to the same replicate of [`train`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The steps and updates recorded.
    pub log: TraceLog,
    /// The run, as [`TrainResult::runs`] keeps it.
    pub run: RunResult,
    /// The final table, flat `s * n_actions + a` (`-inf` where not allowed).
    pub q: Vec<f64>,
}

/// Trains replicate `replicate` of `learner` (within `max_steps` environment steps),
/// recording its first `record` steps. `None` when it has experiences its algorithm
/// cannot be fed (which the checker refuses).
#[must_use]
pub fn trace(
    mdp: &Mdp,
    learner: &Learner,
    replicate: u32,
    record: u64,
    max_steps: u64,
) -> Option<Trace> {
    let recorder = trace::Recorder::new(record);
    let problem = mdp.problem(learner.seed, replicate);
    let mdp = problem.as_ref().unwrap_or(mdp);
    if let Some(p) = &learner.prediction {
        let (run, q) = predict::traced(mdp, learner, p, replicate, &recorder, max_steps);
        return Some(Trace {
            log: trace::tidy(recorder.finish()),
            run,
            q,
        });
    }
    let done = AtomicU64::new(0);
    let view = mdp.learner_view();
    let env = Env::new(&view, &done).reporting(mdp);
    let spares = Spares::default();
    let (run, q) = feed::replicate(&env, learner, replicate, &recorder, max_steps, &spares)?;
    Some(Trace {
        log: trace::tidy(recorder.finish()),
        run,
        q,
    })
}

/// One replicate: the algorithm and exploration are chosen here, once, so each
/// combination gets its own monomorphised episode loop.
fn run_replicate(
    mdp: &Mdp,
    learner: &Learner,
    replicate: u32,
    episodes_done: &AtomicU64,
    max_steps: u64,
    record: Option<&Recording>,
    spares: &Spares,
) -> (RunResult, Vec<f64>) {
    // A model without draws is stepped in as it is: no copy.
    let problem = mdp.problem(learner.seed, replicate);
    let model = problem.as_ref().unwrap_or(mdp);
    let (mut run, q) = run_in(
        model,
        learner,
        replicate,
        episodes_done,
        max_steps,
        record,
        spares,
    );
    if let Some(problem) = &problem {
        run.optimal = problem_optimal(problem);
    }
    (run, q)
}

/// Per state, the best actions of a run's own problem, solved exactly by value iteration
/// (a drawn model is a `states` block: a few states, solved in a few sweeps).
fn problem_optimal(problem: &Mdp) -> Vec<u16> {
    let solution =
        crate::plan::value_iteration(problem, problem.discount, crate::plan::Sweeps::default());
    let n = problem.n_actions;
    (0..problem.n_states)
        .map(|s| best_actions(&solution.q[s * n..(s + 1) * n], problem.allowed[s]))
        .collect()
}

/// One replicate in `mdp`, the model itself or the run's own problem.
fn run_in(
    mdp: &Mdp,
    learner: &Learner,
    replicate: u32,
    episodes_done: &AtomicU64,
    max_steps: u64,
    record: Option<&Recording>,
    spares: &Spares,
) -> (RunResult, Vec<f64>) {
    let model = mdp;
    let view = model.learner_view();
    let mdp: &Mdp = &view;
    let budget = match learner.stop {
        StopRule::Steps(n) => n.min(max_steps),
        _ => max_steps,
    };
    let env = Env::new(mdp, episodes_done)
        .recording(record)
        .reporting(model)
        .cumulative(cumulative_every(learner), budget);
    if !learner.experiences.is_empty() {
        if let Some(fed) =
            feed::replicate(&env, learner, replicate, trace::NoTrace, max_steps, spares)
        {
            return fed;
        }
    }
    let mut rng = Rng::replicate(learner.seed, replicate);
    let setup = Setup {
        mdp,
        learner,
        watch: matches!(learner.stop, StopRule::Converged { .. }),
        spares,
    };
    let rng = &mut rng;
    let exploration = &learner.exploration;
    match &learner.algorithm {
        Algorithm::QLearning => with_explorer!(exploration, e => with_width!(mdp, w => {
            let agent = td::QLearning::new(&setup, e, w, rng);
            drive(&env, learner, agent, rng, max_steps)
        })),
        Algorithm::Sarsa => with_explorer!(exploration, e => with_width!(mdp, w => {
            let agent = td::Sarsa::new(&setup, e, w, rng);
            drive(&env, learner, agent, rng, max_steps)
        })),
        Algorithm::ExpectedSarsa => with_explorer!(exploration, e => with_width!(mdp, w => {
            let agent = td::ExpectedSarsa::new(&setup, e, w, rng);
            drive(&env, learner, agent, rng, max_steps)
        })),
        Algorithm::DoubleQ => with_explorer!(exploration, e => with_width!(mdp, w => {
            let agent = td::DoubleQ::new(&setup, e, w, rng);
            drive(&env, learner, agent, rng, max_steps)
        })),
        Algorithm::MonteCarlo { visit } => with_explorer!(exploration, e => {
            let agent = monte_carlo::MonteCarlo::new(&setup, e, *visit, rng);
            drive(&env, learner, agent, rng, max_steps)
        }),
        Algorithm::Reinforce { baseline } => {
            let agent = policy_gradient::Reinforce::new(&setup, *baseline, rng);
            drive(&env, learner, agent, rng, max_steps)
        }
        Algorithm::ActorCritic => {
            let agent = policy_gradient::ActorCritic::new(&setup, rng);
            drive(&env, learner, agent, rng, max_steps)
        }
        Algorithm::NStepSarsa { steps } | Algorithm::NStepExpectedSarsa { steps } => {
            let expected = matches!(learner.algorithm, Algorithm::NStepExpectedSarsa { .. });
            with_explorer!(exploration, e => {
                let agent = nstep::NStep::new(&setup, e, *steps, expected, rng);
                drive(&env, learner, agent, rng, max_steps)
            })
        }
        Algorithm::SarsaLambda { lambda, traces } | Algorithm::WatkinsQ { lambda, traces } => {
            let watkins = matches!(learner.algorithm, Algorithm::WatkinsQ { .. });
            with_explorer!(exploration, e => {
                let agent = traces::Eligibility::new(&setup, e, (*lambda, *traces), watkins, rng);
                drive(&env, learner, agent, rng, max_steps)
            })
        }
        Algorithm::DynaQ { planning } => with_explorer!(exploration, e => {
            let agent = dyna::Dyna::new(&setup, e, *planning, None, rng);
            drive(&env, learner, agent, rng, max_steps)
        }),
        Algorithm::DynaQPlus { planning, kappa } => with_explorer!(exploration, e => {
            let agent = dyna::Dyna::new(&setup, e, *planning, Some(*kappa), rng);
            drive(&env, learner, agent, rng, max_steps)
        }),
        Algorithm::PrioritizedSweeping { planning, theta } => with_explorer!(exploration, e => {
            let agent = sweeping::PrioritizedSweeping::new(&setup, e, *planning, *theta, rng);
            drive(&env, learner, agent, rng, max_steps)
        }),
        // Invariant: the checker gives every `td` learner a `predict` policy, and
        // `train_recording` hands those to `predict` before any replicate runs here.
        Algorithm::Td => unreachable!("a td learner without a prediction"),
    }
}

/// `sum / n` entrywise: the mean of `n` tables summed by [`add_into`].
fn divided(mut sum: Vec<f64>, n: usize) -> Vec<f64> {
    // runs are counted in u32
    let n = n.max(1) as f64;
    for s in &mut sum {
        *s /= n;
    }
    sum
}

/// Mean and sample standard deviation (two passes, in run order) of `f` over the
/// runs' episode `e`, for the `n` runs that have it.
fn mean_sd(runs: &[RunResult], e: usize, n: u32, f: impl Fn(&Episode) -> f64) -> (f64, f64) {
    let values = || runs.iter().filter_map(|r| r.episodes.get(e)).map(&f);
    let count = f64::from(n);
    let mean = values().sum::<f64>() / count;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = values().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (count - 1.0);
    (mean, var.sqrt())
}

fn curves(runs: &[RunResult]) -> Curves {
    let longest = runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0);
    let mut c = Curves {
        runs: Vec::with_capacity(longest),
        return_mean: Vec::with_capacity(longest),
        return_sd: Vec::with_capacity(longest),
        length_mean: Vec::with_capacity(longest),
        length_sd: Vec::with_capacity(longest),
        success_rate: Vec::with_capacity(longest),
    };
    for e in 0..longest {
        let mut n = 0u32;
        let mut successes = 0u32;
        for ep in runs.iter().filter_map(|r| r.episodes.get(e)) {
            n += 1;
            successes += u32::from(ep.success);
        }
        let (rm, rsd) = mean_sd(runs, e, n, |ep| ep.ret);
        let (lm, lsd) = mean_sd(runs, e, n, |ep| ep.length as f64);
        c.runs.push(n);
        c.return_mean.push(rm);
        c.return_sd.push(rsd);
        c.length_mean.push(lm);
        c.length_sd.push(lsd);
        c.success_rate.push(f64::from(successes) / f64::from(n));
    }
    c
}
