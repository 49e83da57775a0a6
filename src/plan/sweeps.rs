//! What value iteration is asked to do and what it tells while running: the [`Method`]
//! (the order of the Bellman updates), [`Sweeps`] (when to stop) and [`SweepProgress`]
//! (what a progress bar reads from another thread).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::{CS188_THETA, DEFAULT_TOLERANCE};
use crate::limits::DEFAULT_MAX_SWEEPS;

/// How value iteration orders its Bellman updates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Every state from the previous sweep's values (Jacobi): CS188's `V_k`.
    #[default]
    Synchronous,
    /// One state at a time from the current values, cycling in CS188's state order
    /// (CS188 project 3, q4).
    InPlace,
    /// The state with the largest Bellman error first, then its predecessors (CS188
    /// project 3, q5).
    Prioritized,
}

impl Method {
    /// Every method, in the order the docs list them.
    pub const ALL: [Method; 3] = [Method::Synchronous, Method::InPlace, Method::Prioritized];

    /// The name on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Synchronous => "synchronous",
            Method::InPlace => "in-place",
            Method::Prioritized => "prioritized",
        }
    }

    /// The method of this name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether a solution's `iterations` count single-state updates rather than
    /// sweeps: prioritized always, in-place with [`Sweeps::exactly`] (as CS188 counts).
    #[must_use]
    pub fn counts_updates(self, exactly: bool) -> bool {
        match self {
            Method::Synchronous => false,
            Method::InPlace => exactly,
            Method::Prioritized => true,
        }
    }
}

/// When value iteration stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweeps {
    /// Stop once no value of a sweep changed by this much times its magnitude, at most
    /// 1 (module docs); the prioritized method queues a state only when its Bellman
    /// error is above it.
    pub tolerance: f64,
    /// Stop after this many sweeps in any case (in-place with [`Sweeps::exactly`] and
    /// prioritized: single-state updates).
    pub max_sweeps: u64,
    /// The order of the updates.
    pub method: Method,
    /// The prioritized method's θ with [`Sweeps::exactly`] (absolute, as CS188's).
    pub theta: f64,
}

impl Default for Sweeps {
    fn default() -> Sweeps {
        Sweeps {
            tolerance: DEFAULT_TOLERANCE,
            max_sweeps: DEFAULT_MAX_SWEEPS,
            method: Method::Synchronous,
            theta: CS188_THETA,
        }
    }
}

impl Sweeps {
    /// Exactly `k` sweeps, whatever the changes: CS188's `V_k` (in-place and
    /// prioritized: `k` single-state updates, as CS188 counts them).
    #[must_use]
    pub fn exactly(k: u64) -> Sweeps {
        Sweeps {
            tolerance: 0.0,
            max_sweeps: k,
            ..Sweeps::default()
        }
    }

    /// The same stopping rule with another method.
    #[must_use]
    pub fn with_method(self, method: Method) -> Sweeps {
        Sweeps { method, ..self }
    }
}

/// What a running value iteration has done, for a progress bar: written after every
/// sweep (or cycle of updates), read from another thread. Planning prints nothing.
#[derive(Debug, Default)]
pub struct SweepProgress {
    /// Sweeps (or single-state updates) done so far.
    pub done: AtomicU64,
    /// The largest relative change of the last sweep (the stopping rule's measure),
    /// as `f64` bits.
    pub change: AtomicU64,
    /// Value iteration is over (what follows is the exact evaluation of its policy).
    pub swept: AtomicBool,
}

impl SweepProgress {
    pub(super) fn record(progress: Option<&SweepProgress>, done: u64, change: f64) {
        if let Some(p) = progress {
            p.done.store(done, Ordering::Relaxed);
            p.change.store(change.to_bits(), Ordering::Relaxed);
        }
    }

    /// The last recorded change.
    #[must_use]
    pub fn last_change(&self) -> f64 {
        f64::from_bits(self.change.load(Ordering::Relaxed))
    }
}
