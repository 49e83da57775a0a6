//! Test support: small MDPs built by hand, independent of `model::compile`, so the
//! planners and learners can be checked against the reference environments.
//!
//! Map characters: `S` start (floor), `.` floor, `#` wall, `G` goal (terminal,
//! success), `H` hole (terminal, failure), `C` cliff (pays `cliff` and sends the
//! agent back to the start; the episode goes on).

use crate::model::{Mdp, Outcome};
use crate::scenario::Action;

pub(crate) struct Grid<'a> {
    pub map: &'a [&'a str],
    pub actions: Vec<Action>,
    /// Paid for every move, including the one onto the goal.
    pub step: f64,
    /// Paid instead of `step` for landing on `G`.
    pub goal: f64,
    /// Paid instead of `step` for landing on `C`.
    pub cliff: f64,
    /// The intended move with `1 - slip`, each perpendicular with `slip / 2`.
    pub slip: f64,
    /// Upward wind per column (Sutton & Barto 6.5).
    pub wind: Option<Vec<i64>>,
    pub discount: f64,
    pub episode_limit: Option<u64>,
}

pub(crate) const NESW: [Action; 4] = [Action::Up, Action::Right, Action::Down, Action::Left];

impl Grid<'_> {
    pub fn new<'a>(map: &'a [&'a str]) -> Grid<'a> {
        Grid {
            map,
            actions: NESW.to_vec(),
            step: -1.0,
            goal: -1.0,
            cliff: -100.0,
            slip: 0.0,
            wind: None,
            discount: 1.0,
            episode_limit: None,
        }
    }

    fn at(&self, r: usize, c: usize) -> u8 {
        self.map[r].as_bytes()[c]
    }
    fn land(&self, r: usize, c: usize, action: Action) -> (usize, usize) {
        let rows = self.map.len() as i64;
        let cols = self.map[0].len() as i64;
        let (dr, dc) = action.delta();
        let push = self.wind.as_ref().map_or(0, |w| w[c]);
        let nr = (r as i64 + dr - push).clamp(0, rows - 1);
        let nc = (c as i64 + dc).clamp(0, cols - 1);
        if self.at(nr as usize, nc as usize) == b'#' {
            (r, c)
        } else {
            (nr as usize, nc as usize)
        }
    }

    pub fn build(&self) -> Mdp {
        let rows = self.map.len();
        let cols = self.map[0].len();
        let n = rows * cols;
        let n_actions = self.actions.len();
        let starts: Vec<usize> = (0..n)
            .filter(|&s| self.at(s / cols, s % cols) == b'S')
            .collect();
        let start = starts[0];
        let mut offsets = vec![0u32];
        let mut outcomes = Vec::new();
        let kind = |s: usize| self.at(s / cols, s % cols);
        for s in 0..n {
            let blocked = matches!(kind(s), b'#' | b'G' | b'H');
            for &action in &self.actions {
                if !blocked {
                    let mut list: Vec<Outcome> = Vec::new();
                    let slips = [
                        (action, 1.0 - self.slip),
                        (action.turn_left(), self.slip / 2.0),
                        (action.turn_right(), self.slip / 2.0),
                    ];
                    for (moved, p) in slips {
                        if p <= 0.0 {
                            continue;
                        }
                        let (r, c) = self.land(s / cols, s % cols, moved);
                        let mut next = r * cols + c;
                        let (reward, terminated, success) = match kind(next) {
                            b'G' => (self.goal, true, true),
                            b'H' => (self.step, true, false),
                            b'C' => {
                                next = start;
                                (self.cliff, false, false)
                            }
                            _ => (self.step, false, false),
                        };
                        if let Some(o) = list
                            .iter_mut()
                            .find(|o| o.next as usize == next && o.reward == reward)
                        {
                            o.prob += p;
                        } else {
                            list.push(Outcome {
                                prob: p,
                                cum: 0.0,
                                reward,
                                next: next as u32,
                                reward_dist: Outcome::CONSTANT_REWARD,
                                terminated,
                                success,
                            });
                        }
                    }
                    let mut cum = 0.0;
                    for o in &mut list {
                        cum += o.prob;
                        o.cum = cum;
                    }
                    if let Some(last) = list.last_mut() {
                        last.cum = 1.0;
                    }
                    outcomes.extend(list);
                }
                offsets.push(outcomes.len() as u32);
            }
        }
        let full = ((1u32 << n_actions) - 1) as u16;
        let share = 1.0 / starts.len() as f64;
        Mdp {
            rows,
            cols,
            n_states: n,
            n_actions,
            actions: self.actions.clone(),
            initial: starts.iter().map(|&s| (s, share)).collect(),
            terminal: (0..n).map(|s| matches!(kind(s), b'G' | b'H')).collect(),
            wall: (0..n).map(|s| kind(s) == b'#').collect(),
            allowed: (0..n)
                .map(|s| {
                    if matches!(kind(s), b'#' | b'G' | b'H') {
                        0
                    } else {
                        full
                    }
                })
                .collect(),
            offsets,
            outcomes: outcomes.into(),
            reward_dists: Vec::new(),
            // Hand-built models have no geometry for greedy paths.
            intended: vec![Mdp::NO_CELL; n * n_actions],
            discount: self.discount,
            episode_limit: self.episode_limit,
            earlier: Vec::new(),
            draws: Vec::new(),
        }
    }
}

