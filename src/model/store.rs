//! How the model keeps its outcomes: 16 bytes each, instead of the 40 of an [`Outcome`].
//!
//! A model has millions of outcomes but few distinct numbers in them: a slippery grid's
//! probabilities are 1/3 and its rewards 0 and 1. So an outcome is stored as four `u32`s
//! (its next state, and indices into a table of the distinct probabilities and
//! cumulative probabilities and one of the distinct rewards, with the termination and
//! success flags in the reward index's top bits), and the tables hold the very `f64`s the
//! compiler made, so every figure computed from a model is bit for bit what it was with
//! the 40-byte outcomes. Learners step through these 16 bytes (issue #16: the 300 x 300
//! lake's outcomes are 43 MB at 40 bytes, past every cache, and a step is a miss into
//! them); everyone else reads decoded [`Outcome`]s through [`OutcomeList`].
//!
//! Values are interned in first-seen order, so a model's tables do not depend on
//! anything but the order its outcomes were pushed in.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::Outcome;

/// One outcome, packed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Packed {
    next: u32,
    /// Index into [`Outcomes::numbers`] of its probability.
    prob: u32,
    /// Index into [`Outcomes::numbers`] of its cumulative probability.
    cum: u32,
    /// Index into [`Outcomes::pays`] in the low 30 bits, and the two flags.
    pay: u32,
}

const TERMINATED: u32 = 1 << 31;
const SUCCESS: u32 = 1 << 30;
const PAY_INDEX: u32 = SUCCESS - 1;

/// A reward as an outcome pays it: its mean and its distribution's index.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pay {
    reward: f64,
    dist: u32,
}

/// The outcomes of a model, in the order they were pushed.
#[derive(Clone, Default)]
pub struct Outcomes {
    packed: Vec<Packed>,
    /// The distinct probabilities and cumulative probabilities, one table for both.
    numbers: Vec<f64>,
    pays: Vec<Pay>,
    /// Where each number and pay is in its table, by its bits.
    number_index: HashMap<u64, u32, Mixed>,
    pay_index: HashMap<(u64, u32), u32, Mixed>,
}

/// More distinct rewards than the packed index holds (2^30): compiling such a model fails
/// as a model too large does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooManyRewards;

impl Outcomes {
    /// The bytes one outcome takes, whatever its numbers (the tables aside).
    pub const PACKED_BYTES: usize = std::mem::size_of::<Packed>();

    /// The most bytes one outcome can take with its share of the tables, when each of
    /// its numbers is new: two numbers and a pay, each in its table (whose capacity may
    /// have just doubled) and in its index (a hash table at least 7/16 full after it
    /// doubled, so three slots an entry, each with a byte of control).
    pub const WORST_BYTES: usize = Self::PACKED_BYTES
        + 2 * (2 * 8 + 3 * (std::mem::size_of::<(u64, u32)>() + 1))
        + (2 * std::mem::size_of::<Pay>() + 3 * (std::mem::size_of::<((u64, u32), u32)>() + 1));

    /// The bytes the outcomes and their tables take (the indices aside).
    #[must_use]
    pub fn bytes(&self) -> usize {
        self.packed.len() * Self::PACKED_BYTES
            + self.numbers.len() * 8
            + self.pays.len() * std::mem::size_of::<Pay>()
    }

    #[must_use]
    pub fn with_capacity(n: usize) -> Outcomes {
        Outcomes {
            packed: Vec::with_capacity(n),
            ..Outcomes::default()
        }
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.packed.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.packed.is_empty()
    }

    /// Appends `o`.
    ///
    /// # Errors
    /// [`TooManyRewards`] when `o` would be the model's 2^30-th distinct reward.
    pub fn try_push(&mut self, o: Outcome) -> Result<(), TooManyRewards> {
        let packed = self.pack(o)?;
        self.packed.push(packed);
        Ok(())
    }

    /// Appends `o`, for models built by hand (tests), which never have 2^30 rewards.
    pub fn push(&mut self, o: Outcome) {
        // Invariant: a hand-built model has far fewer than 2^30 distinct rewards.
        self.try_push(o).expect("fewer than 2^30 distinct rewards");
    }

