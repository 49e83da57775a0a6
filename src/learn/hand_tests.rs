//! The multi-step and planning learners (`nstep`, `traces`, `dyna`, `sweeping`) and the
//! counted step sizes, checked against updates computed by hand on tiny models, in the
//! style of the lecture's worked example; then against the tiny grid every learner
//! solves, and for bit-for-bit reproducibility.

use super::explore::Explore;
use super::run::{Agent, Next, Step};
use super::testkit::{self, Grid, greedy_path, learner};
use super::*;
use crate::rng::Rng;
use crate::scenario::{Action, Schedule, StepSize, Traces};

/// `S..G` with the one action `right`: states 0, 1, 2, then the goal 3 (+1, ends);
/// every other step pays 0. Discount 0.9.
fn corridor(actions: &[Action]) -> Mdp {
    let mut g = Grid::new(&["S..G"]);
    g.actions = actions.to_vec();
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.9;
    g.build()
}

/// Greedy, α 0.5, one run of `episodes`, Q starting at 0.
fn hand_learner(mdp: &Mdp, algorithm: Algorithm, episodes: u64) -> Learner {
    let mut l = learner(mdp, algorithm);
    l.exploration = Exploration::Greedy;
    l.step_size = StepSize::Schedule(Schedule::Constant(0.5));
    l.max_episodes = episodes;
    l
}

/// The table after training (one run, so the run's own).
fn q_after(mdp: &Mdp, l: &Learner) -> Vec<f64> {
    train_with(mdp, l, Parallelism::Serial).mean_q
}

fn close(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            g == w || (g - w).abs() < 1e-12,
            "got {got:?}, want {want:?}"
        );
    }
}

fn step(next: usize, reward: f64) -> Step {
    Step {
        next,
        reward,
        ends: false,
        success: false,
    }
}

#[test]
fn n_step_sarsa_sums_n_rewards_then_bootstraps() {
    // n = 2, α 0.5, γ 0.9. Episode 1: at t = 1, τ = 0: G = 0 + 0.9·0 + 0.81·Q(2) = 0;
    // at the goal (T = 3) τ = 1: G = 0 + 0.9·1 = 0.9, Q(1) = 0.45; τ = 2: G = 1, Q(2) = 0.5.
    // Episode 2: τ = 0: G = 0.81·0.5 = 0.405, Q(0) = 0.2025; Q(1) = 0.45 + 0.5·0.45 =
    // 0.675; Q(2) = 0.75. The goal holds no value (-inf row, one action).
    let mdp = corridor(&[Action::Right]);
    let nstep = Algorithm::NStepSarsa { steps: 2 };
    let inf = f64::NEG_INFINITY;
    close(
        &q_after(&mdp, &hand_learner(&mdp, nstep.clone(), 1))[..3],
        &[0.0, 0.45, 0.5],
    );
    let two = q_after(&mdp, &hand_learner(&mdp, nstep, 2));
    close(&two[..3], &[0.2025, 0.675, 0.75]);
    assert_eq!(two[3], inf);
    // n longer than the episode: every pair gets its whole discounted return.
    let long = Algorithm::NStepSarsa { steps: 10 };
    close(
        &q_after(&mdp, &hand_learner(&mdp, long, 1))[..3],
        &[0.405, 0.45, 0.5],
    );
    // n = 1 is one-step SARSA.
    let one = q_after(
        &mdp,
        &hand_learner(&mdp, Algorithm::NStepSarsa { steps: 1 }, 3),
    );
    close(
        &one,
        &q_after(&mdp, &hand_learner(&mdp, Algorithm::Sarsa, 3)),
    );
}

