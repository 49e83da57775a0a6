//! The pieces every learner's tables share: step sizes, initial values, and the
//! change watch that `converged` stop rules read.
//!
//! - Step size α: the learner's [`Schedule`] at the episode number, or with
//!   [`StepSize::SampleAverage`] `1 / N` where `N` counts the updates of that entry
//!   including the current one (so the first update copies the target); with
//!   [`StepSize::Count`] `a / (b + N)` and with [`StepSize::Power`] `1 / N^ω`, the same `N`.
//! - Initial values: a constant, or `low + (high - low) u` with one uniform draw per
//!   entry from the run's PRNG, drawn in state order and, within a state, in
//!   declared action order, allowed entries only. Entries of actions that are not
//!   allowed hold `-inf`; terminal and wall states hold no value (V = 0, never
//!   bootstrapped).

use super::tables::Spares;
use crate::model::Mdp;
use crate::rng::Rng;
use crate::scenario::{InitialValues, Learner, Schedule, StepSize};

pub(crate) struct StepSizes {
    source: Source,
    alpha: f64,
    sample_average: bool,
    counts: Vec<u64>,
}

/// Where the step size comes from: a schedule by episode, or the count of an entry's
/// updates: one field, no larger than the `Option<Schedule>` it replaced, so that the
/// struct the hot loop reads keeps its size.
enum Source {
    Schedule(Schedule),
    /// `1/N` (with `sample_average`).
    SampleAverage,
    /// `a / (b + N)`.
    Count(f64, f64),
    /// `1 / N^ω`.
    Power(f64),
}

impl Source {
    /// The step size of an entry's `n`-th update, for the counted forms other than `1/N`
    /// (out of line: the loops of the other step sizes do not carry it).
    #[cold]
    #[inline(never)]
    fn counted(&self, n: f64) -> f64 {
        match *self {
            Source::Count(a, b) => a / (b + n),
            // `libm::pow`: the same bits on every target (`f64::powf` is the platform's).
            Source::Power(omega) => libm::pow(n, omega).recip(),
            Source::SampleAverage | Source::Schedule(_) => n.recip(),
        }
    }
}

impl StepSizes {
    /// Step sizes for a table of `len` entries.
    pub fn new(step: &StepSize, len: usize) -> StepSizes {
        match step {
            StepSize::Schedule(s) => StepSizes {
                source: Source::Schedule(s.clone()),
                alpha: s.at(0),
                sample_average: false,
                counts: Vec::new(),
            },
            StepSize::SampleAverage => StepSizes::counted(Source::SampleAverage, len),
            StepSize::Count { a, b } => StepSizes::counted(Source::Count(*a, *b), len),
            StepSize::Power(omega) => StepSizes::counted(Source::Power(*omega), len),
        }
    }

    fn counted(source: Source, len: usize) -> StepSizes {
        StepSizes {
            source,
            alpha: 0.0,
            sample_average: true,
            counts: vec![0; len],
        }
    }

    pub fn begin_episode(&mut self, episode: u64) {
        if let Source::Schedule(s) = &self.source {
            self.alpha = s.at(episode);
        }
    }

    /// The step size of this update of entry `i`.
    #[inline(always)]
    pub fn next(&mut self, i: usize) -> f64 {
        if !self.sample_average {
            self.alpha
        } else {
            self.counts[i] += 1;
            // exact below 2^53 updates
            let n = self.counts[i] as f64;
            if let Source::SampleAverage = self.source {
                n.recip()
            } else {
                self.source.counted(n)
            }
        }
    }
}

/// The policy step size of the policy-gradient learners, by episode.
pub(crate) struct Scheduled {
    schedule: Schedule,
    pub value: f64,
}

impl Scheduled {
    pub fn new(schedule: &Schedule) -> Scheduled {
        Scheduled {
            schedule: schedule.clone(),
            value: schedule.at(0),
        }
    }

    pub fn begin_episode(&mut self, episode: u64) {
        self.value = self.schedule.at(episode);
    }
}

fn draw(init: &InitialValues, rng: &mut Rng) -> f64 {
    match *init {
        InitialValues::Constant(c) => c,
        InitialValues::Uniform { low, high } => low + (high - low) * rng.uniform(),
    }
}

/// A learner's fresh action-value table, in a spare buffer when there is one:
/// `-inf` where not allowed, the initial values elsewhere, then its declared entries
/// (after every draw, so they leave the draws of the other entries unchanged).
pub(crate) fn initial_table(
    mdp: &Mdp,
    learner: &Learner,
    rng: &mut Rng,
    spares: &Spares,
) -> Vec<f64> {
    let mut q = spares.take();
    match learner.initial {
        // A constant needs no draw: its loop has no call in it.
        InitialValues::Constant(c) => fill_q(&mut q, mdp, || c),
        ref init => fill_q(&mut q, mdp, || draw(init, rng)),
    }
    for e in &learner.initial_entries {
        // An action that is not allowed there (an exit cell's moves) keeps its -inf.
        if let Some(x) = q
            .get_mut(e.state * mdp.n_actions + e.action)
            .filter(|x| x.is_finite())
        {
            *x = e.value;
        }
    }
    q
}

