use super::*;
use crate::learn::testkit::{self, Grid, greedy_path};
use crate::limits::DEFAULT_MAX_STATE_SWEEPS;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn value_iteration_on_small_grid() {
    let mdp = testkit::small();
    let sol = value_iteration(&mdp, 0.9, Sweeps::default());
    assert!(sol.converged);
    assert!(close(sol.v[0], 0.9f64.powi(5), 1e-9), "{}", sol.v[0]);
    // The goal and walls are worth 0 and have no action.
    assert_eq!(sol.v[7], 0.0);
    assert_eq!(sol.policy[7], None);
    assert_eq!(sol.policy[3], None);
    assert!(sol.q.iter().all(|q| !q.is_nan()));
    assert!(sol.q[7 * 4..8 * 4].iter().all(|&q| q == f64::NEG_INFINITY));
}

#[test]
fn exactly_k_sweeps_gives_v_k() {
    let mdp = testkit::small();
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(1));
    assert_eq!(sol.iterations, 1);
    // After one sweep only the cell below the goal knows about it.
    assert_eq!(sol.v[11], 1.0);
    assert_eq!(sol.v[0], 0.0);
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(3));
    assert_eq!(sol.iterations, 3);
    assert!(close(sol.v[9], 0.81, 1e-12));
    assert_eq!(sol.v[0], 0.0);
    assert!(!sol.converged);
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(0));
    assert_eq!(sol.iterations, 0);
    assert!(sol.v.iter().all(|&v| v == 0.0));
}

#[test]
fn cliff_optimum_is_the_13_step_edge_path() {
    let mdp = testkit::cliff();
    let sol = value_iteration(&mdp, 1.0, Sweeps::default());
    assert!(sol.converged);
    assert_eq!(sol.v[36], -13.0);
    let path = greedy_path(&mdp, &sol.policy, 100);
    assert_eq!(path.len(), 14, "{path:?}");
    assert_eq!(path[1], 24);
    assert!(path[1..13].iter().all(|&s| s / 12 == 2));
}

#[test]
fn windy_optimum_is_15_steps() {
    let mdp = testkit::windy();
    let sol = value_iteration(&mdp, 1.0, Sweeps::default());
    assert!(sol.converged);
    assert_eq!(sol.v[30], -15.0);
    let ev = evaluate(&mdp, 1.0, Policy::Deterministic(&sol.policy));
    assert_eq!(ev.expected_length, Some(15.0));
    assert_eq!(ev.success, 1.0);
}

fn slippery() -> crate::model::Mdp {
    let mut g = Grid::new(&["S...", ".#.H", "...G"]);
    g.slip = 0.2;
    g.step = -0.04;
    g.goal = 1.0;
    g.discount = 0.9;
    g.build()
}

#[test]
fn policy_iteration_agrees_with_value_iteration() {
    for (mdp, discount) in [
        (testkit::small(), 0.9),
        (testkit::cliff(), 1.0),
        (testkit::windy(), 1.0),
        (slippery(), 0.9),
        (slippery(), 1.0),
    ] {
        let vi = value_iteration(&mdp, discount, Sweeps::default());
        let pi = policy_iteration(&mdp, discount, DEFAULT_MAX_IMPROVEMENTS);
        assert!(
            vi.converged && pi.converged,
            "{discount} {} {} {} {}",
            vi.converged,
            pi.converged,
            pi.iterations,
            pi.residual
        );
        for s in 0..mdp.n_states {
            assert!(
                close(vi.v[s], pi.v[s], 1e-7),
                "{s}: {} {}",
                vi.v[s],
                pi.v[s]
            );
        }
        assert_eq!(vi.policy, pi.policy);
        assert!(pi.residual < 1e-9, "{}", pi.residual);
    }
}

#[test]
fn exact_evaluation_of_the_optimum_is_v_star() {
    for (mdp, discount) in [
        (testkit::cliff(), 1.0),
        (slippery(), 0.9),
        (slippery(), 1.0),
    ] {
        let vi = value_iteration(&mdp, discount, Sweeps::default());
        let ev = evaluate(&mdp, discount, Policy::Deterministic(&vi.policy));
        assert!(ev.converged);
        for s in 0..mdp.n_states {
            let v = ev.values[s].expect("optimal policy is proper");
            assert!(close(v, vi.v[s], 1e-8), "{s}: {v} {}", vi.v[s]);
        }
        let start = ev.expected_return.expect("proper");
        assert!(close(start, vi.v[mdp.initial[0].0], 1e-8));
    }
}

