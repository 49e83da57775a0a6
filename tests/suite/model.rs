//! `model::compile` against the reference environments, rebuilt independently here
//! from their own source (Gymnasium's `frozen_lake.py` and `cliffwalking.py`, CS188's
//! `gridworld.py`) and from the books' published values.

use rlscript::internal::model::{Mdp, Outcome, compile};
use rlscript::internal::scenario::{
    Action, Cell, Declared, Dynamics, EntryReward, Reward, Scenario, Slip, SourceSpans,
    StartDistribution, Tile, TileKind, Wind,
};

// ---------------------------------------------------------------------------------------
// Building scenarios by hand (the parser lands separately).

/// A scenario from grid rows and a legend. Rows with spaces are split on whitespace,
/// others into single characters. The start is uniform over `Start` tiles.
struct Build {
    scenario: Scenario,
}

fn tile(symbol: &str, kind: TileKind, entry: EntryReward) -> Tile {
    Tile {
        symbol: symbol.to_string(),
        kind,
        entry,
    }
}

fn floor(symbol: &str) -> Tile {
    tile(symbol, TileKind::Floor, EntryReward::Step)
}

fn exit(symbol: &str, reward: f64) -> Tile {
    tile(
        symbol,
        TileKind::Exit {
            reward: Reward::Constant(reward),
            success: reward > 0.0,
        },
        EntryReward::Step,
    )
}

fn deterministic() -> Dynamics {
    slips(&[(Slip::Forward, 1.0)], Declared::Deterministic)
}

fn slips(table: &[(Slip, f64)], declared: Declared) -> Dynamics {
    Dynamics {
        slips: table.to_vec(),
        stay_probability: 0.0,
        wind: None,
        declared,
    }
}

/// CS188 noise: intended `1 - noise`, each perpendicular `noise / 2`.
fn noisy(noise: f64) -> Dynamics {
    let side = noise / 2.0;
    slips(
        &[
            (Slip::Forward, 1.0 - noise),
            (Slip::Left, side),
            (Slip::Right, side),
        ],
        Declared::Noise(noise),
    )
}

/// FrozenLake's slippery ice: each of intended and perpendicular 1/3.
fn slippery_ice() -> Dynamics {
    let third = 1.0 / 3.0;
    slips(
        &[
            (Slip::Forward, third),
            (Slip::Left, third),
            (Slip::Right, third),
        ],
        Declared::Slippery {
            success_rate: third,
        },
    )
}

const UDRL: [Action; 4] = [Action::Up, Action::Right, Action::Down, Action::Left];

impl Build {
    fn new(grid: &[&str], legend: Vec<Tile>) -> Build {
        let mut cells = Vec::new();
        let mut cols = 0;
        for row in grid {
            let tokens: Vec<String> = if row.contains(' ') {
                row.split_whitespace().map(str::to_string).collect()
            } else {
                row.chars().map(|c| c.to_string()).collect()
            };
            cols = tokens.len();
            for t in tokens {
                let i = legend
                    .iter()
                    .position(|tile| tile.symbol == t)
                    .unwrap_or_else(|| panic!("no legend entry for {t:?}"));
                cells.push(i);
            }
        }
        let rows = grid.len();
        let starts: Vec<Cell> = (0..rows * cols)
            .filter(|&s| legend[cells[s]].kind == TileKind::Start)
            .map(|s| Cell {
                row: s / cols,
                col: s % cols,
            })
            .collect();
        let p = 1.0 / starts.len().max(1) as f64;
        Build {
            scenario: Scenario {
                name: "test".to_string(),
                description: None,
                rows,
                cols,
                tiles: legend,
                cells,
                start: StartDistribution(starts.into_iter().map(|c| (c, p)).collect()),
                actions: UDRL.to_vec(),
                step_reward: Reward::Constant(0.0),
                bump_reward: None,
                dynamics: deterministic(),
                discount: 1.0,
                episode_limit: None,
                sweep_windows: Default::default(),
                learners: Vec::new(),
                expectations: Vec::new(),
                skipped: Vec::new(),
                spans: SourceSpans::default(),
                coords: Default::default(),
                earlier: Vec::new(),
                explicit: None,
            },
        }
    }

    fn actions(mut self, actions: &[Action]) -> Build {
        self.scenario.actions = actions.to_vec();
        self
    }

    fn step(mut self, reward: f64) -> Build {
        self.scenario.step_reward = Reward::Constant(reward);
        self
    }

    fn step_reward(mut self, reward: Reward) -> Build {
        self.scenario.step_reward = reward;
        self
    }

    fn bump(mut self, reward: f64) -> Build {
        self.scenario.bump_reward = Some(Reward::Constant(reward));
        self
    }

    fn dynamics(mut self, dynamics: Dynamics) -> Build {
        self.scenario.dynamics = dynamics;
        self
    }

    fn discount(mut self, discount: f64) -> Build {
        self.scenario.discount = discount;
        self
    }

    fn done(self) -> Scenario {
        self.scenario
    }
}

/// Compile and check the invariants every model must hold.
fn compiled(scenario: &Scenario) -> Mdp {
    let mdp = compile(scenario);
    check_invariants(&mdp);
    mdp
}

fn check_invariants(mdp: &Mdp) {
    assert_eq!(mdp.n_states, mdp.rows * mdp.cols);
    assert_eq!(mdp.offsets.len(), mdp.n_states * mdp.n_actions + 1);
    assert_eq!(*mdp.offsets.last().unwrap() as usize, mdp.outcomes.len());
    for s in 0..mdp.n_states {
        if mdp.wall[s] || mdp.terminal[s] {
            assert_eq!(mdp.allowed[s], 0, "state {s} allows actions");
        }
        for a in 0..mdp.n_actions {
            let outcomes = mdp.outcomes(s, a);
            if !mdp.is_allowed(s, a) {
                assert!(outcomes.is_empty(), "disallowed ({s}, {a}) has outcomes");
                continue;
            }
            assert!(!outcomes.is_empty(), "allowed ({s}, {a}) has no outcomes");
            let total: f64 = outcomes.iter().map(|o| o.prob).sum();
            assert!((total - 1.0).abs() < 1e-12, "({s}, {a}) sums to {total}");
            let mut cum = 0.0;
            for (i, o) in outcomes.iter().enumerate() {
                assert!(o.prob > 0.0);
                cum += o.prob;
                assert!((o.cum - cum).abs() < 1e-12);
                assert!((o.next as usize) < mdp.n_states);
                assert!(!mdp.wall[o.next as usize], "({s}, {a}) enters a wall");
                if o.reward_dist == Outcome::CONSTANT_REWARD {
                    continue;
                }
                let dist = &mdp.reward_dists[o.reward_dist as usize];
                assert_eq!(o.reward, dist.mean());
                let _ = i;
            }
            assert_eq!(outcomes.last().unwrap().cum, 1.0);
            for pair in outcomes.to_vec().windows(2) {
                let key = |o: &Outcome| (o.next, o.terminated);
                assert!(key(&pair[0]) <= key(&pair[1]), "({s}, {a}) not sorted");
                let same = pair[0].next == pair[1].next
                    && pair[0].terminated == pair[1].terminated
                    && pair[0].reward.to_bits() == pair[1].reward.to_bits()
                    && pair[0].reward_dist == pair[1].reward_dist
                    && pair[0].success == pair[1].success;
                assert!(!same, "({s}, {a}) not merged");
                if key(&pair[0]) == key(&pair[1]) {
                    assert!(pair[0].reward <= pair[1].reward);
                }
            }
        }
    }
    let total: f64 = mdp.initial.iter().map(|&(_, p)| p).sum();
    assert!((total - 1.0).abs() < 1e-12);
    assert!(mdp.initial.windows(2).all(|w| w[0].0 < w[1].0));
}