#[test]
fn n_step_expected_sarsa_bootstraps_from_the_policy_s_mean() {
    // Two actions (right, left), uniform behaviour, Q(2, right) = 1 and Q(2, left) = 0.
    // The step 0 -> 1 -> 2 with rewards 0: τ = 0 is updated with
    // G = 0 + 0.9·0 + 0.81·(1 + 0)/2 = 0.405, so Q(0, A_0) = 0 + 0.5·0.405 = 0.2025;
    // n-step SARSA would use Q(2, A_2), 0.81 or 0.
    let mdp = corridor(&[Action::Right, Action::Left]);
    let mut l = hand_learner(&mdp, Algorithm::NStepExpectedSarsa { steps: 2 }, 1);
    l.exploration = Exploration::Uniform;
    let setup = Setup {
        mdp: &mdp,
        learner: &l,
        watch: false,
        spares: &Spares::default(),
    };
    let mut rng = Rng::new(3);
    let mut agent = nstep::NStep::new(&setup, explore::Uniform, 2, true, &mut rng);
    agent.begin_episode(0);
    agent.core_q()[2 * 2] = 1.0;
    agent.core_q()[2 * 2 + 1] = 0.0;
    let a0 = agent.first_action(0, &mut rng);
    let a1 = agent.step(0, a0, &step(1, 0.0), Next::Continue, &mut rng);
    agent.step(1, a1, &step(2, 0.0), Next::Continue, &mut rng);
    let q = agent.core_q();
    assert!((q[a0] - 0.2025).abs() < 1e-12, "{q:?}");
    assert_eq!(q[1 - a0], 0.0);
}

#[test]
fn sarsa_lambda_spreads_the_error_over_its_traces() {
    // One action; the steps 0 -> 0 (a bump), 0 -> 1, 1 -> end with reward 1; α 0.5,
    // γ 0.9, λ 0.5, so traces decay by 0.45. Accumulating: z(0) = 1, 0.45, 1.45, 0.6525;
    // the last step has δ = 1, z(1) = 1: Q(0) = 0.5·0.6525 = 0.32625, Q(1) = 0.5.
    // Replacing: z(0) = 1 again at its second visit, then 0.45: Q(0) = 0.225.
    let mdp = corridor(&[Action::Right]);
    for (traces, q0) in [(Traces::Accumulating, 0.32625), (Traces::Replacing, 0.225)] {
        let q = traces_after(&mdp, (0.5, traces), false, |agent| {
            agent.learn(0, 0, 0.0, Some((0, 0)));
            agent.learn(0, 0, 0.0, Some((1, 0)));
            agent.learn(1, 0, 1.0, None);
        });
        close(&q[..2], &[q0, 0.5]);
    }
}

#[test]
fn watkins_q_lambda_cuts_its_traces_after_an_exploratory_action() {
    // Actions (right, left); Q(1, right) = 1 to start. Step 1: (0, right) -> 1, reward 0:
    // δ = 0 + 0.9·max Q(1, ·) − 0 = 0.9, Q(0, right) = 0.45. Step 2: (1, A') -> 0, reward
    // 0, then (0, right):
    // - A' = right (greedy): the trace of (0, right) decayed to 0.9·0.5 = 0.45, and
    //   δ = 0.9·0.45 − 1 = −0.595: Q(1, right) = 0.7025, Q(0, right) = 0.45 − 0.5·0.595·0.45;
    // - A' = left (exploratory): the traces were cut, δ = 0.9·0.45 − 0 = 0.405:
    //   Q(1, left) = 0.2025 and Q(0, right) stays 0.45.
    let mdp = corridor(&[Action::Right, Action::Left]);
    let run = |a1: usize| {
        traces_after(&mdp, (0.5, Traces::Accumulating), true, |agent| {
            agent.core_q()[2] = 1.0;
            agent.core_q()[3] = 0.0;
            agent.learn(0, 0, 0.0, Some((1, a1)));
            agent.learn(1, a1, 0.0, Some((0, 0)));
        })
    };
    close(&run(0)[..4], &[0.45 - 0.5 * 0.595 * 0.45, 0.0, 0.7025, 0.0]);
    close(&run(1)[..4], &[0.45, 0.0, 1.0, 0.2025]);
}

#[test]
fn sarsa_lambda_with_lambda_0_is_sarsa_bit_for_bit() {
    let mdp = testkit::cliff();
    let mut l = learner(&mdp, Algorithm::Sarsa);
    l.max_episodes = 30;
    let sarsa = train_with(&mdp, &l, Parallelism::Serial);
    l.algorithm = Algorithm::SarsaLambda {
        lambda: 0.0,
        traces: Traces::Accumulating,
    };
    let lambda = train_with(&mdp, &l, Parallelism::Serial);
    let bits = |r: &TrainResult| r.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&sarsa), bits(&lambda));
    assert_eq!(sarsa.runs, lambda.runs);
}

