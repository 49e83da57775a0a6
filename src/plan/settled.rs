//! Which stretches of states a sweep may skip because nothing they read has changed.
//!
//! A backup reads only its state's successors, so a state whose successors all hold the
//! values they held when it was last backed up backs up to the same bits again: its
//! update can be skipped, and the sweep's values and largest change stay exactly what
//! they would be. Value iteration's values settle from the goal outwards (far states
//! are still 0 until the goal's news reaches them; near ones stop moving once they
//! round to their fixpoint), so on a large grid most states of a sweep are idle.
//!
//! The test is made per [`Segments`]: states cut into runs of [`SEGMENT`] within rows,
//! each with the list of segments its states read (itself among them). A check per
//! state would cost as much as the backup it saves.
//!
//! Synchronous sweeps also know which segments hold a single value ([`LEVEL`]). A
//! segment whose states share one shape and read only level segments of its own value
//! gets one value for all: each of its backups sums the same numbers in the same order.
//! Far from the goal of an open floor with a step cost, every state holds
//! `-(1 - gamma^k) / (1 - gamma)` after `k` sweeps, so one backup does for 64 states there.

use std::ops::Range;

use super::backups::Backups;

/// States in a segment: enough that the check (a flag per segment read, about 8 on a
/// grid) is small beside the segment's backups, few enough that the states near the
/// edge of the settled region do not keep many settled ones busy. On the open 1000 x 1000
/// grid 32 beat 16, 64 and 128 (`docs/performance.md`, "Skipping what has settled").
pub(super) const SEGMENT: usize = 32;

/// The states cut into segments: each row of `width` states (the grid's rows for the
/// in-place passes, all states as one row for synchronous sweeps) into runs of
/// [`SEGMENT`], the last of a row shorter. With each segment, the segments it reads.
pub(super) struct Segments {
    n_states: usize,
    width: usize,
    per_row: usize,
    /// Segment `g` reads `reads[start[g]..start[g + 1]]`, sorted, itself included.
    start: Vec<usize>,
    reads: Vec<u32>,
    /// Whether segment `g` has states, all of one shape.
    one_shape: Vec<bool>,
}

impl Segments {
    /// The segments of `backups`' states in rows of `width` (at least 1; a partial last
    /// row is its own).
    pub(super) fn new(backups: &Backups, n_states: usize, width: usize) -> Segments {
        let width = width.max(1);
        let mut segments = Segments {
            n_states,
            width,
            per_row: width.div_ceil(SEGMENT),
            start: vec![0],
            reads: Vec::new(),
            one_shape: Vec::new(),
        };
        let mut read = Vec::new();
        for g in 0..segments.count() {
            read.clear();
            read.push(g);
            for s in segments.states(g) {
                read.extend(
                    backups
                        .successors(s)
                        .iter()
                        .map(|&t| segments.of(t as usize)),
                );
            }
            read.sort_unstable();
            read.dedup();
            // Segments are fewer than states, whose indices fit `u32` (the backups').
            #[allow(clippy::cast_possible_truncation)]
            segments.reads.extend(read.iter().map(|&g| g as u32));
            segments.start.push(segments.reads.len());
            let states = segments.states(g);
            let one =
                !states.is_empty() && states.clone().all(|s| backups.same_shape(s, states.start));
            segments.one_shape.push(one);
        }
        segments
    }

    /// How many segments there are.
    pub(super) fn count(&self) -> usize {
        self.n_states.div_ceil(self.width) * self.per_row
    }

    /// How many segments a row has.
    pub(super) fn per_row(&self) -> usize {
        self.per_row
    }

    /// The segment holding state `s`.
    fn of(&self, s: usize) -> usize {
        (s / self.width) * self.per_row + (s % self.width) / SEGMENT
    }

