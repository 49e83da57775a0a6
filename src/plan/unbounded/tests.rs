//! The unbounded-return analysis on tiny hand-made models, deterministic and stochastic.

use super::analyse;
use crate::learn::testkit::Grid;
use crate::model::{Mdp, Outcome};
use crate::plan::{Sweeps, value_iteration};
use crate::scenario::Action;

/// One outcome: `(probability, next state, reward, terminated)`.
type Out = (f64, usize, f64, bool);

/// A model with `n` states and two actions (`up`, `right`); `table[s][a]` lists the
/// outcomes (empty: not allowed). State 0 is the start; `terminal` states have none.
#[allow(clippy::needless_range_loop)] // tiny models
fn model(table: &[[&[Out]; 2]], terminal: &[usize]) -> Mdp {
    let n = table.len() + terminal.len();
    let mut offsets = vec![0u32];
    let mut outcomes = Vec::new();
    let mut allowed = vec![0u16; n];
    for s in 0..n {
        for a in 0..2 {
            if let Some(row) = table.get(s) {
                if !row[a].is_empty() {
                    allowed[s] |= 1 << a;
                }
                let mut cum = 0.0;
                for &(prob, next, reward, terminated) in row[a] {
                    cum += prob;
                    outcomes.push(Outcome {
                        prob,
                        cum,
                        reward,
                        next: next as u32,
                        reward_dist: Outcome::CONSTANT_REWARD,
                        terminated,
                        success: terminated && reward > 0.0,
                    });
                }
            }
            offsets.push(outcomes.len() as u32);
        }
    }
    Mdp {
        rows: 1,
        cols: n,
        n_states: n,
        n_actions: 2,
        actions: vec![Action::Up, Action::Right],
        initial: vec![(0, 1.0)],
        terminal: (0..n).map(|s| terminal.contains(&s)).collect(),
        wall: vec![false; n],
        allowed,
        offsets,
        outcomes: outcomes.into(),
        reward_dists: Vec::new(),
        intended: vec![Mdp::NO_CELL; n * 2],
        discount: 1.0,
        episode_limit: None,
        earlier: Vec::new(),
        draws: Vec::new(),
    }
}

const NONE: &[Out] = &[];

#[test]
fn a_loop_that_pays_every_step_is_unbounded_and_kept() {
    // 0 -> 1 pays 1; 1 loops paying 1 (up) or ends (right).
    let m = model(
        &[
            [&[(1.0, 1, 1.0, false)], NONE],
            [&[(1.0, 1, 1.0, false)], &[(1.0, 2, 5.0, false)]],
        ],
        &[2],
    );
    let u = analyse(&m).expect("a paying loop");
    assert_eq!(u.states, vec![true, true, false]);
    assert_eq!(u.policy[1], Some(0));
    assert!(u.is_optimal(1, 0) && !u.is_optimal(1, 1));
    assert_eq!(u.policy[0], Some(0));
}

#[test]
fn costs_and_zero_loops_are_bounded() {
    // A loop paying -1, and a loop paying 0: neither grows.
    let costly = model(&[[&[(1.0, 0, -1.0, false)], &[(1.0, 1, 1.0, true)]]], &[1]);
    assert_eq!(analyse(&costly), None);
    let zero = model(&[[&[(1.0, 0, 0.0, false)], &[(1.0, 1, 1.0, true)]]], &[1]);
    assert_eq!(analyse(&zero), None);
}

#[test]
fn a_loop_that_pays_only_on_average_is_found() {
    // Two states in a cycle: +3 then -2 (mean 0.5 a step), nowhere paying every step.
    let m = model(
        &[
            [&[(1.0, 1, 3.0, false)], &[(1.0, 2, 0.0, true)]],
            [&[(1.0, 0, -2.0, false)], NONE],
        ],
        &[2],
    );
    let u = analyse(&m).expect("mean reward 0.5 a step");
    assert_eq!(u.states, vec![true, true, false]);
    assert_eq!(u.policy[0], Some(0));
    // +2 then -2: mean exactly 0, bounded.
    let even = model(
        &[
            [&[(1.0, 1, 2.0, false)], &[(1.0, 2, 0.0, true)]],
            [&[(1.0, 0, -2.0, false)], NONE],
        ],
        &[2],
    );
    assert_eq!(analyse(&even), None);
}

