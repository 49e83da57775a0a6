//! The yardstick: Q-learning and SARSA written by hand for two fixed maps, with no
//! interpreter in between. It shares nothing with rlscript but the published rules, so
//! it is an honest reference:
//!
//! - the same PRNG, seeded the same way (PCG-XSL-RR 128/64 from `rand_pcg`, the state
//!   from two splitmix64 outputs, stream `replicate * 2^64 + seed`), the same `f64`
//!   conversion (top 53 bits times 2^-53) and Lemire's method for integers below `n`;
//! - ε-greedy with one uniform draw, a uniformly random action when it is below ε, and
//!   otherwise a greedy action with exactly equal maxima broken by one more draw;
//! - the same update `Q(S, A) += α (target - Q(S, A))`, terminal targets not bootstrapped,
//!   truncation (FrozenLake's 200 steps) bootstrapped;
//! - the maps compiled to flat arrays the way anyone would write them: per state-action
//!   at most three successors with cumulative probabilities (FrozenLake), or one
//!   successor, reward and end flag (cliff walking).
//!
//! Because the random streams line up, for the same seed it computes bit for bit the same
//! Q table as rlscript; the benchmark checks that before timing anything.

use rand::RngCore;
use rand_pcg::Pcg64;

pub const ACTIONS: usize = 4;

pub struct Rng(Pcg64);

fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    pub fn replicate(seed: u64, replicate: u32) -> Rng {
        let mut x = seed ^ u64::from(replicate).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let hi = splitmix64(&mut x);
        let lo = splitmix64(&mut x);
        let state = (u128::from(hi) << 64) | u128::from(lo);
        let stream = (u128::from(replicate) << 64) | u128::from(seed);
        Rng(Pcg64::new(state, stream))
    }

    #[inline]
    #[allow(clippy::cast_precision_loss)]
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }

    #[inline]
    #[allow(clippy::cast_possible_truncation)]
    fn below(&mut self, n: u64) -> usize {
        let mut m = u128::from(self.0.next_u64()) * u128::from(n);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = u128::from(self.0.next_u64()) * u128::from(n);
            }
        }
        (m >> 64) as usize
    }
}

/// A fixed map: where a step goes, what it pays, whether it ends the episode.
pub trait World {
    fn states(&self) -> usize;
    const START: usize;
    const GAMMA: f64;
    const LIMIT: u64;
    fn terminal(&self, s: usize) -> bool;
    fn step(&self, s: usize, a: usize, rng: &mut Rng) -> (usize, f64, bool);
}

/// Gymnasium's FrozenLake 8x8 map, slippery: the intended move and both perpendicular
/// ones with probability 1/3 each, moves off the grid stay, 1 for reaching `G`.
pub struct FrozenLake {
    terminal: [bool; 64],
    /// Per `s * 4 + a`: up to three distinct successors in increasing order.
    next: [[u8; 3]; 64 * ACTIONS],
    cum: [[f64; 3]; 64 * ACTIONS],
    len: [u8; 64 * ACTIONS],
}

const LAKE: [&[u8; 8]; 8] = [
    b"SFFFFFFF",
    b"FFFFFFFF",
    b"FFFHFFFF",
    b"FFFFFHFF",
    b"FFFHFFFF",
    b"FHHFFFHF",
    b"FHFFHFHF",
    b"FFFHFFFG",
];
const GOAL: usize = 63;

impl FrozenLake {
    pub fn new() -> FrozenLake {
        let mut lake = FrozenLake {
            terminal: [false; 64],
            next: [[0; 3]; 64 * ACTIONS],
            cum: [[1.0; 3]; 64 * ACTIONS],
            len: [0; 64 * ACTIONS],
        };
        for s in 0..64 {
            lake.terminal[s] = matches!(LAKE[s / 8][s % 8], b'H' | b'G');
        }
        // Actions left, down, right, up (Gymnasium's order); slips to a - 1, a, a + 1.
        let delta: [(i32, i32); 4] = [(0, -1), (1, 0), (0, 1), (-1, 0)];
        for s in 0..64 {
            for a in 0..ACTIONS {
                let mut targets = [0usize; 3];
                for (k, b) in [(a + 3) % 4, a, (a + 1) % 4].into_iter().enumerate() {
                    let r = (s / 8) as i32 + delta[b].0;
                    let c = (s % 8) as i32 + delta[b].1;
                    targets[k] = (r.clamp(0, 7) * 8 + c.clamp(0, 7)) as usize;
                }
                targets.sort_unstable();
                let i = s * ACTIONS + a;
                let (mut n, mut cum) = (0, 0.0);
                let mut k = 0;
                while k < 3 {
                    let mut p = 1.0 / 3.0;
                    while k + 1 < 3 && targets[k + 1] == targets[k] {
                        p += 1.0 / 3.0;
                        k += 1;
                    }
                    cum += p;
                    lake.next[i][n] = targets[k] as u8;
                    lake.cum[i][n] = cum;
                    n += 1;
                    k += 1;
                }
                lake.cum[i][n - 1] = 1.0;
                lake.len[i] = n as u8;
            }
        }
        lake
    }
}