/// `(next, prob, reward, terminated)` summed by (next, reward, terminated) and sorted.
/// Zero-probability entries (CS188 lists them with noise 0) are dropped.
type Summed = Vec<(usize, f64, f64, bool)>;

fn sum_by_next(entries: impl IntoIterator<Item = (f64, usize, f64, bool)>) -> Summed {
    let mut out: Summed = Vec::new();
    for (p, next, r, t) in entries.into_iter().filter(|e| e.0 > 0.0) {
        match out.iter_mut().find(|e| (e.0, e.2, e.3) == (next, r, t)) {
            Some(e) => e.1 += p,
            None => out.push((next, p, r, t)),
        }
    }
    out.sort_by(|x, y| (x.0, x.3).cmp(&(y.0, y.3)).then(x.2.total_cmp(&y.2)));
    out
}

fn ours(mdp: &Mdp, s: usize, a: usize) -> Summed {
    sum_by_next(
        mdp.outcomes(s, a)
            .iter()
            .map(|o| (o.prob, o.next as usize, o.reward, o.terminated)),
    )
}

fn assert_same(label: &str, s: usize, a: usize, got: &Summed, want: &Summed) {
    assert_eq!(
        got.len(),
        want.len(),
        "{label} ({s}, {a}): {got:?} vs {want:?}"
    );
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.0, w.0, "{label} ({s}, {a}): {got:?} vs {want:?}");
        assert!(
            (g.1 - w.1).abs() < 1e-12,
            "{label} ({s}, {a}): {got:?} vs {want:?}"
        );
        assert_eq!(
            (g.2, g.3),
            (w.2, w.3),
            "{label} ({s}, {a}): {got:?} vs {want:?}"
        );
    }
}