/// Makes `q` an action-value table of `mdp`, `-inf` where not allowed and `value()`
/// elsewhere, called in state order and within a state in action order: one pass over
/// every entry, so a recycled buffer of the right length is overwritten in place (no
/// fresh pages) and ends up with the same bits as a fresh one.
fn fill_q(q: &mut Vec<f64>, mdp: &Mdp, mut value: impl FnMut() -> f64) {
    let n = mdp.n_actions;
    q.resize(mdp.n_states * n, f64::NEG_INFINITY);
    for (row, &mask) in q.chunks_exact_mut(n.max(1)).zip(&mdp.allowed) {
        for (a, x) in row.iter_mut().enumerate() {
            // A mask has a bit per action, and there are at most 16.
            *x = if u32::from(mask) >> a & 1 == 1 {
                value()
            } else {
                f64::NEG_INFINITY
            };
        }
    }
}

/// A fresh preference table: `-inf` where not allowed, 0 elsewhere (the uniform policy).
pub(crate) fn initial_preferences(mdp: &Mdp) -> Vec<f64> {
    let mut q = Vec::new();
    fill_q(&mut q, mdp, || 0.0);
    q
}

/// A fresh state-value table: 0 where no action is allowed, `init` elsewhere.
pub(crate) fn initial_v(mdp: &Mdp, init: &InitialValues, rng: &mut Rng) -> Vec<f64> {
    (0..mdp.n_states)
        .map(|s| {
            if mdp.allowed[s] == 0 {
                0.0
            } else {
                draw(init, rng)
            }
        })
        .collect()
}

/// Which states' reported rows changed during an episode, and by how much at most.
/// Off (a single predictable branch per update) unless the stop rule needs it.
pub(crate) struct Watch {
    on: bool,
    marked: Vec<bool>,
    pub dirty: Vec<u32>,
    pub max_delta: f64,
}

impl Watch {
    pub fn new(on: bool, n_states: usize) -> Watch {
        Watch {
            on,
            marked: if on {
                vec![false; n_states]
            } else {
                Vec::new()
            },
            dirty: Vec::new(),
            max_delta: 0.0,
        }
    }

    /// Entry of state `s` changed by `delta`.
    #[inline(always)]
    pub fn touch(&mut self, s: usize, delta: f64) {
        if self.on {
            if !self.marked[s] {
                self.marked[s] = true;
                // state numbers fit u32
                self.dirty.push(s as u32);
            }
            self.max_delta = self.max_delta.max(delta.abs());
        }
    }

    /// Forget the episode's changes (keeps the list's capacity).
    pub fn reset(&mut self) {
        for &s in &self.dirty {
            self.marked[s as usize] = false;
        }
        self.dirty.clear();
        self.max_delta = 0.0;
    }
}

#[cfg(test)]
mod size {
    /// The source of a step size takes no more room than the `Option<Schedule>` it
    /// replaced (see `Source`).
    #[test]
    fn a_source_is_no_larger_than_an_optional_schedule() {
        assert!(
            std::mem::size_of::<super::Source>()
                <= std::mem::size_of::<Option<crate::scenario::Schedule>>()
        );
    }
}

#[cfg(test)]
mod recycling {
    use super::*;
    use crate::learn::testkit;
    use crate::scenario::{Algorithm, QEntry};

    /// A table filled in a spare buffer, stale and of any length, has the bits of one
    /// filled fresh and draws as much from the run's PRNG.
    #[test]
    fn a_recycled_buffer_gives_the_fresh_table_s_bits() {
        let mut mdp = testkit::small();
        // A state allowing some actions only, next to the wall and the goal, which allow none.
        mdp.allowed[1] = 0b0101;
        let mut learner = testkit::learner(&mdp, Algorithm::QLearning);
        learner.initial_entries = vec![
            QEntry {
                state: 0,
                action: 2,
                value: 7.5,
            },
            // Not allowed there: stays -inf.
            QEntry {
                state: 1,
                action: 1,
                value: 3.0,
            },
        ];
        for initial in [
            InitialValues::Constant(0.5),
            InitialValues::Uniform {
                low: -1.0,
                high: 1.0,
            },
        ] {
            learner.initial = initial;
            let filled = |spares: &Spares| {
                let mut rng = Rng::new(9);
                let q = initial_table(&mdp, &learner, &mut rng, spares);
                let bits: Vec<u64> = q.iter().map(|x| x.to_bits()).collect();
                (bits, rng.uniform())
            };
            let (fresh, next) = filled(&Spares::default());
            let n = mdp.n_actions;
            assert_eq!(fresh.len(), mdp.n_states * n);
            assert_eq!(f64::from_bits(fresh[2]), 7.5);
            assert!(f64::from_bits(fresh[n]).is_finite());
            assert_eq!(f64::from_bits(fresh[n + 1]), f64::NEG_INFINITY);
            let none = (0..mdp.n_states).find(|&s| mdp.allowed[s] == 0);
            let s = none.expect("the small grid has a wall");
            assert!(
                fresh[s * n..][..n]
                    .iter()
                    .all(|&x| f64::from_bits(x) == f64::NEG_INFINITY)
            );
            for stale in [0, fresh.len() - 3, fresh.len(), fresh.len() + 5] {
                let spares = Spares::default();
                spares.give(vec![f64::NAN; stale]);
                assert_eq!(
                    filled(&spares),
                    (fresh.clone(), next),
                    "{stale} stale entries"
                );
            }
        }
    }
}
