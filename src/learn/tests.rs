//! Tests of the learners on hand-built reference MDPs. Statistical claims use
//! fixed seeds; none depends on timing.

use super::testkit::{self, Grid, greedy_path, learner};
use super::*;
use crate::plan::{Policy, Sweeps, evaluate, value_iteration};
use crate::rng::Rng;
use crate::scenario::{Exploration, InitialValues, Schedule, StepSize, StopRule, Visit};

fn alpha(x: f64) -> StepSize {
    StepSize::Schedule(Schedule::Constant(x))
}

fn eps(x: f64) -> Exploration {
    Exploration::EpsilonGreedy(Schedule::Constant(x))
}

/// Mean online return over episodes `from..to` (0-based) and all runs.
fn mean_return(result: &TrainResult, from: usize, to: usize) -> f64 {
    let xs: Vec<f64> = result
        .runs
        .iter()
        .flat_map(|r| r.episodes[from..to].iter().map(|e| e.ret))
        .collect();
    let n = xs.len() as f64;
    xs.iter().sum::<f64>() / n
}

fn mean_length(result: &TrainResult, from: usize, to: usize) -> f64 {
    let xs: Vec<f64> = result
        .runs
        .iter()
        .flat_map(|r| r.episodes[from..to].iter())
        .map(|e| e.length as f64)
        .collect();
    let n = xs.len() as f64;
    xs.iter().sum::<f64>() / n
}

#[test]
fn q_learning_converges_to_q_star() {
    let mdp = testkit::small();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.exploration = Exploration::Uniform;
    l.step_size = alpha(0.5);
    l.max_episodes = 3000;
    let result = train(&mdp, &l);
    let star = value_iteration(&mdp, 0.9, Sweeps::default());
    let worst = result
        .mean_q
        .iter()
        .zip(&star.q)
        .filter(|(_, b)| b.is_finite())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "max |Q - Q*| = {worst}");
    assert_eq!(result.runs[0].policy, star.policy);
}

#[test]
fn cliff_sarsa_earns_more_q_learning_walks_the_edge() {
    let mdp = testkit::cliff();
    let mut l = learner(&mdp, Algorithm::Sarsa);
    l.step_size = alpha(0.5);
    l.runs = 50;
    let sarsa = train(&mdp, &l);
    l.algorithm = Algorithm::QLearning;
    let q = train(&mdp, &l);
    let (rs, rq) = (mean_return(&sarsa, 400, 500), mean_return(&q, 400, 500));
    eprintln!("cliff, last 100 episodes: sarsa {rs:.2}, q-learning {rq:.2}");
    assert!(rs > rq + 10.0, "sarsa {rs} q-learning {rq}");
    let qpath = greedy_path(&mdp, &q.majority.policy, 100);
    assert_eq!(qpath.len(), 14, "{qpath:?}");
    assert!(qpath[1..13].iter().all(|&s| s / 12 == 2), "{qpath:?}");
    let spath = greedy_path(&mdp, &sarsa.majority.policy, 100);
    eprintln!("sarsa path {spath:?}");
    assert_eq!(spath.last(), Some(&47));
    assert!(spath.len() > 14, "{spath:?}");
    // Safer: off the row along the cliff except to go up at the start and down at the end.
    assert!(
        spath
            .iter()
            .all(|&s| s / 12 < 2 || s % 12 == 0 || s % 12 == 11),
        "{spath:?}"
    );
    // Per run too: nearly every Q-learning run has the edge path, few SARSA runs do.
    let edge = |p: &[Option<usize>]| greedy_path(&mdp, p, 100).len() == 14;
    let q_edge = q.runs.iter().filter(|r| edge(&r.policy)).count();
    let s_edge = sarsa.runs.iter().filter(|r| edge(&r.policy)).count();
    eprintln!("edge path: q-learning {q_edge}/50, sarsa {s_edge}/50");
    assert!(q_edge >= 45 && s_edge <= 5);
}

