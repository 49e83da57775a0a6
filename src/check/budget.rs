//! The static limits on work and memory: what a file certainly asks for, refused before
//! any of it is done or allocated.
//!
//! Only what is certain is refused here. The steps a learner takes depend on what it
//! learns, so the check counts the fewest it can take (one per episode, at most its
//! `until N steps` budget); the rest of the step budget is enforced while training
//! ([`crate::learn::train_within`], stop reason `work budget`). Memory is counted for
//! what a run keeps (see [`kept_bytes`]); the model's outcomes are counted as it is
//! compiled ([`crate::model::compile_within`]), within what the tables leave of
//! `--max-memory`.

use super::Checker;
use crate::ast::Span;
use crate::diagnostic::Diagnostic;
use crate::learn::Episode;
use crate::limits::{CHUNK, Limits, SAFETY_CAP};
use crate::model::Mdp;
use crate::scenario::{Learner, StopRule};

/// Bytes of one `f64` table entry.
const F64: u64 = 8;
/// Bytes of one greedy action (`Option<usize>`).
const ACTION: u64 = 16;
/// Bytes of one averaged curve point: five `f64` figures and a run count.
const CURVE_POINT: u64 = 5 * F64 + 4;

/// The most episodes `learner` can record: its runs times its episodes, and at most its
/// `until N steps` budget per run (every episode takes a step).
#[must_use]
pub fn most_episodes(learner: &Learner) -> u64 {
    let per_run = match learner.stop {
        StopRule::Steps(n) => learner.max_episodes.min(n),
        _ => learner.max_episodes,
    };
    u64::from(learner.runs.max(1)).saturating_mul(per_run)
}

/// The fewest environment steps `learner` can take when no episode is shorter than
/// `shortest` steps: each run takes its episodes, or stops at its `until N steps` budget.
#[must_use]
pub fn fewest_steps(learner: &Learner, shortest: u64) -> u64 {
    let all = learner.max_episodes.saturating_mul(shortest);
    let per_run = match learner.stop {
        StopRule::Steps(n) => all.min(n),
        _ => all,
    };
    u64::from(learner.runs.max(1)).saturating_mul(per_run)
}

/// The fewest steps any episode of `mdp` takes: the shortest path from a start state to
/// an episode's end (an outcome that terminates, or lands where no action is allowed),
/// and at most the episode limit, or [`SAFETY_CAP`] without one. A breadth-first search
/// over the outcomes, linear in the model.
#[must_use]
pub fn shortest_episode(mdp: &Mdp) -> u64 {
    let cap = mdp.episode_limit.unwrap_or(SAFETY_CAP);
    let mut seen = vec![false; mdp.n_states];
    let mut frontier: Vec<usize> = Vec::new();
    for &(s, p) in &mdp.initial {
        if p > 0.0 && !seen[s] {
            if mdp.allowed[s] == 0 {
                return 0;
            }
            seen[s] = true;
            frontier.push(s);
        }
    }
    let mut next = Vec::new();
    let mut depth = 0;
    while !frontier.is_empty() && depth < cap {
        depth += 1;
        for &s in &frontier {
            for a in mdp.allowed_actions(s) {
                for o in mdp.outcomes(s, a) {
                    let to = o.next as usize;
                    if o.terminated || mdp.allowed[to] == 0 {
                        return depth;
                    }
                    if !seen[to] {
                        seen[to] = true;
                        next.push(to);
                    }
                }
            }
        }
        frontier.clear();
        std::mem::swap(&mut frontier, &mut next);
    }
    cap
}

/// Report a file whose learners, together, certainly take more steps than `--max-steps`:
/// each episode at least [`shortest_episode`] steps. Anything less is enforced while
/// training instead.
#[must_use]
pub fn check_steps(learners: &[Learner], mdp: &Mdp, limits: Limits) -> Vec<Diagnostic> {
    let shortest = shortest_episode(mdp);
    let mut steps = 0u64;
    for l in learners {
        let mine = fewest_steps(l, shortest);
        steps = steps.saturating_add(mine);
        if steps > limits.max_steps {
            let all = if steps == mine {
                String::new()
            } else {
                format!(", {steps} with the learners before it")
            };
            return vec![
                Diagnostic::error(
                    "rlgrid::check::limit",
                    format!(
                        "learner `{}` takes at least {mine} steps{all}, more than the limit of {}",
                        l.name, limits.max_steps
                    ),
                    l.name_span,
                )
                .with_label(format!(
                    "{} runs x {} episodes of at least {shortest} steps",
                    l.runs, l.max_episodes
                ))
                .with_help("use fewer episodes or runs, a shorter `episode limit` or a smaller `until N steps` budget, or raise the limit with `--max-steps`."),
            ];
        }
    }
    Vec::new()
}

