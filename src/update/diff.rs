//! What `--update` would change in a failing snapshot, as data for a review front end
//! (`rlscript test --review`, an editor): the body as written, the body `--update` writes
//! and the cells that differ between them.
//!
//! Both bodies are cut into cells as the checker cuts them ([`crate::check::grid::cut_rows`]),
//! so a cell here is a cell of the file: an arrow or tile of a policy or path, a number of a
//! values grid, a word of a metrics line. A cell is changed when its text changes, so the
//! diff is what accepting the snapshot does to the file; `--update` keeps the values and
//! metrics that still hold as written, so their cells change only beyond the precision.

use crate::Loaded;
use crate::ast::{Span, Spanned};
use crate::check::grid::cut_rows;
use crate::expect::ExpectationResult;
use crate::report::RunReport;
use crate::scenario::Claim;

use super::{Rewrite, plan};

/// The kind of a snapshot: what its body draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SnapshotKind {
    /// `policy snapshot { }`: the greedy action per cell.
    Policy,
    /// `values snapshot { }`: a value per cell.
    Values,
    /// `path snapshot { }`: the greedy path on the map.
    Path,
    /// `metrics snapshot { }`: one figure a line, its cells the line's words.
    Metrics,
}

/// A failing snapshot and the rewrite that `rlscript test --update` would make.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SnapshotDiff {
    /// Index into `Scenario::expectations`.
    pub index: usize,
    pub kind: SnapshotKind,
    /// The body as written, row by row, cut into cells (empty for an empty body).
    pub old: Vec<Vec<String>>,
    /// The body `--update` writes, likewise.
    pub new: Vec<Vec<String>>,
    /// `(row, column)` of every cell whose text differs, or that only one side has, in
    /// row-major order.
    pub changed: Vec<(usize, usize)>,
    /// The rewrite itself, for [`super::apply`].
    pub rewrite: Rewrite,
}

/// The diff of every snapshot that `--update` would rewrite, in file order.
#[must_use]
pub fn snapshot_diffs(
    source: &str,
    loaded: &Loaded,
    report: &RunReport,
    results: &[ExpectationResult],
) -> Vec<SnapshotDiff> {
    plan(source, loaded, report, results)
        .into_iter()
        .filter_map(|rewrite| {
            let claim = &loaded.scenario.expectations.get(rewrite.index)?.claim;
            let span = claim.body_span()?;
            let old = body_rows(source.get(span.start..span.end)?);
            // The rewrite replaces the body from the end of its opening line to its `}`.
            let new = body_rows(&format!("{{{}", rewrite.text));
            Some(SnapshotDiff {
                index: rewrite.index,
                kind: kind(claim)?,
                changed: changed(&old, &new),
                old,
                new,
                rewrite,
            })
        })
        .collect()
}

/// The kind of snapshot `claim` is, if it is one.
#[must_use]
pub fn kind(claim: &Claim) -> Option<SnapshotKind> {
    match claim {
        Claim::Policy { snapshot: true, .. } => Some(SnapshotKind::Policy),
        Claim::Values { .. } => Some(SnapshotKind::Values),
        Claim::PathSnapshot { .. } => Some(SnapshotKind::Path),
        Claim::Metrics { .. } => Some(SnapshotKind::Metrics),
        _ => None,
    }
}

/// The cells of a `{ ... }` body: the lines after the opening one, up to the closing `}`.
#[must_use]
pub fn body_rows(body: &str) -> Vec<Vec<String>> {
    let inner = body.strip_suffix('}').unwrap_or(body);
    let lines: Vec<Spanned<String>> = inner
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| Spanned::new(l.to_owned(), Span::new(0, l.len())))
        .collect();
    // A body that was checked cuts without errors; any other is drawn as far as it goes.
    let mut errors = Vec::new();
    cut_rows(&lines, &mut errors)
        .into_iter()
        .map(|row| row.into_iter().map(|cell| cell.value).collect())
        .collect()
}

/// The cells that differ between two bodies, or that only one has.
fn changed(old: &[Vec<String>], new: &[Vec<String>]) -> Vec<(usize, usize)> {
    let empty = Vec::new();
    (0..old.len().max(new.len()))
        .flat_map(|r| {
            let (a, b) = (old.get(r).unwrap_or(&empty), new.get(r).unwrap_or(&empty));
            (0..a.len().max(b.len()))
                .filter(move |&c| a.get(c) != b.get(c))
                .map(move |c| (r, c))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_body_is_cut_into_cells_without_its_braces() {
        assert_eq!(
            body_rows("{  # note\n  > v\n  G H\n}"),
            vec![vec![">", "v"], vec!["G", "H"]]
        );
        assert!(body_rows("{\n}").is_empty());
        assert!(body_rows("{ }").is_empty());
    }

    #[test]
    fn changed_cells_include_those_only_one_side_has() {
        let old = vec![vec![String::from(">"), String::from("v")]];
        let new = vec![
            vec![String::from(">"), String::from("^")],
            vec![String::from("G")],
        ];
        assert_eq!(changed(&old, &new), vec![(0, 1), (1, 0)]);
        assert!(changed(&new, &new).is_empty());
    }
}