/// The outcomes of `action` from `(row, col)` as `((row, col), prob, reward, terminated)`.
fn from(mdp: &Mdp, row: usize, col: usize, action: usize) -> Vec<((usize, usize), f64, f64, bool)> {
    mdp.outcomes(row * mdp.cols + col, action)
        .iter()
        .map(|o| {
            let n = o.next as usize;
            ((n / mdp.cols, n % mdp.cols), o.prob, o.reward, o.terminated)
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// Value iteration to convergence (a test oracle, independent of `plan`).
fn optimal_values(mdp: &Mdp) -> Vec<f64> {
    let mut v = vec![0.0; mdp.n_states];
    for _ in 0..100_000 {
        let mut delta: f64 = 0.0;
        for s in 0..mdp.n_states {
            let best = mdp
                .allowed_actions(s)
                .map(|a| q_value(mdp, &v, s, a))
                .fold(f64::NEG_INFINITY, f64::max);
            if best.is_finite() {
                delta = delta.max((best - v[s]).abs());
                v[s] = best;
            }
        }
        if delta < 1e-12 {
            break;
        }
    }
    v
}

fn q_value(mdp: &Mdp, v: &[f64], s: usize, a: usize) -> f64 {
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
        .sum()
}

/// The values of the uniformly random policy.
fn random_policy_values(mdp: &Mdp) -> Vec<f64> {
    let mut v = vec![0.0; mdp.n_states];
    for _ in 0..100_000 {
        let mut delta: f64 = 0.0;
        for s in 0..mdp.n_states {
            let allowed: Vec<usize> = mdp.allowed_actions(s).collect();
            if allowed.is_empty() {
                continue;
            }
            let new =
                allowed.iter().map(|&a| q_value(mdp, &v, s, a)).sum::<f64>() / allowed.len() as f64;
            delta = delta.max((new - v[s]).abs());
            v[s] = new;
        }
        if delta < 1e-12 {
            break;
        }
    }
    v
}

// ---------------------------------------------------------------------------------------
// Gymnasium FrozenLake

const FROZEN_4X4: [&str; 4] = ["SFFF", "FHFH", "FFFH", "HFFG"];
const FROZEN_8X8: [&str; 8] = [
    "SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF", "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG",
];

fn frozen_lake(map: &[&str], slippery: bool) -> Scenario {
    let legend = vec![
        tile("S", TileKind::Start, EntryReward::Step),
        floor("F"),
        tile("H", TileKind::Hole, EntryReward::Step),
        tile(
            "G",
            TileKind::Goal,
            EntryReward::Instead(Reward::Constant(1.0)),
        ),
    ];
    let dynamics = if slippery {
        slippery_ice()
    } else {
        deterministic()
    };
    Build::new(map, legend)
        .actions(&[Action::Left, Action::Down, Action::Right, Action::Up])
        .dynamics(dynamics)
        .done()
}

/// Gymnasium's `FrozenLakeEnv.__init__` P construction, transcribed.
/// Gymnasium's `P[s][a]`: a list of `(prob, next_state, reward, terminated)`.
type GymP = Vec<Vec<Vec<(f64, usize, f64, bool)>>>;

// The loops mirror `frozen_lake.py` line by line, indices included.
#[allow(clippy::needless_range_loop)]
fn gymnasium_frozen_lake_p(map: &[&str], slippery: bool) -> GymP {
    let desc: Vec<Vec<u8>> = map.iter().map(|r| r.as_bytes().to_vec()).collect();
    let (nrow, ncol) = (desc.len(), desc[0].len());
    let to_s = |row: usize, col: usize| row * ncol + col;
    let inc = |row: usize, col: usize, a: usize| -> (usize, usize) {
        match a {
            0 => (row, col.saturating_sub(1)),
            1 => ((row + 1).min(nrow - 1), col),
            2 => (row, (col + 1).min(ncol - 1)),
            3 => (row.saturating_sub(1), col),
            _ => unreachable!(),
        }
    };
    let update = |row: usize, col: usize, a: usize| -> (usize, f64, bool) {
        let (nr, nc) = inc(row, col, a);
        let letter = desc[nr][nc];
        let terminated = letter == b'G' || letter == b'H';
        let reward = if letter == b'G' { 1.0 } else { 0.0 };
        (to_s(nr, nc), reward, terminated)
    };
    let mut p = vec![vec![Vec::new(); 4]; nrow * ncol];
    for row in 0..nrow {
        for col in 0..ncol {
            let s = to_s(row, col);
            for a in 0..4 {
                let li = &mut p[s][a];
                let letter = desc[row][col];
                if letter == b'G' || letter == b'H' {
                    li.push((1.0, s, 0.0, true));
                } else if slippery {
                    for b in [(a + 3) % 4, a, (a + 1) % 4] {
                        let (n, r, t) = update(row, col, b);
                        li.push((1.0 / 3.0, n, r, t));
                    }
                } else {
                    let (n, r, t) = update(row, col, a);
                    li.push((1.0, n, r, t));
                }
            }
        }
    }
    p
}

fn check_frozen_lake(map: &[&str], slippery: bool) {
    let mdp = compiled(&frozen_lake(map, slippery));
    let gym = gymnasium_frozen_lake_p(map, slippery);
    let cols = map[0].len();
    for (s, actions) in gym.iter().enumerate() {
        let letter = map[s / cols].as_bytes()[s % cols];
        let terminal = letter == b'G' || letter == b'H';
        assert_eq!(mdp.terminal[s], terminal);
        for (a, entries) in actions.iter().enumerate() {
            if terminal {
                // Gymnasium's self-loop on a terminal is never taken; ours has no outcomes.
                assert!(mdp.outcomes(s, a).is_empty());
                continue;
            }
            assert_same(
                "frozen lake",
                s,
                a,
                &ours(&mdp, s, a),
                &sum_by_next(entries.clone()),
            );
        }
    }
    assert_eq!(mdp.initial, vec![(0, 1.0)]);
}

#[test]
fn frozen_lake_4x4_slippery_matches_gymnasium() {
    check_frozen_lake(&FROZEN_4X4, true);
}

#[test]
fn frozen_lake_8x8_slippery_matches_gymnasium() {
    check_frozen_lake(&FROZEN_8X8, true);
}

#[test]
fn frozen_lake_not_slippery_matches_gymnasium() {
    check_frozen_lake(&FROZEN_4X4, false);
    check_frozen_lake(&FROZEN_8X8, false);
}

#[test]
fn frozen_lake_4x4_slippery_success_probability() {
    // The optimal success probability of FrozenLake 4x4 slippery from the start,
    // undiscounted: 0.8235 (widely reported value-iteration result).
    let mdp = compiled(&frozen_lake(&FROZEN_4X4, true));
    let v = optimal_values(&mdp);
    assert!((v[0] - 0.8235).abs() < 1e-4, "V*(start) = {}", v[0]);
}

// ---------------------------------------------------------------------------------------
// Gymnasium CliffWalking

fn cliff_walking(dynamics: Dynamics) -> Scenario {
    let mut grid = vec!["............"; 3];
    grid.push("SCCCCCCCCCCG");
    let legend = vec![
        floor("."),
        tile("S", TileKind::Start, EntryReward::Step),
        tile(
            "C",
            TileKind::Cliff,
            EntryReward::Instead(Reward::Constant(-100.0)),
        ),
        tile("G", TileKind::Goal, EntryReward::Step),
    ];
    Build::new(&grid, legend)
        .step(-1.0)
        .dynamics(dynamics)
        .done()
}

/// Gymnasium's `CliffWalkingEnv._calculate_transition_prob`, transcribed (4 x 12).
fn gymnasium_cliff(current: (i64, i64), delta: (i64, i64)) -> (f64, usize, f64, bool) {
    let row = (current.0 + delta.0).clamp(0, 3);
    let col = (current.1 + delta.1).clamp(0, 11);
    let new_state = (row * 12 + col) as usize;
    if row == 3 && (1..=10).contains(&col) {
        return (1.0, 36, -100.0, false);
    }
    (1.0, new_state, -1.0, (row, col) == (3, 11))
}

fn check_cliff_walking(slippery: bool) {
    let dynamics = if slippery {
        slippery_ice()
    } else {
        deterministic()
    };
    let mdp = compiled(&cliff_walking(dynamics));
    // Gymnasium's UP, RIGHT, DOWN, LEFT.
    let deltas = [(-1, 0), (0, 1), (1, 0), (0, -1)];
    for s in 0..48 {
        if s == 47 {
            assert!(mdp.terminal[s]);
            continue;
        }
        let position = ((s / 12) as i64, (s % 12) as i64);
        for a in 0..4 {
            let want = if slippery {
                sum_by_next([(a + 3) % 4, a, (a + 1) % 4].map(|b| {
                    let (_, n, r, t) = gymnasium_cliff(position, deltas[b]);
                    (1.0 / 3.0, n, r, t)
                }))
            } else {
                sum_by_next([gymnasium_cliff(position, deltas[a])])
            };
            assert_same("cliff walking", s, a, &ours(&mdp, s, a), &want);
        }
    }
    assert_eq!(mdp.initial, vec![(36, 1.0)]);
}

#[test]
fn cliff_walking_matches_gymnasium() {
    check_cliff_walking(false);
}

#[test]
fn cliff_walking_slippery_matches_gymnasium() {
    check_cliff_walking(true);
}

#[test]
fn cliff_walking_optimal_return_is_minus_13() {
    // Sutton & Barto Example 6.6: the optimal path along the edge takes 13 steps.
    let mdp = compiled(&cliff_walking(deterministic()));
    let v = optimal_values(&mdp);
    assert!(close(v[36], -13.0), "V*(start) = {}", v[36]);
}

// ---------------------------------------------------------------------------------------
// Berkeley CS188

const NSEW: [Action; 5] = [
    Action::Up,
    Action::Down,
    Action::Right,
    Action::Left,
    Action::Exit,
];

fn cs188_legend() -> Vec<Tile> {
    vec![
        floor("_"),
        tile("#", TileKind::Wall, EntryReward::Step),
        tile("S", TileKind::Start, EntryReward::Step),
        exit("+1", 1.0),
        exit("-1", -1.0),
        exit("1", 1.0),
        exit("10", 10.0),
        exit("-100", -100.0),
    ]
}

const BOOK_GRID: [&str; 3] = ["_ _ _ +1", "_ # _ -1", "S _ _ _"];
const BRIDGE_GRID: [&str; 3] = [
    "# -100 -100 -100 -100 -100 #",
    "1 S _ _ _ _ 10",
    "# -100 -100 -100 -100 -100 #",
];

fn cs188(grid: &[&str], noise: f64, living: f64) -> Scenario {
    Build::new(grid, cs188_legend())
        .actions(&NSEW)
        .step(living)
        .dynamics(noisy(noise))
        .discount(0.9)
        .done()
}

/// `(next, prob, reward)`; `None` is CS188's TERMINAL_STATE.
type Cs188Successor = (Option<(usize, usize)>, f64, f64);

/// CS188 `Gridworld.getTransitionStatesAndProbs` and `getReward`, transcribed with its
/// own coordinates (`x` from the left, `y` from the bottom). `None` = the exit's
/// TERMINAL_STATE. Returns `(next, prob, reward)`.
fn cs188_transitions(
    grid: &[&str],
    noise: f64,
    living: f64,
    x: usize,
    y: usize,
    action: &str,
) -> Vec<Cs188Successor> {
    let rows: Vec<Vec<&str>> = grid
        .iter()
        .map(|r| r.split_whitespace().collect())
        .collect();
    let (height, width) = (rows.len(), rows[0].len());
    let at = |x: usize, y: usize| rows[height - 1 - y][x];
    if let Ok(reward) = at(x, y).parse::<f64>() {
        return vec![(None, 1.0, reward)];
    }
    let allowed = |x: i64, y: i64| {
        y >= 0
            && y < height as i64
            && x >= 0
            && x < width as i64
            && at(x as usize, y as usize) != "#"
    };
    let go = |dx: i64, dy: i64| {
        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
        if allowed(nx, ny) {
            (nx as usize, ny as usize)
        } else {
            (x, y)
        }
    };
    let (north, south, east, west) = (go(0, 1), go(0, -1), go(1, 0), go(-1, 0));
    let mut successors = Vec::new();
    match action {
        "north" | "south" => {
            successors.push((if action == "north" { north } else { south }, 1.0 - noise));
            successors.push((west, noise / 2.0));
            successors.push((east, noise / 2.0));
        }
        _ => {
            successors.push((if action == "west" { west } else { east }, 1.0 - noise));
            successors.push((north, noise / 2.0));
            successors.push((south, noise / 2.0));
        }
    }
    // __aggregate
    let mut aggregated: Vec<((usize, usize), f64)> = Vec::new();
    for (state, p) in successors {
        match aggregated.iter_mut().find(|e| e.0 == state) {
            Some(e) => e.1 += p,
            None => aggregated.push((state, p)),
        }
    }
    aggregated
        .into_iter()
        .map(|(s, p)| (Some(s), p, living))
        .collect()
}

fn check_cs188(grid: &[&str], noise: f64, living: f64) {
    let mdp = compiled(&cs188(grid, noise, living));
    let height = grid.len();
    let names = ["north", "south", "east", "west"];
    for s in 0..mdp.n_states {
        let (row, col) = (s / mdp.cols, s % mdp.cols);
        let symbol = grid[row].split_whitespace().nth(col).unwrap();
        let (x, y) = (col, height - 1 - row);
        if symbol == "#" {
            assert!(mdp.wall[s] && mdp.allowed[s] == 0);
            continue;
        }
        assert!(!mdp.terminal[s]);
        if let Ok(reward) = symbol.parse::<f64>() {
            assert_eq!(mdp.allowed[s], 1 << 4, "exit cell {s} allows only exit");
            let got = mdp.outcomes(s, 4).to_vec();
            assert_eq!(got.len(), 1);
            let want = cs188_transitions(grid, noise, living, x, y, "exit");
            assert_eq!(want, vec![(None, 1.0, reward)]);
            assert_eq!(
                (
                    got[0].prob,
                    got[0].next as usize,
                    got[0].reward,
                    got[0].terminated
                ),
                (1.0, s, reward, true)
            );
            assert_eq!(got[0].success, reward > 0.0);
            continue;
        }
        assert_eq!(
            mdp.allowed[s], 0b1111,
            "cell {s} allows the moves, not exit"
        );
        for (a, name) in names.iter().enumerate() {
            let want: Summed = sum_by_next(
                cs188_transitions(grid, noise, living, x, y, name)
                    .into_iter()
                    .map(|(next, p, r)| {
                        let (nx, ny) = next.unwrap();
                        (p, (height - 1 - ny) * mdp.cols + nx, r, false)
                    }),
            );
            assert_same("cs188", s, a, &ours(&mdp, s, a), &want);
        }
    }
}

#[test]
fn cs188_book_grid_matches_gridworld_py() {
    check_cs188(&BOOK_GRID, 0.2, 0.0);
    check_cs188(&BOOK_GRID, 0.2, -0.1);
}

#[test]
fn cs188_bridge_grid_matches_gridworld_py() {
    check_cs188(&BRIDGE_GRID, 0.2, 0.0);
    check_cs188(&BRIDGE_GRID, 0.0, 0.0);
}

#[test]
fn cs188_book_grid_values() {
    // CS188 project 3, question 1: `-i 100` on BookGrid shows these values (two decimals).
    let mdp = compiled(&cs188(&BOOK_GRID, 0.2, 0.0));
    let v = optimal_values(&mdp);
    let want = [
        0.64, 0.74, 0.85, 1.00, 0.57, 0.0, 0.57, -1.00, 0.49, 0.43, 0.48, 0.28,
    ];
    for s in 0..12 {
        assert!(
            (v[s] - want[s]).abs() < 0.005,
            "V({s}) = {} vs {}",
            v[s],
            want[s]
        );
    }
}

// ---------------------------------------------------------------------------------------
// Russell & Norvig 4x3

fn aima() -> Scenario {
    let legend = vec![
        floor("."),
        tile("#", TileKind::Wall, EntryReward::Step),
        tile("S", TileKind::Start, EntryReward::Step),
        tile(
            "+",
            TileKind::Goal,
            EntryReward::PlusStep(Reward::Constant(1.0)),
        ),
        tile(
            "-",
            TileKind::Hole,
            EntryReward::PlusStep(Reward::Constant(-1.0)),
        ),
    ];
    Build::new(&["...+", ".#.-", "S..."], legend)
        .step(-0.04)
        .dynamics(noisy(0.2))
        .done()
}

#[test]
fn aima_4x3_transitions() {
    let mdp = compiled(&aima());
    let (up, right) = (0, 1);
    // From the start (1,1) up: 0.8 to (1,2), 0.1 bumps the left edge, 0.1 to (2,1).
    assert_eq!(
        from(&mdp, 2, 0, up),
        vec![
            ((1, 0), 0.8, -0.04, false),
            ((2, 0), 0.1, -0.04, false),
            ((2, 1), 0.1, -0.04, false)
        ]
    );
    // From (3,3) right: 0.8 onto +1 paying -0.04 + 1, 0.1 bumps the top, 0.1 down to (3,2).
    let got = from(&mdp, 0, 2, right);
    assert_eq!(got.len(), 3);
    assert_eq!((got[0].0, got[0].1, got[0].3), ((0, 2), 0.1, false));
    assert_eq!((got[1].0, got[1].1, got[1].3), ((0, 3), 0.8, true));
    assert!(close(got[1].2, 0.96));
    assert_eq!(got[2], ((1, 2), 0.1, -0.04, false));
    // From (3,2) right: the -1 terminal with 0.8, paying -1.04; up to (3,3); down to (3,1).
    let got = from(&mdp, 1, 2, right);
    assert_eq!((got[1].0, got[1].1, got[1].3), ((1, 3), 0.8, true));
    assert!(close(got[1].2, -1.04));
    // (2,1) up bumps the wall (2,2) with 0.8 and stays.
    assert_eq!(from(&mdp, 2, 1, up)[0], ((2, 0), 0.1, -0.04, false));
    assert_eq!(from(&mdp, 2, 1, up)[1], ((2, 1), 0.8, -0.04, false));
}

#[test]
fn aima_4x3_utilities() {
    // AIMA 3rd ed. Figure 17.3: the utilities with R(s) = -0.04 and gamma = 1.
    let mdp = compiled(&aima());
    let v = optimal_values(&mdp);
    let want = [
        (0, 0, 0.812),
        (0, 1, 0.868),
        (0, 2, 0.918),
        (1, 0, 0.762),
        (1, 2, 0.660),
        (2, 0, 0.705),
        (2, 1, 0.655),
        (2, 2, 0.611),
        (2, 3, 0.388),
    ];
    for (row, col, u) in want {
        let got = v[row * 4 + col];
        assert!((got - u).abs() < 0.0005, "U({row},{col}) = {got} vs {u}");
    }
}

// ---------------------------------------------------------------------------------------
// Sutton & Barto windy gridworld

const WINDY: [&str; 7] = [
    "..........",
    "..........",
    "..........",
    "S......G..",
    "..........",
    "..........",
    "..........",
];

fn windy(actions: &[Action], stochastic: bool) -> Scenario {
    let legend = vec![
        floor("."),
        tile("S", TileKind::Start, EntryReward::Step),
        tile("G", TileKind::Goal, EntryReward::Step),
    ];
    let mut dynamics = deterministic();
    dynamics.wind = Some(Wind {
        per_column: Some((Action::Up, vec![0, 0, 0, 1, 1, 1, 2, 2, 1, 0])),
        per_row: None,
        stochastic,
    });
    Build::new(&WINDY, legend)
        .actions(actions)
        .step(-1.0)
        .dynamics(dynamics)
        .done()
}

#[test]
fn windy_gridworld_transitions() {
    let mdp = compiled(&windy(&UDRL, false));
    let (up, right, down, left) = (0, 1, 2, 3);
    // Column 6 (wind 2) moving right: two up and one right, onto the goal.
    assert_eq!(from(&mdp, 3, 6, right), vec![((1, 7), 1.0, -1.0, false)]);
    // The wind of the column being left: from column 2 (calm) into 3 (windy), no push.
    assert_eq!(from(&mdp, 3, 2, right), vec![((3, 3), 1.0, -1.0, false)]);
    // Column 5 (wind 1) right lands in column 6 one row up.
    assert_eq!(from(&mdp, 3, 5, right), vec![((2, 6), 1.0, -1.0, false)]);
    // Column 8 (wind 1) left, onto the goal column 7 one up: (2, 7).
    assert_eq!(from(&mdp, 3, 8, left), vec![((2, 7), 1.0, -1.0, false)]);
    // Column 7 (wind 2) down from (4, 7): -2 + 1, onto the goal at (3, 7).
    assert_eq!(from(&mdp, 4, 7, down), vec![((3, 7), 1.0, -1.0, true)]);
    // Move and wind clipped together: (1, 6) up with wind 2 ends in row 0.
    assert_eq!(from(&mdp, 1, 6, up), vec![((0, 6), 1.0, -1.0, false)]);
    // (0, 6) right: clipped to row 0 of column 7.
    assert_eq!(from(&mdp, 0, 6, right), vec![((0, 7), 1.0, -1.0, false)]);
    // Shortest episode: 15 steps (Example 6.5).
    let v = optimal_values(&mdp);
    assert!(close(v[30], -15.0), "V*(start) = {}", v[30]);
}

const KING: [Action; 8] = [
    Action::Up,
    Action::UpRight,
    Action::Right,
    Action::DownRight,
    Action::Down,
    Action::DownLeft,
    Action::Left,
    Action::UpLeft,
];

#[test]
fn windy_kings_moves() {
    let mdp = compiled(&windy(&KING, false));
    // (3, 6) down-right: +1 row, +1 col, wind 2 up: (2, 7).
    assert_eq!(from(&mdp, 3, 6, 3), vec![((2, 7), 1.0, -1.0, false)]);
    // (6, 0) down-left: into the corner, a bump.
    assert_eq!(from(&mdp, 6, 0, 5), vec![((6, 0), 1.0, -1.0, false)]);
    // Exercise 6.9: with king's moves the shortest episode takes 7 steps.
    let v = optimal_values(&mdp);
    assert!(close(v[30], -7.0), "V*(start) = {}", v[30]);

    let mut with_stay = KING.to_vec();
    with_stay.push(Action::Stay);
    let mdp = compiled(&windy(&with_stay, false));
    // Staying in column 6 is pushed up two rows; staying in a calm column stays.
    assert_eq!(from(&mdp, 4, 6, 8), vec![((2, 6), 1.0, -1.0, false)]);
    assert_eq!(from(&mdp, 4, 0, 8), vec![((4, 0), 1.0, -1.0, false)]);
    let v = optimal_values(&mdp);
    assert!(close(v[30], -7.0), "V*(start) = {}", v[30]);
}

#[test]
fn windy_stochastic_wind() {
    let mdp = compiled(&windy(&UDRL, true));
    let third = 1.0 / 3.0;
    // Column 6 (wind 2): pushed 1, 2 or 3 up.
    assert_eq!(
        from(&mdp, 3, 6, 1),
        vec![
            ((0, 7), third, -1.0, false),
            ((1, 7), third, -1.0, false),
            ((2, 7), third, -1.0, false)
        ]
    );
    // Column 3 (wind 1): 0, 1 or 2 up.
    assert_eq!(
        from(&mdp, 3, 3, 1),
        vec![
            ((1, 4), third, -1.0, false),
            ((2, 4), third, -1.0, false),
            ((3, 4), third, -1.0, false)
        ]
    );
    // Calm columns stay deterministic.
    assert_eq!(from(&mdp, 3, 0, 1), vec![((3, 1), 1.0, -1.0, false)]);
    // Column 7 from (1, 7) up: -1 - {1, 2, 3} clipped to row 0 every time: merged.
    assert_eq!(from(&mdp, 1, 7, 0), vec![((0, 7), 1.0, -1.0, false)]);
    // Column 6 down from (0, 6): +1 - {1, 2, 3}: row 0 (a bump) twice, row 0 once by
    // the zero displacement of a gust of 1 (not a bump): all land on (0, 6), merged.
    assert_eq!(from(&mdp, 0, 6, 2), vec![((0, 6), 1.0, -1.0, false)]);
}

#[test]
fn wind_per_row_adds_to_per_column() {
    let legend = vec![floor("."), tile("S", TileKind::Start, EntryReward::Step)];
    let mut dynamics = deterministic();
    dynamics.wind = Some(Wind {
        per_column: Some((Action::Up, vec![0, 1, 0, 0])),
        per_row: Some((Action::Right, vec![0, 0, 2, 0])),
        stochastic: false,
    });
    let scenario = Build::new(&["S...", "....", "....", "...."], legend)
        .dynamics(dynamics)
        .actions(&[Action::Stay])
        .done();
    let mdp = compiled(&scenario);
    // (2, 1): column 1 pushes one up, row 2 two right.
    assert_eq!(from(&mdp, 2, 1, 0), vec![((1, 3), 1.0, 0.0, false)]);
    // (2, 3): clipped at the right edge; column 3 calm; staying is then a bump.
    assert_eq!(from(&mdp, 2, 3, 0), vec![((2, 3), 1.0, 0.0, false)]);
}

// ---------------------------------------------------------------------------------------
// Slip tables, stay probability, bumps

fn open_3x3(dynamics: Dynamics, actions: &[Action]) -> Scenario {
    let legend = vec![floor("."), tile("S", TileKind::Start, EntryReward::Step)];
    Build::new(&["...", ".S.", "..."], legend)
        .actions(actions)
        .step(-1.0)
        .bump(-5.0)
        .dynamics(dynamics)
        .done()
}

#[test]
fn general_slip_table() {
    let table = [
        (Slip::Forward, 0.6),
        (Slip::Left, 0.1),
        (Slip::Right, 0.1),
        (Slip::Back, 0.1),
        (Slip::Stay, 0.1),
    ];
    let mut actions = UDRL.to_vec();
    actions.push(Action::Stay);
    let mdp = compiled(&open_3x3(slips(&table, Declared::Table), &actions));
    // Centre, up: up 0.6, left 0.1, right 0.1, down 0.1, stay 0.1 (a stay, not a bump).
    assert_eq!(
        from(&mdp, 1, 1, 0),
        vec![
            ((0, 1), 0.6, -1.0, false),
            ((1, 0), 0.1, -1.0, false),
            ((1, 1), 0.1, -1.0, false),
            ((1, 2), 0.1, -1.0, false),
            ((2, 1), 0.1, -1.0, false)
        ]
    );
    // Corner (0, 0), up: forward and left bump (-5), right to (0, 1), back to (1, 0),
    // stay slip stays without a bump (-1).
    assert_eq!(
        from(&mdp, 0, 0, 0),
        vec![
            ((0, 0), 0.7, -5.0, false),
            ((0, 0), 0.1, -1.0, false),
            ((0, 1), 0.1, -1.0, false),
            ((1, 0), 0.1, -1.0, false)
        ]
    );
    // Right is the agent's right of up: from (1, 1) right, the left slip goes up.
    let got = from(&mdp, 1, 1, 1);
    assert!(got.contains(&((0, 1), 0.1, -1.0, false)));
    // The stay action slips into stay only, never a bump.
    assert_eq!(from(&mdp, 0, 0, 4), vec![((0, 0), 1.0, -1.0, false)]);
}

#[test]
fn stay_probability_stays_without_bump() {
    let mut dynamics = noisy(0.2);
    dynamics.stay_probability = 0.25;
    let mdp = compiled(&open_3x3(dynamics, &UDRL));
    let got = from(&mdp, 0, 1, 0);
    // Stay 0.25 (step reward), then of 0.75: up bumps (0.8 -> 0.6), left 0.075, right 0.075.
    assert_eq!(got.len(), 4);
    assert_eq!((got[0].0, got[0].2), ((0, 0), -1.0));
    assert!(close(got[0].1, 0.075));
    assert_eq!((got[1].0, got[1].2), ((0, 1), -5.0));
    assert!(close(got[1].1, 0.6));
    assert_eq!((got[2].0, got[2].2), ((0, 1), -1.0));
    assert!(close(got[2].1, 0.25));
    assert_eq!((got[3].0, got[3].2), ((0, 2), -1.0));
    assert!(close(got[3].1, 0.075));
}

// ---------------------------------------------------------------------------------------
// Sutton & Barto Example 3.5: teleports and bump rewards

fn sb_grid() -> Scenario {
    let legend = vec![
        floor("."),
        tile(
            "A",
            TileKind::Teleport {
                to: Cell { row: 4, col: 1 },
                reward: Reward::Constant(10.0),
            },
            EntryReward::Step,
        ),
        tile(
            "B",
            TileKind::Teleport {
                to: Cell { row: 2, col: 3 },
                reward: Reward::Constant(5.0),
            },
            EntryReward::Step,
        ),
        tile("S", TileKind::Start, EntryReward::Step),
    ];
    Build::new(&[".A.B.", ".....", ".....", ".....", "S...."], legend)
        .step(0.0)
        .bump(-1.0)
        .discount(0.9)
        .done()
}

#[test]
fn sutton_barto_grid_teleports() {
    let mdp = compiled(&sb_grid());
    for a in 0..4 {
        assert_eq!(from(&mdp, 0, 1, a), vec![((4, 1), 1.0, 10.0, false)]);
        assert_eq!(from(&mdp, 0, 3, a), vec![((2, 3), 1.0, 5.0, false)]);
    }
    assert_eq!(from(&mdp, 0, 0, 0), vec![((0, 0), 1.0, -1.0, false)]);
    assert_eq!(from(&mdp, 0, 0, 1), vec![((0, 1), 1.0, 0.0, false)]);
}

#[test]
fn sutton_barto_grid_values() {
    let mdp = compiled(&sb_grid());
    // Figure 3.2: the equiprobable random policy, one decimal.
    let random = [
        3.3, 8.8, 4.4, 5.3, 1.5, 1.5, 3.0, 2.3, 1.9, 0.5, 0.1, 0.7, 0.7, 0.4, -0.4, -1.0, -0.4,
        -0.4, -0.6, -1.2, -1.9, -1.3, -1.2, -1.4, -2.0,
    ];
    let v = random_policy_values(&mdp);
    for s in 0..25 {
        assert!((v[s] - random[s]).abs() < 0.05, "v_pi({s}) = {}", v[s]);
    }
    // Figure 3.5: the optimal values.
    let optimal = [
        22.0, 24.4, 22.0, 19.4, 17.5, 19.8, 22.0, 19.8, 17.8, 16.0, 17.8, 19.8, 17.8, 16.0, 14.4,
        16.0, 17.8, 16.0, 14.4, 13.0, 14.4, 16.0, 14.4, 13.0, 11.7,
    ];
    let v = optimal_values(&mdp);
    for s in 0..25 {
        assert!((v[s] - optimal[s]).abs() < 0.05, "v*({s}) = {}", v[s]);
    }
}

// ---------------------------------------------------------------------------------------
// Stochastic rewards

#[test]
fn stochastic_rewards_use_the_mean_and_keep_the_distribution() {
    let coin = Reward::Choice(vec![(0.0, 0.5), (-10.0, 0.5)]);
    let legend = vec![
        floor("."),
        tile("S", TileKind::Start, EntryReward::Step),
        tile(
            "G",
            TileKind::Goal,
            EntryReward::PlusStep(Reward::Constant(10.0)),
        ),
        tile("C", TileKind::Floor, EntryReward::Instead(coin.clone())),
        tile("D", TileKind::Floor, EntryReward::PlusStep(coin.clone())),
    ];
    let step = Reward::Normal {
        mean: -1.0,
        sd: 2.0,
    };
    let scenario = Build::new(&["S.G", "CD."], legend)
        .step_reward(step.clone())
        .done();
    let mdp = compiled(&scenario);
    // First seen, state by state and action by action: the step (state 0 up, a bump),
    // the coin (state 0 down), the goal (state 1 right), the shifted coin (state 1 down).
    assert_eq!(
        mdp.reward_dists,
        vec![
            step,
            coin,
            Reward::Normal { mean: 9.0, sd: 2.0 },
            Reward::Choice(vec![(-1.0, 0.5), (-11.0, 0.5)]),
        ]
    );
    let o = mdp.outcomes(1, 1).get(0).unwrap();
    assert_eq!(
        (o.next, o.reward, o.reward_dist, o.terminated),
        (2, 9.0, 2, true)
    );
    assert!(o.success);
    let o = mdp.outcomes(0, 2).get(0).unwrap();
    assert_eq!((o.next, o.reward, o.reward_dist), (3, -5.0, 1));
    let o = mdp.outcomes(3, 1).get(0).unwrap();
    assert_eq!((o.next, o.reward, o.reward_dist), (4, -6.0, 3));
    // Constant rewards stay constant.
    let scenario = Build::new(&["S.G"], cs188_free_legend()).done();
    let mdp = compiled(&scenario);
    assert!(mdp.reward_dists.is_empty());
    assert!(
        mdp.outcomes
            .iter()
            .all(|o| o.reward_dist == Outcome::CONSTANT_REWARD)
    );
}

fn cs188_free_legend() -> Vec<Tile> {
    vec![
        floor("."),
        tile("S", TileKind::Start, EntryReward::Step),
        tile("G", TileKind::Goal, EntryReward::Step),
    ]
}

// ---------------------------------------------------------------------------------------
// Cliffs with a start distribution, walls, scale

#[test]
fn cliff_sends_to_every_start_cell() {
    let legend = vec![
        floor("."),
        tile("S", TileKind::Start, EntryReward::Step),
        tile(
            "C",
            TileKind::Cliff,
            EntryReward::PlusStep(Reward::Constant(-10.0)),
        ),
        tile("#", TileKind::Wall, EntryReward::Step),
    ];
    let scenario = Build::new(&["S.S", ".C#"], legend)
        .step(-1.0)
        .dynamics(noisy(0.5))
        .done();
    let mdp = compiled(&scenario);
    assert_eq!(mdp.initial, vec![(0, 0.5), (2, 0.5)]);
    assert!(mdp.wall[5] && mdp.allowed[5] == 0);
    // (0, 1) down: 0.5 onto the cliff -> each start 0.25 paying -11; left/right 0.25 each.
    let got = from(&mdp, 0, 1, 2);
    assert_eq!(
        got,
        vec![
            ((0, 0), 0.25, -11.0, false),
            ((0, 0), 0.25, -1.0, false),
            ((0, 2), 0.25, -11.0, false),
            ((0, 2), 0.25, -1.0, false)
        ]
    );
    // (0, 2) down: into the wall (0.5) or the edge (0.25), stays: a bump paying the
    // step reward, as no bump reward is set; the other side slip goes to (0, 1).
    assert_eq!(
        from(&mdp, 0, 2, 2),
        vec![((0, 1), 0.25, -1.0, false), ((0, 2), 0.75, -1.0, false)]
    );
}

#[test]
fn large_grid_compiles() {
    let row = ".".repeat(1000);
    let mut grid = vec![row.as_str(); 1000];
    let first = format!("S{}", ".".repeat(998) + "G");
    grid[0] = &first;
    let scenario = Build::new(&grid, cs188_free_legend())
        .dynamics(slippery_ice())
        .done();
    let started = std::time::Instant::now();
    let mdp = compile(&scenario);
    let elapsed = started.elapsed();
    assert_eq!(mdp.n_states, 1_000_000);
    assert!(mdp.terminal[999]);
    eprintln!(
        "1000x1000 slippery: {} outcomes in {elapsed:?}",
        mdp.outcomes.len()
    );
}

// ---------------------------------------------------------------------------------------
// export and show

use rlscript::internal::render::{export::export_json, show::show};

/// Tiny scenarios, one per kind of dynamics.
fn tiny() -> Vec<(&'static str, Scenario)> {
    let deterministic_grid = {
        let legend = vec![
            tile("S", TileKind::Start, EntryReward::Step),
            floor("."),
            tile("#", TileKind::Wall, EntryReward::Step),
            tile(
                "G",
                TileKind::Goal,
                EntryReward::PlusStep(Reward::Constant(10.0)),
            ),
            tile(
                "T",
                TileKind::Teleport {
                    to: Cell { row: 0, col: 0 },
                    reward: Reward::Constant(2.0),
                },
                EntryReward::Step,
            ),
        ];
        let mut s = Build::new(&["S.G", "T#."], legend)
            .step(-1.0)
            .bump(-2.0)
            .discount(0.9)
            .done();
        s.name = "deterministic".to_string();
        s.episode_limit = Some(20);
        s
    };
    let slippery_lake = {
        let mut s = frozen_lake(&["SF", "HG"], true);
        s.name = "slippery".to_string();
        s.episode_limit = Some(100);
        s
    };
    let noisy_bridge = {
        let mut s = cs188(&["-1 S _ 10"], 0.2, -0.1);
        s.name = "cs188 noise".to_string();
        s
    };
    let windy_coin = {
        let legend = vec![
            tile("S", TileKind::Start, EntryReward::Step),
            floor("."),
            tile("G", TileKind::Goal, EntryReward::Step),
            tile(
                "$",
                TileKind::Floor,
                EntryReward::Instead(Reward::Choice(vec![(0.0, 0.5), (-4.0, 0.5)])),
            ),
        ];
        let mut dynamics = deterministic();
        dynamics.wind = Some(Wind {
            per_column: Some((Action::Up, vec![0, 1, 0])),
            per_row: None,
            stochastic: true,
        });
        let mut s = Build::new(&["..G", ".$.", "S.."], legend)
            .step_reward(Reward::Normal {
                mean: -1.0,
                sd: 0.5,
            })
            .dynamics(dynamics)
            .done();
        s.name = "windy".to_string();
        s.description = Some("Stochastic wind and rewards.".to_string());
        s
    };
    vec![
        ("deterministic", deterministic_grid),
        ("slippery", slippery_lake),
        ("cs188_noise", noisy_bridge),
        ("windy_stochastic", windy_coin),
    ]
}

#[test]
fn export_snapshots() {
    for (name, scenario) in tiny() {
        let mdp = compiled(&scenario);
        insta::assert_snapshot!(format!("export_{name}"), export_json(&scenario, &mdp));
    }
}

#[test]
fn show_snapshots() {
    for (name, scenario) in tiny() {
        insta::assert_snapshot!(format!("show_{name}"), show(&scenario));
    }
}

/// A `states` file is shown by its state names and outcomes, not as its inner one-row grid.
#[test]
fn show_of_a_states_file() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/corpus/ok_states_mdp.rlgrid"
    );
    let source = std::fs::read_to_string(path).unwrap();
    let loaded =
        rlscript::load_str(&source, "ok_states_mdp.rlgrid", rlscript::Limits::default()).unwrap();
    let text = show(&loaded.scenario);
    assert!(!text.contains("grid:"), "{text}");
    insta::assert_snapshot!("show_states_mdp", text);
}

/// A drawn mean is shown as what each run draws it from.
#[test]
fn show_of_a_drawn_mean() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/ten_armed_testbed.rlgrid"
    );
    let source = std::fs::read_to_string(path).unwrap();
    let loaded =
        rlscript::load_str(&source, "ten_armed_testbed.rlgrid", Default::default()).unwrap();
    let text = show(&loaded.scenario);
    assert!(
        text.contains(
            "arm1 -> done, reward normal(mean drawn per run from normal(mean 0, sd 1), sd 1)"
        ),
        "{text}"
    );
}

