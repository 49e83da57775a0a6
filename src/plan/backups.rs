//! The Bellman backups of an [`Mdp`] for one discount, laid out for fast sweeps.
//!
//! For each allowed pair `(s, a)`, in state order and declared action order, the
//! expected reward `R(s, a) = sum_o p_o r_o` and the continuing outcomes as
//! `(gamma p_o, s'_o)`, so that `Q(s, a) = R(s, a) + sum_o (gamma p_o) V(s'_o)`.
//! Terminating outcomes, zero probabilities and a zero discount leave no continuing
//! entry, so a `-inf` value is never multiplied by 0.
//!
//! The backups are stored by *shape*, since loads bound a sweep. A state keeps only its
//! distinct successors, in first-seen order, and the index of its shape: its pairs'
//! actions, expected rewards and terms, where a term is a weight and the place of its
//! successor in the state's list (`0..k`). Every inner cell of a slippery lake has one
//! shape (a 1000 x 1000 grid has 9), so a state takes 8 bytes and 4 a successor (24 on a
//! lake, against 136 when each pair and outcome was stored), the shapes stay in the
//! cache, and a backup reads each successor's value once (4 reads for a lake's 12 terms).
//! The terms are the same `f64`s in the same order as when each outcome was stored, so
//! every value is the same bit for bit. A model whose states all differ (a `states` block
//! with its own numbers everywhere) has a shape per state: then the table is about twice
//! as large as storing each pair and outcome was, 16 bytes a term.

use std::collections::HashMap;

use super::mask_actions;
use crate::model::Mdp;

pub(crate) struct Backups {
    /// Per state, its shape and where its successors start in `successors`.
    states: Vec<StateRow>,
    /// Each state's distinct continuing successors, in first-seen order.
    successors: Vec<u32>,
    shapes: Vec<Shape>,
    /// The pairs of every shape, shape after shape.
    pairs: Vec<PairRow>,
    /// The terms of every pair, pair after pair.
    terms: Vec<Term>,
}

#[derive(Clone, Copy)]
struct StateRow {
    shape: u32,
    first: u32,
}

/// What the states of one shape share.
#[derive(Clone, Copy)]
struct Shape {
    /// Its pairs: `pairs[start..end]`.
    start: u32,
    end: u32,
    /// How many successors a state of this shape has.
    width: u32,
    /// The terms every pair has when they all have as many (1 to 4), else 0: such a
    /// shape's backup is a loop of known length, which the compiler unrolls.
    uniform: u32,
}

/// One allowed action of a shape: its expected reward and its terms, `terms[start..end]`.
#[derive(Clone, Copy)]
struct PairRow {
    reward: f64,
    start: u32,
    end: u32,
    action: u8,
}

/// One continuing outcome of a pair: `weight * V(successors[first + local])`.
#[derive(Clone, Copy)]
struct Term {
    weight: f64,
    local: u32,
}

/// A pair of one state, as [`Backups::pairs`] gives it, for [`Backups::q`] and
/// [`Backups::terms`].
#[derive(Clone, Copy)]
pub(crate) struct Pair {
    index: u32,
    first: u32,
}

/// Gives each distinct `f64` (by its bits) one slot of a table.
#[derive(Default)]
struct Interner {
    slots: HashMap<u64, u32>,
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

/// What the shapes are built from: one state at a time, encoded as
/// `[pairs, (action, reward, terms, (local, weight) * terms) * pairs]`.
#[derive(Default)]
struct Builder {
    numbers: Interner,
    /// Each distinct encoding and its shape index (first-seen order).
    shapes: HashMap<Box<[u32]>, u32>,
    /// The state being encoded, and its successors.
    code: Vec<u32>,
    successors: Vec<u32>,
}

/// A state with at most this many successors reads their values once into a local array
/// in a backup (8 covers the king's moves).
const GATHERED: usize = 8;

/// A state with more successors than this finds a successor's place through a map,
/// not by a scan (a `states` block may give one state thousands).
const SCAN: usize = 32;

// counts fit u32, as `Mdp::offsets` do; actions < 16
#[allow(clippy::cast_possible_truncation)]
impl Builder {
    /// Encodes state `s`, leaving its successors in `self.successors`; returns its shape.
    fn shape_of(&mut self, mdp: &Mdp, discount: f64, s: usize) -> u32 {
        self.code.clear();
        self.successors.clear();
        let mut places: HashMap<u32, u32> = HashMap::new();
        self.code.push(0);
        for a in mask_actions(mdp.allowed[s]) {
            self.code[0] += 1;
            let head = self.code.len();
            self.code.extend([a as u32, 0, 0]);
            let mut reward = 0.0;
            for o in mdp.outcomes(s, a) {
                if o.prob == 0.0 {
                    continue;
                }
                reward += o.prob * o.reward;
                let weight = discount * o.prob;
                if !o.terminated && weight != 0.0 {
                    let local = self.place(&mut places, o.next);
                    self.code.push(local);
                    self.code.push(self.numbers.slot(weight));
                    self.code[head + 2] += 1;
                }
            }
            self.code[head + 1] = self.numbers.slot(reward);
        }
        let next = self.shapes.len() as u32;
        if let Some(&shape) = self.shapes.get(self.code.as_slice()) {
            return shape;
        }
        self.shapes
            .insert(self.code.clone().into_boxed_slice(), next);
        next
    }

