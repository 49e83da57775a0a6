//! Changing environments (`grid after N steps`): the map switch and the cumulative reward
//! curve, against trajectories worked by hand on three-cell corridors with the one action
//! `right`, Q-learning, greedy, α 0.5, γ 1; every move pays -1, landing on the goal 10.

use super::testkit::{Grid, learner};
use super::*;
use crate::model::EarlierMdp;
use crate::scenario::{Action, Schedule, StepSize};

fn corridor(map: &'static [&'static str]) -> Mdp {
    let mut g = Grid::new(map);
    g.actions = vec![Action::Right];
    g.goal = 10.0;
    g.build()
}

/// `earlier` until step `until`, then `last`.
fn changing(earlier: &'static [&'static str], until: u64, last: &'static [&'static str]) -> Mdp {
    let mut mdp = corridor(last);
    mdp.earlier = vec![EarlierMdp {
        mdp: corridor(earlier),
        until,
    }];
    mdp
}

fn q_learning(mdp: &Mdp, steps: u64) -> Learner {
    let mut l = learner(mdp, Algorithm::QLearning);
    l.exploration = Exploration::Greedy;
    l.step_size = StepSize::Schedule(Schedule::Constant(0.5));
    l.stop = StopRule::Steps(steps);
    l.max_episodes = 100;
    l
}

#[test]
fn the_wall_opens_after_three_steps_in_the_middle_of_an_episode() {
    // Steps 1-3 bump into the wall of `S#G` (-1 each): Q(0) goes 0 -> -0.5 -> -1 -> -1.5.
    // Step 4 is the first in `S.G`: 0 -> 1 pays -1, Q(0) = -1.5 + 0.5 (-1 + 0 + 1.5) = -1.25;
    // step 5 reaches the goal: Q(1) = 0.5 * 10 = 5. Episode 1: 5 steps, return 6.
    // Episode 2: step 6, Q(0) = -1.25 + 0.5 (-1 + 5 + 1.25) = 1.375; step 7, Q(1) = 7.5.
    let mdp = changing(&["S#G"], 3, &["S.G"]);
    let r = train_with(&mdp, &q_learning(&mdp, 7), Parallelism::Serial);
    let run = &r.runs[0];
    let shape: Vec<(f64, u64, bool)> = run
        .episodes
        .iter()
        .map(|e| (e.ret, e.length, e.success))
        .collect();
    assert_eq!(shape, [(6.0, 5, true), (9.0, 2, true)]);
    assert_eq!(run.steps, 7);
    assert_eq!(&r.mean_q[..2], &[1.375, 7.5]);
    assert_eq!(run.cumulative, [-1.0, -2.0, -3.0, -4.0, 6.0, 5.0, 15.0]);
    assert_eq!(r.cumulative.every, 1);
    assert_eq!(r.cumulative.at(0), Some(0.0));
    assert_eq!(r.cumulative.at(5), Some(6.0));
    assert_eq!(r.cumulative.at(8), None);
}

#[test]
fn a_cell_that_becomes_a_wall_ends_the_episode_there() {
    // Step 1 in `S.G`: 0 -> 1 pays -1. The map becomes `S#G`, where 1 is a wall: the
    // episode ends (no success, not truncated), bootstrapping from Q(1) = 0: Q(0) = -0.5.
    // Episode 2 bumps at 0: Q(0) = -1 at step 2, -1.5 at step 3, where the budget cuts
    // it (not recorded). The reported table is the final map's: the wall's row is -inf.
    let mdp = changing(&["S.G"], 1, &["S#G"]);
    let r = train_with(&mdp, &q_learning(&mdp, 3), Parallelism::Serial);
    let run = &r.runs[0];
    assert_eq!(run.episodes.len(), 1);
    let e = run.episodes[0];
    assert_eq!(
        (e.ret, e.length, e.success, e.truncated),
        (-1.0, 1, false, false)
    );
    assert_eq!(run.steps, 3);
    assert_eq!(r.mean_q[0], -1.5);
    assert_eq!(r.mean_q[1], f64::NEG_INFINITY);
    assert_eq!(run.policy[1], None);
    assert_eq!(run.cumulative, [-1.0, -2.0, -3.0]);
}

#[test]
fn a_long_budget_notes_the_curve_every_few_steps() {
    let mdp = corridor(&["S.G"]);
    let mut l = q_learning(&mdp, 25_000);
    assert_eq!(cumulative_every(&l), 3);
    l.stop = StopRule::Episodes;
    assert_eq!(cumulative_every(&l), 0);
    let mut l = q_learning(&mdp, 30_000);
    l.max_episodes = 20_000;
    let r = train_with(&mdp, &l, Parallelism::Serial);
    // Every episode takes 2 steps and returns 9: after 3k steps, 9 * 3k / 2 (k even).
    assert_eq!(r.cumulative.every, 3);
    assert_eq!(r.cumulative.mean.len(), 10_000);
    assert_eq!(r.cumulative.at(6), Some(27.0));
    assert_eq!(r.cumulative.at(30_000), Some(135_000.0));
    assert_eq!(r.cumulative.at(7), None);
}