#[test]
fn uniform_behaviour_q_learning_optimal_sarsa_not() {
    let mut g = Grid::new(&["......", "SCCCCG"]);
    g.discount = 0.9;
    let mdp = g.build();
    let star = value_iteration(&mdp, 0.9, Sweeps::default());
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.exploration = Exploration::Uniform;
    l.max_episodes = 2000;
    let gap = |result: &TrainResult| {
        let ev = evaluate(&mdp, 0.9, Policy::Deterministic(&result.runs[0].policy));
        star.v[6] - ev.expected_return.expect("discounted")
    };
    let q = train(&mdp, &l);
    l.algorithm = Algorithm::Sarsa;
    let sarsa = train(&mdp, &l);
    eprintln!("gap to V*: q-learning {}, sarsa {}", gap(&q), gap(&sarsa));
    assert!(gap(&q).abs() < 1e-9);
    assert!(gap(&sarsa) > 0.1);
}

#[test]
fn windy_sarsa_gets_faster() {
    let mdp = testkit::windy();
    let mut l = learner(&mdp, Algorithm::Sarsa);
    l.step_size = alpha(0.5);
    l.max_episodes = 200;
    l.runs = 10;
    let result = train(&mdp, &l);
    let (early, late) = (mean_length(&result, 0, 10), mean_length(&result, 150, 200));
    eprintln!("windy sarsa mean length: first 10 {early:.1}, last 50 {late:.1}");
    assert!(early > 100.0 && late < 25.0, "{early} {late}");
    let star = value_iteration(&mdp, 1.0, Sweeps::default());
    assert_eq!(star.v[30], -15.0);
    let path = greedy_path(&mdp, &result.majority.policy, 100);
    assert!(path.len() <= 18, "{path:?}");
}

#[test]
fn results_are_identical_across_runs_and_threads() {
    let mdp = testkit::cliff();
    for algorithm in [
        Algorithm::QLearning,
        Algorithm::DoubleQ,
        Algorithm::MonteCarlo {
            visit: Visit::First,
        },
        Algorithm::ActorCritic,
    ] {
        let mut l = learner(&mdp, algorithm);
        l.runs = 6;
        l.max_episodes = 50;
        l.initial = InitialValues::Uniform {
            low: -1.0,
            high: 0.0,
        };
        l.seed = 42;
        let a = train_with(&mdp, &l, Parallelism::Serial);
        let b = train_with(&mdp, &l, Parallelism::Threads(3));
        let c = train(&mdp, &l);
        for other in [&b, &c] {
            let bits = |r: &TrainResult| r.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(other));
            let curve = |r: &TrainResult| {
                r.curves
                    .return_mean
                    .iter()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(curve(&a), curve(other));
            assert_eq!(a.runs, other.runs);
            assert_eq!(a.curves, other.curves);
        }
        // Replicates differ from each other.
        assert_ne!(a.runs[0].episodes, a.runs[1].episodes);
    }
}

/// Runs trained one after the other fill their tables in the buffers of earlier runs'
/// (`tables`): each is still the run trained alone, in a fresh table, and the mean is
/// their tables' sum in run order.
#[test]
fn runs_in_recycled_tables_are_the_runs_trained_alone() {
    let mdp = testkit::cliff();
    for algorithm in [
        Algorithm::QLearning,
        Algorithm::DoubleQ,
        Algorithm::MonteCarlo {
            visit: Visit::Every,
        },
    ] {
        let mut l = learner(&mdp, algorithm);
        l.runs = 4;
        l.max_episodes = 30;
        l.initial = InitialValues::Uniform {
            low: -1.0,
            high: 0.0,
        };
        l.initial_entries = vec![crate::scenario::QEntry {
            state: 0,
            action: 1,
            value: 2.0,
        }];
        l.seed = 7;
        let trained = train_with(&mdp, &l, Parallelism::Serial);
        let mut sum: Vec<f64> = Vec::new();
        for i in 0..l.runs {
            let alone = trace(&mdp, &l, i, 0, u64::MAX).expect("an acting learner");
            assert_eq!(trained.runs[i as usize], alone.run, "run {i}");
            tables::add_into(&mut sum, &alone.q);
        }
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mean: Vec<f64> = sum.iter().map(|x| x / f64::from(l.runs)).collect();
        assert_eq!(bits(&trained.mean_q), bits(&mean));
    }
}

/// A tiny grid every learner should solve: the goal (+1) 3 moves away, discount
/// 0.9. (Rewards in [0, 1] keep REINFORCE stable at the default policy step size.)
fn tiny() -> crate::model::Mdp {
    let mut g = Grid::new(&["S..", "#.G"]);
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.9;
    g.build()
}