#[test]
fn improper_policy_is_none_not_a_hang() {
    let mdp = testkit::cliff();
    // Always up: bumps the top edge forever at -1 a step.
    let up: Vec<Option<usize>> = (0..mdp.n_states)
        .map(|s| (!mdp.terminal[s]).then_some(0))
        .collect();
    let ev = evaluate(&mdp, 1.0, Policy::Deterministic(&up));
    assert_eq!(ev.expected_return, None);
    assert_eq!(ev.expected_length, None);
    assert_eq!(ev.success, 0.0);
    assert!(ev.values[36].is_none());
    // Discounted, the same policy has a finite value: -1 / (1 - 0.9).
    let ev = evaluate(&mdp, 0.9, Policy::Deterministic(&up));
    assert!(close(ev.expected_return.expect("discounted"), -10.0, 1e-9));
}

#[test]
fn zero_reward_loop_has_value_zero_but_no_length() {
    let mut g = Grid::new(&["S.G"]);
    g.step = 0.0;
    g.goal = 1.0;
    let mdp = g.build();
    let left: Vec<Option<usize>> = (0..3).map(|s| (s != 2).then_some(3)).collect();
    let ev = evaluate(&mdp, 1.0, Policy::Deterministic(&left));
    assert_eq!(ev.expected_return, Some(0.0));
    assert_eq!(ev.expected_length, None);
    assert_eq!(ev.success, 0.0);
}

#[test]
fn stochastic_policy_and_horizon() {
    let mut g = Grid::new(&["SG"]);
    g.episode_limit = Some(2);
    let mdp = g.build();
    let uniform = vec![0.25; mdp.n_states * mdp.n_actions];
    let ev = evaluate(&mdp, 1.0, Policy::Stochastic(&uniform));
    // Right reaches the goal with 1/4 per step: geometric, mean 4 steps.
    assert!(close(ev.expected_length.expect("proper"), 4.0, 1e-12));
    assert!(close(ev.expected_return.expect("proper"), -4.0, 1e-12));
    assert_eq!(ev.success, 1.0);
    let h = ev.within_limit.clone().expect("limit");
    assert!(close(h.success, 1.0 - 0.75 * 0.75, 1e-15));
    assert!(close(h.expected_length, 1.0 + 0.75, 1e-15));
    assert!(close(ev.success_in_episode(), h.success, 0.0));
    // Within two steps the return is -1.75, not the unlimited -4.
    assert!(close(h.expected_return, -1.75, 1e-15));
    assert_eq!(ev.return_in_episode(), Some(h.expected_return));
    g.episode_limit = None;
    let unlimited = evaluate(&g.build(), 1.0, Policy::Stochastic(&uniform));
    assert_eq!(unlimited.return_in_episode(), unlimited.expected_return);
}

#[test]
fn horizon_cuts_the_cliff_path() {
    let mut g = Grid::new(&testkit::CLIFF);
    g.episode_limit = Some(10);
    let mdp = g.build();
    let vi = value_iteration(&mdp, 1.0, Sweeps::default());
    let ev = evaluate(&mdp, 1.0, Policy::Deterministic(&vi.policy));
    assert_eq!(ev.success, 1.0);
    let h = ev.within_limit.expect("limit");
    assert_eq!(h.success, 0.0);
    assert_eq!(h.expected_length, 10.0);
    assert_eq!(success_in_episode(&mdp, &vi.policy), 0.0);
}

#[test]
fn greedy_ties_take_the_first_declared_action() {
    assert_eq!(
        greedy_action(&[1.0, 2.0, 2.0 - 1e-10, 0.0], 0b1111),
        Some(1)
    );
    assert_eq!(
        greedy_action(&[1.0, 2.0 - 1e-10, 2.0, 0.0], 0b1111),
        Some(1)
    );
    assert_eq!(greedy_action(&[5.0, 2.0, 2.0, 3.0], 0b1110), Some(3));
    assert_eq!(greedy_action(&[5.0, 2.0], 0), None);
    assert_eq!(greedy_action(&[f64::NAN, 2.0], 0b11), Some(1));
}