#[test]
fn n_step_sarsa_with_n_1_is_sarsa_bit_for_bit() {
    let mdp = testkit::cliff();
    let mut l = learner(&mdp, Algorithm::Sarsa);
    l.max_episodes = 30;
    let sarsa = train_with(&mdp, &l, Parallelism::Serial);
    l.algorithm = Algorithm::NStepSarsa { steps: 1 };
    let n_step = train_with(&mdp, &l, Parallelism::Serial);
    let bits = |r: &TrainResult| r.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&sarsa), bits(&n_step));
    assert_eq!(sarsa.runs, n_step.runs);
}

/// The table of a trace learner (α 0.5) after `steps` feeds it.
fn traces_after(
    mdp: &Mdp,
    params: (f64, Traces),
    watkins: bool,
    steps: impl FnOnce(&mut traces::Eligibility<'_, explore::Greedy>),
) -> Vec<f64> {
    let l = hand_learner(mdp, Algorithm::QLearning, 1);
    let setup = Setup {
        mdp,
        learner: &l,
        watch: false,
        spares: &Spares::default(),
    };
    let mut agent =
        traces::Eligibility::new(&setup, explore::Greedy, params, watkins, &mut Rng::new(0));
    agent.begin_episode(0);
    steps(&mut agent);
    agent.finish().0
}

#[test]
fn dyna_q_replays_its_model_n_times_per_step() {
    // One state, one action; the real step 0 -> 0 pays 1 and goes on. α 0.5, γ 0.9:
    // real Q = 0.5·1 = 0.5; planning: 0.5 + 0.5·(1 + 0.45 − 0.5) = 0.975, then
    // 0.975 + 0.5·(1 + 0.8775 − 0.975) = 1.42625.
    let mdp = testkit::self_loop(0.5);
    let mut l = hand_learner(&mdp, Algorithm::DynaQ { planning: 2 }, 1);
    l.discount = 0.9;
    let setup = Setup {
        mdp: &mdp,
        learner: &l,
        watch: false,
        spares: &Spares::default(),
    };
    let mut rng = Rng::new(0);
    let mut agent = dyna::Dyna::new(&setup, explore::Greedy, 2, None, &mut rng);
    agent.begin_episode(0);
    agent.step(0, 0, &step(0, 1.0), Next::Continue, &mut rng);
    close(&agent.finish().0[..1], &[1.42625]);
}

#[test]
fn dyna_q_plus_plans_untried_actions_with_its_bonus() {
    // `SG` with (right, left): the real step (0, left) -> 0 pays 0 at real step 1. The
    // model also holds the untried (0, right) -> 0 with reward 0, last tried at step 0.
    // One planning step draws the state (one), then one of the two actions:
    // - right: τ = 1, target 0 + 0.01·√1 + 0.9·0 = 0.01, Q(0, right) = 0.005;
    // - left: τ = 0, target 0, nothing moves.
    let mut g = Grid::new(&["SG"]);
    g.actions = vec![Action::Right, Action::Left];
    g.step = 0.0;
    g.discount = 0.9;
    let mdp = g.build();
    let l = hand_learner(&mdp, Algorithm::QLearning, 1);
    let setup = Setup {
        mdp: &mdp,
        learner: &l,
        watch: false,
        spares: &Spares::default(),
    };
    for seed in 0..8 {
        let mut rng = Rng::new(seed);
        let mut agent = dyna::Dyna::new(&setup, explore::Greedy, 1, Some(0.01), &mut rng);
        agent.begin_episode(0);
        let mut ahead = rng.clone();
        ahead.below(1);
        let drawn = ahead.below(2);
        agent.step(0, 1, &step(0, 0.0), Next::Truncated, &mut rng);
        let want = if drawn == 0 { [0.005, 0.0] } else { [0.0, 0.0] };
        close(&agent.finish().0[..2], &want);
    }
}

#[test]
fn prioritized_sweeping_updates_backwards_from_the_goal() {
    // The corridor, θ 0.0001, α 0.5, γ 0.9, 2 planning updates a step. Episode 1: only the
    // step onto the goal has an error (1): Q(2) = 0.5; its predecessor 1 is queued
    // (0.45) and updated, Q(1) = 0.225; 0 is queued (0.2025) but the planning is spent.
    // Episode 2: 0 leaves the queue, Q(0) = 0.10125; the step 1 -> 2 queues 1 (0.225):
    // Q(1) = 0.3375, then 0 (0.2025): Q(0) = 0.2025; the step onto the goal queues 2
    // (0.5): Q(2) = 0.75, then 1 (0.3375): Q(1) = 0.50625.
    let mdp = corridor(&[Action::Right]);
    let ps = |episodes| {
        let algorithm = Algorithm::PrioritizedSweeping {
            planning: 2,
            theta: 0.0001,
        };
        q_after(&mdp, &hand_learner(&mdp, algorithm, episodes))
    };
    close(&ps(1)[..3], &[0.0, 0.225, 0.5]);
    close(&ps(2)[..3], &[0.2025, 0.50625, 0.75]);
}

#[test]
fn counted_step_sizes_fall_with_the_visits() {
    // aima-python's 60/(59 + N): 1 at the first visit, then 60/61; 1/N^0.5: 1, then 1/√2.
    let mut aima = table::StepSizes::new(&StepSize::Count { a: 60.0, b: 59.0 }, 2);
    assert_eq!(
        [aima.next(0), aima.next(0), aima.next(1)],
        [1.0, 60.0 / 61.0, 1.0]
    );
    let mut power = table::StepSizes::new(&StepSize::Power(0.5), 1);
    assert_eq!([power.next(0), power.next(0)], [1.0, 2f64.sqrt().recip()]);
    // In a learner: Q-learning on the corridor with 1/(0 + N) copies its first targets.
    let mdp = corridor(&[Action::Right]);
    let mut l = hand_learner(&mdp, Algorithm::QLearning, 1);
    l.step_size = StepSize::Count { a: 1.0, b: 0.0 };
    close(&q_after(&mdp, &l)[..3], &[0.0, 0.0, 1.0]);
}

/// The new control algorithms, at their defaults: those after `actor-critic`, but not
/// `td`, the last, which only predicts (`learn::predict`'s tests).
fn new_algorithms() -> &'static [Algorithm] {
    let all = &Algorithm::ALL[7..];
    assert_eq!(all.last(), Some(&Algorithm::Td));
    &all[..all.len() - 1]
}