#[test]
fn every_algorithm_learns_the_tiny_grid() {
    let mdp = tiny();
    let algorithms = [
        Algorithm::QLearning,
        Algorithm::Sarsa,
        Algorithm::ExpectedSarsa,
        Algorithm::DoubleQ,
        Algorithm::MonteCarlo {
            visit: Visit::First,
        },
        Algorithm::MonteCarlo {
            visit: Visit::Every,
        },
        Algorithm::Reinforce { baseline: false },
        Algorithm::Reinforce { baseline: true },
        Algorithm::ActorCritic,
    ];
    for algorithm in algorithms {
        let mut l = learner(&mdp, algorithm.clone());
        l.runs = 20;
        l.max_episodes = 500;
        let result = train(&mdp, &l);
        let reaching = result
            .runs
            .iter()
            .filter(|r| {
                let path = greedy_path(&mdp, &r.policy, 20);
                path.len() == 4 && path.last() == Some(&5)
            })
            .count();
        let late = mean_length(&result, 400, 500);
        eprintln!("{algorithm:?}: {reaching}/20 runs optimal, late mean length {late:.2}");
        assert!(reaching >= 18, "{algorithm:?}: {reaching}");
        assert!(late < 5.0, "{algorithm:?}: {late}");
        assert!(
            result.mean_q.iter().all(|q| !q.is_nan())
                && result.mean_v.iter().all(|v| v.is_finite())
        );
    }
}

#[test]
fn first_and_every_visit_differ_as_they_should() {
    // One state, returns equal to the number of steps left: after one episode of
    // length L, first visit holds G_0 = L, every visit the mean (L + 1) / 2.
    let mdp = testkit::self_loop(0.7);
    for visit in [Visit::First, Visit::Every] {
        let mut l = learner(&mdp, Algorithm::MonteCarlo { visit });
        l.step_size = StepSize::SampleAverage;
        l.max_episodes = 1;
        l.runs = 30;
        let result = train(&mdp, &l);
        let mut longer = 0;
        for run in &result.runs {
            let length = run.episodes[0].length as f64;
            let expected = match visit {
                Visit::First => length,
                Visit::Every => f64::midpoint(length, 1.0),
            };
            assert!(
                // One state with one action: its V is its Q.
                (run.v[0] - expected).abs() < 1e-12,
                "{visit:?} {} {length}",
                run.v[0]
            );
            longer += usize::from(length > 1.0);
        }
        assert!(longer > 10);
    }
    // Both are consistent: the sample average over many episodes tends to 1 / (1 - p).
    for visit in [Visit::First, Visit::Every] {
        let mut l = learner(&mdp, Algorithm::MonteCarlo { visit });
        l.step_size = StepSize::SampleAverage;
        l.max_episodes = 20_000;
        let q = train(&mdp, &l).mean_q[0];
        assert!((q - 1.0 / 0.3).abs() < 0.1, "{visit:?} {q}");
    }
}

#[test]
fn schedules_and_step_sizes_take_their_documented_values() {
    let linear = Schedule::Linear {
        from: 1.0,
        to: 0.1,
        episodes: 10,
    };
    assert_eq!(linear.at(0), 1.0);
    assert!((linear.at(5) - 0.55).abs() < 1e-15);
    assert_eq!(linear.at(10), 0.1);
    assert_eq!(linear.at(1000), 0.1);
    let exp = Schedule::Exponential {
        from: 1.0,
        rate: 0.5,
        floor: 0.2,
    };
    assert_eq!(exp.at(1), 0.5);
    assert_eq!(exp.at(2), 0.25);
    assert_eq!(exp.at(3), 0.2);
    let mut sizes = table::StepSizes::new(&StepSize::SampleAverage, 2);
    assert_eq!(
        [sizes.next(0), sizes.next(0), sizes.next(1), sizes.next(0)],
        [1.0, 0.5, 1.0, 1.0 / 3.0]
    );
    let mut sizes = table::StepSizes::new(&StepSize::Schedule(linear.clone()), 2);
    sizes.begin_episode(5);
    assert!((sizes.next(0) - 0.55).abs() < 1e-15);
    // An epsilon schedule as exploration: clamped to [0, 1], read per episode.
    use explore::Explore;
    let mut e = explore::EpsilonGreedy::new(&Schedule::Linear {
        from: 2.0,
        to: 0.0,
        episodes: 4,
    });
    let row = [0.0, 1.0];
    assert_eq!(e.expected(&row, 0b11), 0.5);
    e.begin_episode(3);
    assert!((e.expected(&row, 0b11) - (0.5 * 1.0 + 0.5 * 0.5)).abs() < 1e-15);
    e.begin_episode(4);
    assert_eq!(e.expected(&row, 0b11), 1.0);
}