impl World for FrozenLake {
    fn states(&self) -> usize {
        64
    }
    const START: usize = 0;
    const GAMMA: f64 = 0.99;
    const LIMIT: u64 = 200;

    #[inline]
    fn terminal(&self, s: usize) -> bool {
        self.terminal[s]
    }

    #[inline]
    fn step(&self, s: usize, a: usize, rng: &mut Rng) -> (usize, f64, bool) {
        let i = s * ACTIONS + a;
        let n = self.len[i] as usize;
        let mut k = 0;
        if n > 1 {
            let u = rng.uniform();
            while k + 1 < n && u >= self.cum[i][k] {
                k += 1;
            }
        }
        let next = self.next[i][k] as usize;
        let reward = if next == GOAL { 1.0 } else { 0.0 };
        (next, reward, self.terminal[next])
    }
}

/// The slippery lake of `sweep::lake_text` at any size (benchmark 9): start top left, goal
/// bottom right (1, terminal), holes where `(7r + 13c) mod 29 = 0`, actions left, down,
/// right, up, each the intended move or either side with 1/3 each, no episode limit
/// (rlscript's safety cap of a million steps). Compiled as [`FrozenLake`] is: per
/// state-action up to three distinct successors in increasing order.
pub struct BigLake {
    terminal: Vec<bool>,
    next: Vec<[u32; 3]>,
    cum: Vec<[f64; 3]>,
    len: Vec<u8>,
    goal: usize,
}

impl BigLake {
    pub fn new(size: usize) -> BigLake {
        let n = size * size;
        let hole = |r: usize, c: usize| (r, c) != (0, 0) && (7 * r + 13 * c).is_multiple_of(29);
        let mut lake = BigLake {
            terminal: (0..n)
                .map(|s| hole(s / size, s % size) || s == n - 1)
                .collect(),
            next: vec![[0; 3]; n * ACTIONS],
            cum: vec![[1.0; 3]; n * ACTIONS],
            len: vec![0; n * ACTIONS],
            goal: n - 1,
        };
        let delta: [(i64, i64); 4] = [(0, -1), (1, 0), (0, 1), (-1, 0)];
        let last = size as i64 - 1;
        for s in 0..n {
            for a in 0..ACTIONS {
                let mut targets = [0u32; 3];
                for (k, b) in [(a + 3) % 4, a, (a + 1) % 4].into_iter().enumerate() {
                    let r = (s / size) as i64 + delta[b].0;
                    let c = (s % size) as i64 + delta[b].1;
                    let (r, c) = if (0..=last).contains(&r) && (0..=last).contains(&c) {
                        (r, c)
                    } else {
                        ((s / size) as i64, (s % size) as i64)
                    };
                    #[allow(clippy::cast_possible_truncation)] // a million states fit u32
                    let t = (r * size as i64 + c) as u32;
                    targets[k] = t;
                }
                targets.sort_unstable();
                let i = s * ACTIONS + a;
                let (mut m, mut cum, mut k) = (0, 0.0, 0);
                while k < 3 {
                    let mut p = 1.0 / 3.0;
                    while k + 1 < 3 && targets[k + 1] == targets[k] {
                        p += 1.0 / 3.0;
                        k += 1;
                    }
                    cum += p;
                    lake.next[i][m] = targets[k];
                    lake.cum[i][m] = cum;
                    m += 1;
                    k += 1;
                }
                lake.cum[i][m - 1] = 1.0;
                lake.len[i] = m as u8;
            }
        }
        lake
    }
}

