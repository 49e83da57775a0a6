//! `rlscript play`, the model: the person is the agent. [`PlayState`] takes keys
//! ([`Key`]) and steps the compiled model with the core's simulator ([`crate::sim`]), from
//! one [`Rng`] seeded once, so a key sequence replays the same episodes. It keeps what the
//! screen shows (the position, the discounted return so far, the steps, the last reward)
//! and, in mystery mode, the shuffled keys and what the person has found out about each
//! cell. At the end of an episode it has the optimum's (and the `--against` learners')
//! exact expected return and length from the same start ([`crate::plan::evaluate`]).
//! Drawing is [`super::play_view`]'s; reading the terminal is `cli::play`'s.

use std::collections::BTreeMap;

use crate::model::Mdp;
use crate::plan::{self, Policy};
use crate::report::{Spread, episode_length};
use crate::rng::Rng;
use crate::scenario::{Action, Scenario};
use crate::sim;

/// A key press, as the model reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    Up,
    Down,
    Left,
    Right,
    Char(char),
}

/// The keys of each action in normal mode; the help line lists those the file declares.
/// The diagonals are the roguelike `y u b n`, since `q` quits.
const ACTION_KEYS: [(Action, &str); 10] = [
    (Action::Up, "w"),
    (Action::Left, "a"),
    (Action::Down, "s"),
    (Action::Right, "d"),
    (Action::UpLeft, "y"),
    (Action::UpRight, "u"),
    (Action::DownLeft, "b"),
    (Action::DownRight, "n"),
    (Action::Stay, "."),
    (Action::Exit, "e"),
];

/// The keys of `action` in normal mode (besides the arrows of the compass moves).
#[must_use]
pub fn action_key(action: Action) -> &'static str {
    ACTION_KEYS
        .iter()
        .find(|(a, _)| *a == action)
        .map_or("", |(_, k)| k)
}

/// The mystery key of the `i`-th shuffled slot: `1` to `9`, then `0`.
#[must_use]
pub fn mystery_key(i: usize) -> char {
    char::from_digit(((i + 1) % 10) as u32, 10).unwrap_or('?')
}

/// Someone whose expected return the person's is set against: the optimum, or a learner
/// through each of its runs' greedy policies (their mean is reported).
#[derive(Debug, Clone)]
pub struct Rival {
    pub name: String,
    pub policies: Vec<Vec<Option<usize>>>,
}

/// A rival's exact figures from one start: the mean over its policies.
#[derive(Debug, Clone, PartialEq)]
pub struct RivalFigures {
    pub name: String,
    /// The expected discounted return of an episode as the model runs it.
    pub expected_return: Option<f64>,
    /// The expected number of steps of an episode.
    pub expected_length: Option<f64>,
}

/// What the person has found out about a cell in mystery mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Revealed {
    /// Been there (the start), not yet entered by a move.
    Visited,
    /// Entered with this reward, and the game went on.
    Reward(f64),
    /// Entering it ended the game: `won` when that was a goal.
    Ended { reward: f64, won: bool },
}

/// The last step, as the screen tells it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LastStep {
    pub action: usize,
    pub reward: f64,
    /// The agent did not land where the action meant to go: a slip, a gust of wind, or a
    /// cliff that sent it back to the start.
    pub diverted: bool,
    /// The cell the action meant to go to ([`Mdp::intended`]).
    pub intended: usize,
}

/// How an episode ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Ending {
    pub won: bool,
    /// Cut at the episode limit, not terminated.
    pub truncated: bool,
    /// The optimum first, then each `--against` learner in the order named.
    pub rivals: Vec<RivalFigures>,
}

/// The game: everything the screen shows, changed only by [`PlayState::press`].
#[derive(Debug, Clone)]
pub struct PlayState<'a> {
    pub scenario: &'a Scenario,
    pub mdp: &'a Mdp,
    rng: Rng,
    rivals: Vec<Rival>,
    /// Mystery mode: the action of each key slot, shuffled by the seed.
    pub mystery: Option<Vec<usize>>,
    /// Per state, what mystery mode has shown of it (kept across episodes).
    pub revealed: Vec<Option<Revealed>>,
    pub episode: u64,
    pub start: usize,
    pub state: usize,
    pub steps: u64,
    /// The discounted return so far, `sum γ^t r_t`: what the optimum's expected return is.
    pub ret: f64,
    weight: f64,
    pub last: Option<LastStep>,
    /// A key that did nothing, and why.
    pub note: Option<&'static str>,
    pub ending: Option<Ending>,
    pub quit: bool,
    figures: BTreeMap<usize, Vec<RivalFigures>>,
}