    /// The place of `next` in the state's successors, added at the end if new.
    fn place(&mut self, places: &mut HashMap<u32, u32>, next: u32) -> u32 {
        let found = if self.successors.len() <= SCAN {
            self.successors.iter().position(|&x| x == next)
        } else {
            if places.is_empty() {
                places.extend(
                    self.successors
                        .iter()
                        .enumerate()
                        .map(|(i, &x)| (x, i as u32)),
                );
            }
            places.get(&next).map(|&i| i as usize)
        };
        found.map_or_else(
            || {
                self.successors.push(next);
                if !places.is_empty() {
                    places.insert(next, self.successors.len() as u32 - 1);
                }
                self.successors.len() as u32 - 1
            },
            |i| i as u32,
        )
    }
}

#[allow(clippy::cast_possible_truncation)] // counts fit u32, as `Mdp::offsets` do
impl Backups {
    pub fn new(mdp: &Mdp, discount: f64) -> Backups {
        let mut builder = Builder::default();
        let mut states = Vec::with_capacity(mdp.n_states);
        let mut successors = Vec::new();
        for s in 0..mdp.n_states {
            let shape = builder.shape_of(mdp, discount, s);
            states.push(StateRow {
                shape,
                first: successors.len() as u32,
            });
            successors.extend_from_slice(&builder.successors);
        }
        let mut b = Backups {
            states,
            successors,
            shapes: Vec::with_capacity(builder.shapes.len()),
            pairs: Vec::new(),
            terms: Vec::new(),
        };
        let mut codes: Vec<(u32, Box<[u32]>)> =
            builder.shapes.into_iter().map(|(c, k)| (k, c)).collect();
        codes.sort_unstable_by_key(|(k, _)| *k);
        for (_, code) in codes {
            b.push_shape(&code, &builder.numbers.values);
        }
        b
    }

    /// Appends the shape of encoding `code` ([`Builder`]), whose numbers are `values`.
    fn push_shape(&mut self, code: &[u32], values: &[f64]) {
        let start = self.pairs.len() as u32;
        let mut at = 1;
        let mut width = 0;
        for _ in 0..code[0] {
            let (action, reward, n) = (code[at], code[at + 1], code[at + 2] as usize);
            at += 3;
            let first = self.terms.len() as u32;
            for t in code[at..at + 2 * n].chunks_exact(2) {
                width = width.max(t[0] + 1);
                self.terms.push(Term {
                    weight: values[t[1] as usize],
                    local: t[0],
                });
            }
            at += 2 * n;
            self.pairs.push(PairRow {
                reward: values[reward as usize],
                start: first,
                end: self.terms.len() as u32,
                action: action as u8,
            });
        }
        let pairs = &self.pairs[start as usize..];
        let counts = pairs.iter().map(|p| p.end - p.start);
        let uniform = match counts.clone().next() {
            Some(n @ 1..=4) if counts.clone().all(|m| m == n) => n,
            _ => 0,
        };
        self.shapes.push(Shape {
            start,
            end: self.pairs.len() as u32,
            // Successors are numbered in first-seen order, so the largest place is the last.
            width,
            uniform,
        });
    }

    /// The pairs of shape `k`, as indices into `pairs`.
    #[inline(always)]
    fn shape_pairs(&self, k: u32) -> std::ops::Range<usize> {
        let shape = self.shapes[k as usize];
        shape.start as usize..shape.end as usize
    }

    /// The pairs of state `s` as `(pair, action)`.
    #[inline]
    pub fn pairs(&self, s: usize) -> impl Iterator<Item = (Pair, usize)> + '_ {
        let row = self.states[s];
        self.shape_pairs(row.shape).map(move |p| {
            let pair = Pair {
                index: p as u32,
                first: row.first,
            };
            (pair, usize::from(self.pairs[p].action))
        })
    }

    /// The terms of `pair`.
    #[inline(always)]
    fn pair_terms(&self, pair: Pair) -> &[Term] {
        let p = self.pairs[pair.index as usize];
        &self.terms[p.start as usize..p.end as usize]
    }