#[test]
fn every_new_algorithm_learns_the_tiny_grid() {
    let mut g = Grid::new(&["S..", "#.G"]);
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.9;
    let mdp = g.build();
    for algorithm in new_algorithms() {
        let mut l = learner(&mdp, algorithm.clone());
        l.runs = 20;
        l.max_episodes = 300;
        let result = train(&mdp, &l);
        let reaching = result
            .runs
            .iter()
            .filter(|r| {
                let path = greedy_path(&mdp, &r.policy, 20);
                path.len() == 4 && path.last() == Some(&5)
            })
            .count();
        assert!(reaching >= 18, "{algorithm:?}: {reaching}");
        assert!(result.mean_q.iter().all(|q| !q.is_nan()), "{algorithm:?}");
    }
}

#[test]
fn new_algorithms_are_identical_across_threads() {
    let mdp = testkit::cliff();
    for algorithm in new_algorithms() {
        let mut l = learner(&mdp, algorithm.clone());
        l.runs = 4;
        l.max_episodes = 30;
        l.seed = 42;
        let a = train_with(&mdp, &l, Parallelism::Serial);
        let b = train_with(&mdp, &l, Parallelism::Threads(3));
        let bits = |r: &TrainResult| r.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{algorithm:?}");
        assert_eq!(a.runs, b.runs, "{algorithm:?}");
        assert_ne!(a.runs[0].episodes, a.runs[1].episodes, "{algorithm:?}");
    }
}

