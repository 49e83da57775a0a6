//! What `rlscript watch` shows, as data: one learner's first run trained once, with a
//! [`Frame`] of its table every K episodes (values, greedy policy, greedy path), and the
//! run's episodes for the return curve. The terminal view (`tui::watch`) and the animated
//! picture (`render::svg::animation`) only present it. Prints nothing.
//!
//! The frames come from one training, recorded as it goes ([`learn::Recording`]), not from
//! retraining for each frame: the run is the learner's replicate 0, bit for bit the first
//! run of `rlscript run` with the same seed (`tests.rs` in `learn` and the suite check it).
//!
//! Bounded: at most [`MAX_FRAMES`] frames, and their tables within the memory limit
//! ([`frames_fit`]); the command line refuses a `--every` that gives more.

use std::sync::atomic::AtomicU64;

use crate::Loaded;
use crate::expect::{GreedyPath, greedy_path};
use crate::learn::{self, Episode, Parallelism, Recording, TrainResult};
use crate::model::Mdp;
use crate::plan;
use crate::scenario::{Learner, Scenario};

/// The most frames a watch records (the first, before training, not counted).
pub const MAX_FRAMES: u64 = 500;

/// The frames a watch aims at when `--every` is not given.
pub const DEFAULT_FRAMES: u64 = 50;

/// The learner's table after `episode` episodes, read as a policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Episodes trained so far (0: before the first).
    pub episode: u64,
    /// Per state, the table's maximum over the allowed actions (0 on terminal and wall
    /// states); for policy-gradient learners, of their preferences.
    pub v: Vec<f64>,
    /// The greedy policy ([`plan::greedy_policy`]'s tie rule).
    pub policy: Vec<Option<usize>>,
    /// Its greedy path from the most likely start ([`greedy_path`]).
    pub path: GreedyPath,
}

/// One learner's first run, watched.
#[derive(Debug, Clone)]
pub struct Watched {
    /// The learner's name.
    pub learner: String,
    /// Episodes between frames.
    pub every: u64,
    /// The learner's episode budget (`episodes`), which the run may stop short of.
    pub planned: u64,
    /// In episode order: before training, every `every`-th episode, and the last.
    pub frames: Vec<Frame>,
    /// The run's episodes, in order.
    pub episodes: Vec<Episode>,
    /// The training itself: one run, the learner's replicate 0.
    pub result: TrainResult,
}

/// `--every` when it is not given: about [`DEFAULT_FRAMES`] frames over `episodes`.
#[must_use]
pub fn default_every(episodes: u64) -> u64 {
    episodes.div_ceil(DEFAULT_FRAMES).max(1)
}

/// How many frames `every` gives over `episodes` (the first, before training, not counted).
#[must_use]
pub fn frame_count(episodes: u64, every: u64) -> u64 {
    episodes.div_ceil(every.max(1))
}

/// Whether `frames` frames of `mdp`'s tables fit in `max_memory` bytes (a table of
/// `f64`s plus a value, an action and a path entry per state for each).
#[must_use]
pub fn frames_fit(mdp: &Mdp, frames: u64, max_memory: u64) -> bool {
    let per_state = (mdp.n_actions as u64 + 4) * 8;
    let bytes = (mdp.n_states as u64)
        .saturating_mul(per_state)
        .saturating_mul(frames.saturating_add(1));
    bytes <= max_memory
}

/// Train `learner`'s first run (its replicate 0: its seed, its settings, one run) and
/// record a frame every `every` episodes.
#[must_use]
pub fn watch(loaded: &Loaded, learner: &Learner, every: u64) -> Watched {
    let one = Learner {
        runs: 1,
        ..learner.clone()
    };
    let record = Recording::every(every);
    let result = learn::train_recording(
        &loaded.mdp,
        &one,
        Parallelism::Serial,
        &AtomicU64::new(0),
        loaded.limits.max_steps,
        Some(&record),
    );
    let frames = record
        .into_snapshots()
        .into_iter()
        .map(|snap| frame(&loaded.scenario, &loaded.mdp, snap.episode, &snap.table))
        .collect();
    let episodes = result
        .runs
        .first()
        .map(|r| r.episodes.clone())
        .unwrap_or_default();
    Watched {
        learner: learner.name.clone(),
        every: every.max(1),
        planned: learner.max_episodes,
        frames,
        episodes,
        result,
    }
}

fn frame(scenario: &Scenario, mdp: &Mdp, episode: u64, table: &[f64]) -> Frame {
    let policy = plan::greedy_policy(mdp, table);
    Frame {
        episode,
        v: plan::v_from_q(mdp, table),
        path: greedy_path(scenario, mdp, &policy),
        policy,
    }
}