#[test]
fn ties_are_relative_below_magnitude_one() {
    // Absolute at 1 and above: CS188's and Gymnasium's references are read this way.
    assert!(ties(2.0 - 1e-10, 2.0) && !ties(2.0 - 2e-9, 2.0));
    // Relative below: 1e-12 and 0.9e-12 are far apart, equal values still tie.
    assert_eq!(greedy_action(&[0.9e-12, 1e-12], 0b11), Some(1));
    assert_eq!(greedy_action(&[1e-12, 1e-12], 0b11), Some(0));
    assert_eq!(greedy_action(&[0.0, 0.0, -0.0], 0b111), Some(0));
    assert!(ties(f64::INFINITY, f64::INFINITY));
}

#[test]
fn optimal_policy_reaches_a_far_goal_of_tiny_value() {
    // A 41-cell corridor, reward 1 only at the goal, discount 0.5: the start is worth
    // 0.5^39 (2e-12), its actions differ by about 1e-12. The old absolute 1e-9 rule
    // called them all ties and took `up` (declared first), which bumps into the edge
    // forever: success probability 0. The default stopping rule is relative, so the
    // sweeps reach the start (see the next test).
    let mdp = far_corridor(39, 0.5);
    let sol = value_iteration(&mdp, 0.5, Sweeps::default());
    assert!(sol.converged);
    assert!(close(sol.v[0], 0.5f64.powi(39), 1e-20), "{}", sol.v[0]);
    assert!(sol.q[0] < sol.q[1] && sol.q[1] - sol.q[0] < 1e-9);
    assert!(
        sol.policy[..40].iter().all(|&a| a == Some(1)),
        "{:?}",
        sol.policy
    );
    assert_eq!(success_in_episode(&mdp, &sol.policy), 1.0);
    let pi = policy_iteration(&mdp, 0.5, 100);
    assert_eq!(pi.policy, sol.policy);
}

/// `S`, `floor` cells, `G`: reward 1 only on reaching the goal.
fn far_corridor(floor: usize, discount: f64) -> crate::model::Mdp {
    let corridor = format!("S{}G", ".".repeat(floor));
    let map = [corridor.as_str()];
    Grid {
        step: 0.0,
        goal: 1.0,
        discount,
        ..Grid::new(&map)
    }
    .build()
}

#[test]
fn the_stopping_rule_is_relative_so_tiny_values_converge() {
    // The old absolute rule (no change of 1e-10 or more) stopped this corridor after
    // 35 sweeps: the goal's news, worth 0.5^34 < 1e-10 by then, had not reached the
    // start, which was left at exactly 0 with every action tied.
    let mdp = far_corridor(39, 0.5);
    let sol = value_iteration(&mdp, 0.5, Sweeps::default());
    assert!(sol.converged && !sol.underflow);
    assert!(sol.iterations > 40, "{}", sol.iterations);
    for (s, &v) in sol.v[..40].iter().enumerate() {
        let want = 0.5f64.powi(39 - i32::try_from(s).unwrap());
        assert!(
            ((v - want) / want).abs() < 1e-12,
            "V({s}) = {v:e}, not {want:e}"
        );
    }
    // Values of 1 and more are held to the same absolute rule as before.
    let sol = value_iteration(&testkit::cliff(), 1.0, Sweeps::default());
    assert_eq!(sol.v[36], -13.0);
}

#[test]
fn values_that_underflow_are_not_converged() {
    // 1100 cells at discount 0.5: the start is worth 0.5^1100, below the smallest
    // subnormal `f64`, so it stays 0 however many sweeps are made. Claiming
    // convergence would report a policy that never leaves the start.
    let mdp = far_corridor(1100, 0.5);
    let sol = value_iteration(&mdp, 0.5, Sweeps::default());
    assert!(sol.underflow && !sol.converged);
    assert_eq!(sol.v[0], 0.0);
    assert!(sol.iterations < 2000, "{}", sol.iterations);
    // A state worth 0 because no reward is reachable is no underflow.
    let lone = Grid {
        step: 0.0,
        goal: 0.0,
        discount: 0.5,
        ..Grid::new(&["S..G"])
    }
    .build();
    let sol = value_iteration(&lone, 0.5, Sweeps::default());
    assert!(sol.converged && !sol.underflow);
}

