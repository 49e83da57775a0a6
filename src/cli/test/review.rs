//! `rlscript test --review`: walk the failing and empty snapshots one by one, old beside new,
//! and take a key for each, as `cargo insta review` does.
//!
//! Takes the [`Rewrite`]s that `--update` would make ([`crate::update::plan`]) and the source
//! they apply to; gives [`PendingSnapshot`]s (old body, new body, changed cells), and a
//! [`Decision`] for each from the keys of a [`KeyReader`]. The loop is a pure state machine
//! ([`Review`]) fed by the reader, so tests feed it keys; the terminal's reader is in
//! `review_term.rs`. Writing the accepted rewrites is left to the caller (`test.rs`), one
//! atomic write a file.
//!
//! The view compares the text of the bodies token by token, so any snapshot kind whose
//! `--update` is a body [`Rewrite`] is reviewed the same way.

use std::io;

use super::failure::side_by_side;
use crate::update::{Rewrite, SnapshotKind};

/// A snapshot that `--update` would rewrite, as the review shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct PendingSnapshot {
    /// The file as it was named.
    pub file: String,
    /// The statement's line in the file, from 1.
    pub line: usize,
    /// The statement up to its body: `expect q policy snapshot`.
    pub statement: String,
    /// A metrics body is a list of lines, shown `-` old `+` new; the others are grids.
    pub kind: SnapshotKind,
    /// The body's lines as written and as `--update` writes them, for a list.
    pub lines: (Vec<String>, Vec<String>),
    /// The body's cells as written, row by row; `None` for an empty body.
    pub old: Option<Vec<Vec<String>>>,
    /// The cells `--update` would write.
    pub new: Vec<Vec<String>>,
    /// The cells of `new` (row * columns + column) that differ from `old`.
    pub changed_cells: Vec<usize>,
    /// What accepting it writes.
    pub rewrite: Rewrite,
}

impl PendingSnapshot {
    /// The pending snapshot of `rewrite`, which applies to `source`.
    pub fn new(
        file: &str,
        line: usize,
        statement: String,
        kind: SnapshotKind,
        source: &str,
        rewrite: Rewrite,
    ) -> PendingSnapshot {
        let old_text = source.get(rewrite.range.clone()).unwrap_or_default();
        let lines = (body_lines(old_text), body_lines(&rewrite.text));
        let old = Some(body_rows(old_text)).filter(|rows| !rows.is_empty());
        let new = body_rows(&rewrite.text);
        let changed_cells = old
            .as_deref()
            .map_or_else(Vec::new, |old| changed(old, &new));
        PendingSnapshot {
            file: file.to_owned(),
            line,
            statement,
            kind,
            lines,
            old,
            new,
            changed_cells,
            rewrite,
        }
    }

    /// The screen of this snapshot: where it is, old beside new, and the keys.
    pub fn view(&self, position: usize, count: usize) -> String {
        let mut text = format!(
            "snapshot {} of {count}: {}:{}: {}\n",
            position + 1,
            self.file,
            self.line,
            self.statement
        );
        match &self.old {
            Some(_) if self.kind == SnapshotKind::Metrics => text.push_str(&self.line_diff()),
            Some(old) => {
                let n = self.changed_cells.len();
                let cells = if n == 1 { "cell" } else { "cells" };
                text.push_str(&format!(
                    "  old | new: {n} {cells} marked `*` change\n{}\n",
                    side_by_side(Some(old), &self.new, &self.changed_cells)
                ));
            }
            None => text.push_str(&format!(
                "  the snapshot is empty; new:\n{}\n",
                side_by_side(None, &self.new, &[])
            )),
        }
        text.push_str(KEYS_HELP);
        text
    }
}