    /// Replaces the `i`-th outcome by `o`: a run's own problem ([`super::Mdp::problem`]),
    /// models edited by hand (tests).
    pub fn set(&mut self, i: usize, o: Outcome) {
        // Invariant: as in `push`.
        self.packed[i] = self.pack(o).expect("fewer than 2^30 distinct rewards");
    }

    /// Every outcome, in order.
    #[must_use]
    pub fn iter(&self) -> Iter<'_> {
        self.list(0..self.len()).iter()
    }

    /// The outcomes `range` as a list.
    #[must_use]
    pub(crate) fn list(&self, range: std::ops::Range<usize>) -> OutcomeList<'_> {
        OutcomeList {
            packed: &self.packed[range],
            store: self,
        }
    }

    fn pack(&mut self, o: Outcome) -> Result<Packed, TooManyRewards> {
        let prob = self.number(o.prob);
        let cum = self.number(o.cum);
        let pay = self.pay(o.reward, o.reward_dist)?;
        let flags = if o.terminated { TERMINATED } else { 0 } | if o.success { SUCCESS } else { 0 };
        Ok(Packed {
            next: o.next,
            prob,
            cum,
            pay: pay | flags,
        })
    }

    fn number(&mut self, x: f64) -> u32 {
        let numbers = &mut self.numbers;
        *self.number_index.entry(x.to_bits()).or_insert_with(|| {
            numbers.push(x);
            // Invariant: at most two numbers per outcome, and the outcomes fit in u32.
            u32::try_from(numbers.len() - 1).expect("numbers fit in u32")
        })
    }

    fn pay(&mut self, reward: f64, dist: u32) -> Result<u32, TooManyRewards> {
        if let Some(&i) = self.pay_index.get(&(reward.to_bits(), dist)) {
            return Ok(i);
        }
        let i = u32::try_from(self.pays.len())
            .ok()
            .filter(|&i| i <= PAY_INDEX)
            .ok_or(TooManyRewards)?;
        self.pays.push(Pay { reward, dist });
        self.pay_index.insert((reward.to_bits(), dist), i);
        Ok(i)
    }

    #[inline]
    fn decode(&self, p: Packed) -> Outcome {
        // Invariant: `pack` made every index, into tables that only grow.
        let pay = self.pays[(p.pay & PAY_INDEX) as usize];
        Outcome {
            prob: self.numbers[p.prob as usize],
            cum: self.numbers[p.cum as usize],
            reward: pay.reward,
            next: p.next,
            reward_dist: pay.dist,
            terminated: p.pay & TERMINATED != 0,
            success: p.pay & SUCCESS != 0,
        }
    }
}

impl From<Vec<Outcome>> for Outcomes {
    fn from(list: Vec<Outcome>) -> Outcomes {
        list.into_iter().collect()
    }
}

impl FromIterator<Outcome> for Outcomes {
    fn from_iter<I: IntoIterator<Item = Outcome>>(iter: I) -> Outcomes {
        let mut out = Outcomes::default();
        for o in iter {
            out.push(o);
        }
        out
    }
}

/// Equal when they hold the same outcomes in the same order (the indices are made in
/// first-seen order, so equal outcomes are equal packed).
impl PartialEq for Outcomes {
    fn eq(&self, other: &Outcomes) -> bool {
        self.packed == other.packed && self.numbers == other.numbers && self.pays == other.pays
    }
}

impl std::fmt::Debug for Outcomes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.list(0..self.len())).finish()
    }
}

/// An outcome as a step takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Taken {
    pub next: u32,
    pub reward: f64,
    pub reward_dist: u32,
    pub terminated: bool,
    pub success: bool,
}

/// The outcomes of one state and action, decoded as they are read.
#[derive(Clone, Copy)]
pub struct OutcomeList<'a> {
    packed: &'a [Packed],
    store: &'a Outcomes,
}

