//! The JSON of `rlscript test --format json`: per file, each expectation's result, and the
//! totals.

use serde::Serialize;

use super::SCHEMA;
use super::run::{ExpectationJson, expectation};
use crate::diagnostic::json::{DiagnosticJson, FileJson};
use crate::expect::ExpectationResult;
use crate::scenario::Scenario;

/// Everything `rlscript test` found.
#[derive(Debug, Serialize)]
pub struct TestReport {
    schema: u32,
    files: Vec<TestFile>,
    passed: usize,
    failed: usize,
}

/// One file: `loaded` is false when it has errors (its diagnostics go to stderr, and as
/// data into `diagnostics`, as `check --format json` gives them).
#[derive(Debug, Serialize)]
pub struct TestFile {
    file: String,
    loaded: bool,
    expectations: Vec<TestExpectation>,
    passed: usize,
    failed: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    diagnostics: Option<Vec<DiagnosticJson>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    not_shown: Option<usize>,
}

/// One expectation of a file, with the learner (or `optimal`) it is about.
#[derive(Debug, Serialize)]
pub struct TestExpectation {
    subject: String,
    #[serde(flatten)]
    result: ExpectationJson,
}

impl TestFile {
    /// A file that could not be loaded, with its diagnostics: it counts as one failure.
    #[must_use]
    pub fn invalid(diagnostics: FileJson) -> TestFile {
        TestFile {
            file: diagnostics.file,
            loaded: false,
            expectations: Vec::new(),
            passed: 0,
            failed: 1,
            diagnostics: Some(diagnostics.diagnostics),
            not_shown: Some(diagnostics.not_shown),
        }
    }

    /// A file that ran; `results` as the test command settled them (after `--update`).
    #[must_use]
    pub fn ran(
        file: &str,
        scenario: &Scenario,
        source: &str,
        results: &[ExpectationResult],
    ) -> TestFile {
        let lines = crate::render::describe::LineIndex::new(source);
        let expectations: Vec<TestExpectation> = results
            .iter()
            .filter_map(|r| {
                let e = scenario.expectations.get(r.index)?;
                Some(TestExpectation {
                    subject: crate::render::describe::subject_name(scenario, e.subject).to_owned(),
                    result: expectation(scenario, source, &lines, r)?,
                })
            })
            .collect();
        let passed = expectations.iter().filter(|e| e.result.passed).count();
        TestFile {
            file: file.to_owned(),
            loaded: true,
            failed: expectations.len() - passed,
            passed,
            expectations,
            diagnostics: None,
            not_shown: None,
        }
    }
}

impl TestReport {
    #[must_use]
    /// The report of these files, with the schema version.
    pub fn new(files: Vec<TestFile>) -> TestReport {
        TestReport {
            schema: SCHEMA,
            passed: files.iter().map(|f| f.passed).sum(),
            failed: files.iter().map(|f| f.failed).sum(),
            files,
        }
    }

    /// On one line.
    #[must_use]
    pub fn to_json(&self) -> String {
        super::to_string(self)
    }
}
