//! Completion: what may come next where the cursor is, told by the block the line is in and
//! the words before the cursor on it.
//!
//! At the start of a line, the statements (or, in a learner block, the settings); after a
//! legend symbol, the tile kinds; after `algorithm` or `exploration`, their names; after
//! `expect`, the learners of the file and `optimal`, then the expectation forms; after
//! `action at (r, c) is`, the actions the file declares.

use lsp_types::{CompletionItem, CompletionItemKind};

use super::document::Document;
use super::vocab::{EXPECTATIONS, STATEMENTS};
use crate::ast::ItemKind;
use crate::scenario::Algorithm;
use crate::vocab::{ExplorationName, LearnerSetting, TileKindName};

/// The kind of block a line stands in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Context {
    TopLevel,
    Tiles,
    Start,
    Learner,
    /// A grid or policy art: cells, nothing to complete.
    Rows,
}

/// The completions at byte `at`.
pub(crate) fn complete(doc: &Document, at: usize) -> Vec<CompletionItem> {
    let line = doc.map.line(at);
    let start = doc.map.line_start(line);
    let prefix = doc.text.get(start..at).unwrap_or("");
    if in_comment(prefix) {
        return Vec::new();
    }
    let mut words: Vec<&str> = prefix.split_whitespace().collect();
    if !prefix.ends_with([' ', '\t']) {
        words.pop();
    }
    match (context(doc, line), words.as_slice()) {
        (Context::TopLevel, []) => described(
            STATEMENTS.iter().map(|e| (e.name, e.meaning)),
            CompletionItemKind::KEYWORD,
        ),
        (Context::TopLevel, ["expect"]) => {
            let mut items = names(learners(doc), CompletionItemKind::VARIABLE, "learner");
            items.extend(names(
                ["optimal".to_owned()],
                CompletionItemKind::VARIABLE,
                "the optimum",
            ));
            items
        }
        (Context::TopLevel, ["expect", _]) => names(
            EXPECTATIONS.iter().map(|s| (*s).to_owned()),
            CompletionItemKind::SNIPPET,
            "expectation",
        ),
        (Context::TopLevel, ["expect", .., "is"]) if words.contains(&"action") => {
            names(actions(doc), CompletionItemKind::ENUM_MEMBER, "action")
        }
        (Context::TopLevel, ["legend"]) => names(
            ["frozen-lake".to_owned(), "cs188".to_owned()],
            CompletionItemKind::ENUM_MEMBER,
            "built-in legend",
        ),
        (Context::Learner, []) => described(
            LearnerSetting::ALL.map(|s| (s.name(), s.meaning())),
            CompletionItemKind::PROPERTY,
        ),
        (Context::Learner, ["algorithm"]) => described(
            Algorithm::ALL.iter().map(|a| (a.name(), a.update_rule())),
            CompletionItemKind::ENUM_MEMBER,
        ),
        (Context::Learner, ["exploration"]) => described(
            ExplorationName::ALL.map(|e| (e.name(), e.rule())),
            CompletionItemKind::ENUM_MEMBER,
        ),
        (Context::Tiles, [_]) => described(
            TileKindName::ALL.map(|k| (k.name(), k.meaning())),
            CompletionItemKind::ENUM_MEMBER,
        ),
        _ => Vec::new(),
    }
}

/// Completions of words, each with its one line as the detail.
fn described(
    words: impl IntoIterator<Item = (&'static str, &'static str)>,
    kind: CompletionItemKind,
) -> Vec<CompletionItem> {
    words
        .into_iter()
        .map(|(label, line)| CompletionItem {
            label: label.to_owned(),
            kind: Some(kind),
            detail: Some(line.to_owned()),
            ..CompletionItem::default()
        })
        .collect()
}

fn names(
    names: impl IntoIterator<Item = String>,
    kind: CompletionItemKind,
    detail: &str,
) -> Vec<CompletionItem> {
    names
        .into_iter()
        .map(|label| CompletionItem {
            label,
            kind: Some(kind),
            detail: Some(detail.to_owned()),
            ..CompletionItem::default()
        })
        .collect()
}

fn learners(doc: &Document) -> Vec<String> {
    doc.learner_blocks()
        .map(|(_, b)| b.name.value.clone())
        .collect()
}

/// The actions of the file: as checked when it loads, else as written, else the default.
fn actions(doc: &Document) -> Vec<String> {
    if let Some(loaded) = &doc.loaded {
        return loaded
            .scenario
            .actions
            .iter()
            .map(|a| a.name().to_owned())
            .collect();
    }
    let written = doc.ast.items.iter().find_map(|item| match &item.kind {
        ItemKind::Actions(words) => Some(words.iter().map(|w| w.value.clone()).collect()),
        _ => None,
    });
    written.unwrap_or_else(|| ["up", "right", "down", "left"].map(str::to_owned).to_vec())
}

/// Whether the end of `prefix` is in a comment: after a `#` outside quotes.
fn in_comment(prefix: &str) -> bool {
    let mut quoted = false;
    let mut chars = prefix.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' if quoted => {
                chars.next();
            }
            '"' => quoted = !quoted,
            '#' if !quoted => return true,
            _ => {}
        }
    }
    false
}

/// The block line `line` stands in, from the lines above it: a line whose code ends with
/// `{` opens one, a line starting with `}` closes it. The file may not parse while it is
/// being typed, so this reads the text, not the AST.
fn context(doc: &Document, line: usize) -> Context {
    let mut context = Context::TopLevel;
    for i in 0..line {
        let text = doc.map.line_text(&doc.text, i);
        let trimmed = text.trim_start();
        if context != Context::TopLevel {
            if trimmed.starts_with('}') {
                context = Context::TopLevel;
            }
            continue;
        }
        let code = text.split('#').next().unwrap_or("").trim_end();
        if code.ends_with('{') {
            context = match trimmed.split_whitespace().next() {
                Some("tiles") => Context::Tiles,
                Some("start") => Context::Start,
                Some("learner") => Context::Learner,
                _ => Context::Rows,
            };
        }
    }
    context
}