#[test]
fn greedy_ties_are_broken_uniformly() {
    let mut rng = Rng::new(1);
    let mut counts = [0u32; 4];
    for _ in 0..4000 {
        counts[explore::greedy(&[1.0, 3.0, 3.0, 3.0], 0b1111, &mut rng)] += 1;
    }
    assert_eq!(counts[0], 0);
    assert!(
        counts[1..].iter().all(|&c| (1200..1470).contains(&c)),
        "{counts:?}"
    );
    // Not allowed actions are never chosen, even when they look best.
    for _ in 0..100 {
        assert_eq!(explore::greedy(&[9.0, 3.0, 3.0, 1.0], 0b1010, &mut rng), 1);
        assert_ne!(explore::random_allowed(4, 0b1010, &mut rng) % 2, 0);
    }
}

#[test]
fn step_budget_stops_exactly() {
    let mdp = testkit::cliff();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.stop = StopRule::Steps(1234);
    l.runs = 3;
    let result = train(&mdp, &l);
    for run in &result.runs {
        assert_eq!(run.steps, 1234);
        assert_eq!(run.stop, StopReason::StepBudget);
        assert!(run.episodes.iter().map(|e| e.length).sum::<u64>() <= 1234);
    }
    assert_eq!(result.total_steps, 3 * 1234);
}

#[test]
fn converged_and_good_enough_stop_early() {
    // Greedy with optimistic values (0 against -1 a step) finds the shortest path.
    let mdp = Grid::new(&["S..#", "..#G", "...."]).build();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.step_size = alpha(1.0);
    l.exploration = eps(0.0);
    l.max_episodes = 5000;
    l.stop = StopRule::Converged {
        tolerance: 1e-9,
        episodes: 10,
    };
    let result = train(&mdp, &l);
    let StopReason::Converged { episode } = result.runs[0].stop else {
        panic!("{:?}", result.runs[0].stop)
    };
    assert_eq!(result.runs[0].episodes.len() as u64, episode);
    assert!(episode < 200, "{episode}");
    let path = greedy_path(&mdp, &result.runs[0].policy, 20);
    assert_eq!(path.len(), 7, "{path:?}");

    let mdp = testkit::small();
    let mut l = learner(&mdp, Algorithm::Sarsa);
    l.max_episodes = 5000;
    l.stop = StopRule::GoodEnough {
        level: 1.0,
        every: 5,
    };
    let result = train(&mdp, &l);
    let StopReason::GoodEnough { episode } = result.runs[0].stop else {
        panic!("{:?}", result.runs[0].stop)
    };
    assert_eq!(episode % 5, 0);
    assert!(episode < 5000);
    assert_eq!(
        crate::plan::success_in_episode(&mdp, &result.runs[0].policy),
        1.0
    );
}

#[test]
fn episode_limit_truncates_and_curves_count_runs() {
    let mut g = Grid::new(&testkit::CLIFF);
    g.episode_limit = Some(30);
    let mdp = g.build();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.runs = 4;
    l.max_episodes = 40;
    let result = train(&mdp, &l);
    let episodes = result.runs.iter().flat_map(|r| &r.episodes);
    assert!(episodes.clone().all(|e| e.length <= 30));
    assert!(
        episodes
            .clone()
            .any(|e| e.truncated && !e.success && e.length == 30)
    );
    assert!(episodes.clone().all(|e| e.truncated != e.success));
    assert_eq!(result.curves.runs, vec![4; 40]);
    let first: f64 = result.runs.iter().map(|r| r.episodes[0].ret).sum::<f64>() / 4.0;
    assert_eq!(result.curves.return_mean[0], first);
}