#[test]
fn export_round_trips_through_json() {
    let scenarios = [
        frozen_lake(&FROZEN_8X8, true),
        cs188(&BRIDGE_GRID, 0.2, 0.0),
        windy(&KING, true),
    ];
    for scenario in scenarios.iter().chain(tiny().iter().map(|(_, s)| s)) {
        let mdp = compiled(scenario);
        let text = export_json(scenario, &mdp);
        let json: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(json["n_states"], mdp.n_states);
        assert_eq!(json["actions"].as_array().unwrap().len(), mdp.n_actions);
        let p = json["P"].as_array().unwrap();
        assert_eq!(p.len(), mdp.n_states);
        for (s, per_state) in p.iter().enumerate() {
            let per_state = per_state.as_array().unwrap();
            assert_eq!(per_state.len(), mdp.n_actions);
            for (a, list) in per_state.iter().enumerate() {
                let list = list.as_array().unwrap();
                let want = mdp.outcomes(s, a);
                assert_eq!(list.len(), want.len());
                for (entry, o) in list.iter().zip(want) {
                    assert_eq!(entry[0].as_f64().unwrap(), o.prob);
                    assert_eq!(entry[1].as_u64().unwrap(), u64::from(o.next));
                    assert_eq!(entry[2].as_f64().unwrap(), o.reward);
                    assert_eq!(entry[3].as_bool().unwrap(), o.terminated);
                }
            }
            let allowed: Vec<usize> = json["allowed"][s]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a.as_u64().unwrap() as usize)
                .collect();
            assert_eq!(allowed, mdp.allowed_actions(s).collect::<Vec<_>>());
        }
        let stochastic = mdp
            .outcomes
            .iter()
            .filter(|o| o.reward_dist != Outcome::CONSTANT_REWARD)
            .count();
        match json.get("stochastic_rewards") {
            Some(list) => assert_eq!(list.as_array().unwrap().len(), stochastic),
            None => assert_eq!(stochastic, 0),
        }
    }
}