    /// The states of segment `g`, in index order (empty for the tail of a partial last
    /// row).
    pub(super) fn states(&self, g: usize) -> Range<usize> {
        let row_start = (g / self.per_row) * self.width;
        let row_end = (row_start + self.width).min(self.n_states);
        let first = (row_start + (g % self.per_row) * SEGMENT).min(row_end);
        first..(first + SEGMENT).min(row_end)
    }

    /// The segments that segment `g` reads, itself included.
    pub(super) fn reads(&self, g: usize) -> impl Iterator<Item = usize> + '_ {
        self.reads[self.start[g]..self.start[g + 1]]
            .iter()
            .map(|&r| r as usize)
    }

    /// Whether segment `g` reads a segment that `status` says [`MOVED`].
    #[inline]
    pub(super) fn reads_a_change(&self, g: usize, status: &[Status]) -> bool {
        self.reads(g).any(|r| status[r] & MOVED != 0)
    }

    /// Whether segment `g`'s states share one shape and read only segments that `status`
    /// says are [`LEVEL`] at `g`'s own value in `v`: then one backup gives them all.
    #[inline]
    pub(super) fn reads_one_value(&self, g: usize, status: &[Status], v: &[f64]) -> bool {
        if !self.one_shape[g] {
            return false;
        }
        let value = v[self.states(g).start].to_bits();
        self.reads(g)
            .all(|r| status[r] & LEVEL != 0 && v[self.states(r).start].to_bits() == value)
    }
}

/// A segment's state after a synchronous sweep: [`MOVED`], [`LEVEL`], both or neither.
pub(super) type Status = u8;
/// A value of the segment moved in the sweep.
pub(super) const MOVED: Status = 1;
/// Every state of the segment holds one value (by its bits).
pub(super) const LEVEL: Status = 2;

/// Whether a backup moved a value: by its bits, so that a skipped state is one whose
/// backup would give exactly the bits it holds (`-0.0` and `0.0` differ in a product's
/// sign, `+inf` stays `+inf`).
#[inline]
pub(super) fn moved(new: f64, old: f64) -> bool {
    new.to_bits() != old.to_bits()
}

/// When each segment was last backed up and last changed, for passes that update in
/// place: a segment whose reads have not changed since its last backup (which changed
/// nothing, or it would count as a read that changed) backs up to the same bits, in
/// whatever order its states are taken.
pub(super) struct Stamps {
    /// The stamp of each segment's last backup.
    backed_up: Vec<u64>,
    /// The stamp of each segment's last backup that moved a value.
    changed: Vec<u64>,
    now: u64,
}

impl Stamps {
    /// Stamps as if every segment had just changed: the first pass backs each up.
    pub(super) fn new(count: usize) -> Stamps {
        Stamps {
            backed_up: vec![0; count],
            changed: vec![1; count],
            now: 1,
        }
    }

    /// Whether a segment that segment `g` reads changed in or since `g`'s last backup
    /// (`g` itself in it, another since).
    #[inline]
    pub(super) fn reads_a_change(&self, segments: &Segments, g: usize) -> bool {
        let since = self.backed_up[g];
        segments.reads(g).any(|r| self.changed[r] >= since)
    }

