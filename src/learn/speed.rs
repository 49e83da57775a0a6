//! `train` against a Q-learning loop written out by hand with the same draws: the
//! results must be bit-identical. (Speed is measured by `cargo bench`, never by tests.)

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
            // The cliff is deterministic: every allowed action has one outcome.
            let o = mdp.outcomes(s, a).first().expect("a deterministic outcome");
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
    let mut l = learner(&mdp, Algorithm::QLearning);
    l.step_size = alpha(0.5);
    l.max_episodes = 200;
    l.seed = 9;
    let (q, steps) = hand_q_learning(&mdp, 200, 9);
    let result = train(&mdp, &l);
    assert_eq!(result.total_steps, steps);
    let bits = |t: &[f64]| t.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&result.mean_q), bits(&q));
}