/// With `RLSCRIPT_DUMP_DIR` set, write the exports of the reference environments there,
/// for a side-by-side check against the real Gymnasium in Python (`P` of `FrozenLake-v1`,
/// `FrozenLake8x8-v1` and `CliffWalking-v1`). Does nothing otherwise.
#[test]
fn dump_reference_exports() {
    let Some(dir) = std::env::var_os("RLSCRIPT_DUMP_DIR") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    let scenarios = [
        ("frozen_lake_4x4_slippery", frozen_lake(&FROZEN_4X4, true)),
        ("frozen_lake_4x4", frozen_lake(&FROZEN_4X4, false)),
        ("frozen_lake_8x8_slippery", frozen_lake(&FROZEN_8X8, true)),
        ("cliff_walking", cliff_walking(deterministic())),
        ("cliff_walking_slippery", cliff_walking(slippery_ice())),
    ];
    for (name, scenario) in scenarios {
        let mdp = compiled(&scenario);
        std::fs::write(
            dir.join(format!("{name}.json")),
            export_json(&scenario, &mdp),
        )
        .unwrap();
    }
}

// ---------------------------------------------------------------------------------------
// The same models from `.rlgrid` text, through the real parser and checker

fn load(source: &str) -> Mdp {
    match rlscript::load_str(source, "test.rlgrid", rlscript::Limits::default()) {
        Ok(loaded) => {
            check_invariants(&loaded.mdp);
            loaded.mdp
        }
        Err(e) => panic!("{e}"),
    }
}