/// Sutton & Barto Example 6.6 / Gymnasium `CliffWalking-v1`.
pub(crate) const CLIFF: [&str; 4] = [
    "............",
    "............",
    "............",
    "SCCCCCCCCCCG",
];

/// Sutton & Barto Example 6.5 (wind per column `0 0 0 1 1 1 2 2 1 0`).
pub(crate) const WINDY: [&str; 7] = [
    "..........",
    "..........",
    "..........",
    "S......G..",
    "..........",
    "..........",
    "..........",
];

pub(crate) fn cliff() -> Mdp {
    Grid::new(&CLIFF).build()
}

pub(crate) fn windy() -> Mdp {
    let mut g = Grid::new(&WINDY);
    g.wind = Some(vec![0, 0, 0, 1, 1, 1, 2, 2, 1, 0]);
    g.build()
}

/// A small deterministic grid with a wall, discount 0.9, goal +1, steps 0.
pub(crate) fn small() -> Mdp {
    let mut g = Grid::new(&["S..#", "..#G", "...."]);
    g.step = 0.0;
    g.goal = 1.0;
    g.discount = 0.9;
    g.build()
}

/// The path from the most likely start following `policy`, as visited states; stops
/// at a terminal, a repeated state or after `cap` moves.
pub(crate) fn greedy_path(mdp: &Mdp, policy: &[Option<usize>], cap: usize) -> Vec<usize> {
    let mut s = mdp.initial[0].0;
    let mut path = vec![s];
    while path.len() <= cap {
        let Some(a) = policy[s] else { break };
        let o = mdp
            .outcomes(s, a)
            .iter()
            .max_by(|x, y| x.prob.total_cmp(&y.prob));
        let Some(o) = o else { break };
        s = o.next as usize;
        if path.contains(&s) {
            path.push(s);
            break;
        }
        path.push(s);
        if o.terminated {
            break;
        }
    }
    path
}

/// One state with one action (`stay`): with probability `p` it stays (reward 1),
/// otherwise it ends in the terminal state 1 (reward 1). Every return is the
/// episode's length.
pub(crate) fn self_loop(p: f64) -> Mdp {
    let out = |prob: f64, cum: f64, next: u32, terminated: bool| Outcome {
        prob,
        cum,
        reward: 1.0,
        next,
        reward_dist: Outcome::CONSTANT_REWARD,
        terminated,
        success: terminated,
    };
    Mdp {
        rows: 1,
        cols: 2,
        n_states: 2,
        n_actions: 1,
        actions: vec![Action::Stay],
        initial: vec![(0, 1.0)],
        terminal: vec![false, true],
        wall: vec![false, false],
        allowed: vec![1, 0],
        offsets: vec![0, 2, 2],
        outcomes: vec![out(p, p, 0, false), out(1.0 - p, 1.0, 1, true)].into(),
        reward_dists: Vec::new(),
        intended: vec![Mdp::NO_CELL; 2],
        discount: 1.0,
        episode_limit: None,
        earlier: Vec::new(),
        draws: Vec::new(),
    }
}

/// A learner with the defaults `docs/learners.md` lists, on `mdp` (whose discount it
/// uses, as the checker resolves a learner without its own).
pub(crate) fn learner(
    mdp: &Mdp,
    algorithm: crate::scenario::Algorithm,
) -> crate::scenario::Learner {
    use crate::scenario::{Exploration, InitialValues, Learner, Schedule, StepSize, StopRule};
    Learner {
        name: "test".into(),
        name_span: crate::ast::Span { start: 0, end: 0 },
        algorithm,
        exploration: Exploration::EpsilonGreedy(Schedule::Constant(0.1)),
        step_size: StepSize::Schedule(Schedule::Constant(0.1)),
        policy_step_size: Schedule::Constant(0.1),
        discount: mdp.discount,
        own_discount: None,
        initial: InitialValues::Constant(0.0),
        max_episodes: 500,
        stop: StopRule::Episodes,
        runs: 1,
        seed: 0,
        initial_entries: Vec::new(),
        experiences: Vec::new(),
        prediction: None,
        point: None,
    }
}
