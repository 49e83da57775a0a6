//! Prediction updates against hand-worked episodes on a corridor `S A G`: one action
//! (`right`), the goal pays 1, γ = 0.9, α = 0.5, values from 0. Every episode is
//! `S -0-> A -1-> G`, so the exact values are v(A) = 1 and v(S) = 0.9.

use super::{PredictionResult, rms};
use crate::learn::{Parallelism, TrainResult, train_with};
use crate::{Limits, Loaded, load_str};

fn corridor(settings: &str, algorithm: &str) -> (Loaded, TrainResult) {
    let source = format!(
        "grid {{\n  SAG\n}}\ntiles {{\n  S start\n  A floor\n  G goal reward 1\n}}\n\
         actions right\ndynamics deterministic\ndiscount 0.9\n\
         learner p {{\n  algorithm {algorithm}\n  predict random\n  step size 0.5\n  episodes 2\n{settings}}}\n"
    );
    let loaded = load_str(&source, "corridor.rlgrid", Limits::default()).expect("a valid file");
    let learner = &loaded.scenario.learners[0];
    let result = train_with(&loaded.mdp, learner, Parallelism::Serial);
    (loaded, result)
}

fn prediction(result: &TrainResult) -> &PredictionResult {
    result.prediction.as_ref().expect("a predicting learner")
}

#[test]
fn td0_updates_as_worked_by_hand() {
    let (_, result) = corridor("", "td");
    // Episode 1: V(S) ← 0 + 0.5 [0 + 0.9 · 0 − 0] = 0; V(A) ← 0 + 0.5 [1 − 0] = 0.5.
    // Episode 2: V(S) ← 0 + 0.5 [0 + 0.9 · 0.5 − 0] = 0.225; V(A) ← 0.5 + 0.5 [1 − 0.5] = 0.75.
    let v = &result.runs[0].v;
    assert_eq!(v, &[0.225, 0.75, 0.0]);
    let p = prediction(&result);
    assert_eq!(p.truth, vec![Some(0.9), Some(1.0), Some(0.0)]);
    // RMS over S and A after each episode.
    let after_one = ((0.9f64 * 0.9 + 0.5 * 0.5) / 2.0).sqrt();
    let after_two = ((0.675f64 * 0.675 + 0.25 * 0.25) / 2.0).sqrt();
    assert!((p.rms_error[0] - after_one).abs() < 1e-15);
    assert!((p.rms_error[1] - after_two).abs() < 1e-15);
}

#[test]
fn two_step_td_sums_two_rewards_before_bootstrapping() {
    let (_, result) = corridor("  steps 2\n", "td");
    // Episode 1: at its end, V(S) ← 0.5 [0 + 0.9 · 1] = 0.45, then V(A) ← 0.5 [1] = 0.5.
    // Episode 2: V(S) ← 0.45 + 0.5 [0.9 − 0.45] = 0.675; V(A) ← 0.5 + 0.5 [1 − 0.5] = 0.75.
    assert_eq!(result.runs[0].v, vec![0.675, 0.75, 0.0]);
}

#[test]
fn every_visit_monte_carlo_moves_towards_the_returns() {
    let (_, result) = corridor("", "monte-carlo every-visit");
    // Returns G_0 = 0.9, G_1 = 1 each episode: 0.45 and 0.5, then 0.675 and 0.75.
    assert_eq!(result.runs[0].v, vec![0.675, 0.75, 0.0]);
}

#[test]
fn td_lambda_zero_is_td0_and_one_is_monte_carlo_here() {
    let (_, zero) = corridor("  lambda 0\n", "td");
    let (_, td0) = corridor("", "td");
    assert_eq!(zero.runs[0].v, td0.runs[0].v);
    // λ = 1 with accumulating traces: in episode 1, δ at A is 1 and S's trace is γ = 0.9,
    // so V(S) ← 0.5 · 1 · 0.9 = 0.45 and V(A) ← 0.5; in episode 2, δ at S is
    // 0 + 0.9 · 0.5 − 0.45 = 0 and δ at A is 0.5, so V(S) ← 0.45 + 0.5 · 0.5 · 0.9 = 0.675
    // and V(A) ← 0.75: Monte Carlo's values.
    let (_, one) = corridor("  lambda 1\n", "td");
    let (_, mc) = corridor("", "monte-carlo every-visit");
    for (x, y) in one.runs[0].v.iter().zip(&mc.runs[0].v) {
        assert!((x - y).abs() < 1e-15, "{x} against {y}");
    }
    assert!((one.runs[0].v[0] - 0.675).abs() < 1e-15);
}

#[test]
fn rms_is_over_the_scored_states() {
    assert_eq!(rms(&[1.0, 3.0], &[(0, 0.0), (1, 0.0)]), 5.0f64.sqrt());
    assert_eq!(rms(&[1.0], &[]), 0.0);
}

/// The random walk `L A B C D E R` under the random policy: states are revisited, so a
/// trace decays and the state is visited again within an episode.
fn walk(settings: &str) -> TrainResult {
    let source = format!(
        "grid {{\n  LABCDER\n}}\ntiles {{\n  L hole\n  A floor\n  B floor\n  C start\n  D floor\n  E floor\n  R goal reward 1\n}}\n\
         actions left right\ndynamics deterministic\ndiscount 1\n\
         learner p {{\n  algorithm td\n  predict random\n  step size 0.1\n  initial values 0.5\n  episodes 20\n  seed 3\n{settings}}}\n"
    );
    let loaded = load_str(&source, "walk.rlgrid", Limits::default()).expect("a valid file");
    train_with(
        &loaded.mdp,
        &loaded.scenario.learners[0],
        Parallelism::Serial,
    )
}

#[test]
fn td_lambda_zero_is_td0_where_states_repeat_with_either_traces() {
    let td0 = walk("");
    for traces in ["accumulating", "replacing"] {
        let zero = walk(&format!("  lambda 0\n  traces {traces}\n"));
        assert_eq!(zero.runs[0].v, td0.runs[0].v, "traces {traces}");
    }
    // With λ > 0 a revisited state's trace is above 1 only when accumulating.
    let acc = walk("  lambda 0.9\n");
    let rep = walk("  lambda 0.9\n  traces replacing\n");
    assert_ne!(acc.runs[0].v, rep.runs[0].v);
}