/// Bytes that training `learners` keeps until the report is written, on a model of
/// `n_states` states and `n_actions` actions: the one place that counts what a result
/// holds, so a change to what runs keep changes only this function.
///
/// Per run: its greedy policy, best-action mask (`u16`) and state values per state, and a
/// record of every episode. While training: the full tables (`f64` per state-action pair)
/// of at most [`CHUNK`] runs at once, and the table they are summed into.
/// Per learner: the mean table and values, the majority policy with its agreement counts,
/// and the averaged curves.
#[must_use]
pub fn kept_bytes(n_states: u64, n_actions: u64, learners: &[Learner]) -> u64 {
    let table = n_states.saturating_mul(n_actions).saturating_mul(F64);
    let per_state = n_states.saturating_mul(ACTION + 2 + F64);
    let episode = std::mem::size_of::<Episode>() as u64;
    learners
        .iter()
        .map(|l| {
            let runs = u64::from(l.runs.max(1));
            let episodes = most_episodes(l) / runs;
            let per_run = per_state.saturating_add(episodes.saturating_mul(episode));
            let training = table.saturating_mul(runs.min(u64::from(CHUNK)) + 1);
            let summary = table
                .saturating_add(n_states.saturating_mul(F64 + ACTION + 4))
                .saturating_add(episodes.saturating_mul(CURVE_POINT));
            runs.saturating_mul(per_run)
                .saturating_add(training)
                .saturating_add(summary)
        })
        .fold(0, u64::saturating_add)
}

/// Bytes of the model without its outcomes, and of solving it: per state-action pair an
/// outcome offset and the intended cell (`u32` each), per state its flags and action mask,
/// and value iteration's two value tables, Q table and policy.
#[must_use]
pub fn model_bytes_without_outcomes(n_states: u64, n_actions: u64) -> u64 {
    let pairs = n_states.saturating_mul(n_actions);
    pairs
        .saturating_mul(8 + F64)
        .saturating_add(n_states.saturating_mul(4 + 2 * F64 + ACTION))
}

/// Report learners whose episodes, over the whole file, pass `--max-episodes`, and a
/// file whose tables alone would not fit in `--max-memory`.
pub(super) fn check_work(
    cx: &mut Checker,
    learners: &[Learner],
    grid: Option<(u64, u64, Span)>,
    limits: Limits,
) {
    let mut episodes = 0u64;
    for l in learners {
        let mine = most_episodes(l);
        episodes = episodes.saturating_add(mine);
        if episodes > limits.max_episodes {
            let all = if episodes == mine {
                format!(", {episodes} in all")
            } else {
                format!(", {episodes} with the learners before it")
            };
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::limit",
                    format!(
                        "learner `{}` asks for {} runs of {} episodes{all}, more than the limit of {}",
                        l.name, l.runs, l.max_episodes, limits.max_episodes
                    ),
                    l.name_span,
                )
                .with_label("too many episodes")
                .with_help("every episode is recorded; use fewer runs or episodes, or raise the limit with `--max-episodes`."),
            );
            return;
        }
    }
    let Some((n_states, n_actions, grid_span)) = grid else {
        return;
    };
    let kept = kept_bytes(n_states, n_actions, learners)
        .saturating_add(model_bytes_without_outcomes(n_states, n_actions));
    if kept > limits.max_memory {
        // The learner that keeps the most, or the grid when there is none.
        let most = learners
            .iter()
            .max_by_key(|l| kept_bytes(n_states, n_actions, std::slice::from_ref(l)));
        let (span, label) = most.map_or((grid_span, "the model's tables"), |l| {
            (l.name_span, "keeps every run's table and episodes")
        });
        cx.error(
            Diagnostic::error(
                "rlgrid::check::memory_limit",
                format!(
                    "the tables of this file take about {} MB, more than the limit of {} MB",
                    kept.div_ceil(1_000_000),
                    limits.max_memory / 1_000_000
                ),
                span,
            )
            .with_label(label)
            .with_help("use fewer runs or episodes or a smaller grid, or raise the limit with `--max-memory`."),
        );
    }
}
