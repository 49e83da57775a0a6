//! Go to definition (a learner named in an `expect` to its block, a grid symbol to its
//! legend entry) and the document's outline (the scenario, its learners, its expectations).

use lsp_types::{DocumentSymbol, SymbolKind};

use super::document::Document;
use crate::ast::{ClaimExpr, ItemKind, Rhs, Span};

fn contains(span: Span, at: usize) -> bool {
    span.start <= at && at <= span.end
}

/// Where the name or symbol at byte `at` is defined.
pub(crate) fn definition(doc: &Document, at: usize) -> Option<Span> {
    let item = doc.item_at(at)?;
    match &item.kind {
        ItemKind::Expect(stmt) => {
            let other = match &stmt.claim {
                ClaimExpr::Number {
                    rhs: Rhs::Other { subject, .. },
                    ..
                } => Some(subject),
                _ => None,
            };
            let name = std::iter::once(&stmt.subject)
                .chain(other)
                .find(|s| contains(s.span, at))?;
            doc.learner_blocks()
                .find(|(_, b)| b.name.value == name.value)
                .map(|(_, b)| b.name.span)
        }
        ItemKind::Grid(block) => {
            let rows = crate::check::grid::cut_rows(&block.lines, &mut Vec::new());
            let cell = rows
                .iter()
                .flatten()
                .find(|c| c.span.start <= at && at < c.span.end)?;
            legend_entry(doc, &cell.value)
        }
        _ => None,
    }
}

/// The legend entry of `symbol`: its line in `tiles`, or the `legend` statement.
fn legend_entry(doc: &Document, symbol: &str) -> Option<Span> {
    let written = doc.ast.items.iter().find_map(|item| match &item.kind {
        ItemKind::Tiles(entries) => entries
            .iter()
            .find(|e| e.symbol.value == symbol)
            .map(|e| e.symbol.span),
        _ => None,
    });
    written.or_else(|| {
        doc.ast.items.iter().find_map(|item| match &item.kind {
            ItemKind::Legend(_) => Some(item.span),
            _ => None,
        })
    })
}

/// The scenario, holding its learners and its expectations.
// `deprecated` is a field of the protocol's type that must still be given.
#[allow(deprecated)]
pub(crate) fn symbols(doc: &Document) -> Vec<DocumentSymbol> {
    let symbol =
        |name: String, detail: Option<String>, kind, span: Span, select: Span| DocumentSymbol {
            name,
            detail,
            kind,
            tags: None,
            deprecated: None,
            range: doc.range(span),
            selection_range: doc.range(select),
            children: None,
        };
    let mut children = Vec::new();
    for item in &doc.ast.items {
        match &item.kind {
            ItemKind::Learner(block) => children.push(symbol(
                block.name.value.clone(),
                Some("learner".to_owned()),
                SymbolKind::CLASS,
                item.span,
                block.name.span,
            )),
            ItemKind::Expect(_) => {
                let text = doc.text[item.span.start..item.span.end]
                    .lines()
                    .next()
                    .unwrap_or("")
                    .trim_end_matches(['{', ' '])
                    .to_owned();
                children.push(symbol(
                    text,
                    Some("expectation".to_owned()),
                    SymbolKind::EVENT,
                    item.span,
                    item.keyword,
                ));
            }
            _ => {}
        }
    }
    let (name, select) = doc
        .ast
        .items
        .iter()
        .find_map(|item| match &item.kind {
            ItemKind::Scenario(name) => Some((name.value.clone(), item.span)),
            _ => None,
        })
        .unwrap_or_else(|| (super::document::file_name(&doc.uri), Span::new(0, 0)));
    let mut scenario = symbol(
        name,
        Some("scenario".to_owned()),
        SymbolKind::MODULE,
        Span::new(0, doc.text.len()),
        select,
    );
    scenario.children = Some(children);
    vec![scenario]
}