#[test]
fn stochastic_rewards_are_sampled() {
    let mut mdp = testkit::self_loop(0.0);
    mdp.reward_dists = vec![crate::scenario::Reward::Normal { mean: 2.0, sd: 1.0 }];
    let ends = mdp
        .outcomes(0, 0)
        .get(1)
        .expect("the self-loop's second outcome");
    mdp.outcomes.set(
        1,
        crate::model::Outcome {
            reward: 2.0,
            reward_dist: 0,
            ..ends
        },
    );
    let mut l = learner(
        &mdp,
        Algorithm::MonteCarlo {
            visit: Visit::Every,
        },
    );
    l.step_size = StepSize::SampleAverage;
    l.max_episodes = 4000;
    let result = train(&mdp, &l);
    let returns: Vec<f64> = result.runs[0].episodes.iter().map(|e| e.ret).collect();
    assert!(returns.windows(2).any(|w| w[0] != w[1]));
    assert!((result.mean_q[0] - 2.0).abs() < 0.1, "{}", result.mean_q[0]);
}

#[test]
fn every_exploration_learns_the_tiny_grid() {
    let mdp = tiny();
    let explorations = [
        Exploration::Greedy,
        Exploration::Softmax(Schedule::Constant(0.05)),
        Exploration::Softmax(Schedule::Exponential {
            from: 1.0,
            rate: 0.99,
            floor: 0.01,
        }),
        Exploration::EpsilonGreedy(Schedule::Linear {
            from: 1.0,
            to: 0.0,
            episodes: 200,
        }),
    ];
    for exploration in explorations {
        for algorithm in [Algorithm::QLearning, Algorithm::ExpectedSarsa] {
            let mut l = learner(&mdp, algorithm.clone());
            l.exploration = exploration.clone();
            l.runs = 10;
            let result = train(&mdp, &l);
            let optimal = result
                .runs
                .iter()
                .filter(|r| greedy_path(&mdp, &r.policy, 20).len() == 4)
                .count();
            assert!(optimal >= 9, "{algorithm:?} {exploration:?}: {optimal}");
        }
    }
}

#[test]
fn training_uses_the_learners_discount_not_the_models() {
    let mdp = testkit::small();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.exploration = Exploration::Uniform;
    l.step_size = alpha(0.5);
    l.max_episodes = 3000;
    l.discount = 0.5;
    let result = train(&mdp, &l);
    assert_eq!(result.discount, 0.5);
    let star = value_iteration(&mdp, 0.5, Sweeps::default());
    assert!(
        (result.mean_v[0] - star.v[0]).abs() < 1e-6,
        "{} {}",
        result.mean_v[0],
        star.v[0]
    );
    assert!((result.mean_v[0] - 0.5f64.powi(5)).abs() < 1e-6);
}

#[test]
fn actions_that_are_not_allowed_are_never_taken() {
    // Only `right` is allowed on the first cell: every episode's first move is right.
    let mut mdp = Grid::new(&["S..G"]).build();
    mdp.allowed[0] = 0b0010;
    for algorithm in [Algorithm::Sarsa, Algorithm::DoubleQ, Algorithm::ActorCritic] {
        let mut l = learner(&mdp, algorithm);
        l.exploration = Exploration::Uniform;
        if matches!(l.algorithm, Algorithm::ActorCritic) {
            l.exploration = Exploration::Greedy;
        }
        l.max_episodes = 200;
        let result = train(&mdp, &l);
        for a in [0, 2, 3] {
            assert_eq!(result.mean_q[a], f64::NEG_INFINITY);
        }
        assert!(result.mean_q[1].is_finite());
        assert_eq!(result.runs[0].policy[0], Some(1));
    }
}

#[test]
fn the_episode_observer_sees_every_episode_and_changes_nothing() {
    use std::sync::atomic::Ordering;
    // Process-wide, like the observer: other tests' episodes may be counted as well.
    static CALLS: AtomicU64 = AtomicU64::new(0);
    fn observe(_done: u64) {
        CALLS.fetch_add(1, Ordering::Relaxed);
    }
    let mdp = tiny();
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.runs = 4;
    l.max_episodes = 10;
    let unobserved = train(&mdp, &l);
    let set = EPISODE_OBSERVER.set(observe).is_ok();
    assert!(set, "only this test sets the observer");
    let counter = AtomicU64::new(0);
    let observed = train_observed(&mdp, &l, Parallelism::Serial, &counter);
    assert_eq!(counter.load(Ordering::Relaxed), 40);
    assert!(CALLS.load(Ordering::Relaxed) >= 40);
    assert_eq!(observed.mean_q, unobserved.mean_q);
    assert_eq!(observed.curves.return_mean, unobserved.curves.return_mean);
}