    /// The continuing outcomes of `pair` as `(gamma p_o, s'_o)`.
    pub fn terms(&self, pair: Pair) -> impl Iterator<Item = (f64, usize)> + '_ {
        self.pair_terms(pair).iter().map(move |t| {
            let next = self.successors[(pair.first + t.local) as usize];
            (t.weight, next as usize)
        })
    }

    /// The distinct states that state `s` continues to, in first-seen order.
    pub fn successors(&self, s: usize) -> &[u32] {
        let row = self.states[s];
        let first = row.first as usize;
        &self.successors[first..first + self.shapes[row.shape as usize].width as usize]
    }

    /// The smallest expected reward of any pair (0 when there is none). Every shape is
    /// some state's, so its pairs' rewards are all the model's.
    pub fn min_reward(&self) -> f64 {
        self.pairs.iter().map(|p| p.reward).fold(0.0, f64::min)
    }

    /// Whether states `s` and `t` have one shape: the same pairs, rewards and terms, so
    /// that from successors of equal values they back up to the same bits.
    pub fn same_shape(&self, s: usize, t: usize) -> bool {
        self.states[s].shape == self.states[t].shape
    }

    /// Whether state `s` has an allowed action (terminal and wall states have none).
    #[inline]
    pub fn has_pairs(&self, s: usize) -> bool {
        !self.shape_pairs(self.states[s].shape).is_empty()
    }

    /// `Q` of `pair` from `v` (always inlined: it is the inner loop of every sweep).
    #[inline(always)]
    pub fn q(&self, pair: Pair, v: &[f64]) -> f64 {
        let successors = &self.successors[pair.first as usize..];
        let mut total = self.pairs[pair.index as usize].reward;
        for t in self.pair_terms(pair) {
            total += t.weight * v[successors[t.local as usize] as usize];
        }
        total
    }

    /// `max_a Q(s, a)` from `v`; 0 when `s` has no allowed action (always inlined, into
    /// each sweep's loop over states: a call a state cost 7% of a sweep).
    #[inline(always)]
    pub fn backup(&self, s: usize, v: &[f64]) -> f64 {
        let row = self.states[s];
        let shape = self.shapes[row.shape as usize];
        let pairs = &self.pairs[shape.start as usize..shape.end as usize];
        if pairs.is_empty() {
            return 0.0;
        }
        let first = row.first as usize;
        let successors = &self.successors[first..first + shape.width as usize];
        if successors.len() > GATHERED {
            return self.best_of(pairs, |local| v[successors[local] as usize]);
        }
        // Each successor's value is read once, not once a term: a lake's 12 terms read 4.
        let mut near = [0.0; GATHERED];
        for (x, &next) in near.iter_mut().zip(successors) {
            *x = v[next as usize];
        }
        let terms = &self.terms[pairs[0].start as usize..];
        match shape.uniform {
            1 => best_of_uniform::<1>(pairs, terms, &near),
            2 => best_of_uniform::<2>(pairs, terms, &near),
            3 => best_of_uniform::<3>(pairs, terms, &near),
            4 => best_of_uniform::<4>(pairs, terms, &near),
            _ => self.best_of(pairs, |local| near[local]),
        }
    }

    /// The best `Q` of `pairs`, reading successor `i`'s value as `value(i)`.
    #[inline(always)]
    fn best_of(&self, pairs: &[PairRow], value: impl Fn(usize) -> f64) -> f64 {
        // Never NaN (see the module docs), so a comparison is as good as `f64::max`.
        let mut best = f64::NEG_INFINITY;
        for p in pairs {
            let mut q = p.reward;
            for t in &self.terms[p.start as usize..p.end as usize] {
                q += t.weight * value(t.local as usize);
            }
            if q > best {
                best = q;
            }
        }
        best
    }

    /// How many distinct shapes the states have.
    #[cfg(test)]
    pub fn shape_count(&self) -> usize {
        self.shapes.len()
    }
}

