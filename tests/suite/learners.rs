//! Planners and learners on the shipped scenarios, compiled by `model::compile` exactly as
//! a user's files are: CS188's V_k, FrozenLake's known optimum, and reproducibility of
//! learners on stochastic models.

use std::path::Path;

use rlscript::internal::learn::{self, Parallelism, StopReason, TableKind};
use rlscript::internal::plan::{self, Policy, Sweeps};
use rlscript::internal::scenario::{Algorithm, Exploration, Schedule, StepSize, StopRule, Visit};
use rlscript::{Limits, Loaded};

fn load(name: &str) -> Loaded {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    rlscript::load_path(&path, Limits::default()).expect("shipped scenarios load")
}

fn state(l: &Loaded, row: usize, col: usize) -> usize {
    row * l.mdp.cols + col
}

#[test]
fn book_grid_v_k_matches_cs188() {
    // `python gridworld.py -a value -i K` (noise 0.2, discount 0.9, living reward 0).
    let l = load("book_grid.rlgrid");
    let v = |k: u64| plan::value_iteration(&l.mdp, 0.9, Sweeps::exactly(k)).v;
    let v1 = v(1);
    assert_eq!(v1[state(&l, 0, 3)], 1.0);
    assert_eq!(v1[state(&l, 1, 3)], -1.0);
    assert_eq!(v1[state(&l, 0, 2)], 0.0);
    let v2 = v(2);
    assert!((v2[state(&l, 0, 2)] - 0.72).abs() < 1e-12);
    assert_eq!(v2[state(&l, 1, 2)], 0.0);
    let v3 = v(3);
    assert!((v3[state(&l, 0, 1)] - 0.5184).abs() < 1e-12);
    assert!((v3[state(&l, 0, 2)] - 0.7848).abs() < 1e-12);
    assert!((v3[state(&l, 1, 2)] - 0.4284).abs() < 1e-12);
    let solved = plan::value_iteration(&l.mdp, 0.9, Sweeps::default());
    assert!(solved.converged);
    let pi = plan::policy_iteration(&l.mdp, 0.9, plan::DEFAULT_MAX_IMPROVEMENTS);
    assert!(pi.converged);
    for s in 0..l.mdp.n_states {
        assert!((solved.v[s] - pi.v[s]).abs() < 1e-8);
    }
    assert!(solved.q.iter().all(|q| !q.is_nan()));
}

#[test]
fn frozen_lake_optimum_succeeds_14_in_17_without_a_time_limit() {
    // Undiscounted, the best policy on the slippery 4x4 lake reaches the goal with
    // probability 14/17 from the start; within Gymnasium's 100 steps, a bit less.
    let l = load("frozen_lake_4x4.rlgrid");
    let solved = plan::value_iteration(&l.mdp, 1.0, Sweeps::default());
    assert!(solved.converged);
    assert!((solved.v[0] - 14.0 / 17.0).abs() < 1e-8, "{}", solved.v[0]);
    let pi = plan::policy_iteration(&l.mdp, 1.0, plan::DEFAULT_MAX_IMPROVEMENTS);
    assert!(pi.converged);
    assert!((pi.v[0] - 14.0 / 17.0).abs() < 1e-9, "{}", pi.v[0]);
    let ev = plan::evaluate(&l.mdp, 1.0, Policy::Deterministic(&pi.policy));
    assert!((ev.success - 14.0 / 17.0).abs() < 1e-9);
    assert_eq!(
        ev.expected_return.map(|r| (r - ev.success).abs() < 1e-12),
        Some(true)
    );
    let within = ev.within_limit.as_ref().expect("the file has a limit");
    assert_eq!(within.limit, 100);
    eprintln!(
        "frozen lake 4x4 optimum: success {:.6}, within 100 steps {:.6}",
        ev.success, within.success
    );
    assert!(
        within.success < ev.success && within.success > 0.7,
        "{}",
        within.success
    );
    // The optimal policy never steps into a hole but may wander for long: it ends with
    // probability 1, so its length is finite.
    assert!(ev.expected_length.is_some_and(|x| x > 10.0));
}

