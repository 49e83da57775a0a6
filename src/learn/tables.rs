//! Where the runs' full tables go: folded into their sum in run order as soon as every
//! earlier run's is, and their buffers kept as [`Spares`] that the next runs' initial
//! tables are filled in. On a large model a fresh table costs a page fault per page
//! touched; a recycled one costs none, so one thread trains its runs in two table
//! buffers (the sum and one working table) whatever their number.
//!
//! Both live for one call of `train_recording` and are handed down to the learners
//! explicitly ([`super::Setup::spares`]); nothing outlives the call. The sum's bits do
//! not depend on the threads: the fold always goes in run order, and a recycled buffer
//! is refilled entry by entry, exactly as a fresh one is filled (`table::initial_table`).

use std::sync::{Mutex, MutexGuard, PoisonError};

/// Table buffers whose runs are over, for the next runs' tables.
#[derive(Default)]
pub(crate) struct Spares {
    buffers: Mutex<Vec<Vec<f64>>>,
}

impl Spares {
    /// A spare buffer (its contents are stale: the caller overwrites every entry), or an
    /// empty one when there is none.
    pub fn take(&self) -> Vec<f64> {
        lock(&self.buffers).pop().unwrap_or_default()
    }

    /// Keeps `buffer` for a later [`Spares::take`].
    pub fn give(&self, buffer: Vec<f64>) {
        lock(&self.buffers).push(buffer);
    }
}

/// The runs' final tables summed entrywise in run order, whatever order they end in.
pub(crate) struct Sum<'a> {
    spares: &'a Spares,
    folding: Mutex<Folding>,
}

struct Folding {
    /// The run whose table is to be added next.
    next: u32,
    sum: Vec<f64>,
    /// Tables of later runs that ended before run `next`.
    waiting: Vec<(u32, Vec<f64>)>,
}

impl<'a> Sum<'a> {
    /// An empty sum, whose tables' buffers go back to `spares` once added.
    pub fn new(spares: &'a Spares) -> Sum<'a> {
        Sum {
            spares,
            folding: Mutex::new(Folding {
                next: 0,
                sum: Vec::new(),
                waiting: Vec::new(),
            }),
        }
    }

    /// Run `run`'s final table (runs are numbered from 0, each added once): added now,
    /// with any waiting tables that follow it, if every earlier run's has been, else kept
    /// until then.
    pub fn add(&self, run: u32, table: Vec<f64>) {
        let mut f = lock(&self.folding);
        f.waiting.push((run, table));
        while let Some(k) = f.waiting.iter().position(|&(r, _)| r == f.next) {
            let (_, table) = f.waiting.swap_remove(k);
            if f.sum.is_empty() {
                // The first table becomes the sum: the same bits as a copy, without one.
                f.sum = table;
            } else {
                add_into(&mut f.sum, &table);
                self.spares.give(table);
            }
            f.next += 1;
        }
    }

    /// The sum of the tables added (empty when none was).
    pub fn total(self) -> Vec<f64> {
        let f = self
            .folding
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner);
        debug_assert!(f.waiting.is_empty(), "a run's table was never folded");
        f.sum
    }
}

/// The lock, also after a panic elsewhere while it was held (the data are plain buffers,
/// whole at every point a panic could leave them).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Adds `table` entrywise into `sum` (a copy of it when `sum` is empty). Called in run
/// order, so the mean's bits do not depend on the threads.
pub(crate) fn add_into(sum: &mut Vec<f64>, table: &[f64]) {
    if sum.is_empty() {
        sum.extend_from_slice(table);
    } else {
        for (s, x) in sum.iter_mut().zip(table) {
            *s += x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_summed_in_run_order_whatever_order_they_end_in() {
        // Floating-point addition is not associative: 1e16 + 1 + 1 - 1e16 is 0 in run
        // order but 2 when the ones are added first.
        let tables = [[1e16], [1.0], [1.0], [-1e16]];
        let in_order = {
            let spares = Spares::default();
            let sum = Sum::new(&spares);
            for (r, t) in tables.iter().enumerate() {
                sum.add(r as u32, t.to_vec());
            }
            sum.total()
        };
        let spares = Spares::default();
        let sum = Sum::new(&spares);
        for r in [3, 1, 2, 0] {
            sum.add(r, tables[r as usize].to_vec());
        }
        assert_eq!(sum.total(), in_order);
        assert_eq!(in_order, vec![0.0]);
        // The first table became the sum; the other three are spare.
        assert_eq!(lock(&spares.buffers).len(), 3);
    }

    #[test]
    fn a_spare_is_a_buffer_given_back() {
        let spares = Spares::default();
        assert!(spares.take().is_empty());
        let buffer = Vec::with_capacity(10);
        let at = buffer.as_ptr();
        spares.give(buffer);
        let again = spares.take();
        assert_eq!(again.as_ptr(), at);
        assert_eq!(again.capacity(), 10);
        assert_eq!(spares.take().capacity(), 0);
    }
}