impl<'a> OutcomeList<'a> {
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.packed.len()
    }

    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.packed.is_empty()
    }

    #[inline]
    #[must_use]
    pub fn get(&self, i: usize) -> Option<Outcome> {
        self.packed.get(i).map(|&p| self.store.decode(p))
    }

    #[inline]
    #[must_use]
    pub fn first(&self) -> Option<Outcome> {
        self.get(0)
    }

    #[inline]
    #[must_use]
    pub fn last(&self) -> Option<Outcome> {
        self.packed.last().map(|&p| self.store.decode(p))
    }

    #[inline]
    #[must_use]
    pub fn iter(&self) -> Iter<'a> {
        Iter {
            packed: self.packed.iter(),
            store: self.store,
        }
    }

    /// The outcome a step takes, and what the step needs of it (not its probabilities):
    /// the only one, with no draw, or the one `draw`'s uniform picks as [`Self::pick`].
    #[inline]
    pub(crate) fn take(&self, draw: impl FnOnce() -> f64) -> Option<Taken> {
        let p = match self.packed {
            [] => return None,
            [only] => only,
            [.., last] => {
                let u = draw();
                let numbers = &self.store.numbers;
                self.packed
                    .iter()
                    .find(|p| u < numbers[p.cum as usize])
                    .unwrap_or(last)
            }
        };
        // Invariant: as in `decode`.
        let pay = self.store.pays[(p.pay & PAY_INDEX) as usize];
        Some(Taken {
            next: p.next,
            reward: pay.reward,
            reward_dist: pay.dist,
            terminated: p.pay & TERMINATED != 0,
            success: p.pay & SUCCESS != 0,
        })
    }

    /// The outcomes, decoded into a vector.
    #[must_use]
    pub fn to_vec(&self) -> Vec<Outcome> {
        self.iter().collect()
    }

    /// The outcome a uniform draw `u` in [0, 1) picks: the first whose cumulative
    /// probability is above `u`, or the last (so rounding in the sum cannot pick none).
    /// Reads only the cumulative probabilities until it has found it. `None` when there
    /// are no outcomes.
    #[inline]
    #[must_use]
    pub fn pick(&self, u: f64) -> Option<Outcome> {
        let numbers = &self.store.numbers;
        let found = self
            .packed
            .iter()
            .find(|p| u < numbers[p.cum as usize])
            .or(self.packed.last());
        found.map(|&p| self.store.decode(p))
    }
}

impl<'a> IntoIterator for OutcomeList<'a> {
    type Item = Outcome;
    type IntoIter = Iter<'a>;
    fn into_iter(self) -> Iter<'a> {
        self.iter()
    }
}

impl std::fmt::Debug for OutcomeList<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// The outcomes of a list, decoded one by one.
#[derive(Clone)]
pub struct Iter<'a> {
    packed: std::slice::Iter<'a, Packed>,
    store: &'a Outcomes,
}

impl Iterator for Iter<'_> {
    type Item = Outcome;

    #[inline]
    fn next(&mut self) -> Option<Outcome> {
        self.packed.next().map(|&p| self.store.decode(p))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.packed.size_hint()
    }
}

impl DoubleEndedIterator for Iter<'_> {
    fn next_back(&mut self) -> Option<Outcome> {
        self.packed.next_back().map(|&p| self.store.decode(p))
    }
}

impl ExactSizeIterator for Iter<'_> {}

/// A hasher for the bits of `f64`s and `u32`s: the interning tables are looked up once
/// per outcome pushed, and SipHash, the standard one, made compiling the 1000 x 1000
/// lake's twelve million outcomes measurably slower. Keys come from the model, and
/// splitmix64's finaliser spreads them over all 64 bits (floats such as 0.5 differ only in
/// their top bits).
#[derive(Default, Clone, Copy)]
struct MixHasher(u64);

type Mixed = BuildHasherDefault<MixHasher>;

