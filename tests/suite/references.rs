//! The shipped scenarios (`scenarios/*.rlgrid`) against the reference environments they
//! claim to be.
//!
//! Each file is loaded with `rlscript::load_str`, exactly as a user's would be, and its
//! compiled `Mdp` is compared, state by state and action by action, with an independent
//! re-implementation of the reference written here from `/work/shared/references.md`:
//! Gymnasium's `frozen_lake.py` and `cliffwalking.py` `P` construction, Sutton & Barto's
//! windy rules, CS188's `gridworld.py` noise and exit rules, AIMA's 4x3 world and
//! Sutton & Barto's A/B grid. Outcomes are merged by next state on both sides (Gymnasium
//! does not merge, rlscript does) and compared within 1e-12: the probability, the
//! probability-weighted reward and the termination flag.
//!
//! `tests/model.rs` checks the compiler on hand-built scenarios; this file checks that the
//! files users get say what the references say (grid, legend, action order, dynamics,
//! rewards, discount, time limit, start).

use rlscript::internal::model::Mdp;
use rlscript::internal::scenario::Action;
use rlscript::{Limits, Loaded};

const TOL: f64 = 1e-12;

fn load(name: &str) -> Loaded {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    match rlscript::load_str(&source, name, Limits::default()) {
        Ok(loaded) => loaded,
        Err(e) => panic!("{name} does not load:\n{e}"),
    }
}

/// One merged outcome: `(next state, probability, probability * reward, terminated)`.
type Merged = Vec<(usize, f64, f64, bool)>;

/// Merge `(prob, next, reward, terminated)` entries by next state, sorted by next state.
fn merge(entries: impl IntoIterator<Item = (f64, usize, f64, bool)>) -> Merged {
    let mut out: Merged = Vec::new();
    for (p, next, r, done) in entries {
        if p == 0.0 {
            continue;
        }
        match out.iter_mut().find(|e| e.0 == next) {
            Some(e) => {
                assert_eq!(e.3, done, "next state {next} both terminal and not");
                e.1 += p;
                e.2 += p * r;
            }
            None => out.push((next, p, p * r, done)),
        }
    }
    out.sort_by_key(|e| e.0);
    out
}

fn ours(mdp: &Mdp, s: usize, a: usize) -> Merged {
    merge(
        mdp.outcomes(s, a)
            .iter()
            .map(|o| (o.prob, o.next as usize, o.reward, o.terminated)),
    )
}

fn assert_same(what: &str, mdp: &Mdp, s: usize, a: usize, want: &Merged) {
    let got = ours(mdp, s, a);
    let cell = (s / mdp.cols, s % mdp.cols);
    let action = mdp.actions[a].name();
    let same = got.len() == want.len()
        && got.iter().zip(want).all(|(g, w)| {
            g.0 == w.0 && (g.1 - w.1).abs() <= TOL && (g.2 - w.2).abs() <= TOL && g.3 == w.3
        });
    assert!(
        same,
        "{what}: cell {cell:?} action `{action}`\n  rlscript:  {got:?}\n  reference: {want:?}"
    );
}

fn action_names(mdp: &Mdp) -> Vec<&'static str> {
    mdp.actions.iter().map(|a| a.name()).collect()
}

fn assert_initial(what: &str, mdp: &Mdp, want: &[(usize, f64)]) {
    assert_eq!(mdp.initial.len(), want.len(), "{what}: start distribution");
    for (g, w) in mdp.initial.iter().zip(want) {
        assert_eq!(g.0, w.0, "{what}: start state");
        assert!((g.1 - w.1).abs() <= TOL, "{what}: start probability");
    }
}

fn assert_no_actions(what: &str, mdp: &Mdp, s: usize) {
    assert_eq!(mdp.allowed[s], 0, "{what}: state {s} allows actions");
    for a in 0..mdp.n_actions {
        assert!(
            mdp.outcomes(s, a).is_empty(),
            "{what}: state {s} has outcomes"
        );
    }
}

fn clip(v: i64, n: usize) -> usize {
    usize::try_from(v.clamp(0, i64::try_from(n).unwrap() - 1)).unwrap()
}

// ---------------------------------------------------------------------------------------
// Gymnasium FrozenLake: `frozen_lake.py`, `FrozenLakeEnv.__init__`.

const MAP_4X4: [&str; 4] = ["SFFF", "FHFH", "FFFH", "HFFG"];
const MAP_8X8: [&str; 8] = [
    "SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF", "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG",
];