#[test]
fn ucb1_tries_every_action_then_weighs_value_against_tries() {
    // Q = (0.5, 0), c = 2. Choices 1 and 2: the two untried actions, in a drawn order.
    // Choice 3, t = 3, N = (1, 1): 0.5 + 2 √(ln 3) = 2.596 against 2 √(ln 3) = 2.096: action 0.
    // Choice 4, t = 4, N = (2, 1): 0.5 + 2 √(ln 4 / 2) = 2.165 against 2 √(ln 4) = 2.355: 1.
    let row = [0.5, 0.0];
    let mut rng = Rng::new(5);
    let mut ucb = explore::Ucb::new(&Schedule::Constant(2.0));
    let first = ucb.choose(0, &row, 0b11, &mut rng);
    let second = ucb.choose(0, &row, 0b11, &mut rng);
    assert_eq!(first + second, 1, "each action once");
    assert_eq!(ucb.expected_in(0, &row, 0b11), 0.5);
    assert_eq!(ucb.choose(0, &row, 0b11, &mut rng), 0);
    assert_eq!(ucb.expected_in(0, &row, 0b11), 0.0);
    assert_eq!(ucb.choose(0, &row, 0b11, &mut rng), 1);
    // Another state has counts of its own: its first choice is an untried action again,
    // whatever its values.
    let mut other = [0; 2];
    for _ in 0..2 {
        other[ucb.choose(7, &[9.0, 0.0], 0b11, &mut rng)] += 1;
    }
    assert_eq!(other, [1, 1]);
}

#[test]
fn aima_s_exploration_function_is_optimistic_until_n_tries() {
    // R⁺ = 2, Nₑ = 2, Q = (0.5, 1): f is 2 for an action tried fewer than twice, so the
    // first four choices take each action twice; then f = Q and the choice is action 1.
    let row = [0.5, 1.0];
    let mut rng = Rng::new(1);
    let mut f = explore::Optimistic::new(2.0, 2);
    let mut counts = [0; 2];
    for _ in 0..4 {
        counts[f.choose(0, &row, 0b11, &mut rng)] += 1;
    }
    assert_eq!(counts, [2, 2]);
    assert_eq!(f.expected_in(0, &row, 0b11), 1.0);
    assert_eq!(f.choose(0, &row, 0b11, &mut rng), 1);
}

#[test]
fn ucb1_and_the_exploration_function_drive_q_learning_to_the_goal() {
    let mut g = Grid::new(&["S..", "#.G"]);
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.9;
    let mdp = g.build();
    for exploration in [
        Exploration::Ucb(Schedule::Constant(0.5)),
        Exploration::Optimistic {
            reward: 1.0,
            tries: 5,
        },
    ] {
        for algorithm in [Algorithm::QLearning, Algorithm::ExpectedSarsa] {
            let mut l = learner(&mdp, algorithm);
            l.exploration = exploration.clone();
            l.runs = 10;
            l.max_episodes = 200;
            let result = train(&mdp, &l);
            let optimal = result
                .runs
                .iter()
                .filter(|r| greedy_path(&mdp, &r.policy, 20).len() == 4)
                .count();
            assert_eq!(optimal, 10, "{exploration:?}");
        }
    }
}

#[test]
fn q_learning_maxes_over_the_next_states_own_actions_in_a_states_file() {
    // Actions [go, stop]: A has only `go` (to B, reward 0), B only `stop` (ends, -1).
    // α 0.5, γ 1, greedy. Episode 1: Q(A, go) = 0 + 0.5·[0 + max_B Q − 0] = 0, with
    // max_B over B's own action `stop` only (Q 0); Q(B, stop) = 0.5·(−1) = −0.5.
    // Episode 2: Q(A, go) = 0.5·[0 + (−0.5)] = −0.25 (a max over every action would
    // take B's unavailable `go` at 0 and leave 0); Q(B, stop) = −0.5 + 0.5·(−1 + 0.5) = −0.75.
    let source =
        "states {\n  A start\n  A go -> B reward 0\n  B stop -> end reward -1\n  end terminal\n}\n";
    let loaded = crate::load_str(source, "per-state.rlgrid", crate::Limits::default())
        .unwrap_or_else(|e| panic!("{e:?}"));
    let mdp = &loaded.mdp;
    assert_eq!((mdp.n_states, mdp.n_actions), (3, 2));
    assert_eq!(mdp.allowed, vec![0b01, 0b10, 0]);
    let mut l = hand_learner(mdp, Algorithm::QLearning, 2);
    l.discount = 1.0;
    let q = q_after(mdp, &l);
    close(&[q[0], q[3]], &[-0.25, -0.75]);
}
