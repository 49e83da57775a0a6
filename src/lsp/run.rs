//! Running a file's expectations from the editor: the command `rlscript.run` trains as
//! `rlscript run` does (`report::run`), then each `expect` gets a code lens saying PASS or
//! FAIL with what was measured, and each `policy snapshot` that does not hold gets a code
//! action that fills it with the learned or optimal policy, values, path or metrics
//! (`update::plan`, as `test --update`).
//!
//! The results belong to the text they were computed on: an edit makes a new
//! [`Document`], which has none, so a lens never describes text that changed since.

use lsp_types::{CodeLens, Command};

use super::document::Document;
use crate::ast::{ItemKind, Span};

/// The command the lenses run.
pub(crate) const RUN: &str = "rlscript.run";

/// The outcome of a run of a document's expectations.
#[derive(Debug, Clone)]
pub(crate) struct Outcomes {
    /// Per expectation: its span, whether it held, what was measured.
    pub results: Vec<(Span, bool, String)>,
    /// The snapshots to fill.
    pub fills: Vec<Fill>,
}

/// A snapshot that does not hold, and what `test --update` would write in it.
#[derive(Debug, Clone)]
pub(crate) struct Fill {
    /// The statement's span.
    pub statement: Span,
    /// The body's bytes, replaced by `text`.
    pub body: Span,
    pub text: String,
    /// The quick fix's title: `fill the snapshot with the learned policy`.
    pub title: String,
}

/// Train the document's learners and judge its expectations; `None` when it does not load.
pub(crate) fn run(doc: &Document) -> Option<Outcomes> {
    let loaded = doc.loaded.as_ref()?;
    let options = crate::report::TrainOptions::new(crate::learn::Parallelism::Auto);
    let report = loaded.run(&options);
    let span_of = |index: usize| loaded.scenario.expectations.get(index).map(|e| e.span);
    let results = report
        .expectations
        .iter()
        .filter_map(|r| {
            let actual = crate::render::describe::actual(r);
            Some((span_of(r.index)?, r.passed, actual))
        })
        .collect();
    let fills = crate::update::plan(&doc.text, loaded, &report, &report.expectations)
        .into_iter()
        .filter_map(|r| {
            let e = loaded.scenario.expectations.get(r.index)?;
            Some(Fill {
                statement: e.span,
                body: Span::new(r.range.start, r.range.end),
                text: r.text,
                title: fill_title(e),
            })
        })
        .collect();
    Some(Outcomes { results, fills })
}

/// What filling `e`'s snapshot writes: the learned or optimal policy, values, path or metrics.
fn fill_title(e: &crate::scenario::Expectation) -> String {
    use crate::update::SnapshotKind;
    let found = match e.subject {
        crate::scenario::Subject::Learner(_) => "learned",
        crate::scenario::Subject::Optimal => "optimal",
    };
    let what = match crate::update::snapshot_kind(&e.claim) {
        Some(SnapshotKind::Values) => "values",
        Some(SnapshotKind::Path) => "path",
        Some(SnapshotKind::Metrics) => "metrics",
        _ => "policy",
    };
    format!("fill the snapshot with the {found} {what}")
}

/// A lens above each `expect`: its outcome after a run, else the command that runs them.
pub(crate) fn lenses(doc: &Document, outcomes: Option<&Outcomes>) -> Vec<CodeLens> {
    let command = |title: String| Command {
        title,
        command: RUN.to_owned(),
        arguments: Some(vec![serde_json::Value::String(doc.uri.as_str().to_owned())]),
    };
    doc.ast
        .items
        .iter()
        .filter(|item| matches!(item.kind, ItemKind::Expect(_)))
        .map(|item| {
            let outcome = outcomes.and_then(|o| o.results.iter().find(|(s, ..)| *s == item.span));
            let title = match outcome {
                Some((_, true, actual)) => format!("PASS ({actual})"),
                Some((_, false, actual)) => format!("FAIL ({actual})"),
                None if outcomes.is_some() => "not run".to_owned(),
                None => "▶ run the expectations".to_owned(),
            };
            CodeLens {
                range: doc.range(item.keyword),
                command: Some(command(title)),
                data: None,
            }
        })
        .collect()
}