impl Hasher for MixHasher {
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }

    fn write_u32(&mut self, x: u32) {
        self.0 = self.0.rotate_left(32) ^ u64::from(x);
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = self.0.rotate_left(29).wrapping_add(x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(prob: f64, cum: f64, reward: f64, next: u32) -> Outcome {
        Outcome {
            prob,
            cum,
            reward,
            next,
            reward_dist: Outcome::CONSTANT_REWARD,
            terminated: next == 2,
            success: reward > 0.0,
        }
    }

    #[test]
    fn an_outcome_packs_into_16_bytes_and_reads_back_bit_for_bit() {
        assert_eq!(Outcomes::PACKED_BYTES, 16);
        let third = 1.0 / 3.0;
        let written = vec![
            outcome(third, third, -0.0, 0),
            outcome(third, third + third, 0.0, 1),
            outcome(third, 1.0, 1.0, 2),
            outcome(1.0, 1.0, 0.1 + 0.2, 1),
        ];
        let store = Outcomes::from(written.clone());
        let read: Vec<Outcome> = store.list(0..4).iter().collect();
        for (w, r) in written.iter().zip(&read) {
            assert_eq!(w.prob.to_bits(), r.prob.to_bits());
            assert_eq!(w.cum.to_bits(), r.cum.to_bits());
            // -0.0 and 0.0 are different rewards to the bit.
            assert_eq!(w.reward.to_bits(), r.reward.to_bits());
            assert_eq!(
                (w.next, w.terminated, w.success),
                (r.next, r.terminated, r.success)
            );
        }
        // 1/3, 2/3 and 1 once each; -0.0, 0, 1 and 0.30000000000000004.
        assert_eq!(store.numbers.len(), 3);
        assert_eq!(store.pays.len(), 4);
    }

    /// What the store has allocated: its vectors' capacities and its indices' slots
    /// (a hash table of capacity c has at most 8c/7 + 1 slots).
    fn allocated(store: &Outcomes) -> usize {
        let slots = |c: usize| c * 8 / 7 + 1;
        store.packed.capacity() * Outcomes::PACKED_BYTES
            + store.numbers.capacity() * 8
            + store.pays.capacity() * std::mem::size_of::<Pay>()
            + slots(store.number_index.capacity()) * (std::mem::size_of::<(u64, u32)>() + 1)
            + slots(store.pay_index.capacity()) * (std::mem::size_of::<((u64, u32), u32)>() + 1)
    }

    #[test]
    fn outcomes_with_numbers_of_their_own_take_at_most_the_worst_bytes() {
        assert_eq!(Outcomes::WORST_BYTES, 257);
        let mut store = Outcomes::default();
        let mut most = 0.0f64;
        for i in 1..=40_000u32 {
            let x = f64::from(i) / 65_536.0;
            let mut o = outcome(x, x + 2.0, x - 1.0, i);
            o.reward_dist = i;
            store.push(o);
            // The first few allocations are rounded up to a few entries: a bound that
            // matters for a large model need not hold for a handful of outcomes.
            if i >= 1024 {
                #[allow(clippy::cast_precision_loss)]
                let per = allocated(&store) as f64 / f64::from(i);
                most = most.max(per);
            }
        }
        assert!(
            most <= Outcomes::WORST_BYTES as f64,
            "{most} bytes an outcome"
        );
        // Every number and pay was new.
        assert_eq!((store.numbers.len(), store.pays.len()), (80_000, 40_000));
    }

    #[test]
    fn a_draw_picks_the_first_outcome_whose_cumulative_probability_is_above_it() {
        let store = Outcomes::from(vec![
            outcome(0.25, 0.25, 0.0, 0),
            outcome(0.5, 0.75, 0.0, 1),
            outcome(0.25, 1.0, 0.0, 2),
        ]);
        let list = store.list(0..3);
        let next = |u: f64| list.pick(u).map(|o| o.next);
        assert_eq!(next(0.0), Some(0));
        assert_eq!(next(0.25), Some(1));
        assert_eq!(next(0.7499), Some(1));
        assert_eq!(next(0.75), Some(2));
        // Past the last cumulative probability (never drawn): the last outcome.
        assert_eq!(next(1.0), Some(2));
        assert_eq!(store.list(0..0).pick(0.5), None);
    }
}
