//! Where work runs: the one place that turns a [`Parallelism`] into threads (rayon, with
//! the `parallel` feature) or the calling thread. Every caller gets its results in input
//! order, so a result is bit-identical whichever runs it. Without the feature (the core
//! for `wasm32-unknown-unknown`, which has no threads) every [`Parallelism`] is serial.

use std::ops::Range;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use crate::learn::Parallelism;

/// Runs closures over index ranges as a [`Parallelism`] says.
pub(crate) struct Runner {
    mode: Mode,
}

enum Mode {
    Serial,
    /// Rayon's global pool.
    #[cfg(feature = "parallel")]
    Global,
    /// A dedicated pool (`Parallelism::Threads`).
    #[cfg(feature = "parallel")]
    Pool(rayon::ThreadPool),
}

impl Runner {
    /// The runner for `parallelism`. A pool of `Threads(k)` that cannot be built runs
    /// serially (the result is the same).
    pub(crate) fn new(parallelism: Parallelism) -> Runner {
        #[cfg(feature = "parallel")]
        let mode = match parallelism {
            Parallelism::Serial => Mode::Serial,
            Parallelism::Auto => Mode::Global,
            Parallelism::Threads(k) => rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .map_or(Mode::Serial, Mode::Pool),
        };
        #[cfg(not(feature = "parallel"))]
        let mode = {
            let _ = parallelism;
            Mode::Serial
        };
        Runner { mode }
    }

    /// Whether work runs on the calling thread only.
    #[cfg(test)]
    pub(crate) fn is_serial(&self) -> bool {
        matches!(self.mode, Mode::Serial)
    }

    /// `f` of every index in `range`, in index order.
    pub(crate) fn map<R: Send>(
        &self,
        range: Range<usize>,
        f: impl Fn(usize) -> R + Sync + Send,
    ) -> Vec<R> {
        match &self.mode {
            Mode::Serial => range.map(f).collect(),
            #[cfg(feature = "parallel")]
            Mode::Global => range.into_par_iter().map(f).collect(),
            #[cfg(feature = "parallel")]
            Mode::Pool(pool) => pool.install(|| range.into_par_iter().map(f).collect()),
        }
    }

    /// The largest of `f(first, chunk)` over `items` cut into chunks of `size` (`first` is
    /// the chunk's first index), and 0 for none. A maximum does not depend on the order
    /// it is taken in, so the threads cannot change it.
    pub(crate) fn max_over_chunks<T: Send>(
        &self,
        items: &mut [T],
        size: usize,
        f: impl Fn(usize, &mut [T]) -> f64 + Sync + Send,
    ) -> f64 {
        let chunks_max = |items: &mut [T]| {
            items
                .chunks_mut(size)
                .enumerate()
                .map(|(c, chunk)| f(c * size, chunk))
                .fold(0.0, f64::max)
        };
        #[cfg(feature = "parallel")]
        let par_chunks_max = |items: &mut [T]| {
            items
                .par_chunks_mut(size)
                .enumerate()
                .map(|(c, chunk)| f(c * size, chunk))
                .reduce(|| 0.0, f64::max)
        };
        match &self.mode {
            Mode::Serial => chunks_max(items),
            #[cfg(feature = "parallel")]
            Mode::Global => par_chunks_max(items),
            #[cfg(feature = "parallel")]
            Mode::Pool(pool) => pool.install(|| par_chunks_max(items)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without the `parallel` feature no [`Parallelism`] may start a thread; with it only
    /// `Serial` stays on the calling thread.
    #[test]
    fn only_serial_or_no_feature_resolves_to_the_calling_thread() {
        for p in [
            Parallelism::Auto,
            Parallelism::Threads(2),
            Parallelism::Serial,
        ] {
            let serial = p == Parallelism::Serial || !cfg!(feature = "parallel");
            assert_eq!(Runner::new(p).is_serial(), serial, "{p:?}");
        }
    }

    #[test]
    fn every_runner_keeps_the_order_and_the_maximum() {
        for p in [
            Parallelism::Auto,
            Parallelism::Threads(3),
            Parallelism::Serial,
        ] {
            let runner = Runner::new(p);
            assert_eq!(
                runner.map(0..100, |i| i * i),
                (0..100).map(|i| i * i).collect::<Vec<_>>()
            );
            // Each chunk's last index less its first: 63 for full chunks of 64, so the
            // maximum is 63 only when every chunk is told its own first index.
            let mut items: Vec<f64> = (0..1000).map(f64::from).collect();
            let max = runner.max_over_chunks(&mut items, 64, |first, chunk| {
                chunk.iter_mut().for_each(|x| *x += 1.0);
                chunk.last().map_or(0.0, |&x| x - 1.0 - first as f64)
            });
            assert_eq!(max, 63.0, "{p:?}");
            assert!(
                items.iter().enumerate().all(|(i, &x)| x == i as f64 + 1.0),
                "{p:?}: every item was visited once"
            );
        }
    }
}
