//! `train` against a Q-learning loop written out by hand with the same draws: the
//! results must be bit-identical, and (ignored tests, run by hand in release) the
//! speed ratio is measured: `cargo test --release --lib -- --ignored --nocapture speed`.

use super::testkit::{self, learner};
use super::*;
use crate::scenario::{Schedule, StepSize};

fn alpha(x: f64) -> StepSize {
    StepSize::Schedule(Schedule::Constant(x))
}

/// Q-learning on the cliff written out by hand, with the same draws as `train`: the
/// baseline of the speed check, and a check that the abstractions change nothing.
fn hand_q_learning(mdp: &crate::model::Mdp, episodes: u64, seed: u64) -> (Vec<f64>, u64) {
    let na = mdp.n_actions;
    let mut q = vec![0.0; mdp.n_states * na];
    for s in 0..mdp.n_states {
        if mdp.allowed[s] == 0 {
            q[s * na..(s + 1) * na].fill(f64::NEG_INFINITY);
        }
    }
    let mut rng = Rng::replicate(seed, 0);
    let mut steps = 0;
    for _ in 0..episodes {
        let mut s = mdp.initial[0].0;
        loop {
            let a = if rng.uniform() < 0.1 {
                rng.below(na)
            } else {
                explore::greedy(&q[s * na..(s + 1) * na], 0b1111, &mut rng)
            };
            let o = &mdp.outcomes(s, a)[0];
            let next = o.next as usize;
            steps += 1;
            let target = if o.terminated {
                o.reward
            } else {
                o.reward
                    + q[next * na..(next + 1) * na]
                        .iter()
                        .copied()
                        .fold(f64::NEG_INFINITY, f64::max)
            };
            q[s * na + a] += 0.5 * (target - q[s * na + a]);
            if o.terminated {
                break;
            }
            s = next;
        }
    }
    (q, steps)
}

#[test]
fn train_matches_the_hand_written_loop() {
    let mdp = testkit::cliff();
    let mut l = learner(Algorithm::QLearning);
    l.step_size = alpha(0.5);
    l.max_episodes = 200;
    l.seed = 9;
    let (q, steps) = hand_q_learning(&mdp, 200, 9);
    let result = train(&mdp, &l);
    assert_eq!(result.total_steps, steps);
    let bits = |t: &[f64]| t.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&result.q), bits(&q));
}

/// `cargo test --release -- --ignored --nocapture speed`: train against the hand loop
/// (best of 5 each, as the machine is shared).
#[test]
#[ignore = "timing; run in release by hand"]
fn speed_against_the_hand_written_loop() {
    let mdp = testkit::cliff();
    let mut l = learner(Algorithm::QLearning);
    l.step_size = alpha(0.5);
    l.max_episodes = 500_000;
    let best = |f: &mut dyn FnMut() -> u64| {
        let mut fastest = f64::INFINITY;
        let mut steps = 0;
        for _ in 0..5 {
            let t = std::time::Instant::now();
            steps = f();
            fastest = fastest.min(t.elapsed().as_secs_f64());
        }
        (fastest, steps)
    };
    let (hand, steps) = best(&mut || hand_q_learning(&mdp, l.max_episodes, 0).1);
    let (looped, s1) = best(&mut || run_replicate(&mdp, &l, 0).steps);
    let (trained, s2) = best(&mut || train_with(&mdp, &l, Parallelism::Serial).total_steps);
    assert_eq!((s1, s2), (steps, steps));
    #[allow(clippy::cast_precision_loss)]
    let rate = |secs: f64| steps as f64 / secs / 1e6;
    eprintln!(
        "hand {:.1} M steps/s; episode loop {:.1} (ratio {:.2}); train {:.1} (ratio {:.2})",
        rate(hand),
        rate(looped),
        hand / looped,
        rate(trained),
        hand / trained
    );
}

/// For `perf stat -e cycles:u`: the hand loop alone (see the speed test).
#[test]
#[ignore = "profiling aid"]
fn profile_hand_loop() {
    let steps = hand_q_learning(&testkit::cliff(), 2_000_000, 0).1;
    eprintln!("{steps} steps");
}

/// For `perf stat -e cycles:u`: `train` alone on the same task.
#[test]
#[ignore = "profiling aid"]
fn profile_train() {
    let mut l = learner(Algorithm::QLearning);
    l.step_size = alpha(0.5);
    l.max_episodes = 2_000_000;
    let steps = train_with(&testkit::cliff(), &l, Parallelism::Serial).total_steps;
    eprintln!("{steps} steps");
}

/// For profiling: one replicate's episode loop, without aggregation.
#[test]
#[ignore = "profiling aid"]
fn profile_replicate() {
    let mut l = learner(Algorithm::QLearning);
    l.step_size = alpha(0.5);
    l.max_episodes = 2_000_000;
    let steps = run_replicate(&testkit::cliff(), &l, 0).steps;
    eprintln!("{steps} steps");
}