/// `P[s][a]` as Gymnasium builds it (success_rate 1/3, reward_schedule (1, 0, 0)).
fn gymnasium_frozen_lake(desc: &[&str], row: usize, col: usize, a: usize) -> Merged {
    let (nrow, ncol) = (desc.len(), desc[0].len());
    let letter = |r: usize, c: usize| desc[r].as_bytes()[c];
    // LEFT = 0, DOWN = 1, RIGHT = 2, UP = 3.
    let inc = |r: usize, c: usize, a: usize| match a {
        0 => (r, c.saturating_sub(1)),
        1 => ((r + 1).min(nrow - 1), c),
        2 => (r, (c + 1).min(ncol - 1)),
        _ => (r.saturating_sub(1), c),
    };
    let update = |b: usize| {
        let (nr, nc) = inc(row, col, b);
        let new_letter = letter(nr, nc);
        let reward = if new_letter == b'G' { 1.0 } else { 0.0 };
        (
            nr * ncol + nc,
            reward,
            new_letter == b'G' || new_letter == b'H',
        )
    };
    let success_rate = 1.0 / 3.0;
    merge([(a + 3) % 4, a, (a + 1) % 4].into_iter().map(|b| {
        let p = if b == a {
            success_rate
        } else {
            (1.0 - success_rate) / 2.0
        };
        let (next, reward, terminated) = update(b);
        (p, next, reward, terminated)
    }))
}

fn check_frozen_lake(file: &str, desc: &[&str], limit: u64) {
    let Loaded { mdp, .. } = load(file);
    let (nrow, ncol) = (desc.len(), desc[0].len());
    assert_eq!((mdp.rows, mdp.cols), (nrow, ncol), "{file}: shape");
    assert_eq!(
        action_names(&mdp),
        ["left", "down", "right", "up"],
        "{file}"
    );
    assert_eq!(mdp.episode_limit, Some(limit), "{file}: time limit");
    let starts: Vec<usize> = (0..nrow * ncol)
        .filter(|&s| desc[s / ncol].as_bytes()[s % ncol] == b'S')
        .collect();
    let p = 1.0 / starts.len() as f64;
    assert_initial(
        file,
        &mdp,
        &starts.iter().map(|&s| (s, p)).collect::<Vec<_>>(),
    );
    for s in 0..nrow * ncol {
        let (row, col) = (s / ncol, s % ncol);
        assert!(!mdp.wall[s], "{file}: FrozenLake has no walls");
        let letter = desc[row].as_bytes()[col];
        if letter == b'G' || letter == b'H' {
            // Gymnasium: (1.0, s, 0, True); rlscript: terminal, never acted in.
            assert!(mdp.terminal[s], "{file}: {row},{col} is terminal");
            assert_no_actions(file, &mdp, s);
            continue;
        }
        for a in 0..4 {
            assert_same(file, &mdp, s, a, &gymnasium_frozen_lake(desc, row, col, a));
        }
    }
}

#[test]
fn frozen_lake_4x4_is_gymnasium_frozen_lake_v1() {
    check_frozen_lake("frozen_lake_4x4.rlgrid", &MAP_4X4, 100);
}

#[test]
fn frozen_lake_8x8_is_gymnasium_frozen_lake_8x8_v1() {
    check_frozen_lake("frozen_lake_8x8.rlgrid", &MAP_8X8, 200);
}

// ---------------------------------------------------------------------------------------
// Gymnasium CliffWalking: `cliffwalking.py`, `_calculate_transition_prob`.

