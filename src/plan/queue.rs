//! The priority queue of prioritized sweeping: CS188's `util.PriorityQueue` of states,
//! `(priority, count)` keys, where `update` lowers a queued state's key only when the
//! new one sorts first and keeps its count.
//!
//! Keys, counts and states together are distinct, so the smallest entry is one entry
//! whatever structure holds them: an indexed binary heap (each state's place kept, so
//! `update` moves it up in place) pops what an ordered set would, in the same order, at
//! a fraction of a B-tree's cost (the B-tree's inserts and removals were 60% of a
//! prioritized solve's time).

/// A state's place in the heap when it is not queued.
const NOT_QUEUED: u32 = u32::MAX;

/// A priority as a key that sorts the largest error first (a total order on `f64`).
fn key(error: f64) -> u64 {
    let bits = (-error).to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The queue (module docs).
pub(super) struct Queue {
    /// A binary min-heap of `(key, count, state)`.
    heap: Vec<(u64, u64, u32)>,
    /// Each state's index in `heap`, or [`NOT_QUEUED`].
    place: Vec<u32>,
    count: u64,
}

impl Queue {
    /// An empty queue of states `0..n_states` (fewer than `u32::MAX`, as the backups').
    pub(super) fn new(n_states: usize) -> Queue {
        Queue {
            heap: Vec::new(),
            place: vec![NOT_QUEUED; n_states],
            count: 0,
        }
    }

    /// Whether no state is queued.
    pub(super) fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }

    /// Queues `s` with priority `error`, or raises its priority if it is queued lower.
    pub(super) fn update(&mut self, s: usize, error: f64) {
        let k = key(error);
        match self.place[s] {
            NOT_QUEUED => {
                // Fewer states than `u32::MAX` (`new`), and fewer queued than states.
                #[allow(clippy::cast_possible_truncation)]
                let (state, at) = (s as u32, self.heap.len());
                self.heap.push((k, self.count, state));
                self.count += 1;
                self.sift_up(at);
            }
            at => {
                let entry = &mut self.heap[at as usize];
                if k < entry.0 {
                    entry.0 = k;
                    self.sift_up(at as usize);
                }
            }
        }
    }

    /// Takes the state of the smallest key (the earliest queued among equal ones).
    pub(super) fn pop(&mut self) -> Option<usize> {
        let last = self.heap.pop()?;
        let top = if self.heap.is_empty() {
            last
        } else {
            let top = std::mem::replace(&mut self.heap[0], last);
            self.sift_down(0);
            top
        };
        self.place[top.2 as usize] = NOT_QUEUED;
        Some(top.2 as usize)
    }

    /// Moves the entry at `at` up to its place, keeping `place` in step.
    fn sift_up(&mut self, mut at: usize) {
        let entry = self.heap[at];
        while at > 0 {
            let parent = (at - 1) / 2;
            if self.heap[parent] <= entry {
                break;
            }
            self.set(at, self.heap[parent]);
            at = parent;
        }
        self.set(at, entry);
    }

    /// Moves the entry at `at` down to its place, keeping `place` in step.
    fn sift_down(&mut self, mut at: usize) {
        let entry = self.heap[at];
        let len = self.heap.len();
        loop {
            let left = 2 * at + 1;
            if left >= len {
                break;
            }
            let right = left + 1;
            let child = if right < len && self.heap[right] < self.heap[left] {
                right
            } else {
                left
            };
            if entry <= self.heap[child] {
                break;
            }
            self.set(at, self.heap[child]);
            at = child;
        }
        self.set(at, entry);
    }

    fn set(&mut self, at: usize, entry: (u64, u64, u32)) {
        self.heap[at] = entry;
        // Heap indices are below the number of states, which fits `u32` (`new`).
        #[allow(clippy::cast_possible_truncation)]
        let at = at as u32;
        self.place[entry.2 as usize] = at;
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;
    use crate::rng::Rng;

    /// CS188's queue as an ordered set: the reference the heap must pop like.
    struct Reference {
        set: BTreeSet<(u64, u64, usize)>,
        queued: Vec<Option<(u64, u64)>>,
        count: u64,
    }

    impl Reference {
        fn update(&mut self, s: usize, error: f64) {
            let k = key(error);
            match self.queued[s] {
                Some((old, _)) if old <= k => {}
                Some((old, count)) => {
                    self.set.remove(&(old, count, s));
                    self.set.insert((k, count, s));
                    self.queued[s] = Some((k, count));
                }
                None => {
                    self.set.insert((k, self.count, s));
                    self.queued[s] = Some((k, self.count));
                    self.count += 1;
                }
            }
        }

        fn pop(&mut self) -> Option<usize> {
            let (_, _, s) = self.set.pop_first()?;
            self.queued[s] = None;
            Some(s)
        }
    }

    /// Random updates and pops, with errors from a handful of values (so that equal
    /// keys are common and the counts decide) and from a wide range: the heap pops the
    /// ordered set's states in the same order.
    #[test]
    fn the_heap_pops_as_the_ordered_set_does() {
        let mut rng = Rng::new(7);
        for round in 0..20 {
            let n = 1 + round * 13;
            let mut heap = Queue::new(n);
            let mut reference = Reference {
                set: BTreeSet::new(),
                queued: vec![None; n],
                count: 0,
            };
            let mut popped = 0;
            for _ in 0..5000 {
                if rng.below(3) == 0 {
                    let (a, b) = (heap.pop(), reference.pop());
                    assert_eq!(a, b);
                    popped += usize::from(a.is_some());
                } else {
                    let s = rng.below(n);
                    let error = if rng.below(2) == 0 {
                        [0.0, 1e-12, 0.5, 1.0][rng.below(4)]
                    } else {
                        rng.uniform() * 10f64.powi(i32::try_from(rng.below(30)).unwrap() - 15)
                    };
                    heap.update(s, error);
                    reference.update(s, error);
                }
                assert_eq!(heap.is_empty(), reference.set.is_empty());
            }
            while let Some(s) = reference.pop() {
                assert_eq!(heap.pop(), Some(s));
            }
            assert_eq!(heap.pop(), None);
            assert!(popped > 100);
        }
    }
}