    /// Segment `g` was backed up, and moved a value or not.
    #[inline]
    pub(super) fn record(&mut self, g: usize, moved: bool) {
        self.now += 1;
        self.backed_up[g] = self.now;
        if moved {
            self.changed[g] = self.now;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::testkit::Grid;
    use crate::model::Mdp;
    use crate::plan::tests::{holey_lake, square_map};
    use crate::plan::{Sweeps, asynchronous, max_scaled_change, synchronous};

    /// An open `size` x `size` grid, noise 0.2 and -1 a step, goal bottom right: every
    /// value moves from the first sweep, and the goal's neighbourhood settles first.
    fn open_grid(size: usize) -> Mdp {
        let rows = square_map(size, |_, _| '.');
        let map: Vec<&str> = rows.iter().map(String::as_str).collect();
        let mut g = Grid::new(&map);
        g.slip = 0.2;
        g.build()
    }

    /// Synchronous sweeps of every state, nothing skipped.
    fn every_state_swept(backups: &Backups, n: usize, sweeps: Sweeps) -> (Vec<f64>, u64) {
        let mut v = vec![0.0; n];
        for k in 1..=sweeps.max_sweeps {
            let old = v.clone();
            let mut delta: f64 = 0.0;
            for (s, x) in v.iter_mut().enumerate() {
                *x = backups.backup(s, &old);
                delta = max_scaled_change(delta, *x, old[s]);
            }
            if delta < sweeps.tolerance {
                return (v, k);
            }
        }
        (v, sweeps.max_sweeps)
    }

    /// Skipping the segments whose reads did not change gives every value and the sweep
    /// count bit for bit: serial sweeps to tolerance and exactly 300, and parallel ones
    /// (a lake of 33 124 states, above `PARALLEL_STATES`) while the goal's values spread.
    #[test]
    fn synchronous_sweeps_that_skip_settled_segments_change_no_value() {
        let (lake, open) = (holey_lake(61), open_grid(70));
        let cases = [
            (&lake, 0.99, Sweeps::default()),
            (&lake, 0.99, Sweeps::exactly(300)),
            (&open, 0.95, Sweeps::default()),
            (&open, 0.95, Sweeps::exactly(300)),
            (&holey_lake(182), 0.99, Sweeps::exactly(120)),
        ];
        for (mdp, discount, sweeps) in cases {
            let backups = Backups::new(mdp, discount);
            let (expected, k) = every_state_swept(&backups, mdp.n_states, sweeps);
            let mut v = vec![0.0; mdp.n_states];
            let (iterations, _) = synchronous(&backups, &mut v, sweeps, None);
            assert_eq!(iterations, k);
            assert!(
                v.iter()
                    .zip(&expected)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    /// In-place passes that back up every state, in the four orders in turn, from
    /// `start` (`asynchronous::in_place`'s, nothing skipped).
    fn every_state_in_place(backups: &Backups, mdp: &Mdp, start: Vec<f64>) -> (Vec<f64>, u64) {
        let mut v = start;
        let orders = [(true, true), (false, false), (true, false), (false, true)];
        for pass in 0..Sweeps::default().max_sweeps {
            let (down, right) = orders[pass as usize % 4];
            let mut delta: f64 = 0.0;
            for i in 0..mdp.rows {
                let row = if down { i } else { mdp.rows - 1 - i };
                for j in 0..mdp.cols {
                    let s = row * mdp.cols + if right { j } else { mdp.cols - 1 - j };
                    if backups.has_pairs(s) {
                        let value = backups.backup(s, &v);
                        delta = max_scaled_change(delta, value, v[s]);
                        v[s] = value;
                    }
                }
            }
            if delta < Sweeps::default().tolerance {
                return (v, pass + 1);
            }
        }
        (v, Sweeps::default().max_sweeps)
    }

    /// The same for in-place passes, whose segments are backed up in either direction
    /// and may skip in the middle of a pass.
    #[test]
    fn in_place_passes_that_skip_settled_segments_change_no_value() {
        for (mdp, discount) in [
            (holey_lake(61), 0.99),
            (holey_lake(100), 0.99),
            (open_grid(70), 0.95),
        ] {
            let backups = Backups::new(&mdp, discount);
            let mut v = vec![0.0; mdp.n_states];
            asynchronous::start_from_below(&backups, &mut v, discount);
            let (expected, k) = every_state_in_place(&backups, &mdp, v);
            let mut v = vec![0.0; mdp.n_states];
            let sweeps = Sweeps::default().with_method(crate::plan::Method::InPlace);
            let (passes, settled) =
                asynchronous::in_place(&mdp, &backups, &mut v, discount, sweeps, None);
            assert!(settled);
            assert_eq!(passes, k);
            assert!(
                v.iter()
                    .zip(&expected)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    /// A segment is backed up first, again after it changed and after a segment it reads
    /// changed, but not after a backup that changed nothing or a change it does not read.
    #[test]
    fn stamps_skip_only_what_reads_no_change() {
        let mdp = holey_lake(150);
        let segments = Segments::new(&Backups::new(&mdp, 0.99), mdp.n_states, mdp.cols);
        let mut stamps = Stamps::new(segments.count());
        let g = segments.per_row() + 1;
        assert!(stamps.reads_a_change(&segments, g));
        stamps.record(g, true);
        assert!(stamps.reads_a_change(&segments, g), "it changed itself");
        stamps.record(g, false);
        assert!(
            !stamps.reads_a_change(&segments, g),
            "nothing changed since"
        );
        for r in 0..segments.count() {
            stamps.record(r, false);
        }
        assert!(
            !stamps.reads_a_change(&segments, g),
            "the others were backed up unchanged"
        );
        let read = segments.reads(g).find(|&r| r != g).unwrap();
        let unread = (0..segments.count())
            .find(|r| !segments.reads(g).any(|x| x == *r))
            .unwrap();
        stamps.record(unread, true);
        assert!(!stamps.reads_a_change(&segments, g));
        stamps.record(read, true);
        assert!(stamps.reads_a_change(&segments, g));
    }

    /// A segment of one shape reads one value only when every segment it reads is level
    /// at its own value; a level segment it does not read changes nothing.
    #[test]
    fn one_value_needs_every_read_segment_level_at_the_same_value() {
        let mdp = open_grid(4 * SEGMENT);
        let segments = Segments::new(&Backups::new(&mdp, 0.9), mdp.n_states, mdp.n_states);
        // The second segment of the third row: interior states only, of one shape.
        let g = 2 * 4 + 1;
        assert!(segments.one_shape[g] && !segments.one_shape[0]);
        let mut status = vec![LEVEL; segments.count()];
        let mut v = vec![-3.0; mdp.n_states];
        assert!(segments.reads_one_value(g, &status, &v));
        let unread = (0..segments.count())
            .find(|r| !segments.reads(g).any(|x| x == *r))
            .unwrap();
        v[segments.states(unread)].fill(-2.0);
        assert!(segments.reads_one_value(g, &status, &v));
        for read in segments.reads(g).filter(|&r| r != g) {
            let mut other = v.clone();
            other[segments.states(read)].fill(-2.0);
            assert!(
                !segments.reads_one_value(g, &status, &other),
                "read {read} differs"
            );
            status[read] = MOVED;
            assert!(
                !segments.reads_one_value(g, &status, &v),
                "read {read} is not level"
            );
            status[read] = LEVEL;
        }
    }

    /// Every segment lists each segment one of its states continues to, and itself;
    /// rows are cut where they end, so the in-place passes can take a row's segments in
    /// either direction.
    #[test]
    fn segments_cover_the_states_and_read_their_successors() {
        let mdp = holey_lake(150);
        let backups = Backups::new(&mdp, 0.9);
        for width in [mdp.cols, mdp.n_states, 1, SEGMENT + 3] {
            let segments = Segments::new(&backups, mdp.n_states, width);
            let mut seen = vec![0; mdp.n_states];
            for g in 0..segments.count() {
                let states = segments.states(g);
                assert!(states.len() <= SEGMENT);
                if !states.is_empty() {
                    assert_eq!(states.start / width, (states.end - 1) / width);
                }
                let reads: Vec<usize> = segments.reads(g).collect();
                assert!(reads.contains(&g));
                for s in states {
                    seen[s] += 1;
                    assert_eq!(segments.of(s), g);
                    for &t in backups.successors(s) {
                        assert!(reads.contains(&segments.of(t as usize)));
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "width {width}");
        }
    }
}