/// Transitions equal within 1e-12 (the checker may compute a slip probability as
/// `(1 - 1/3) / 2` where the hand-built scenario says `1/3`).
fn assert_same_model(got: &Mdp, want: &Mdp) {
    assert_eq!(
        (
            got.rows,
            got.cols,
            &got.actions,
            &got.terminal,
            &got.wall,
            &got.allowed
        ),
        (
            want.rows,
            want.cols,
            &want.actions,
            &want.terminal,
            &want.wall,
            &want.allowed
        )
    );
    assert_eq!(got.initial, want.initial);
    assert_eq!(
        (got.discount, got.episode_limit),
        (want.discount, want.episode_limit)
    );
    for s in 0..want.n_states {
        for a in 0..want.n_actions {
            assert_same("rlgrid", s, a, &ours(got, s, a), &ours(want, s, a));
        }
    }
}

#[test]
fn rlgrid_frozen_lake_is_gymnasiums() {
    let mdp = load(
        "scenario \"frozen lake\"\n\
         grid {\nSFFF\nFHFH\nFFFH\nHFFG\n}\n\
         legend frozen-lake\n\
         actions left down right up\n\
         dynamics slippery\n\
         discount 1\n",
    );
    assert_same_model(&mdp, &compile(&frozen_lake(&FROZEN_4X4, true)));
}

