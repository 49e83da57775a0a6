//! What a learner keeps of its runs: each run's final table is read into the run's
//! greedy policy, its best actions and its state values, then dropped; only its
//! entrywise mean over runs survives, as a named statistic ([`super::TrainResult::mean_q`]).
//! Over the runs' greedy policies, `majority` sums them up.
//!
//! Memory: a run keeps one `Option<usize>` (16 bytes), one `u16` and one `f64` per state,
//! plus its episodes; the full tables of at most [`crate::limits::CHUNK`] runs exist at once.

use super::{Episode, RunResult, StopReason};
use crate::model::Mdp;
use crate::plan;

impl RunResult {
    /// The run as it is kept, read from its final table `q` (flat `s * n_actions + a`)
    /// and, for learners that have one, its own state-value table `v`.
    pub(crate) fn from_table(
        mdp: &Mdp,
        q: &[f64],
        v: Option<Vec<f64>>,
        episodes: Vec<Episode>,
        steps: u64,
        stop: StopReason,
    ) -> RunResult {
        // One pass over the table (it is as large as the model, and this runs once a
        // replicate) for what `plan::v_from_q`, `plan::greedy_policy` and `best_actions`
        // read of each row: its best value and its ties. The greedy actions and the values
        // follow from those and the model's per-state flags, in passes of their own over
        // much less memory (fewer values alive in each loop: none is spilled).
        let n = mdp.n_actions;
        let keep_values = v.is_none();
        let mut best = Vec::with_capacity(mdp.n_states);
        let mut values = Vec::with_capacity(if keep_values { mdp.n_states } else { 0 });
        for (row, &mask) in q.chunks_exact(n.max(1)).zip(&mdp.allowed) {
            let (top, tied) = best_of_row(row, mask);
            best.push(tied);
            if keep_values {
                values.push(top);
            }
        }
        let closed = |s: usize| mdp.terminal[s] || mdp.wall[s];
        let policy = best
            .iter()
            .zip(&mdp.allowed)
            .enumerate()
            .map(|(s, (&tied, &mask))| (!closed(s)).then(|| plan::greedy_of(mask, tied)).flatten())
            .collect();
        for (s, (x, &mask)) in values.iter_mut().zip(&mdp.allowed).enumerate() {
            if mask == 0 || closed(s) {
                *x = 0.0;
            }
        }
        RunResult {
            v: v.unwrap_or(values),
            policy,
            best,
            episodes,
            steps,
            stop,
            cumulative: Vec::new(),
            optimal: Vec::new(),
        }
    }
}

/// [`plan::best_of_row`], with a shortcut for the common row of a grid: four actions,
/// all allowed. The same bits either way.
#[inline]
fn best_of_row(row: &[f64], mask: u16) -> (f64, u16) {
    if let (0b1111, &[a, b, c, d]) = (mask, row) {
        // Without a NaN or a -0.0 in the row, its maximum has one bit pattern, whichever
        // way it is taken; `best_of_row`'s `f64::max` fold is a chain of comparisons
        // that are each slower than one.
        let plain = |x: f64| !x.is_nan() && x.to_bits() != (-0.0f64).to_bits();
        if plain(a) && plain(b) && plain(c) && plain(d) {
            let larger = |x: f64, y: f64| if y > x { y } else { x };
            let top = larger(larger(a, b), larger(c, d));
            // `plan::ties`'s test, with its threshold computed once.
            let low = top - plan::tie_margin(top);
            let tied = u16::from(a >= low)
                | u16::from(b >= low) << 1
                | u16::from(c >= low) << 2
                | u16::from(d >= low) << 3;
            return (top, tied);
        }
    }
    plan::best_of_row(row, mask)
}

/// The actions of `mask` whose value ties with the best ([`plan::ties`]), as
/// a mask (the actions an expectation accepts as greedy).
#[must_use]
pub(crate) fn best_actions(q_row: &[f64], mask: u16) -> u16 {
    plan::best_of_row(q_row, mask).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shortcut_for_four_actions_gives_best_of_row_s_bits() {
        let values = [
            0.0,
            -0.0,
            1.0,
            1.0 - 1e-10,
            1.0 - 1e-8,
            -2.5,
            3e-12,
            2.9e-12,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut shortcuts = 0;
        // Every row of four of these values, under every mask.
        for i in 0..values.len().pow(4) {
            let pick = |k: u32| values[i / values.len().pow(k) % values.len()];
            let row = [pick(0), pick(1), pick(2), pick(3)];
            for mask in 0..16u16 {
                let (top, tied) = best_of_row(&row, mask);
                let (want_top, want_tied) = plan::best_of_row(&row, mask);
                assert_eq!(top.to_bits(), want_top.to_bits(), "{row:?} {mask:b}");
                assert_eq!(tied, want_tied, "{row:?} {mask:b}");
            }
            shortcuts += usize::from(
                row.iter()
                    .all(|x| !x.is_nan() && x.to_bits() != (-0.0f64).to_bits()),
            );
        }
        assert!(shortcuts > 1000, "the shortcut was taken {shortcuts} times");
    }

    #[test]
    fn best_actions_are_those_within_the_tie_tolerance() {
        let row = [1.0, 1.0 - 1e-12, 0.5, f64::NAN];
        assert_eq!(best_actions(&row, 0b1111), 0b0011);
        assert_eq!(best_actions(&row, 0b0110), 0b0010);
        assert_eq!(best_actions(&row, 0), 0);
    }
}