impl World for BigLake {
    fn states(&self) -> usize {
        self.terminal.len()
    }
    const START: usize = 0;
    const GAMMA: f64 = 0.99;
    const LIMIT: u64 = 1_000_000;

    #[inline]
    fn terminal(&self, s: usize) -> bool {
        self.terminal[s]
    }

    #[inline]
    fn step(&self, s: usize, a: usize, rng: &mut Rng) -> (usize, f64, bool) {
        let i = s * ACTIONS + a;
        let n = self.len[i] as usize;
        let mut k = 0;
        if n > 1 {
            let u = rng.uniform();
            while k + 1 < n && u >= self.cum[i][k] {
                k += 1;
            }
        }
        let next = self.next[i][k] as usize;
        let reward = if next == self.goal { 1.0 } else { 0.0 };
        (next, reward, self.terminal[next])
    }
}

/// Sutton & Barto's cliff walking (Gymnasium CliffWalking-v1): 4 x 12, -1 a step, -100
/// and back to the start for the cliff, the episode ends on the goal.
pub struct Cliff {
    next: [u8; 48 * ACTIONS],
    reward: [f64; 48 * ACTIONS],
    done: [bool; 48 * ACTIONS],
}

impl Cliff {
    pub fn new() -> Cliff {
        let mut cliff = Cliff {
            next: [0; 48 * ACTIONS],
            reward: [-1.0; 48 * ACTIONS],
            done: [false; 48 * ACTIONS],
        };
        // Actions up, right, down, left.
        let delta: [(i32, i32); 4] = [(-1, 0), (0, 1), (1, 0), (0, -1)];
        for s in 0..48 {
            for (a, (dr, dc)) in delta.into_iter().enumerate() {
                let r = ((s / 12) as i32 + dr).clamp(0, 3);
                let c = ((s % 12) as i32 + dc).clamp(0, 11);
                let mut t = (r * 12 + c) as usize;
                let i = s * ACTIONS + a;
                if r == 3 && (1..=10).contains(&c) {
                    cliff.reward[i] = -100.0;
                    t = Self::START;
                }
                cliff.done[i] = t == 47;
                cliff.next[i] = t as u8;
            }
        }
        cliff
    }
}

impl World for Cliff {
    fn states(&self) -> usize {
        48
    }
    const START: usize = 36;
    const GAMMA: f64 = 1.0;
    const LIMIT: u64 = 1_000_000;

    #[inline]
    fn terminal(&self, s: usize) -> bool {
        // The cliff cells are never occupied but, as in rlscript, not terminal either.
        s == 47
    }

    #[inline]
    fn step(&self, s: usize, a: usize, _: &mut Rng) -> (usize, f64, bool) {
        let i = s * ACTIONS + a;
        (self.next[i] as usize, self.reward[i], self.done[i])
    }
}

#[inline]
fn act(row: &[f64], epsilon: f64, rng: &mut Rng) -> usize {
    if rng.uniform() < epsilon {
        return rng.below(ACTIONS as u64);
    }
    let best = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ties = row.iter().filter(|&&x| x == best).count();
    if ties == 1 {
        return row.iter().position(|&x| x == best).unwrap_or(0);
    }
    let k = rng.below(ties as u64);
    row.iter()
        .enumerate()
        .filter(|&(_, &x)| x == best)
        .nth(k)
        .map_or(0, |(a, _)| a)
}

/// The result of one run: the final table, the return of every episode, the steps.
pub struct Trained {
    pub q: Vec<f64>,
    pub returns: Vec<f64>,
    pub steps: u64,
}

/// One run of Q-learning (`SARSA = false`) or SARSA on `world`.
pub fn train<W: World, const SARSA: bool>(
    world: &W,
    episodes: usize,
    alpha: f64,
    epsilon: f64,
    seed: u64,
) -> Trained {
    train_replicate::<W, SARSA>(world, episodes, (alpha, epsilon), seed, 0)
}

