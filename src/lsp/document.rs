//! An open document and what the core says about it: the AST (even with errors), the
//! loaded scenario when it is valid, and its diagnostics as LSP diagnostics.
//!
//! Every answer of the server comes from these: `crate::syntax::parse` and
//! `crate::load_bytes` (which also keeps to the input limit) are the core entry points
//! called here, so the server reports
//! exactly what `rlscript check` reports (codes, messages, help, related spans).

use lsp_types::{DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri};

use super::position::LineMap;
use crate::ast::{File, Item, ItemKind, Span};
use crate::diagnostic::Severity;
use crate::{Diagnostic, Limits, LoadError, Loaded};

/// A document's text and its analysis.
pub(crate) struct Document {
    pub uri: Uri,
    pub text: String,
    pub map: LineMap,
    pub ast: File,
    /// Set when the text loads (warnings aside).
    pub loaded: Option<Loaded>,
    /// Every diagnostic of the text, warnings too, in source order.
    pub diagnostics: Vec<Diagnostic>,
    /// The outcome of the last run of this text's expectations (`rlscript.run`).
    pub outcomes: Option<super::run::Outcomes>,
}

impl Document {
    pub fn new(uri: Uri, text: String) -> Document {
        let name = file_name(&uri);
        let (ast, _) = crate::syntax::parse(&text);
        let (loaded, diagnostics) =
            match crate::load_bytes(text.as_bytes(), &name, Limits::default()) {
                Ok(loaded) => {
                    let items = loaded.warnings.items.clone();
                    (Some(loaded), items)
                }
                Err(LoadError::Invalid(d)) => (None, d.items),
                // `load_bytes` reads no file.
                Err(LoadError::Io { .. }) => (None, Vec::new()),
            };
        Document {
            map: LineMap::new(&text),
            uri,
            text,
            ast,
            loaded,
            diagnostics,
            outcomes: None,
        }
    }

    /// The diagnostics as the protocol has them: the label and the help follow the
    /// message, each related span is related information.
    pub fn lsp_diagnostics(&self) -> Vec<lsp_types::Diagnostic> {
        self.diagnostics.iter().map(|d| self.lsp(d)).collect()
    }

    fn lsp(&self, d: &Diagnostic) -> lsp_types::Diagnostic {
        let mut message = d.message.clone();
        if let Some(help) = &d.help {
            message.push_str("\nhelp: ");
            message.push_str(help);
        }
        let related = d
            .related
            .iter()
            .map(|(span, label)| DiagnosticRelatedInformation {
                location: Location::new(self.uri.clone(), self.range(*span)),
                message: label.clone(),
            })
            .collect::<Vec<_>>();
        lsp_types::Diagnostic {
            range: self.range(d.span),
            severity: Some(match d.severity {
                Severity::Error => DiagnosticSeverity::ERROR,
                Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(d.code.to_owned())),
            source: Some("rlscript".to_owned()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..lsp_types::Diagnostic::default()
        }
    }

    pub fn range(&self, span: Span) -> lsp_types::Range {
        self.map.range(&self.text, span)
    }

    /// The statement whose span holds byte `at`.
    pub fn item_at(&self, at: usize) -> Option<&Item> {
        self.ast
            .items
            .iter()
            .find(|i| i.span.start <= at && at <= i.span.end)
    }

    /// The learner blocks of the file, in order.
    pub fn learner_blocks(&self) -> impl Iterator<Item = (&Item, &crate::ast::LearnerBlock)> {
        self.ast.items.iter().filter_map(|item| match &item.kind {
            ItemKind::Learner(block) => Some((item, block)),
            _ => None,
        })
    }

    /// The word (letters, digits, `-`, `_`) around byte `at`, with its span.
    pub fn word_at(&self, at: usize) -> Option<(Span, &str)> {
        let is_word = |c: char| c.is_alphanumeric() || c == '-' || c == '_';
        let at = at.min(self.text.len());
        let start = self.text[..at]
            .char_indices()
            .rev()
            .take_while(|(_, c)| is_word(*c))
            .last()
            .map_or(at, |(i, _)| i);
        let end = self.text[at..]
            .char_indices()
            .find(|(_, c)| !is_word(*c))
            .map_or(self.text.len(), |(i, _)| at + i);
        (start < end).then(|| (Span::new(start, end), &self.text[start..end]))
    }
}

/// The name diagnostics carry: the last segment of the URI's path, never an absolute path.
pub(crate) fn file_name(uri: &Uri) -> String {
    let path = uri.path().as_str();
    let name = path.rsplit('/').next().unwrap_or(path);
    if name.is_empty() {
        "untitled.rlgrid".to_owned()
    } else {
        name.to_owned()
    }
}