impl PendingSnapshot {
    /// A list body, line by line as insta shows it: `-` the line as written, `+` as it
    /// would be written, unchanged lines as they are.
    fn line_diff(&self) -> String {
        let (old, new) = &self.lines;
        let n = (0..old.len().max(new.len()))
            .filter(|&i| old.get(i) != new.get(i))
            .count();
        let what = if n == 1 {
            "line changes"
        } else {
            "lines change"
        };
        let mut text = format!("  -old +new: {n} {what}\n");
        for i in 0..old.len().max(new.len()) {
            match (old.get(i), new.get(i)) {
                (Some(a), Some(b)) if a == b => text.push_str(&format!("    {a}\n")),
                (a, b) => {
                    for (sign, line) in [('-', a), ('+', b)] {
                        if let Some(line) = line {
                            text.push_str(&format!("  {sign} {line}\n"));
                        }
                    }
                }
            }
        }
        text
    }
}

/// The lines of a body's text from the end of its opening `{` line to its `}`, trimmed.
fn body_lines(text: &str) -> Vec<String> {
    let mut lines: Vec<&str> = text.split('\n').skip(1).map(str::trim).collect();
    if lines.last() == Some(&"}") {
        lines.pop();
    }
    lines
        .into_iter()
        .filter(|l| !l.is_empty())
        .map(str::to_owned)
        .collect()
}

/// The prompt under every snapshot.
const KEYS_HELP: &str =
    "  a accept   r reject   s skip   A accept all left   R reject all left   q quit\n";

/// The rows of a body's text from the end of its opening `{` line to its `}`, each cut into
/// cells: at blanks when any row has one, else a cell per character (as policy art is read).
fn body_rows(text: &str) -> Vec<Vec<String>> {
    let rows = body_lines(text);
    let tokens = rows.iter().any(|r| r.contains([' ', '\t']));
    rows.iter()
        .map(|r| {
            if tokens {
                r.split_whitespace().map(str::to_owned).collect()
            } else {
                r.chars().map(String::from).collect()
            }
        })
        .collect()
}

/// The cells of `new` whose text differs from `old` at the same row and column.
fn changed(old: &[Vec<String>], new: &[Vec<String>]) -> Vec<usize> {
    // The view numbers cells by the first row's width, as the failure view does.
    let cols = new.first().map_or(0, Vec::len);
    let mut cells = Vec::new();
    for (r, row) in new.iter().enumerate() {
        for (c, cell) in row.iter().enumerate() {
            if old.get(r).and_then(|o| o.get(c)) != Some(cell) {
                cells.push(r * cols + c);
            }
        }
    }
    cells
}

/// What the reviewer said of one snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Decision {
    Accept,
    Reject,
    /// Skipped, or left when the review stopped: not written, still failing.
    Skip,
}

/// A key of the review, as insta's: `a`, `r`, `s`, `A`, `R`, `q`; any other key is ignored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Key {
    Accept,
    Reject,
    Skip,
    AcceptAll,
    RejectAll,
    Quit,
    Other,
}

impl Key {
    pub fn from_char(c: char) -> Key {
        match c {
            'a' => Key::Accept,
            'r' => Key::Reject,
            's' => Key::Skip,
            'A' => Key::AcceptAll,
            'R' => Key::RejectAll,
            'q' => Key::Quit,
            _ => Key::Other,
        }
    }
}

/// Where the keys come from: the terminal, or a test's list.
pub(crate) trait KeyReader {
    /// The next key; an error ends the review with nothing written.
    ///
    /// # Errors
    /// When no key can be read (the input closed).
    fn next_key(&mut self) -> io::Result<Key>;
}

/// The review's state: a decision per pending snapshot and the one shown.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Review {
    decisions: Vec<Decision>,
    index: usize,
}

impl Review {
    pub fn new(count: usize) -> Review {
        Review {
            decisions: vec![Decision::Skip; count],
            index: 0,
        }
    }

    /// The snapshot shown, or `None` when the review is over.
    pub fn current(&self) -> Option<usize> {
        (self.index < self.decisions.len()).then_some(self.index)
    }