/// Replicate `replicate` (its own random stream, as rlscript's runs) of [`train`].
pub fn train_replicate<W: World, const SARSA: bool>(
    world: &W,
    episodes: usize,
    (alpha, epsilon): (f64, f64),
    seed: u64,
    replicate: u32,
) -> Trained {
    let mut rng = Rng::replicate(seed, replicate);
    let states = world.states();
    let mut q = vec![0.0; states * ACTIONS];
    for s in 0..states {
        if world.terminal(s) {
            q[s * ACTIONS..(s + 1) * ACTIONS].fill(f64::NEG_INFINITY);
        }
    }
    let mut returns = Vec::with_capacity(episodes);
    let mut steps = 0;
    for _ in 0..episodes {
        let mut s = W::START;
        let mut a = act(&q[s * ACTIONS..(s + 1) * ACTIONS], epsilon, &mut rng);
        let (mut ret, mut length) = (0.0, 0);
        loop {
            let (next, reward, done) = world.step(s, a, &mut rng);
            length += 1;
            ret += reward;
            let i = s * ACTIONS + a;
            if done {
                q[i] += alpha * (reward - q[i]);
                break;
            }
            let row = next * ACTIONS..(next + 1) * ACTIONS;
            let cut = length >= W::LIMIT;
            let chosen = if SARSA {
                let b = act(&q[row.clone()], epsilon, &mut rng);
                q[i] += alpha * (reward + W::GAMMA * q[next * ACTIONS + b] - q[i]);
                b
            } else {
                let best = q[row.clone()]
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                q[i] += alpha * (reward + W::GAMMA * best - q[i]);
                if cut {
                    break;
                }
                act(&q[row], epsilon, &mut rng)
            };
            if cut {
                break;
            }
            s = next;
            a = chosen;
        }
        steps += length;
        returns.push(ret);
    }
    Trained { q, returns, steps }
}

/// One replicate's place in [`train_lockstep`].
struct Stream {
    rng: Rng,
    q: Vec<f64>,
    returns: Vec<f64>,
    steps: u64,
    s: usize,
    a: usize,
    ret: f64,
    length: u64,
}

/// The replicates `runs` of Q-learning's [`train_replicate`], stepped in lockstep: one
/// step of each run in turn, so that the CPU overlaps the runs' chains of dependent
/// loads and updates (issue #16's stretch target). Each run makes the very steps and
/// draws it makes alone, so the results are the same bit for bit (benchmark 9 checks).
pub fn train_lockstep<W: World>(
    world: &W,
    episodes: usize,
    (alpha, epsilon): (f64, f64),
    seed: u64,
    runs: std::ops::Range<u32>,
) -> Vec<Trained> {
    let start = |st: &mut Stream| {
        st.s = W::START;
        st.a = act(
            &st.q[W::START * ACTIONS..(W::START + 1) * ACTIONS],
            epsilon,
            &mut st.rng,
        );
        st.ret = 0.0;
        st.length = 0;
    };
    let mut streams: Vec<Stream> = runs
        .map(|i| {
            let mut q = vec![0.0; world.states() * ACTIONS];
            for s in (0..world.states()).filter(|&s| world.terminal(s)) {
                q[s * ACTIONS..(s + 1) * ACTIONS].fill(f64::NEG_INFINITY);
            }
            let mut st = Stream {
                rng: Rng::replicate(seed, i),
                q,
                returns: Vec::with_capacity(episodes),
                steps: 0,
                s: 0,
                a: 0,
                ret: 0.0,
                length: 0,
            };
            start(&mut st);
            st
        })
        .collect();
    let mut live = if episodes == 0 { 0 } else { streams.len() };
    let mut finished = vec![episodes == 0; streams.len()];
    while live > 0 {
        for (st, finished) in streams.iter_mut().zip(&mut finished) {
            if *finished {
                continue;
            }
            let (next, reward, done) = world.step(st.s, st.a, &mut st.rng);
            st.length += 1;
            st.ret += reward;
            let i = st.s * ACTIONS + st.a;
            let ended = if done {
                st.q[i] += alpha * (reward - st.q[i]);
                true
            } else {
                let row = next * ACTIONS..(next + 1) * ACTIONS;
                let best = st.q[row.clone()]
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                st.q[i] += alpha * (reward + W::GAMMA * best - st.q[i]);
                let cut = st.length >= W::LIMIT;
                if !cut {
                    st.a = act(&st.q[row], epsilon, &mut st.rng);
                    st.s = next;
                }
                cut
            };
            if !ended {
                continue;
            }
            st.steps += st.length;
            st.returns.push(st.ret);
            if st.returns.len() == episodes {
                *finished = true;
                live -= 1;
                continue;
            }
            start(st);
        }
    }
    streams
        .into_iter()
        .map(|st| Trained {
            q: st.q,
            returns: st.returns,
            steps: st.steps,
        })
        .collect()
}