#[test]
fn in_place_and_prioritized_reach_the_same_optimum() {
    for (mdp, discount) in [
        (testkit::small(), 0.9),
        (testkit::cliff(), 1.0),
        (testkit::windy(), 1.0),
        (slippery(), 0.9),
        (slippery(), 1.0),
        (holey_lake(12), 0.99),
    ] {
        // Each stops on its own measure of a small change: tight, so all are exact.
        let tight = Sweeps {
            tolerance: 1e-13,
            ..Sweeps::default()
        };
        let sync = value_iteration(&mdp, discount, tight);
        for method in [Method::InPlace, Method::Prioritized] {
            let sol = value_iteration(&mdp, discount, tight.with_method(method));
            assert!(sol.converged, "{method:?}");
            assert_eq!(sol.method, method);
            assert_eq!(sol.policy, sync.policy, "{method:?}");
            for (a, b) in sol.v.iter().zip(&sync.v) {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                    "{method:?}: {a} {b}"
                );
            }
        }
    }
}

#[test]
fn in_place_to_tolerance_starts_below_and_needs_fewer_passes() {
    // An open 30 x 30 grid, -1 a step, noise 0.2, discount 0.99. From 0, neighbours
    // that point at each other look better than the goal and fall by a factor 0.99 a
    // pass; from the lower bound -100 the passes carry the goal's news across.
    let row = ".".repeat(30);
    let mut map = vec![row.clone(); 30];
    map[0].replace_range(0..1, "S");
    map[29].replace_range(29..30, "G");
    let map: Vec<&str> = map.iter().map(String::as_str).collect();
    let mdp = Grid {
        slip: 0.2,
        discount: 0.99,
        ..Grid::new(&map)
    }
    .build();
    let sync = value_iteration(&mdp, 0.99, Sweeps::default());
    let in_place = value_iteration(&mdp, 0.99, Sweeps::default().with_method(Method::InPlace));
    assert!(sync.converged && in_place.converged);
    assert!(
        in_place.iterations * 2 < sync.iterations,
        "{} passes, {} sweeps",
        in_place.iterations,
        sync.iterations
    );
    assert_eq!(in_place.policy, sync.policy);
    for (a, b) in in_place.v.iter().zip(&sync.v) {
        assert!((a - b).abs() < 1e-7, "{a} {b}");
    }
}

#[test]
fn in_place_counts_single_updates_in_cs188s_cycle() {
    // `S..G` in CS188's order: the idle slot, then the cells left to right (one row).
    // Update 4 (the cell next to the goal) is the first to see the goal's reward.
    let mdp = Grid {
        step: 0.0,
        goal: 1.0,
        ..Grid::new(&["S..G"])
    }
    .build();
    let in_place = Sweeps::exactly(3).with_method(Method::InPlace);
    let sol = value_iteration(&mdp, 0.9, in_place);
    assert_eq!((sol.iterations, sol.updates), (3, true));
    assert_eq!(sol.v, [0.0; 4]);
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(4).with_method(Method::InPlace));
    assert_eq!(sol.v, [0.0, 0.0, 1.0, 0.0]);
    // Updates 5 (the goal) and 6 (the idle slot) change nothing, 7 (the start) sees
    // a 0 to its right still, 8 gives the cell next to it 0.9.
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(7).with_method(Method::InPlace));
    assert_eq!(sol.v, [0.0, 0.0, 1.0, 0.0]);
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(8).with_method(Method::InPlace));
    assert_eq!(sol.v, [0.0, 0.9, 1.0, 0.0]);
}

