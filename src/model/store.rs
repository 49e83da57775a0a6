//! How the model keeps its outcomes: 8 bytes each, instead of the 40 of an [`Outcome`].
//!
//! A model has millions of outcomes but few distinct kinds of them: every outcome of a
//! slippery lake is "probability 1/3, cumulative 1/3, 2/3 or 1, reward 0 or 1, ending or
//! not". So an outcome is stored as its next state and the index of its kind (its
//! probability, cumulative probability, reward, reward distribution and flags) in a table
//! of the distinct kinds, which holds the very `f64`s the compiler made: every figure
//! computed from a model is bit for bit what it was with the 40-byte outcomes. Learners
//! step through these 8 bytes (issue #16); everyone else reads decoded [`Outcome`]s
//! through [`OutcomeList`].
//!
//! Kinds are interned in first-seen order, so a model's table does not depend on anything
//! but the order its outcomes were pushed in. A `states` block may give every outcome a
//! kind of its own: then the table is as long as the outcomes ([`Outcomes::WORST_BYTES`]).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::Outcome;

/// One outcome, packed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Packed {
    next: u32,
    /// Index into [`Outcomes::kinds`].
    kind: u32,
}

/// Everything about an outcome but where it leads.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kind {
    prob: f64,
    cum: f64,
    reward: f64,
    reward_dist: u32,
    terminated: bool,
    success: bool,
}

/// A kind by its bits, equal exactly when the kinds are (`-0.0` is not `0.0`).
type KindKey = (u64, u64, u64, u32, u8);

impl Kind {
    fn of(o: &Outcome) -> Kind {
        Kind {
            prob: o.prob,
            cum: o.cum,
            reward: o.reward,
            reward_dist: o.reward_dist,
            terminated: o.terminated,
            success: o.success,
        }
    }

    fn key(&self) -> KindKey {
        let flags = u8::from(self.terminated) | u8::from(self.success) << 1;
        (
            self.prob.to_bits(),
            self.cum.to_bits(),
            self.reward.to_bits(),
            self.reward_dist,
            flags,
        )
    }
}

/// The outcomes of a model, in the order they were pushed.
#[derive(Clone, Default)]
pub struct Outcomes {
    packed: Vec<Packed>,
    /// The distinct kinds, in first-seen order.
    kinds: Vec<Kind>,
    /// Where each kind is in `kinds`.
    index: HashMap<KindKey, u32, Mixed>,
}

impl Outcomes {
    /// The bytes one outcome takes, whatever its numbers (the table aside).
    pub const PACKED_BYTES: usize = std::mem::size_of::<Packed>();

    /// The most bytes one outcome can take with its share of the table, when its kind is
    /// new: the kind in the table (whose capacity may have just doubled) and in its index
    /// (a hash table at least 7/16 full after it doubled, so three slots an entry, each
    /// with a byte of control).
    pub const WORST_BYTES: usize = Self::PACKED_BYTES
        + 2 * std::mem::size_of::<Kind>()
        + 3 * (std::mem::size_of::<(KindKey, u32)>() + 1);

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

    /// The bytes the outcomes and their table take (the index aside).
    #[must_use]
    pub fn bytes(&self) -> usize {
        self.packed.len() * Self::PACKED_BYTES + self.kinds.len() * std::mem::size_of::<Kind>()
    }

    /// Appends `o`.
    pub fn push(&mut self, o: Outcome) {
        let kind = self.kind(Kind::of(&o));
        self.packed.push(Packed { next: o.next, kind });
    }

