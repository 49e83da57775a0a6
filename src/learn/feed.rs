//! A learner fed a fixed list of experiences `(s, a, r, s')` instead of acting (as in
//! CS188's Q-learning test cases), and the replicates that are fed or traced.
//!
//! The list is fed once, in order. An experience ends an episode when its `s'` is
//! terminal or allows no action (no bootstrap), and cuts it (bootstrapped, as at the
//! episode limit) when the list ends there or the next experience does not start from
//! `s'`; otherwise the episode goes on with the next experience, whose action is the
//! learner's next action (SARSA's `a'`). Where no experience gives the next action
//! (SARSA at a cut), the learner's exploration chooses it, from the run's PRNG.
//! `episodes` caps the episodes fed.

use std::cell::Cell;

use super::explore::{self, Explore};
use super::run::{Agent, Env, Next, Step, drive};
use super::tables::Spares;
use super::trace::{Policy, Traced, Tracer};
use super::{
    Episode, RunResult, Setup, StopReason, dyna, monte_carlo, nstep, policy_gradient, sweeping, td,
    traces,
};
use crate::model::Mdp;
use crate::rng::Rng;
use crate::scenario::{Algorithm, Exploration, Learner, StopRule};

/// The learner's exploration, except where the list gives the action.
pub(crate) struct Script<'s> {
    inner: Box<dyn Explore>,
    given: &'s Cell<Option<usize>>,
    /// The last action was given, not chosen.
    was_given: Cell<bool>,
}

impl<'s> Script<'s> {
    fn new(exploration: &Exploration, given: &'s Cell<Option<usize>>) -> Script<'s> {
        let inner: Box<dyn Explore> = match exploration {
            Exploration::Greedy => Box::new(explore::Greedy),
            Exploration::EpsilonGreedy(s) => Box::new(explore::EpsilonGreedy::new(s)),
            Exploration::Softmax(s) => Box::new(explore::Softmax::new(s)),
            Exploration::Uniform => Box::new(explore::Uniform),
            Exploration::Ucb(s) => Box::new(explore::Ucb::new(s)),
            Exploration::Optimistic { reward, tries } => {
                Box::new(explore::Optimistic::new(*reward, *tries))
            }
        };
        Script {
            inner,
            given,
            was_given: Cell::new(false),
        }
    }
}

impl Explore for Script<'_> {
    fn begin_episode(&mut self, episode: u64) {
        self.inner.begin_episode(episode);
    }

    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        let given = self.given.take();
        self.was_given.set(given.is_some());
        given.unwrap_or_else(|| self.inner.act(row, mask, rng))
    }

    fn expected(&self, row: &[f64], mask: u16) -> f64 {
        self.inner.expected(row, mask)
    }

    /// A given action is taken, not chosen: the policies that count their choices
    /// (UCB1, the exploration function) do not count it.
    fn choose(&mut self, s: usize, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        let given = self.given.take();
        self.was_given.set(given.is_some());
        given.unwrap_or_else(|| self.inner.choose(s, row, mask, rng))
    }

    fn expected_in(&self, s: usize, row: &[f64], mask: u16) -> f64 {
        self.inner.expected_in(s, row, mask)
    }

    fn in_force(&self) -> Policy {
        if self.was_given.get() {
            Policy::Given
        } else {
            self.inner.in_force()
        }
    }
}

/// Feeds `learner.experiences` to `agent`; `given` is the cell its [`Script`] reads.
fn feed<A: Agent>(
    mdp: &Mdp,
    learner: &Learner,
    mut agent: A,
    given: &Cell<Option<usize>>,
    rng: &mut Rng,
) -> (RunResult, Vec<f64>) {
    let list = &learner.experiences;
    let mut episodes = Vec::new();
    let (mut i, mut steps) = (0, 0);
    while i < list.len() && (episodes.len() as u64) < learner.max_episodes {
        agent.begin_episode(episodes.len() as u64);
        given.set(Some(list[i].action));
        agent.first_action(list[i].state, rng);
        let mut ep = Episode::starting(list[i].state);
        ep.first = u16::try_from(list[i].action).unwrap_or(Episode::NO_ACTION);
        loop {
            let e = list[i];
            let step = Step {
                next: e.next,
                reward: e.reward,
                ends: mdp.terminal[e.next] || mdp.allowed[e.next] == 0,
                success: mdp
                    .outcomes(e.state, e.action)
                    .iter()
                    .any(|o| o.next as usize == e.next && o.success),
            };
            let goes_on = list.get(i + 1).filter(|n| n.state == e.next);
            let next = match goes_on {
                _ if step.ends => Next::Ended,
                Some(_) => Next::Continue,
                None => Next::Truncated,
            };
            given.set(goes_on.filter(|_| !step.ends).map(|n| n.action));
            agent.step(e.state, e.action, &step, next, rng);
            given.set(None);
            ep.length += 1;
            ep.ret += e.reward;
            i += 1;
            if next != Next::Continue {
                ep.success = step.ends && step.success;
                ep.truncated = next == Next::Truncated;
                break;
            }
        }
        agent.end_episode(true);
        steps += ep.length;
        episodes.push(ep);
    }
    let (q, v) = agent.finish();
    let run = RunResult::from_table(mdp, &q, v, episodes, steps, StopReason::Episodes);
    (run, q)
}

