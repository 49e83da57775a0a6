//! The Bellman backups of an [`Mdp`] for one discount, laid out for fast sweeps.
//!
//! For each allowed pair `(s, a)`, in state order and declared action order, the
//! expected reward `R(s, a) = sum_o p_o r_o` and the continuing outcomes as
//! `(gamma p_o, s'_o)`, so that `Q(s, a) = R(s, a) + sum_o (gamma p_o) V(s'_o)`.
//! Terminating outcomes, zero probabilities and a zero discount leave no continuing
//! entry, so a `-inf` value is never multiplied by 0.
//!
//! A grid has few distinct weights and expected rewards (`gamma / 3`, `2 gamma / 3`,
//! ...), so each is stored once in a table and the pairs and outcomes hold a `u32`
//! index into it: the same `f64`s, hence the same values bit for bit, in 8 bytes an
//! outcome instead of 12. Memory traffic bounds a sweep of a large model (a third of
//! that of reading `Outcome`s).

use super::mask_actions;
use crate::model::Mdp;

pub(crate) struct Backups {
    /// Pairs of state `s`: `state_start[s]..state_start[s + 1]`.
    state_start: Vec<u32>,
    /// The action of each pair.
    action: Vec<u8>,
    /// The expected reward of each pair, as an index into `values`.
    reward: Vec<u32>,
    /// Continuing outcomes of pair `p`: `pair_start[p]..pair_start[p + 1]`.
    pair_start: Vec<u32>,
    /// The weight `gamma p_o` of each continuing outcome, as an index into `values`.
    weight: Vec<u32>,
    next: Vec<u32>,
    /// The distinct rewards and weights, in first-seen order.
    values: Vec<f64>,
}

/// Gives each distinct `f64` (by its bits) one slot of a table.
struct Interner {
    slots: std::collections::HashMap<u64, u32>,
    values: Vec<f64>,
}

impl Interner {
    #[allow(clippy::cast_possible_truncation)] // at most one value per outcome, as `offsets`
    fn slot(&mut self, x: f64) -> u32 {
        let values = &mut self.values;
        *self.slots.entry(x.to_bits()).or_insert_with(|| {
            values.push(x);
            (values.len() - 1) as u32
        })
    }
}

// counts fit u32, as `Mdp::offsets` do; actions < 16
impl Backups {
    pub fn new(mdp: &Mdp, discount: f64) -> Backups {
        let mut b = Backups {
            state_start: Vec::with_capacity(mdp.n_states + 1),
            action: Vec::new(),
            reward: Vec::new(),
            pair_start: vec![0],
            weight: Vec::new(),
            next: Vec::new(),
            values: Vec::new(),
        };
        let mut table = Interner {
            slots: std::collections::HashMap::new(),
            values: Vec::new(),
        };
        b.state_start.push(0);
        for s in 0..mdp.n_states {
            for a in mask_actions(mdp.allowed[s]) {
                let mut reward = 0.0;
                for o in mdp.outcomes(s, a) {
                    if o.prob == 0.0 {
                        continue;
                    }
                    reward += o.prob * o.reward;
                    let weight = discount * o.prob;
                    if !o.terminated && weight != 0.0 {
                        b.weight.push(table.slot(weight));
                        b.next.push(o.next);
                    }
                }
                b.action.push(a as u8);
                b.reward.push(table.slot(reward));
                b.pair_start.push(b.weight.len() as u32);
            }
            b.state_start.push(b.reward.len() as u32);
        }
        b.values = table.values;
        b
    }

    /// The pairs of state `s` as `(pair index, action)`.
    #[inline]
    pub fn pairs(&self, s: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let range = self.state_start[s] as usize..self.state_start[s + 1] as usize;
        range.map(|p| (p, usize::from(self.action[p])))
    }

    /// The continuing outcomes of pair `p` as `(gamma p_o, s'_o)`.
    pub fn terms(&self, p: usize) -> impl Iterator<Item = (f64, usize)> + '_ {
        let range = self.pair_start[p] as usize..self.pair_start[p + 1] as usize;
        let weights = self.weight[range.clone()].iter();
        weights
            .zip(&self.next[range])
            .map(|(&w, &next)| (self.values[w as usize], next as usize))
    }

    /// The smallest expected reward of any pair (0 when there is none).
    pub fn min_reward(&self) -> f64 {
        self.reward
            .iter()
            .map(|&r| self.values[r as usize])
            .fold(0.0, f64::min)
    }

    /// Whether state `s` has an allowed action (terminal and wall states have none).
    #[inline]
    pub fn has_pairs(&self, s: usize) -> bool {
        self.state_start[s] < self.state_start[s + 1]
    }

    /// `Q` of pair `p` from `v` (always inlined: it is the inner loop of every sweep).
    #[inline(always)]
    pub fn q(&self, p: usize, v: &[f64]) -> f64 {
        let range = self.pair_start[p] as usize..self.pair_start[p + 1] as usize;
        let mut total = self.values[self.reward[p] as usize];
        for (&w, &next) in self.weight[range.clone()].iter().zip(&self.next[range]) {
            total += self.values[w as usize] * v[next as usize];
        }
        total
    }

    /// `max_a Q(s, a)` from `v`; 0 when `s` has no allowed action (always inlined, into
    /// each sweep's loop over states: a call a state cost 7% of a sweep).
    #[inline(always)]
    pub fn backup(&self, s: usize, v: &[f64]) -> f64 {
        let range = self.state_start[s] as usize..self.state_start[s + 1] as usize;
        if range.is_empty() {
            return 0.0;
        }
        // Never NaN (see the module docs), so a comparison is as good as `f64::max`.
        let mut best = f64::NEG_INFINITY;
        for p in range {
            let q = self.q(p, v);
            if q > best {
                best = q;
            }
        }
        best
    }
}