#[test]
fn learners_on_a_stochastic_model_are_reproducible() {
    let l = load("frozen_lake_4x4.rlgrid");
    let mut learner = l.scenario.learners[0].clone();
    learner.runs = 5;
    learner.max_episodes = 300;
    for algorithm in [
        Algorithm::ExpectedSarsa,
        Algorithm::MonteCarlo {
            visit: Visit::Every,
        },
        Algorithm::Reinforce { baseline: true },
    ] {
        learner.algorithm = algorithm;
        if matches!(learner.algorithm, Algorithm::Reinforce { .. }) {
            learner.exploration = Exploration::Greedy;
        }
        let one = learn::train_with(&l.mdp, &learner, Parallelism::Serial);
        let many = learn::train_with(&l.mdp, &learner, Parallelism::Threads(4));
        let bits =
            |r: &learn::TrainResult| r.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&many));
        assert_eq!(one.runs, many.runs);
        assert_eq!(one.curves, many.curves);
        assert!(
            one.runs
                .iter()
                .all(|r| r.episodes.iter().all(|e| e.length <= 100))
        );
        assert!(one.mean_v.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn q_learning_on_frozen_lake_gets_close_to_the_optimum() {
    let l = load("frozen_lake_4x4.rlgrid");
    let mut learner = l.scenario.learners[0].clone();
    learner.runs = 4;
    learner.max_episodes = 20_000;
    learner.exploration = Exploration::EpsilonGreedy(Schedule::Linear {
        from: 1.0,
        to: 0.05,
        episodes: 10_000,
    });
    learner.step_size = StepSize::Schedule(Schedule::Constant(0.05));
    let result = learn::train(&l.mdp, &learner);
    let best = plan::value_iteration(&l.mdp, 0.99, Sweeps::default());
    let optimum = plan::success_in_episode(&l.mdp, &best.policy);
    for run in &result.runs {
        let got = plan::success_in_episode(&l.mdp, &run.policy);
        eprintln!("q-learning greedy success {got:.4}, optimum {optimum:.4}");
        assert!(got > optimum - 0.1, "{got} vs {optimum}");
    }
}

#[test]
fn good_enough_stops_on_the_exact_success_probability() {
    let l = load("frozen_lake_4x4.rlgrid");
    let mut learner = l.scenario.learners[0].clone();
    learner.runs = 3;
    learner.max_episodes = 20_000;
    learner.stop = StopRule::GoodEnough {
        level: 0.6,
        every: 100,
    };
    let result = learn::train(&l.mdp, &learner);
    assert_eq!(result.table, TableKind::ActionValues);
    for run in &result.runs {
        let StopReason::GoodEnough { episode } = run.stop else {
            panic!("{:?}", run.stop);
        };
        assert_eq!(episode % 100, 0);
        assert_eq!(run.episodes.len() as u64, episode);
        assert!(plan::success_in_episode(&l.mdp, &run.policy) >= 0.6);
    }
}

/// The probability of reaching a goal within `h` steps by backward finite-horizon DP:
/// `P_h(s) = sum_o p_o (1 if o succeeds, 0 if it ends otherwise, else P_{h-1}(s'))`.
fn success_by_backward_dp(
    mdp: &rlscript::internal::model::Mdp,
    policy: &[Option<usize>],
    h: u64,
) -> f64 {
    let mut p = vec![0.0; mdp.n_states];
    for _ in 0..h {
        let next: Vec<f64> = (0..mdp.n_states)
            .map(|s| match policy[s] {
                None => 0.0,
                Some(a) => mdp
                    .outcomes(s, a)
                    .iter()
                    .map(|o| {
                        let later = if o.success {
                            1.0
                        } else if o.terminated {
                            0.0
                        } else {
                            p[o.next as usize]
                        };
                        o.prob * later
                    })
                    .sum(),
            })
            .collect();
        p = next;
    }
    mdp.initial.iter().map(|&(s, w)| w * p[s]).sum()
}

#[test]
fn frozen_lake_8x8_evaluation_agrees_with_value_iteration_and_backward_dp() {
    let l = load("frozen_lake_8x8.rlgrid");
    let solved = plan::value_iteration(&l.mdp, 1.0, Sweeps::default());
    assert!(solved.converged);
    let ev = plan::evaluate(&l.mdp, 1.0, Policy::Deterministic(&solved.policy));
    assert!(ev.converged);
    for s in 0..l.mdp.n_states {
        let v = ev.values[s].expect("finite: rewards only on reaching the goal");
        assert!((v - solved.v[s]).abs() < 1e-7, "{s}: {v} {}", solved.v[s]);
    }
    assert!((ev.success - solved.v[0]).abs() < 1e-7);
    let within = ev.within_limit.as_ref().expect("200 steps");
    let backward = success_by_backward_dp(&l.mdp, &solved.policy, within.limit);
    eprintln!(
        "frozen lake 8x8 optimum: success {:.6}, within {} steps {:.6}",
        ev.success, within.limit, within.success
    );
    assert!(
        (within.success - backward).abs() < 1e-12,
        "{} {backward}",
        within.success
    );
}

/// The checker resolves each learner's discount once: its own, or the scenario's; training
/// uses that value and reports it.
#[test]
fn a_learners_discount_is_its_own_or_the_scenarios() {
    let source = "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal\n}\ndiscount 0.9\n\
                  learner own {\n  algorithm q-learning\n  discount 0.5\n  episodes 3\n}\n\
                  learner inherited {\n  algorithm sarsa\n  episodes 3\n}\n";
    let l = rlscript::load_str(source, "discounts.rlgrid", Limits::default()).expect("valid");
    let [own, inherited] = &l.scenario.learners[..] else {
        panic!("two learners");
    };
    assert_eq!((own.discount, own.own_discount), (0.5, Some(0.5)));
    assert_eq!((inherited.discount, inherited.own_discount), (0.9, None));
    let trained = learn::train(&l.mdp, inherited);
    assert_eq!(trained.discount, 0.9);
    assert_eq!(learn::train(&l.mdp, own).discount, 0.5);
}