/// The algorithms that can be fed a list: those acting through an [`Explore`] (every
/// one but the policy-gradient learners, which act on preferences). Dyna's and
/// prioritized sweeping's model learns from the experiences fed, as from real steps.
#[must_use]
pub fn can_be_fed(algorithm: &Algorithm) -> bool {
    !matches!(
        algorithm,
        Algorithm::Reinforce { .. } | Algorithm::ActorCritic
    )
}

/// Expands `$body` with `$w` the width of `$mdp`'s rows (as `learn::with_width`).
macro_rules! width {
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

/// One replicate told to `tracer`: fed its list when it has one, else acting as in
/// training. `None` when it has experiences and its algorithm cannot be fed.
pub(crate) fn replicate<T: Tracer>(
    env: &Env<'_>,
    learner: &Learner,
    replicate: u32,
    tracer: T,
    max_steps: u64,
    spares: &Spares,
) -> Option<(RunResult, Vec<f64>)> {
    let mdp = env.mdp;
    let rng = &mut Rng::replicate(learner.seed, replicate);
    let setup = Setup {
        mdp,
        learner,
        watch: matches!(learner.stop, StopRule::Converged { .. }),
        spares,
    };
    let given = Cell::new(None);
    let fed = !learner.experiences.is_empty();
    if fed && !can_be_fed(&learner.algorithm) {
        return None;
    }
    // Fed learners act through a `Script`; acting ones through the explorer `run` uses.
    macro_rules! go {
        ($make:expr) => {{
            if fed {
                let e = Script::new(&learner.exploration, &given);
                let agent = Traced { agent: $make(e), tracer };
                Some(feed(mdp, learner, agent, &given, rng))
            } else {
                Some(with_explorer!(&learner.exploration, e => {
                    let agent = Traced { agent: $make(e), tracer };
                    drive(env, learner, agent, rng, max_steps)
                }))
            }
        }};
    }
    match &learner.algorithm {
        Algorithm::QLearning => {
            width!(mdp, w => go!(|e| td::QLearning::traced(&setup, e, w, rng, tracer)))
        }
        Algorithm::Sarsa => width!(mdp, w => go!(|e| td::Sarsa::traced(&setup, e, w, rng, tracer))),
        Algorithm::ExpectedSarsa => {
            width!(mdp, w => go!(|e| td::ExpectedSarsa::traced(&setup, e, w, rng, tracer)))
        }
        Algorithm::DoubleQ => {
            width!(mdp, w => go!(|e| td::DoubleQ::traced(&setup, e, w, rng, tracer)))
        }
        Algorithm::MonteCarlo { visit } => {
            go!(|e| monte_carlo::MonteCarlo::traced(&setup, e, *visit, rng, tracer))
        }
        Algorithm::NStepSarsa { steps } | Algorithm::NStepExpectedSarsa { steps } => {
            let expected = matches!(learner.algorithm, Algorithm::NStepExpectedSarsa { .. });
            go!(|e| nstep::NStep::traced(&setup, e, *steps, expected, rng, tracer))
        }
        Algorithm::SarsaLambda { lambda, traces } | Algorithm::WatkinsQ { lambda, traces } => {
            let watkins = matches!(learner.algorithm, Algorithm::WatkinsQ { .. });
            let params = (*lambda, *traces);
            go!(|e| traces::Eligibility::traced(&setup, e, params, watkins, rng, tracer))
        }
        Algorithm::DynaQ { planning } => {
            go!(|e| dyna::Dyna::traced(&setup, e, *planning, None, rng, tracer))
        }
        Algorithm::DynaQPlus { planning, kappa } => {
            go!(|e| dyna::Dyna::traced(&setup, e, *planning, Some(*kappa), rng, tracer))
        }
        Algorithm::PrioritizedSweeping { planning, theta } => {
            let params = (*planning, *theta);
            go!(|e| sweeping::PrioritizedSweeping::traced(&setup, e, params, rng, tracer))
        }
        Algorithm::Reinforce { baseline } => {
            let agent = policy_gradient::Reinforce::traced(&setup, *baseline, rng, tracer);
            Some(drive(
                env,
                learner,
                Traced { agent, tracer },
                rng,
                max_steps,
            ))
        }
        Algorithm::ActorCritic => {
            let agent = policy_gradient::ActorCritic::traced(&setup, rng, tracer);
            Some(drive(
                env,
                learner,
                Traced { agent, tracer },
                rng,
                max_steps,
            ))
        }
        // A predicting learner updates V, not Q, and is traced by `predict::traced`.
        Algorithm::Td => None,
    }
}
