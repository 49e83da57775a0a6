//! The limits and caps that more than one phase reads, at the bottom of the crate so that
//! no phase imports a constant from a later one: the checker refuses what would exceed
//! them, and solving and training keep to the same numbers.
//!
//! [`Limits`] are the caller's (each has a command-line flag and is documented in
//! `docs/language.md`, "Limits"); the other constants are fixed.

/// The largest grid accepted unless the caller raises it (see `docs/language.md`).
pub const DEFAULT_MAX_CELLS: usize = 4_000_000;
/// The most environment steps of all the learners of a file: under three minutes of
/// training on one core at the slowest learner's speed (README "Limits").
pub const DEFAULT_MAX_STEPS: u64 = 2_000_000_000;
/// The most episodes all the learners of a file may record (each is kept in memory).
pub const DEFAULT_MAX_EPISODES: u64 = 20_000_000;
/// The most value-iteration sweeps a solve may make.
pub const DEFAULT_MAX_SWEEPS: u64 = 100_000;
/// The largest file read, in bytes: a grid at the cell limit in any row form fits.
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 50_000_000;
/// The most state updates (states x sweeps) of one value iteration or exact evaluation:
/// about a minute at the speeds in the README.
pub const DEFAULT_MAX_STATE_SWEEPS: u64 = 2_000_000_000;
/// The most bytes the model and the kept tables may take.
pub const DEFAULT_MAX_MEMORY: u64 = 4_000_000_000;

/// The most points one sweep may have (`step size 0.1 to 1.0 by 0.1` has 10).
pub const MAX_SWEEP_POINTS: u64 = 1000;

/// Steps after which an episode of an MDP without an episode limit is truncated.
pub const SAFETY_CAP: u64 = 1_000_000;
/// The most points of a run's cumulative reward curve (`until N steps`): beyond, it is
/// noted every `N / CUMULATIVE_POINTS`-th step, rounded up.
pub const CUMULATIVE_POINTS: u64 = 10_000;
/// Runs trained together before their tables are folded into the mean; any size gives
/// the same bits, since the fold always goes in run order. The checker's memory estimate
/// counts the tables of this many runs.
pub const CHUNK: u32 = 32;

/// Limits on what a file may ask for, so that bad input cannot exhaust memory or time.
/// Each is documented in `docs/language.md` ("Limits") and has a command-line flag.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Limits {
    /// Cells of the grid (`--max-cells`).
    pub max_cells: usize,
    /// Environment steps of all the learners together (`--max-steps`). A file whose
    /// learners certainly take more ([`crate::check::check_steps`]) is refused; otherwise
    /// training stops at it (stop reason `work budget`).
    pub max_steps: u64,
    /// Recorded episodes of all the learners together ([`crate::check::most_episodes`],
    /// `--max-episodes`).
    pub max_episodes: u64,
    /// Value-iteration sweeps (`--max-sweeps`); a solve that needs more is reported as
    /// not converged.
    pub max_sweeps: u64,
    /// Bytes of a scenario file (`--max-input-bytes`); reading stops one byte past it.
    pub max_input_bytes: u64,
    /// State updates (states x sweeps) of one value iteration (`--max-state-sweeps`),
    /// which caps its sweeps at `max_state_sweeps / states` ([`Limits::sweep_cap`]),
    /// and of one exact evaluation ([`crate::plan::evaluate_within`]).
    pub max_state_sweeps: u64,
    /// Bytes of the model and of the tables training keeps (`--max-memory`).
    pub max_memory: u64,
}

impl Limits {
    /// The most sweeps value iteration may make on `n_states` states: `max_sweeps`, and
    /// at most `max_state_sweeps / n_states`, so a large model gets fewer.
    #[must_use]
    pub fn sweep_cap(&self, n_states: usize) -> u64 {
        let states = u64::try_from(n_states.max(1)).unwrap_or(u64::MAX);
        self.max_sweeps.min(self.max_state_sweeps / states)
    }

    /// Whether the state-sweep budget, not `max_sweeps`, sets [`Limits::sweep_cap`]
    /// (which flag raises the cap).
    #[must_use]
    pub fn sweeps_capped_by_work(&self, n_states: usize) -> bool {
        self.sweep_cap(n_states) < self.max_sweeps
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_cells: DEFAULT_MAX_CELLS,
            max_steps: DEFAULT_MAX_STEPS,
            max_episodes: DEFAULT_MAX_EPISODES,
            max_sweeps: DEFAULT_MAX_SWEEPS,
            max_input_bytes: DEFAULT_MAX_INPUT_BYTES,
            max_state_sweeps: DEFAULT_MAX_STATE_SWEEPS,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }
}
