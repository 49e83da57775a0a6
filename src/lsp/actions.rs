//! Code actions: the quick fixes of diagnostics whose help suggests a word ("did you mean
//! `floor`?"): the word at the diagnostic's span is replaced by the suggestion; and after a
//! run from the editor (`run.rs`), filling each snapshot that does not hold with the learned
//! or optimal result, as `rlscript test --update` would.

use lsp_types::{
    CodeAction, CodeActionKind, CodeActionOrCommand, DocumentChanges, OneOf,
    OptionalVersionedTextDocumentIdentifier, Range, TextDocumentEdit, TextEdit, WorkspaceEdit,
};

use super::document::Document;

/// The quick fixes of the diagnostics and the snapshots to fill that touch `range`.
pub(crate) fn quick_fixes(doc: &Document, range: Range) -> Vec<CodeActionOrCommand> {
    let start = doc.map.offset(&doc.text, range.start);
    let end = doc.map.offset(&doc.text, range.end);
    let mut actions = suggestions(doc, start, end);
    let fills = doc.outcomes.iter().flat_map(|o| &o.fills);
    for fill in fills {
        if fill.statement.start <= end && start <= fill.statement.end {
            actions.push(action(
                doc,
                fill.title.clone(),
                TextEdit::new(doc.range(fill.body), fill.text.clone()),
                None,
            ));
        }
    }
    actions
}

/// An action of one edit of the document.
fn action(
    doc: &Document,
    title: String,
    edit: TextEdit,
    diagnostic: Option<lsp_types::Diagnostic>,
) -> CodeActionOrCommand {
    // `document_changes`, not `changes`: a map keyed by URI, which clippy rightly
    // calls a mutable key type in lsp-types 0.97.
    let changes = DocumentChanges::Edits(vec![TextDocumentEdit {
        text_document: OptionalVersionedTextDocumentIdentifier {
            uri: doc.uri.clone(),
            version: None,
        },
        edits: vec![OneOf::Left(edit)],
    }]);
    CodeActionOrCommand::CodeAction(CodeAction {
        title,
        kind: Some(CodeActionKind::QUICKFIX),
        diagnostics: diagnostic.map(|l| vec![l]),
        edit: Some(WorkspaceEdit {
            document_changes: Some(changes),
            ..WorkspaceEdit::default()
        }),
        is_preferred: Some(true),
        ..CodeAction::default()
    })
}

/// "did you mean" fixes of the diagnostics between `start` and `end`.
fn suggestions(doc: &Document, start: usize, end: usize) -> Vec<CodeActionOrCommand> {
    doc.diagnostics
        .iter()
        .filter(|d| d.span.start <= end && start <= d.span.end)
        .filter_map(|d| {
            let word = suggestion(d.help.as_deref()?)?;
            let edit = TextEdit::new(doc.range(d.span), word.to_owned());
            let diagnostic = doc
                .lsp_diagnostics()
                .into_iter()
                .find(|l| l.range == doc.range(d.span));
            Some(action(
                doc,
                format!("replace with `{word}`"),
                edit,
                diagnostic,
            ))
        })
        .collect()
}

/// The word of a help line "did you mean `WORD`?".
fn suggestion(help: &str) -> Option<&str> {
    let word = help.strip_prefix("did you mean `")?.strip_suffix("`?")?;
    (!word.is_empty() && !word.contains('`')).then_some(word)
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_a_single_suggested_word_is_a_fix() {
        assert_eq!(super::suggestion("did you mean `floor`?"), Some("floor"));
        assert_eq!(super::suggestion("did you mean `a` or `b`?"), None);
        assert_eq!(super::suggestion("use `floor`."), None);
    }
}