    /// Apply a key to the snapshot shown.
    pub fn press(&mut self, key: Key) {
        let Some(i) = self.current() else {
            return;
        };
        let all = |this: &mut Review, d: Decision| {
            this.decisions[i..].fill(d);
            this.index = this.decisions.len();
        };
        match key {
            Key::Accept => self.decide(Decision::Accept),
            Key::Reject => self.decide(Decision::Reject),
            Key::Skip => self.decide(Decision::Skip),
            Key::AcceptAll => all(self, Decision::Accept),
            Key::RejectAll => all(self, Decision::Reject),
            // What is left stays skipped; what was accepted is still written.
            Key::Quit => self.index = self.decisions.len(),
            Key::Other => {}
        }
    }

    fn decide(&mut self, d: Decision) {
        self.decisions[self.index] = d;
        self.index += 1;
    }

    pub fn decisions(&self) -> &[Decision] {
        &self.decisions
    }
}

/// Walk `pending` with the keys of `keys`, giving each screen to `show` before its key.
///
/// # Errors
/// The reader's error: the review is abandoned and nothing is to be written.
pub(crate) fn review(
    pending: &[PendingSnapshot],
    keys: &mut dyn KeyReader,
    show: &mut dyn FnMut(&str),
) -> io::Result<Vec<Decision>> {
    let mut state = Review::new(pending.len());
    let mut shown = None;
    while let Some(i) = state.current() {
        // An ignored key does not draw the same snapshot again.
        if shown != Some(i) {
            show(&pending[i].view(i, pending.len()));
            shown = Some(i);
        }
        state.press(keys.next_key()?);
    }
    Ok(state.decisions().to_vec())
}

/// The closing line of a review: `review: 1 accepted, 1 rejected, 0 skipped`.
pub(crate) fn summary(decisions: &[Decision]) -> String {
    let count = |d: Decision| decisions.iter().filter(|&&x| x == d).count();
    format!(
        "review: {} accepted, {} rejected, {} skipped",
        count(Decision::Accept),
        count(Decision::Reject),
        count(Decision::Skip)
    )
}

#[cfg(test)]
mod tests {
    use std::collections::VecDeque;

    use super::*;

    /// Keys typed in advance; when they run out, the input is closed.
    struct Typed(VecDeque<char>);

    impl KeyReader for Typed {
        fn next_key(&mut self) -> io::Result<Key> {
            self.0
                .pop_front()
                .map(Key::from_char)
                .ok_or_else(|| io::ErrorKind::UnexpectedEof.into())
        }
    }

    fn typed(keys: &str) -> Typed {
        Typed(keys.chars().collect())
    }

    fn pending(n: usize) -> Vec<PendingSnapshot> {
        let source = "expect q policy snapshot {\n  > v\n  > G\n}\n";
        (0..n)
            .map(|i| {
                let rewrite = Rewrite {
                    index: i,
                    range: 26..source.len() - 1,
                    text: String::from("\n  v v\n  > G\n}"),
                };
                let statement = String::from("expect q policy snapshot");
                PendingSnapshot::new(
                    "a.rlgrid",
                    4,
                    statement,
                    SnapshotKind::Policy,
                    source,
                    rewrite,
                )
            })
            .collect()
    }

    #[test]
    fn each_key_decides_the_snapshot_shown_and_moves_on() {
        let mut shown = Vec::new();
        let decisions = review(&pending(3), &mut typed("ars"), &mut |s| {
            shown.push(s.to_owned());
        })
        .expect("three keys for three snapshots");
        assert_eq!(
            decisions,
            [Decision::Accept, Decision::Reject, Decision::Skip]
        );
        assert_eq!(shown.len(), 3);
        assert!(
            shown[2].starts_with("snapshot 3 of 3: a.rlgrid:4:"),
            "{}",
            shown[2]
        );
    }