/// [`Backups::best_of`] for pairs of `N` terms each, whose terms follow one another from
/// the start of `terms`: the same sums in the same order, in loops of known length.
#[inline(always)]
fn best_of_uniform<const N: usize>(
    pairs: &[PairRow],
    terms: &[Term],
    near: &[f64; GATHERED],
) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for (p, terms) in pairs.iter().zip(terms.chunks_exact(N)) {
        let mut q = p.reward;
        for t in terms {
            q += t.weight * near[t.local as usize];
        }
        if q > best {
            best = q;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::testkit::{self, Grid};
    use crate::rng::Rng;

    /// `Q(s, a)` summed straight from the model's outcomes, in the order the backups
    /// promise: the expected reward first, then each continuing term in outcome order.
    fn direct_q(mdp: &Mdp, discount: f64, s: usize, a: usize, v: &[f64]) -> f64 {
        let outcomes = || mdp.outcomes(s, a).into_iter().filter(|o| o.prob != 0.0);
        let mut q = outcomes().fold(0.0, |r, o| r + o.prob * o.reward);
        for o in outcomes() {
            let weight = discount * o.prob;
            if !o.terminated && weight != 0.0 {
                q += weight * v[o.next as usize];
            }
        }
        q
    }

    /// A `states` block with a hub of 40 successors (more than [`SCAN`] and
    /// [`GATHERED`]), a state with 10, pairs of unequal term counts and a zero
    /// probability.
    fn wide() -> Mdp {
        let mut text = String::from("scenario \"wide\"\nstates {\n  hub start\n  hub go -> ");
        let spokes: Vec<String> = (0..40).map(|i| format!("1/40 t{i}")).collect();
        text.push_str(&spokes.join(", "));
        text.push_str(" reward 1\n  hub stay -> 0 hub, 1 t3 reward -2\n");
        for i in 0..40 {
            let back: Vec<String> = (0..10).map(|k| format!("0.1 t{}", (i + k) % 40)).collect();
            text.push_str(&format!("  t{i} on -> {}\n", back.join(", ")));
            text.push_str(&format!("  t{i} home -> 0.5 hub, 0.5 end reward {i}\n"));
        }
        text.push_str("  end goal\n}\ndiscount 0.95\n");
        let loaded = crate::load_str(&text, "wide.rlgrid", crate::Limits::default())
            .unwrap_or_else(|e| panic!("{e}"));
        loaded.mdp
    }

    fn slippery_lake() -> Mdp {
        let mut g = Grid::new(&["S...H.", ".#..H.", "......", "H...#G"]);
        g.slip = 2.0 / 3.0;
        g.discount = 0.99;
        g.goal = 1.0;
        g.build()
    }

    #[test]
    fn every_backup_is_the_direct_sum_bit_for_bit() {
        let models = [
            (testkit::small(), 0.9),
            (testkit::cliff(), 1.0),
            (testkit::windy(), 1.0),
            (slippery_lake(), 0.99),
            (wide(), 0.95),
        ];
        let mut rng = Rng::replicate(7, 0);
        for (mdp, discount) in &models {
            let backups = Backups::new(mdp, *discount);
            let v: Vec<f64> = (0..mdp.n_states)
                .map(|_| rng.uniform() * 10.0 - 5.0)
                .collect();
            for s in 0..mdp.n_states {
                let mut best = f64::NEG_INFINITY;
                let mut actions = Vec::new();
                for (pair, a) in backups.pairs(s) {
                    let q = backups.q(pair, &v);
                    assert_eq!(q.to_bits(), direct_q(mdp, *discount, s, a, &v).to_bits());
                    best = best.max(q);
                    actions.push(a);
                }
                let allowed: Vec<usize> = mask_actions(mdp.allowed[s]).collect();
                assert_eq!(actions, allowed, "state {s}");
                assert_eq!(backups.has_pairs(s), !allowed.is_empty());
                let expected = if allowed.is_empty() { 0.0 } else { best };
                assert_eq!(
                    backups.backup(s, &v).to_bits(),
                    expected.to_bits(),
                    "state {s}"
                );
            }
        }
    }

    #[test]
    fn states_share_shapes_and_list_each_successor_once() {
        // A 20 x 20 lake with the benchmark's holes, `(7r + 13c) mod 29 = 0`.
        let mdp = crate::plan::tests::holey_lake(20);
        let backups = Backups::new(&mdp, 0.99);
        // Inner cells share one shape; edges, corners and cells beside holes and the goal
        // add a few (17 on the 300 x 300 lake).
        assert!(backups.shape_count() <= 20, "{}", backups.shape_count());
        let wide = wide();
        let backups = Backups::new(&wide, 0.95);
        let hub = 0;
        assert_eq!(backups.successors(hub).len(), 40);
        for s in 0..wide.n_states {
            let listed = backups.successors(s);
            let mut sorted = listed.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(
                sorted.len(),
                listed.len(),
                "state {s} lists a successor twice"
            );
            let mut terms: Vec<u32> = backups
                .pairs(s)
                .flat_map(|(pair, _)| backups.terms(pair).map(|(_, next)| next as u32))
                .collect();
            terms.sort_unstable();
            terms.dedup();
            assert_eq!(sorted, terms, "state {s}");
        }
    }
}