#[test]
fn rlgrid_cliff_walking_is_gymnasiums() {
    let mdp = load(
        "scenario \"cliff walking\"\n\
         grid {\n............\n............\n............\nSCCCCCCCCCCG\n}\n\
         tiles {\n. floor\nS start\nC cliff reward -100 then back to start\nG goal\n}\n\
         step reward -1\n\
         actions up right down left\n\
         discount 1\n",
    );
    assert_same_model(&mdp, &compile(&cliff_walking(deterministic())));
}

#[test]
fn rlgrid_cs188_book_grid() {
    let mdp = load(
        "scenario \"book grid\"\n\
         grid {\n_ _ _ +1\n_ # _ -1\nS _ _ _\n}\n\
         tiles {\n_ floor\n\"#\" wall\nS start\n+1 exit reward 1\n-1 exit reward -1\n}\n\
         actions up down right left exit\n\
         dynamics noise 0.2\n\
         discount 0.9\n",
    );
    assert_same_model(&mdp, &compile(&cs188(&BOOK_GRID, 0.2, 0.0)));
}

#[test]
fn large_rlgrid_loads() {
    let mut source = String::from("scenario \"big lake\"\ngrid {\n");
    for row in 0..1000 {
        let line = match row {
            0 => format!("S{}\n", "F".repeat(999)),
            999 => format!("{}G\n", "F".repeat(999)),
            _ => format!("{}\n", "F".repeat(1000)),
        };
        source.push_str(&line);
    }
    source.push_str("}\nlegend frozen-lake\nactions left down right up\ndynamics slippery\n");
    let started = std::time::Instant::now();
    let loaded = rlscript::load_str(&source, "big.rlgrid", rlscript::Limits::default());
    let elapsed = started.elapsed();
    let mdp = loaded.expect("a valid file").mdp;
    eprintln!(
        "1000x1000 .rlgrid slippery: parse + check + compile + lint {elapsed:?}, {} outcomes",
        mdp.outcomes.len()
    );
    assert_eq!(mdp.n_states, 1_000_000);
}
