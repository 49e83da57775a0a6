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

    /// The largest of `f(first, a_chunk, b_chunk)` over `a` cut into chunks of `a_size`
    /// and `b` into as many chunks of `b_size` (`first` is the `a` chunk's first index),
    /// and 0 for none. A maximum does not depend on the order it is taken in, so the
    /// threads cannot change it.
    pub(crate) fn max_over_chunks<A: Send, B: Send>(
        &self,
        (a, a_size): (&mut [A], usize),
        (b, b_size): (&mut [B], usize),
        f: impl Fn(usize, &mut [A], &mut [B]) -> f64 + Sync + Send,
    ) -> f64 {
        debug_assert_eq!(a.len().div_ceil(a_size), b.len().div_ceil(b_size));
        let chunks_max = |a: &mut [A], b: &mut [B]| {
            a.chunks_mut(a_size)
                .zip(b.chunks_mut(b_size))
                .enumerate()
                .map(|(c, (x, y))| f(c * a_size, x, y))
                .fold(0.0, f64::max)
        };
        #[cfg(feature = "parallel")]
        let par_chunks_max = |a: &mut [A], b: &mut [B]| {
            a.par_chunks_mut(a_size)
                .zip(b.par_chunks_mut(b_size))
                .enumerate()
                .map(|(c, (x, y))| f(c * a_size, x, y))
                .reduce(|| 0.0, f64::max)
        };
        match &self.mode {
            Mode::Serial => chunks_max(a, b),
            #[cfg(feature = "parallel")]
            Mode::Global => par_chunks_max(a, b),
            #[cfg(feature = "parallel")]
            Mode::Pool(pool) => pool.install(|| par_chunks_max(a, b)),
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
            // maximum is 63 only when every chunk is told its own first index. The
            // second slice's chunks of 4 go with them: chunk `c` gets items `4c..`.
            let mut items: Vec<f64> = (0..1000).map(f64::from).collect();
            let mut owners = vec![0usize; 1000usize.div_ceil(16)];
            let max = runner.max_over_chunks((&mut items, 64), (&mut owners, 4), |first, a, b| {
                a.iter_mut().for_each(|x| *x += 1.0);
                b.iter_mut().for_each(|o| *o = first);
                a.last().map_or(0.0, |&x| x - 1.0 - first as f64)
            });
            assert_eq!(max, 63.0, "{p:?}");
            assert!(
                items.iter().enumerate().all(|(i, &x)| x == i as f64 + 1.0),
                "{p:?}: every item was visited once"
            );
            assert!(
                owners.iter().enumerate().all(|(i, &o)| o == i / 4 * 64),
                "{p:?}: each chunk of the second slice went with its own"
            );
        }
    }
}