#[test]
fn falling_values_stop_at_the_cap() {
    // Discount 1 and a region with no way out: V falls by 1 a sweep, forever.
    let mdp = Grid::new(&["S#G"]).build();
    let sol = value_iteration(
        &mdp,
        1.0,
        Sweeps {
            tolerance: 1e-10,
            max_sweeps: 500,
            ..Sweeps::default()
        },
    );
    assert!(!sol.converged);
    assert_eq!(sol.iterations, 500);
    assert_eq!(sol.v[0], -500.0);
    let pi = policy_iteration(&mdp, 1.0, 100);
    assert!(!pi.converged);
    assert!(pi.v.iter().all(|v| !v.is_nan()));
}

#[test]
fn million_states_evaluate_without_recursion() {
    let row = ".".repeat(1000);
    let mut map: Vec<String> = vec![row.clone(); 1000];
    map[0].replace_range(0..1, "S");
    map[999].replace_range(999..1000, "G");
    let refs: Vec<&str> = map.iter().map(String::as_str).collect();
    let mdp = Grid::new(&refs).build();
    // Right along each row to the last column, then down: a 1998-step path.
    let policy: Vec<Option<usize>> = (0..mdp.n_states)
        .map(|s| (!mdp.terminal[s]).then_some(if s % 1000 == 999 { 2 } else { 1 }))
        .collect();
    let ev = evaluate(&mdp, 1.0, Policy::Deterministic(&policy));
    assert_eq!(ev.expected_length, Some(1998.0));
    assert_eq!(ev.expected_return, Some(-1998.0));
}

#[test]
fn v_k_policy_takes_cs188s_exact_argmax() {
    // Declared up, right, down, left; CS188's order is north, west, south, east.
    let mdp = testkit::small();
    let n = mdp.n_actions;
    let mut q = vec![0.0; mdp.n_states * n];
    // State 0: right beats up by 1e-12, which the 1e-9 tie rule would call a tie.
    q[1] = 9.999_999_999_994_827;
    q[0] = 9.999_999_999_993_936;
    // State 1: an exact tie of all four: CS188 takes north (up), then west before south.
    q[n + 1] = 1.0;
    q[n] = 1.0;
    q[n + 2] = 1.0;
    q[n + 3] = 1.0;
    // State 2: left and down tie above up and right: west comes before south.
    q[2 * n + 2] = 3.0;
    q[2 * n + 3] = 3.0;
    let policy = cs188_policy(&mdp, &q);
    assert_eq!(policy[0], Some(1));
    assert_eq!(
        greedy_action(&q[..n], mdp.allowed[0]),
        Some(0),
        "the 1e-9 rule"
    );
    assert_eq!(policy[1], Some(0));
    assert_eq!(policy[2], Some(3));
    let sol = value_iteration(&mdp, 0.9, Sweeps::exactly(3));
    assert_eq!(sol.policy, cs188_policy(&mdp, &sol.q));
}

/// The rows of a `size` x `size` map: start top left, goal bottom right, `cell(r, c)`
/// elsewhere.
pub(super) fn square_map(size: usize, cell: impl Fn(usize, usize) -> char) -> Vec<String> {
    (0..size)
        .map(|r| {
            (0..size)
                .map(|c| match (r, c) {
                    (0, 0) => 'S',
                    _ if r == size - 1 && c == size - 1 => 'G',
                    _ => cell(r, c),
                })
                .collect()
        })
        .collect()
}

/// A `size` x `size` slippery lake with holes where `(7r + 13c) mod 29 = 0`, as in the
/// performance benchmark: under its optimal policy most states form one component.
pub(super) fn holey_lake(size: usize) -> crate::model::Mdp {
    let rows = square_map(
        size,
        |r, c| if (7 * r + 13 * c) % 29 == 0 { 'H' } else { '.' },
    );
    let map: Vec<&str> = rows.iter().map(String::as_str).collect();
    let mut g = Grid::new(&map);
    g.slip = 2.0 / 3.0;
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.99;
    g.build()
}

fn largest_component(mdp: &crate::model::Mdp, policy: &[Option<usize>]) -> usize {
    let chain = chain::Chain::build(mdp, Policy::Deterministic(policy));
    let comps = chain::Components::of(&chain);
    comps.iter().map(<[u32]>::len).max().unwrap_or(0)
}