#[test]
fn cliff_walking_is_gymnasium_cliff_walking_v1() {
    let Loaded { mdp, .. } = load("cliff_walking.rlgrid");
    let (nrow, ncol) = (4, 12);
    assert_eq!((mdp.rows, mdp.cols), (nrow, ncol));
    assert_eq!(action_names(&mdp), ["up", "right", "down", "left"]);
    assert_eq!(mdp.episode_limit, None);
    assert!((mdp.discount - 1.0).abs() <= TOL);
    let start = 3 * ncol;
    let terminal = 3 * ncol + 11;
    assert_initial("cliff", &mdp, &[(start, 1.0)]);
    let cliff = |r: usize, c: usize| r == 3 && (1..=10).contains(&c);
    // UP = 0, RIGHT = 1, DOWN = 2, LEFT = 3.
    let deltas: [(i64, i64); 4] = [(-1, 0), (0, 1), (1, 0), (0, -1)];
    for s in 0..nrow * ncol {
        let (row, col) = (s / ncol, s % ncol);
        if s == terminal {
            assert!(mdp.terminal[s]);
            assert_no_actions("cliff", &mdp, s);
            continue;
        }
        for (a, (dr, dc)) in deltas.iter().enumerate() {
            let nr = clip(i64::try_from(row).unwrap() + dr, nrow);
            let nc = clip(i64::try_from(col).unwrap() + dc, ncol);
            let want = if cliff(nr, nc) {
                (1.0, start, -100.0, false)
            } else {
                let next = nr * ncol + nc;
                (1.0, next, -1.0, next == terminal)
            };
            assert_same("cliff", &mdp, s, a, &merge([want]));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Sutton & Barto, Example 6.5 and Exercises 6.9 and 6.10.

const WIND: [i64; 10] = [0, 0, 0, 1, 1, 1, 2, 2, 1, 0];

/// The book's rules: the upward wind of the column being left is added to the move, the
/// result clipped once; -1 per step; in windy columns a stochastic wind is w - 1, w, w + 1.
fn windy_reference(row: usize, col: usize, delta: (i64, i64), stochastic: bool) -> Merged {
    let w = WIND[col];
    let gusts: Vec<(i64, f64)> = if stochastic && w != 0 {
        vec![(w - 1, 1.0 / 3.0), (w, 1.0 / 3.0), (w + 1, 1.0 / 3.0)]
    } else {
        vec![(w, 1.0)]
    };
    let goal = 3 * 10 + 7;
    merge(gusts.into_iter().map(|(g, p)| {
        let nr = clip(i64::try_from(row).unwrap() + delta.0 - g, 7);
        let nc = clip(i64::try_from(col).unwrap() + delta.1, 10);
        let next = nr * 10 + nc;
        (p, next, -1.0, next == goal)
    }))
}

fn check_windy(file: &str, moves: &[(&str, (i64, i64))], stochastic: bool) {
    let Loaded { mdp, .. } = load(file);
    assert_eq!((mdp.rows, mdp.cols), (7, 10), "{file}");
    let names: Vec<&str> = moves.iter().map(|m| m.0).collect();
    assert_eq!(action_names(&mdp), names, "{file}");
    assert!((mdp.discount - 1.0).abs() <= TOL, "{file}: undiscounted");
    assert_initial(file, &mdp, &[(30, 1.0)]);
    for s in 0..70 {
        if s == 37 {
            assert!(mdp.terminal[s], "{file}: the goal is terminal");
            assert_no_actions(file, &mdp, s);
            continue;
        }
        for (a, (_, delta)) in moves.iter().enumerate() {
            assert_same(
                file,
                &mdp,
                s,
                a,
                &windy_reference(s / 10, s % 10, *delta, stochastic),
            );
        }
    }
}

const COMPASS: [(&str, (i64, i64)); 4] = [
    ("up", (-1, 0)),
    ("right", (0, 1)),
    ("down", (1, 0)),
    ("left", (0, -1)),
];
const KING: [(&str, (i64, i64)); 8] = [
    ("up", (-1, 0)),
    ("up-right", (-1, 1)),
    ("right", (0, 1)),
    ("down-right", (1, 1)),
    ("down", (1, 0)),
    ("down-left", (1, -1)),
    ("left", (0, -1)),
    ("up-left", (-1, -1)),
];

#[test]
fn windy_gridworld_is_example_6_5() {
    check_windy("windy_gridworld.rlgrid", &COMPASS, false);
}

#[test]
fn windy_kings_moves_is_exercise_6_9() {
    check_windy("windy_kings_moves.rlgrid", &KING, false);
}

#[test]
fn windy_stochastic_is_exercise_6_10() {
    check_windy("windy_stochastic.rlgrid", &KING, true);
}

// ---------------------------------------------------------------------------------------
// Berkeley CS188 `gridworld.py`: `getTransitionStatesAndProbs` and `getReward`.

#[derive(Clone, Copy, PartialEq)]
enum Cs {
    Empty,
    Wall,
    Start,
    Exit(f64),
}

const BOOK: [[Cs; 4]; 3] = {
    use Cs::{Empty as E, Exit as X, Start as S, Wall as W};
    [[E, E, E, X(1.0)], [E, W, E, X(-1.0)], [S, E, E, E]]
};

const BRIDGE: [[Cs; 7]; 3] = {
    use Cs::{Empty as E, Exit as X, Start as S, Wall as W};
    [
        [W, X(-100.0), X(-100.0), X(-100.0), X(-100.0), X(-100.0), W],
        [X(1.0), S, E, E, E, E, X(10.0)],
        [W, X(-100.0), X(-100.0), X(-100.0), X(-100.0), X(-100.0), W],
    ]
};

/// `(next, prob, reward)`; `None` as next is CS188's TERMINAL_STATE.
type Cs188Successor = (Option<(usize, usize)>, f64, f64);

/// CS188 in its own coordinates: `grid[x][y]`, x from the left, y from the bottom.
/// `None` as next state is CS188's TERMINAL_STATE (rlscript: stay, terminated).
fn cs188_successors(
    layout: &[&[Cs]],
    noise: f64,
    living: f64,
    x: usize,
    y: usize,
    action: &str,
) -> Vec<Cs188Successor> {
    let (height, width) = (layout.len(), layout[0].len());
    let cell = |x: usize, y: usize| layout[height - 1 - y][x];
    if let Cs::Exit(reward) = cell(x, y) {
        assert_eq!(action, "exit");
        return vec![(None, 1.0, reward)];
    }
    let allowed = |y: i64, x: i64| {
        y >= 0
            && x >= 0
            && (y as usize) < height
            && (x as usize) < width
            && cell(x as usize, y as usize) != Cs::Wall
    };
    let (xi, yi) = (x as i64, y as i64);
    let state = |nx: i64, ny: i64| {
        if allowed(ny, nx) {
            (nx as usize, ny as usize)
        } else {
            (x, y)
        }
    };
    let north = state(xi, yi + 1);
    let south = state(xi, yi - 1);
    let west = state(xi - 1, yi);
    let east = state(xi + 1, yi);
    let mut successors = Vec::new();
    if action == "north" || action == "south" {
        successors.push((if action == "north" { north } else { south }, 1.0 - noise));
        successors.push((west, noise / 2.0));
        successors.push((east, noise / 2.0));
    } else {
        successors.push((if action == "west" { west } else { east }, 1.0 - noise));
        successors.push((north, noise / 2.0));
        successors.push((south, noise / 2.0));
    }
    // getReward(state, action, nextState): the living reward for a non-exit cell.
    successors
        .into_iter()
        .map(|(s, p)| (Some(s), p, living))
        .collect()
}

fn check_cs188(file: &str, layout: &[&[Cs]]) {
    let Loaded { mdp, .. } = load(file);
    let (height, width) = (layout.len(), layout[0].len());
    assert_eq!((mdp.rows, mdp.cols), (height, width), "{file}");
    assert_eq!(
        action_names(&mdp),
        ["up", "right", "down", "left", "exit"],
        "{file}"
    );
    assert!((mdp.discount - 0.9).abs() <= TOL, "{file}: discount 0.9");
    let start: Vec<usize> = (0..height * width)
        .filter(|&s| layout[s / width][s % width] == Cs::Start)
        .collect();
    assert_initial(file, &mdp, &[(start[0], 1.0)]);
    let names = ["north", "east", "south", "west"];
    for s in 0..height * width {
        let (row, col) = (s / width, s % width);
        let (x, y) = (col, height - 1 - row);
        let to_state = |next: Option<(usize, usize)>| {
            next.map_or(s, |(nx, ny)| (height - 1 - ny) * width + nx)
        };
        match layout[row][col] {
            Cs::Wall => {
                assert!(mdp.wall[s], "{file}: wall at {row},{col}");
                assert_no_actions(file, &mdp, s);
            }
            Cs::Exit(_) => {
                assert_eq!(
                    mdp.allowed[s],
                    1 << 4,
                    "{file}: only `exit` on an exit cell"
                );
                let want = merge(
                    cs188_successors(layout, 0.2, 0.0, x, y, "exit")
                        .into_iter()
                        .map(|(n, p, r)| (p, to_state(n), r, n.is_none())),
                );
                assert_same(file, &mdp, s, 4, &want);
            }
            Cs::Empty | Cs::Start => {
                assert_eq!(mdp.allowed[s], 0b1111, "{file}: no `exit` off an exit cell");
                for (a, name) in names.iter().enumerate() {
                    let want = merge(
                        cs188_successors(layout, 0.2, 0.0, x, y, name)
                            .into_iter()
                            .map(|(n, p, r)| (p, to_state(n), r, n.is_none())),
                    );
                    assert_same(file, &mdp, s, a, &want);
                }
            }
        }
    }
}

#[test]
fn book_grid_is_cs188_book_grid() {
    let rows: Vec<&[Cs]> = BOOK.iter().map(|r| r.as_slice()).collect();
    check_cs188("book_grid.rlgrid", &rows);
}

#[test]
fn bridge_grid_is_cs188_bridge_grid() {
    let rows: Vec<&[Cs]> = BRIDGE.iter().map(|r| r.as_slice()).collect();
    check_cs188("bridge_grid.rlgrid", &rows);
}

// ---------------------------------------------------------------------------------------
// Russell & Norvig, the 4x3 world.

#[test]
fn aima_4x3_is_the_books_world() {
    let Loaded { mdp, .. } = load("aima_4x3.rlgrid");
    assert_eq!((mdp.rows, mdp.cols), (3, 4));
    assert!((mdp.discount - 1.0).abs() <= TOL);
    // The book's (x, y) with y from the bottom, as (row, col) from the top.
    let at = |x: usize, y: usize| (3 - y) * 4 + (x - 1);
    let wall = at(2, 2);
    let terminals = [(at(4, 3), 1.0), (at(4, 2), -1.0)];
    assert_initial("aima", &mdp, &[(at(1, 1), 1.0)]);
    let deltas: [(i64, i64); 4] = [(-1, 0), (0, 1), (1, 0), (0, -1)];
    let names: Vec<&str> = mdp.actions.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["up", "right", "down", "left"]);
    let go = |s: usize, (dr, dc): (i64, i64)| {
        let (r, c) = (
            i64::try_from(s / 4).unwrap() + dr,
            i64::try_from(s % 4).unwrap() + dc,
        );
        if !(0..3).contains(&r) || !(0..4).contains(&c) {
            return s;
        }
        let t = usize::try_from(r * 4 + c).unwrap();
        if t == wall { s } else { t }
    };
    for s in 0..12 {
        if s == wall {
            assert!(mdp.wall[s]);
            assert_no_actions("aima", &mdp, s);
            continue;
        }
        if terminals.iter().any(|t| t.0 == s) {
            assert!(mdp.terminal[s]);
            assert_no_actions("aima", &mdp, s);
            continue;
        }
        for (a, &(dr, dc)) in deltas.iter().enumerate() {
            // Intended 0.8; the perpendiculars (dc, -dr) and (-dc, dr) 0.1 each.
            let want = merge([((dr, dc), 0.8), ((dc, -dr), 0.1), ((-dc, dr), 0.1)].map(
                |(d, p)| {
                    let t = go(s, d);
                    let terminal = terminals.iter().find(|x| x.0 == t);
                    (
                        p,
                        t,
                        -0.04 + terminal.map_or(0.0, |x| x.1),
                        terminal.is_some(),
                    )
                },
            ));
            assert_same("aima", &mdp, s, a, &want);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Sutton & Barto, Example 3.5.

#[test]
fn ab_grid_is_example_3_5() {
    let Loaded { mdp, warnings, .. } = load("sutton_barto_ab_grid.rlgrid");
    assert_eq!((mdp.rows, mdp.cols), (5, 5));
    assert!((mdp.discount - 0.9).abs() <= TOL);
    // A continuing task (discount below 1, an episode limit): no warning that episodes never end.
    let codes: Vec<&str> = warnings.items.iter().map(|d| d.code).collect();
    assert!(codes.is_empty(), "{codes:?}");
    assert_initial("ab", &mdp, &(0..25).map(|s| (s, 0.04)).collect::<Vec<_>>());
    assert_eq!(
        mdp.actions,
        [Action::Up, Action::Right, Action::Down, Action::Left]
    );
    let deltas: [(i64, i64); 4] = [(-1, 0), (0, 1), (1, 0), (0, -1)];
    for s in 0..25 {
        assert!(!mdp.terminal[s] && !mdp.wall[s]);
        for (a, &(dr, dc)) in deltas.iter().enumerate() {
            let (r, c) = (
                i64::try_from(s / 5).unwrap() + dr,
                i64::try_from(s % 5).unwrap() + dc,
            );
            let want = match s {
                1 => (1.0, 21, 10.0, false),
                3 => (1.0, 13, 5.0, false),
                _ if !(0..5).contains(&r) || !(0..5).contains(&c) => (1.0, s, -1.0, false),
                _ => (1.0, usize::try_from(r * 5 + c).unwrap(), 0.0, false),
            };
            assert_same("ab", &mdp, s, a, &merge([want]));
        }
    }
}

// ---------------------------------------------------------------------------------------
// The books' published values, by value iteration on the loaded model.

/// `sweeps` synchronous Bellman optimality sweeps from V = 0 (CS188's V_k), or until the
/// change is below 1e-12.
fn values(mdp: &Mdp, sweeps: usize) -> Vec<f64> {
    let mut v = vec![0.0; mdp.n_states];
    for _ in 0..sweeps {
        let next: Vec<f64> = (0..mdp.n_states)
            .map(|s| {
                mdp.allowed_actions(s)
                    .map(|a| {
                        mdp.outcomes(s, a)
                            .iter()
                            .map(|o| {
                                let future = if o.terminated {
                                    0.0
                                } else {
                                    v[o.next as usize]
                                };
                                o.prob * (o.reward + mdp.discount * future)
                            })
                            .sum::<f64>()
                    })
                    .fold(None, |m: Option<f64>, q| Some(m.map_or(q, |m| m.max(q))))
                    .unwrap_or(0.0)
            })
            .collect();
        let delta = next
            .iter()
            .zip(&v)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        v = next;
        if delta < 1e-12 {
            break;
        }
    }
    v
}

fn assert_values(file: &str, sweeps: usize, want: &[((usize, usize), f64, f64)]) {
    let Loaded { mdp, .. } = load(file);
    let v = values(&mdp, sweeps);
    for &((row, col), value, tol) in want {
        let got = v[row * mdp.cols + col];
        assert!(
            (got - value).abs() <= tol,
            "{file}: V({row}, {col}) = {got}, the reference says {value}"
        );
    }
}

#[test]
fn the_books_values() {
    // AIMA 3rd ed. Figure 17.3.
    let aima = [
        ((0, 0), 0.812),
        ((0, 1), 0.868),
        ((0, 2), 0.918),
        ((1, 0), 0.762),
        ((1, 2), 0.660),
        ((2, 0), 0.705),
        ((2, 1), 0.655),
        ((2, 2), 0.611),
        ((2, 3), 0.388),
    ];
    let aima: Vec<_> = aima.iter().map(|&(c, v)| (c, v, 0.0005)).collect();
    assert_values("aima_4x3.rlgrid", 100_000, &aima);
    // Sutton & Barto Figure 3.5 (one decimal).
    let ab = [
        ((0, 1), 24.4),
        ((0, 3), 19.4),
        ((0, 0), 22.0),
        ((4, 4), 11.7),
    ];
    let ab: Vec<_> = ab.iter().map(|&(c, v)| (c, v, 0.05)).collect();
    assert_values("sutton_barto_ab_grid.rlgrid", 100_000, &ab);
    // CS188 `gridworld.py -a value -i 100` on BookGrid (two decimals).
    let book = [
        ((0, 0), 0.64),
        ((0, 2), 0.85),
        ((2, 0), 0.49),
        ((2, 3), 0.28),
    ];
    let book: Vec<_> = book.iter().map(|&(c, v)| (c, v, 0.005)).collect();
    assert_values("book_grid.rlgrid", 100, &book);
    // Shortest episodes: cliff 13 steps, windy 15, king's moves 7.
    assert_values("cliff_walking.rlgrid", 1000, &[((3, 0), -13.0, 1e-9)]);
    assert_values("windy_gridworld.rlgrid", 1000, &[((3, 0), -15.0, 1e-9)]);
    assert_values("windy_kings_moves.rlgrid", 1000, &[((3, 0), -7.0, 1e-9)]);
    // Exercise 6.10 by an independent value iteration (Python, from the rules above).
    assert_values(
        "windy_stochastic.rlgrid",
        100_000,
        &[((3, 0), -10.964_609, 1e-5)],
    );
    // BridgeGrid with noise: west pays 0.8 * 0.9 * 1 + 0.2 * 0.9 * -100.
    assert_values("bridge_grid.rlgrid", 100, &[((1, 1), -17.28, 1e-9)]);
}
