//! The hand-written planning baselines, in plain Rust over flat arrays, without the
//! library: synchronous (Jacobi) value iteration on the slippery lake of [`lake_text`],
//! and in-place value iteration on the open field of benchmark 4 ([`in_place`]).
//!
//! The lake is FrozenLake at scale: `size` x `size`, start top left, goal bottom right
//! (reward 1, terminal), holes where `(7r + 13c) mod 29 = 0` (terminal, 0), every other
//! step 0. Each action moves as intended or to either side with probability 1/3 each;
//! a move off the grid stays. The loop keeps Gymnasium's order of four actions, three
//! outcomes each, and stops when the largest change of a sweep is below the tolerance.

/// What the rule makes of cell `(r, c)`.
fn cell(size: usize, r: usize, c: usize) -> u8 {
    match (r, c) {
        (0, 0) => b'S',
        _ if r == size - 1 && c == size - 1 => b'G',
        _ if (7 * r + 13 * c).is_multiple_of(29) => b'H',
        _ => b'F',
    }
}

/// The state a move `(dr, dc)` from cell `(r, c)` lands in: off the grid it stays.
fn landing(size: usize, r: usize, c: usize, (dr, dc): (isize, isize)) -> u32 {
    let (nr, nc) = (r.wrapping_add_signed(dr), c.wrapping_add_signed(dc));
    let s = if nr < size && nc < size {
        nr * size + nc
    } else {
        r * size + c
    };
    #[allow(clippy::cast_possible_truncation)] // a million states fit u32
    let s = s as u32;
    s
}

/// The lake as a scenario file for `rlscript solve`.
pub fn lake_text(size: usize) -> String {
    let mut text = String::with_capacity(size * (size + 6) + 200);
    text.push_str("scenario \"slippery lake\"\ngrid {\n");
    for r in 0..size {
        text.push_str("  ");
        text.extend((0..size).map(|c| char::from(cell(size, r, c))));
        text.push('\n');
    }
    text.push_str(
        "}\nlegend frozen-lake\nactions left down right up\ndynamics slippery\ndiscount 0.99\n",
    );
    text
}

/// The lake's transitions: per state, 4 actions x 3 next states; the reward of entering
/// a state; terminal states (never updated, worth 0).
pub struct Lake {
    next: Vec<u32>,
    reward: Vec<f64>,
    terminal: Vec<bool>,
}

impl Lake {
    pub fn new(size: usize) -> Lake {
        let n = size * size;
        let mut lake = Lake {
            next: Vec::with_capacity(n * 12),
            reward: vec![0.0; n],
            terminal: vec![false; n],
        };
        // left, down, right, up as (dr, dc); a slip turns by one either way.
        let moves: [(isize, isize); 4] = [(0, -1), (1, 0), (0, 1), (-1, 0)];
        for r in 0..size {
            for c in 0..size {
                let kind = cell(size, r, c);
                lake.terminal[r * size + c] = kind == b'G' || kind == b'H';
                lake.reward[r * size + c] = if kind == b'G' { 1.0 } else { 0.0 };
                for a in 0..4 {
                    for b in [(a + 3) % 4, a, (a + 1) % 4] {
                        lake.next.push(landing(size, r, c, moves[b]));
                    }
                }
            }
        }
        lake
    }

    pub fn n_states(&self) -> usize {
        self.terminal.len()
    }
}

/// Value iteration: `sweeps` synchronous sweeps at most, stopping once the largest change
/// is below `tolerance`. Returns `V` and the sweeps made.
pub fn value_iteration(lake: &Lake, gamma: f64, tolerance: f64, sweeps: u64) -> (Vec<f64>, u64) {
    let n = lake.n_states();
    let third = 1.0 / 3.0;
    let mut v = vec![0.0; n];
    let mut new = vec![0.0; n];
    let mut done = 0;
    while done < sweeps {
        let mut delta: f64 = 0.0;
        for s in 0..n {
            if lake.terminal[s] {
                continue;
            }
            let mut best = f64::NEG_INFINITY;
            for a in 0..4 {
                let mut q = 0.0;
                for &t in &lake.next[s * 12 + a * 3..s * 12 + a * 3 + 3] {
                    let t = t as usize;
                    q += third * (lake.reward[t] + gamma * v[t]);
                }
                best = best.max(q);
            }
            delta = delta.max((best - v[s]).abs());
            new[s] = best;
        }
        std::mem::swap(&mut v, &mut new);
        done += 1;
        if delta < tolerance {
            break;
        }
    }
    (v, done)
}

/// The open field of benchmark 4 (`big_grid` in `main.rs`): `size` x `size`, goal bottom
/// right (terminal, worth 0), -1 a step (a bump too), CS188's noise 0.2: the intended
/// move with probability 0.8 and each move at right angles with 0.1; off the grid stays.
pub struct Field {
    size: usize,
    /// Per state, 4 actions x 3 next states: intended, then the two at right angles.
    next: Vec<u32>,
    terminal: Vec<bool>,
}

impl Field {
    pub fn new(size: usize) -> Field {
        let n = size * size;
        let mut field = Field {
            size,
            next: Vec::with_capacity(n * 12),
            terminal: vec![false; n],
        };
        field.terminal[n - 1] = true;
        // up, right, down, left as (dr, dc): the file's `actions up right down left`.
        let moves: [(isize, isize); 4] = [(-1, 0), (0, 1), (1, 0), (0, -1)];
        for r in 0..size {
            for c in 0..size {
                for a in 0..4 {
                    for b in [a, (a + 3) % 4, (a + 1) % 4] {
                        field.next.push(landing(size, r, c, moves[b]));
                    }
                }
            }
        }
        field
    }
}

/// In-place value iteration on the field as `rlscript solve --method in-place` runs it:
/// from the lower bound `-1 / (1 - gamma)`, whole passes in the fast sweeping method's
/// four orders in turn (rows top down or bottom up, each row left to right or right to
/// left), `passes` at most, stopping once no value changes by `tolerance` times its
/// magnitude (at most 1). Returns `V` and the passes made.
pub fn in_place(field: &Field, gamma: f64, tolerance: f64, passes: u64) -> (Vec<f64>, u64) {
    const ORDERS: [(bool, bool); 4] = [(true, true), (false, false), (true, false), (false, true)];
    let size = field.size;
    let low = -1.0 / (1.0 - gamma);
    let mut v: Vec<f64> = field
        .terminal
        .iter()
        .map(|&t| if t { 0.0 } else { low })
        .collect();
    let mut done = 0;
    while done < passes {
        let (down, right) = ORDERS[(done % 4) as usize];
        let mut delta: f64 = 0.0;
        for i in 0..size {
            let r = if down { i } else { size - 1 - i };
            for j in 0..size {
                let s = r * size + if right { j } else { size - 1 - j };
                if field.terminal[s] {
                    continue;
                }
                let mut best = f64::NEG_INFINITY;
                for a in 0..4 {
                    let t = &field.next[s * 12 + a * 3..s * 12 + a * 3 + 3];
                    let future =
                        0.8 * v[t[0] as usize] + 0.1 * v[t[1] as usize] + 0.1 * v[t[2] as usize];
                    best = best.max(-1.0 + gamma * future);
                }
                let change = (best - v[s]).abs();
                if change > 0.0 {
                    delta = delta.max(change / best.abs().max(v[s].abs()).min(1.0));
                }
                v[s] = best;
            }
        }
        done += 1;
        if delta < tolerance {
            break;
        }
    }
    (v, done)
}