#[test]
fn a_random_reward_counts_by_its_mean() {
    // One action: +3 or -2 with probability 1/2 each, staying: mean 0.5 a step.
    let m = model(
        &[[&[(0.5, 0, 3.0, false), (0.5, 0, -2.0, false)], NONE]],
        &[],
    );
    assert!(analyse(&m).is_some());
    // +1 or -3: mean -1, bounded (it grows only on lucky runs).
    let m = model(
        &[[&[(0.5, 0, 1.0, false), (0.5, 0, -3.0, false)], NONE]],
        &[],
    );
    assert_eq!(analyse(&m), None);
}

#[test]
fn a_loop_that_may_be_left_by_chance_is_not_an_end_component() {
    // State 0 pays 1 and stays with 0.9, ends with 0.1: every policy ends surely.
    let m = model(
        &[[&[(0.9, 0, 1.0, false), (0.1, 1, 0.0, true)], NONE]],
        &[1],
    );
    assert_eq!(analyse(&m), None);
}

#[test]
fn the_best_chance_of_reaching_the_loop_is_taken() {
    // From 0: `up` reaches the paying loop at 2 with 0.5 (else ends), `right` goes to
    // 1, which reaches it surely. Both are unbounded; 0 takes `right`.
    let m = model(
        &[
            [
                &[(0.5, 2, 0.0, false), (0.5, 3, 0.0, true)],
                &[(1.0, 1, 0.0, false)],
            ],
            [&[(1.0, 2, -5.0, false)], NONE],
            [&[(1.0, 2, 1.0, false)], NONE],
        ],
        &[3],
    );
    let u = analyse(&m).expect("a paying loop");
    assert_eq!(u.states, vec![true, true, true, false]);
    assert_eq!(u.policy[0], Some(1));
    assert!(!u.is_optimal(0, 0));
    assert_eq!(u.policy[1], Some(0));
}

#[test]
fn slipping_near_an_exit_keeps_to_the_safe_moves() {
    // A corridor `S..G` with living reward +1 and slip 0.2: moving right next to the goal
    // risks ending; bumping into the left edge or moving left never does.
    let mut g = Grid::new(&["S..G"]);
    g.step = 1.0;
    g.goal = 1.0;
    g.slip = 0.2;
    let m = g.build();
    let u = analyse(&m).expect("living reward +1 at discount 1");
    assert_eq!(u.states, vec![true, true, true, false]);
    // Next to the goal, up, right and down may slip onto it; only left is safe.
    let left = 3;
    assert_eq!(u.actions[2], 1 << left);
    assert_eq!(u.policy[2], Some(left));
    // Further away every move is safe and pays the same.
    assert_eq!(u.actions[0], 0b1111);
    assert_eq!(u.policy[0], Some(0));
    let sol = value_iteration(&m, 1.0, Sweeps::default());
    assert!(sol.diverged && sol.converged);
    assert_eq!(&sol.v[..3], &[f64::INFINITY; 3]);
    assert_eq!(sol.v[3], 0.0);
}

#[test]
fn bounded_states_keep_their_values_next_to_unbounded_ones() {
    // 0 chooses between a paying loop (1) and a goal worth 10 (2): unbounded. A second
    // start-free region 3 -> goal 4 paying 7 is bounded and keeps its value.
    let m = model(
        &[
            [&[(1.0, 1, 0.0, false)], &[(1.0, 2, 10.0, true)]],
            [&[(1.0, 1, 1.0, false)], NONE],
            [NONE, NONE],
            [&[(1.0, 4, 7.0, true)], NONE],
        ],
        &[2, 4],
    );
    let sol = value_iteration(&m, 1.0, Sweeps::default());
    assert_eq!(sol.v[0], f64::INFINITY);
    assert_eq!(sol.v[3], 7.0);
    assert_eq!(sol.policy[0], Some(0));
    assert!(sol.v.iter().chain(&sol.q).all(|x| !x.is_nan()));
    // `V_k` stays finite and says that it diverges.
    let k = value_iteration(&m, 1.0, Sweeps::exactly(100));
    assert!(k.diverged && k.unbounded.is_none());
    assert_eq!(k.v[1], 100.0);
}

#[test]
fn a_large_goal_reward_is_not_divergence() {
    // `S..G` paying -1 a step and 2e15 for the goal: no loop pays, nothing diverges.
    let mut g = Grid::new(&["S..G"]);
    g.goal = 2e15;
    let m = g.build();
    assert_eq!(analyse(&m), None);
    let sol = value_iteration(&m, 1.0, Sweeps::default());
    assert!(sol.converged && !sol.diverged);
    assert_eq!(sol.v[0], 2e15 - 2.0);
}