#[test]
fn krylov_start_agrees_with_gauss_seidel_on_a_large_component() {
    let mdp = holey_lake(40);
    let vi = value_iteration(&mdp, 0.99, Sweeps::default());
    assert!(largest_component(&mdp, &vi.policy) >= krylov::KRYLOV_STATES);
    let policy = Policy::Deterministic(&vi.policy);
    let budget = DEFAULT_MAX_STATE_SWEEPS;
    let plain = evaluate::evaluate_with(&mdp, 0.99, policy, budget, usize::MAX);
    let fast = evaluate::evaluate_with(&mdp, 0.99, policy, budget, krylov::KRYLOV_STATES);
    assert!(plain.converged && fast.converged);
    for (a, b) in [
        (plain.expected_return, fast.expected_return),
        (plain.expected_length, fast.expected_length),
        (Some(plain.success), Some(fast.success)),
    ] {
        let (a, b) = (a.expect("defined"), b.expect("defined"));
        assert!(close(a, b, 1e-9 * a.abs().max(1.0)), "{a} vs {b}");
    }
    for (a, b) in plain.values.iter().zip(&fast.values) {
        let (a, b) = (a.expect("defined"), b.expect("defined"));
        assert!(close(a, b, 1e-9), "{a} vs {b}");
    }
}

#[test]
fn krylov_start_needs_a_fraction_of_the_sweeps() {
    // Gauss-Seidel needs thousands of sweeps for the undiscounted length and success on
    // this component; the Krylov start converges within a budget of 300 sweeps.
    let mdp = holey_lake(40);
    let vi = value_iteration(&mdp, 0.99, Sweeps::default());
    let policy = Policy::Deterministic(&vi.policy);
    let budget = 300 * mdp.n_states as u64;
    let plain = evaluate::evaluate_with(&mdp, 0.99, policy, budget, usize::MAX);
    let fast = evaluate::evaluate_with(&mdp, 0.99, policy, budget, krylov::KRYLOV_STATES);
    assert!(!plain.converged);
    assert!(fast.converged);
}

#[test]
fn krylov_on_every_component_agrees_on_the_small_models() {
    // With a Krylov start on every component of two states or more, the exact figures
    // of the hand-built reference models stay those of plain Gauss-Seidel.
    for (mdp, discount) in [
        (testkit::small(), 0.9),
        (testkit::cliff(), 1.0),
        (testkit::windy(), 1.0),
        (slippery(), 0.9),
        (holey_lake(12), 0.99),
    ] {
        let vi = value_iteration(&mdp, discount, Sweeps::default());
        let uniform: Vec<f64> = (0..mdp.n_states * mdp.n_actions)
            .map(|i| {
                if mdp.is_allowed(i / mdp.n_actions, i % mdp.n_actions) {
                    0.25
                } else {
                    0.0
                }
            })
            .collect();
        for policy in [
            Policy::Deterministic(&vi.policy),
            Policy::Stochastic(&uniform),
        ] {
            let budget = DEFAULT_MAX_STATE_SWEEPS;
            let plain = evaluate::evaluate_with(&mdp, discount, policy, budget, usize::MAX);
            let fast = evaluate::evaluate_with(&mdp, discount, policy, budget, 2);
            assert_eq!(plain.converged, fast.converged);
            assert_eq!(
                plain.expected_length.is_some(),
                fast.expected_length.is_some()
            );
            for (a, b) in plain.values.iter().zip(&fast.values) {
                match (a, b) {
                    // Relative: plain Gauss-Seidel stops on a change of 1e-13 of the
                    // values, which on a slow chain (the cliff's random walk, -65105)
                    // leaves an error of a few 1e-10 of them.
                    (Some(a), Some(b)) => {
                        assert!(close(*a, *b, 1e-9 * a.abs().max(1.0)), "{a} vs {b}");
                    }
                    (a, b) => assert_eq!(a, b),
                }
            }
            assert!(close(plain.success, fast.success, 1e-9));
        }
    }
}

#[test]
fn krylov_start_out_of_budget_is_not_converged_and_finite() {
    let mdp = holey_lake(40);
    let vi = value_iteration(&mdp, 0.99, Sweeps::default());
    let policy = Policy::Deterministic(&vi.policy);
    let ev = evaluate_within(&mdp, 0.99, policy, 3 * mdp.n_states as u64);
    assert!(!ev.converged);
    assert!(ev.values.iter().flatten().all(|v| v.is_finite()));
    assert!(ev.success.is_finite());
}