impl<'a> PlayState<'a> {
    /// A game on this model, its randomness from `seed`. `rivals`: the optimum first.
    #[must_use]
    pub fn new(
        scenario: &'a Scenario,
        mdp: &'a Mdp,
        seed: u64,
        mystery: bool,
        rivals: Vec<Rival>,
    ) -> PlayState<'a> {
        let mut rng = Rng::new(seed);
        let mystery = mystery.then(|| shuffled(mdp.n_actions, &mut rng));
        let mut game = PlayState {
            scenario,
            mdp,
            rng,
            rivals,
            mystery,
            revealed: vec![None; mdp.n_states],
            episode: 0,
            start: 0,
            state: 0,
            steps: 0,
            ret: 0.0,
            weight: 1.0,
            last: None,
            note: None,
            ending: None,
            quit: false,
            figures: BTreeMap::new(),
        };
        game.restart();
        game
    }

    /// Start a new episode from a start the generator picks.
    fn restart(&mut self) {
        self.episode += 1;
        self.start = sim::start(self.mdp, self.rng.uniform());
        self.state = self.start;
        self.steps = 0;
        self.ret = 0.0;
        self.weight = 1.0;
        self.last = None;
        self.ending = None;
        self.revealed[self.start].get_or_insert(Revealed::Visited);
    }

    /// Take a key: a move, `r` (a new episode) or `q` (quit).
    pub fn press(&mut self, key: Key) {
        self.note = None;
        match key {
            Key::Char('q' | 'Q') => self.quit = true,
            Key::Char('r' | 'R') => self.restart(),
            _ if self.ending.is_some() => self.note = Some("the episode is over: r plays again"),
            _ => match self.action_of(key) {
                Some(a) => self.act(a),
                None => self.note = Some("that key does nothing here; the help line has the keys"),
            },
        }
    }

    /// The action a key stands for, among the declared ones.
    fn action_of(&self, key: Key) -> Option<usize> {
        if let Some(slots) = &self.mystery {
            let Key::Char(c) = key else { return None };
            return (0..slots.len())
                .find(|&i| mystery_key(i) == c)
                .map(|i| slots[i]);
        }
        let action = match key {
            Key::Up => Action::Up,
            Key::Down => Action::Down,
            Key::Left => Action::Left,
            Key::Right => Action::Right,
            Key::Char(c) => {
                let c = c.to_ascii_lowercase().to_string();
                ACTION_KEYS.iter().find(|(_, k)| *k == c)?.0
            }
        };
        self.mdp.actions.iter().position(|&a| a == action)
    }

    /// Take action `a` with the file's own dynamics.
    fn act(&mut self, a: usize) {
        let s = self.state;
        if !self.mdp.is_allowed(s, a) {
            self.note = Some(if self.mystery.is_some() {
                "nothing happened"
            } else {
                "that action is not allowed on this cell"
            });
            return;
        }
        let u = self.rng.uniform();
        let rng = &mut self.rng;
        let t = sim::step(self.mdp, s, a, u, || rng.uniform());
        self.ret += self.weight * t.reward;
        self.weight *= self.mdp.discount;
        self.steps += 1;
        self.state = t.next;
        let intended = self.mdp.intended[s * self.mdp.n_actions + a] as usize;
        self.last = Some(LastStep {
            action: a,
            reward: t.reward,
            diverted: t.next != intended,
            intended,
        });
        let truncated = !t.terminated && self.mdp.episode_limit.is_some_and(|l| self.steps >= l);
        self.revealed[t.next] = Some(if t.terminated {
            Revealed::Ended {
                reward: t.reward,
                won: t.success,
            }
        } else {
            Revealed::Reward(t.reward)
        });
        if t.terminated || truncated {
            self.ending = Some(Ending {
                won: t.success,
                truncated,
                rivals: self.rival_figures(self.start),
            });
        }
    }

    /// The rivals' figures from `start`, computed once per start.
    fn rival_figures(&mut self, start: usize) -> Vec<RivalFigures> {
        let (mdp, rivals) = (self.mdp, &self.rivals);
        self.figures
            .entry(start)
            .or_insert_with(|| figures_from(mdp, start, rivals))
            .clone()
    }
}

/// Each rival's exact expected return and length of an episode from `start`.
fn figures_from(mdp: &Mdp, start: usize, rivals: &[Rival]) -> Vec<RivalFigures> {
    let mut from_start = mdp.clone();
    from_start.initial = vec![(start, 1.0)];
    rivals
        .iter()
        .map(|rival| {
            let evaluations: Vec<_> = rival
                .policies
                .iter()
                .map(|p| plan::evaluate(&from_start, mdp.discount, Policy::Deterministic(p)))
                .collect();
            let mean = |f: &dyn Fn(&plan::Evaluation) -> Option<f64>| {
                Spread::of(evaluations.iter().map(f)).map(|s| s.mean)
            };
            RivalFigures {
                name: rival.name.clone(),
                expected_return: mean(&plan::Evaluation::return_in_episode),
                expected_length: mean(&episode_length),
            }
        })
        .collect()
}

/// The actions `0..n` in an order the generator picks (Fisher–Yates).
fn shuffled(n: usize, rng: &mut Rng) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.below(i + 1));
    }
    order
}