    /// Replaces the `i`-th outcome by `o`: a run's own problem ([`super::Mdp::problem`]),
    /// models edited by hand (tests).
    pub fn set(&mut self, i: usize, o: Outcome) {
        let kind = self.kind(Kind::of(&o));
        self.packed[i] = Packed { next: o.next, kind };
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

    fn kind(&mut self, kind: Kind) -> u32 {
        let kinds = &mut self.kinds;
        *self.index.entry(kind.key()).or_insert_with(|| {
            kinds.push(kind);
            // Invariant: at most one kind per outcome, and a model's outcomes are fewer
            // than `u32::MAX` (`compile_within` caps them so the row offsets fit).
            u32::try_from(kinds.len() - 1).expect("kinds fit in u32")
        })
    }

    #[inline]
    fn decode(&self, p: Packed) -> Outcome {
        // Invariant: `kind` made every index, into a table that only grows.
        let k = self.kinds[p.kind as usize];
        Outcome {
            prob: k.prob,
            cum: k.cum,
            reward: k.reward,
            next: p.next,
            reward_dist: k.reward_dist,
            terminated: k.terminated,
            success: k.success,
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
        self.packed == other.packed && self.kinds == other.kinds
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
        let kinds = &self.store.kinds;
        let p = match self.packed {
            [] => return None,
            [only] => only,
            [.., last] => {
                let u = draw();
                self.packed
                    .iter()
                    .find(|p| u < kinds[p.kind as usize].cum)
                    .unwrap_or(last)
            }
        };
        // Invariant: as in `decode`.
        let k = kinds[p.kind as usize];
        Some(Taken {
            next: p.next,
            reward: k.reward,
            reward_dist: k.reward_dist,
            terminated: k.terminated,
            success: k.success,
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
        let kinds = &self.store.kinds;
        let found = self
            .packed
            .iter()
            .find(|p| u < kinds[p.kind as usize].cum)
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

/// A hasher for kinds: the table is looked up once per outcome pushed, and SipHash, the
/// standard one, made compiling the 1000 x 1000 grid's twelve million outcomes measurably
/// slower. Keys come from the model, and splitmix64's finaliser spreads them over all 64
/// bits (floats such as 0.5 differ only in their top bits).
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
    fn an_outcome_packs_into_8_bytes_and_reads_back_bit_for_bit() {
        assert_eq!(Outcomes::PACKED_BYTES, 8);
        let third = 1.0 / 3.0;
        let written = vec![
            outcome(third, third, -0.0, 0),
            outcome(third, third + third, 0.0, 1),
            outcome(third, 1.0, 1.0, 2),
            outcome(1.0, 1.0, 0.1 + 0.2, 1),
            // The first one's kind, to another state.
            outcome(third, third, -0.0, 7),
        ];
        let store = Outcomes::from(written.clone());
        let read: Vec<Outcome> = store.iter().collect();
        assert_eq!(read.len(), written.len());
        for (w, r) in written.iter().zip(&read) {
            assert_eq!(w.prob.to_bits(), r.prob.to_bits());
            assert_eq!(w.cum.to_bits(), r.cum.to_bits());
            // -0.0 and 0.0 are different rewards to the bit.
            assert_eq!(w.reward.to_bits(), r.reward.to_bits());
            assert_eq!(
                (w.next, w.reward_dist, w.terminated, w.success),
                (r.next, r.reward_dist, r.terminated, r.success)
            );
        }
        // The last outcome shares the first one's kind.
        assert_eq!(store.kinds.len(), 4);
        assert_eq!(store.packed[4].kind, store.packed[0].kind);
    }

    /// What the store has allocated: its vectors' capacities and its index's slots (a
    /// hash table of capacity c has at most 8c/7 + 1 slots).
    fn allocated(store: &Outcomes) -> usize {
        let slots = |c: usize| c * 8 / 7 + 1;
        store.packed.capacity() * Outcomes::PACKED_BYTES
            + store.kinds.capacity() * std::mem::size_of::<Kind>()
            + slots(store.index.capacity()) * (std::mem::size_of::<(KindKey, u32)>() + 1)
    }

    #[test]
    fn outcomes_with_kinds_of_their_own_take_at_most_the_worst_bytes() {
        assert_eq!(Outcomes::WORST_BYTES, 195);
        let mut store = Outcomes::default();
        let mut most = 0.0f64;
        for i in 1..=40_000u32 {
            let x = f64::from(i) / 65_536.0;
            store.push(outcome(x, x, x, i));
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
        // Every kind was new.
        assert_eq!(store.kinds.len(), 40_000);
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