    #[test]
    fn upper_case_decides_every_snapshot_left() {
        let accept = review(&pending(3), &mut typed("rA"), &mut |_| {}).expect("keys");
        assert_eq!(
            accept,
            [Decision::Reject, Decision::Accept, Decision::Accept]
        );
        let reject = review(&pending(3), &mut typed("aR"), &mut |_| {}).expect("keys");
        assert_eq!(
            reject,
            [Decision::Accept, Decision::Reject, Decision::Reject]
        );
    }

    #[test]
    fn quit_keeps_what_was_decided_and_skips_the_rest() {
        let decisions = review(&pending(3), &mut typed("aq"), &mut |_| {}).expect("keys");
        assert_eq!(
            decisions,
            [Decision::Accept, Decision::Skip, Decision::Skip]
        );
        assert_eq!(
            summary(&decisions),
            "review: 1 accepted, 0 rejected, 2 skipped"
        );
    }

    #[test]
    fn other_keys_are_ignored_without_drawing_again() {
        let mut screens = 0;
        let decisions =
            review(&pending(1), &mut typed("x\n?a"), &mut |_| screens += 1).expect("keys");
        assert_eq!(decisions, [Decision::Accept]);
        assert_eq!(screens, 1);
    }

    #[test]
    fn a_closed_input_abandons_the_review() {
        let error = review(&pending(2), &mut typed("a"), &mut |_| {}).expect_err("no 2nd key");
        assert_eq!(error.kind(), io::ErrorKind::UnexpectedEof);
    }

    #[test]
    fn the_view_marks_the_changed_cell_on_both_sides() {
        let p = &pending(1)[0];
        assert_eq!(
            p.old,
            Some(vec![
                vec![">".into(), "v".into()],
                vec![">".into(), "G".into()]
            ])
        );
        assert_eq!(p.changed_cells, [0]);
        assert_eq!(
            p.view(0, 1),
            "snapshot 1 of 1: a.rlgrid:4: expect q policy snapshot\n\
             \x20 old | new: 1 cell marked `*` change\n\
             \x20 >* v  | v* v\n\
             \x20 >  G  | >  G\n"
                .to_owned()
                + KEYS_HELP
        );
    }

    #[test]
    fn bodies_are_read_as_policy_art_is() {
        // Character mode, a comment on the opening line, a CRLF file, an empty one-line body.
        assert_eq!(
            body_rows("  # note\r\n  >v\r\n  ^G\r\n}"),
            [[">", "v"], ["^", "G"]]
        );
        assert!(body_rows(" }").is_empty());
        assert!(body_rows("\n}").is_empty());
        let p = PendingSnapshot::new(
            "a.rlgrid",
            1,
            String::new(),
            SnapshotKind::Policy,
            "x {\n}\n",
            Rewrite {
                index: 0,
                range: 3..5,
                text: String::from("\n  > G\n}"),
            },
        );
        assert_eq!(p.old, None);
        assert!(p.changed_cells.is_empty());
        assert!(
            p.view(0, 1)
                .contains("the snapshot is empty; new:\n  >  G\n")
        );
    }

    #[test]
    fn a_metrics_body_is_shown_line_by_line() {
        let source =
            "m {\n  success probability 0.7402 ± 0.0001\n  gap to optimum 0.0000 ± 0.0001\n}\n";
        let rewrite = Rewrite {
            index: 0,
            range: 3..source.len() - 2,
            text: String::from(
                "\n  success probability 0.3329 ± 0.0001\n  gap to optimum 0.0000 ± 0.0001\n}",
            ),
        };
        let p = PendingSnapshot::new(
            "a.rlgrid",
            1,
            String::new(),
            SnapshotKind::Metrics,
            source,
            rewrite,
        );
        let view = p.view(0, 1);
        assert!(
            view.contains(
                "  -old +new: 1 line changes\n  - success probability 0.7402 ± 0.0001\n  + success probability 0.3329 ± 0.0001\n    gap to optimum 0.0000 ± 0.0001\n"
            ),
            "{view}"
        );
    }
}