#[test]
fn success_from_a_previous_check_agrees_with_a_fresh_solve() {
    // The good-enough stop rule checks a changing policy again and again, each check
    // starting from the last one's values; each must equal a solve from scratch.
    let mdp = holey_lake(40);
    let vi = value_iteration(&mdp, 0.99, Sweeps::default());
    let mut stuck = vi.policy.clone();
    // Up everywhere in the top row and the left column: zero-reward loops on the walls.
    for s in (0..40).chain((0..40).map(|r| r * 40)) {
        if stuck[s].is_some() {
            stuck[s] = Some(0);
        }
    }
    let mut last = Vec::new();
    for policy in [&vi.policy, &stuck, &vi.policy, &stuck] {
        let fresh = success_in_episode(&mdp, policy);
        let warm = success_in_episode_from(&mdp, policy, &mut last);
        assert!(close(fresh, warm, 1e-9), "{fresh} vs {warm}");
        assert_eq!(last.len(), mdp.n_states);
    }
    assert!(success_in_episode(&mdp, &stuck) < success_in_episode(&mdp, &vi.policy));
}

#[test]
fn the_largest_scaled_change_divides_only_when_needed_and_agrees_bit_for_bit() {
    // Values of every size, signs, zero, subnormal and infinite, as sweeps meet them.
    let mut values = vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0,
        5e-324,
        1e-300,
        -100.0,
    ];
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for _ in 0..2000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        // A random exponent and mantissa: magnitudes from 1e-308 to 1e308.
        let v = f64::from_bits(x & 0x7fef_ffff_ffff_ffff);
        values.push(if x & 1 == 0 { v } else { -v });
        // Near neighbours, whose changes are tiny relative to them.
        values.push(v * (1.0 + 1e-12));
    }
    let mut checked = 0;
    for (i, &new) in values.iter().enumerate() {
        for &old in values.iter().skip(i % 7).step_by(97) {
            for delta in [0.0, 1e-12, 1e-3, 0.5, 1.0, scaled_change(new, old)] {
                let direct = delta.max(scaled_change(new, old));
                let fast = max_scaled_change(delta, new, old);
                assert_eq!(direct.to_bits(), fast.to_bits(), "{delta} {new} {old}");
                checked += 1;
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

#[test]
fn a_small_component_left_once_in_1e8_steps_is_solved_not_swept_out() {
    // Two states that pass the episode back and forth, leaving to the goal once in 1e8
    // steps: Gauss-Seidel shrinks the error by 1 - 2e-8 a sweep, so its million sweeps
    // cannot converge. After its first sweeps the component gets the Krylov start.
    let source = "scenario \"slow loop\"\nstates {\n  a start\n  \
                  a go -> 0.99999999 b, 0.00000001 done\n  b go -> a\n  done goal\n}\n\
                  discount 1\n";
    let loaded = crate::load_str(source, "slow.rlgrid", crate::Limits::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let mdp = &loaded.mdp;
    let policy = [Some(0), Some(0), None];
    let budget = DEFAULT_MAX_STATE_SWEEPS;
    let plain =
        evaluate::evaluate_with(mdp, 1.0, Policy::Deterministic(&policy), budget, usize::MAX);
    assert!(!plain.converged);
    let ev = evaluate_within(mdp, 1.0, Policy::Deterministic(&policy), budget);
    assert!(ev.converged);
    // From `a`: L_a = 1 + (1 - e) L_b and L_b = 1 + L_a, so L_a = (2 - e) / e.
    let e = 1e-8;
    let length = ev.expected_length.expect("the goal is reached");
    assert!(close(length, (2.0 - e) / e, 1e-6 * length), "{length}");
    // The system is as ill-conditioned as the loop is slow: in `f64`,
    // 1 - 0.99999999 = 1.000000005e-8, so the success of the stored numbers is itself
    // 1 - 5e-9.
    assert!(close(ev.success, 1.0, 1e-7), "{}", ev.success);
}
