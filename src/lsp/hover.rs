//! Hover: what the thing under the cursor is.
//!
//! A cell of the grid: its tile, what entering it pays and whether it ends the episode
//! (`render::show::tile_meaning`, the words of `rlscript show`). A cell `(r, c)`: the tile
//! there. A statement or setting: what it means and its default; an algorithm or an
//! exploration: its rule (`vocab`). A learner named in an `expect`: its settings as the
//! report lists them (`render::describe::settings`).

use super::document::Document;
use super::vocab::{self, ALGORITHMS, EXPLORATIONS, SETTINGS, STATEMENTS, TILE_KINDS};
use crate::ast::{ClaimExpr, ItemKind, Rhs, Span};
use crate::render::show::tile_meaning;
use crate::vocab::LearnerSetting;

/// The hover text (markdown) at byte `at`, and the span it is about.
pub(crate) fn hover(doc: &Document, at: usize) -> Option<(Span, String)> {
    grid_cell(doc, at)
        .or_else(|| cell_reference(doc, at))
        .or_else(|| word(doc, at))
}

fn contains(span: Span, at: usize) -> bool {
    span.start <= at && at <= span.end
}

/// A cell of a `grid` block: its tile.
fn grid_cell(doc: &Document, at: usize) -> Option<(Span, String)> {
    let block = doc.ast.items.iter().find_map(|item| match &item.kind {
        ItemKind::Grid(block) if contains(block.span, at) => Some(block),
        _ => None,
    })?;
    let rows = crate::check::grid::cut_rows(&block.lines, &mut Vec::new());
    rows.iter().enumerate().find_map(|(r, row)| {
        row.iter().enumerate().find_map(|(c, cell)| {
            (cell.span.start <= at && at < cell.span.end)
                .then(|| (cell.span, tile_at(doc, r, c, &cell.value)))
        })
    })
}

/// The tile at `(r, c)`, drawn `symbol`, in words; from the legend as written when the
/// file does not load.
fn tile_at(doc: &Document, r: usize, c: usize, symbol: &str) -> String {
    if let Some(loaded) = &doc.loaded {
        let s = &loaded.scenario;
        if r < s.rows && c < s.cols {
            let tile = &s.tiles[s.cells[r * s.cols + c]];
            let ends = if tile.kind.is_terminal()
                || matches!(tile.kind, crate::scenario::TileKind::Exit { .. })
            {
                "terminal"
            } else {
                "not terminal"
            };
            return format!(
                "`{}` at ({r}, {c}): {}\n\n{ends}",
                tile.symbol,
                tile_meaning(tile)
            );
        }
    }
    let entry = doc.ast.items.iter().find_map(|item| match &item.kind {
        ItemKind::Tiles(entries) => entries.iter().find(|e| e.symbol.value == symbol),
        _ => None,
    });
    match entry {
        Some(e) => format!(
            "`{symbol}` at ({r}, {c}): `{}` (the file has errors: rewards not checked)",
            doc.text[e.span.start..e.span.end].trim()
        ),
        None => format!("`{symbol}` at ({r}, {c})"),
    }
}

/// A cell reference `(r, c)` around byte `at` on its line: the tile there.
fn cell_reference(doc: &Document, at: usize) -> Option<(Span, String)> {
    let loaded = doc.loaded.as_ref()?;
    let line = doc.map.line(at);
    let start = doc.map.line_start(line);
    let text = doc.map.line_text(&doc.text, line);
    let open = text[..(at - start).min(text.len())].rfind('(')?;
    let close = open + text[open..].find(')')?;
    if start + close < at {
        return None;
    }
    let (r, c) = text[open + 1..close].split_once(',')?;
    let (r, c) = (
        r.trim().parse::<usize>().ok()?,
        c.trim().parse::<usize>().ok()?,
    );
    let s = &loaded.scenario;
    if r >= s.rows || c >= s.cols {
        return None;
    }
    let symbol = &s.tiles[s.cells[r * s.cols + c]].symbol;
    Some((
        Span::new(start + open, start + close + 1),
        tile_at(doc, r, c, symbol),
    ))
}

/// A keyword, setting, name or kind under the cursor.
fn word(doc: &Document, at: usize) -> Option<(Span, String)> {
    let item = doc.item_at(at)?;
    let (span, word) = doc.word_at(at)?;
    let text = match &item.kind {
        ItemKind::Learner(block) if contains(block.name.span, at) => learner(doc, word)?,
        ItemKind::Learner(block) => {
            let setting = block.settings.iter().find(|s| contains(s.span, at))?;
            if contains(setting.key.span, at) {
                vocab::describe(
                    "learner setting",
                    vocab::find(SETTINGS, setting.key.value.name())?,
                )
            } else if setting.key.value == LearnerSetting::Algorithm {
                vocab::describe("algorithm", vocab::find(ALGORITHMS, word)?)
            } else if setting.key.value == LearnerSetting::Exploration {
                vocab::describe("exploration", vocab::find(EXPLORATIONS, word)?)
            } else {
                return None;
            }
        }
        ItemKind::Tiles(entries) => {
            let entry = entries.iter().find(|e| contains(e.kind.span, at))?;
            vocab::describe("tile kind", vocab::find(TILE_KINDS, &entry.kind.value)?)
        }
        ItemKind::Expect(stmt) if expect_subjects(stmt).any(|s| contains(s, at)) => {
            learner(doc, word)?
        }
        _ => return statement(doc, item, at),
    };
    Some((span, text))
}

/// The statement whose words (`step reward`) are under the cursor.
fn statement(doc: &Document, item: &crate::ast::Item, at: usize) -> Option<(Span, String)> {
    let first = &doc.text[item.keyword.start..item.keyword.end];
    let entry = STATEMENTS
        .iter()
        .find(|e| e.name.split(' ').next() == Some(first))?;
    // The words as written with one space; else only the first word is the keyword.
    let written = doc.text[item.keyword.start..].starts_with(entry.name);
    let len = if written {
        entry.name.len()
    } else {
        first.len()
    };
    let span = Span::new(item.keyword.start, item.keyword.start + len);
    contains(span, at).then(|| (span, vocab::describe("statement", *entry)))
}

/// The spans of the learners an expectation names.
fn expect_subjects(stmt: &crate::ast::ExpectStmt) -> impl Iterator<Item = Span> {
    let other = match &stmt.claim {
        ClaimExpr::Number {
            rhs: Rhs::Other { subject, .. },
            ..
        } => Some(subject.span),
        _ => None,
    };
    std::iter::once(stmt.subject.span).chain(other)
}

/// A learner's settings, defaults included, as the report lists them.
fn learner(doc: &Document, name: &str) -> Option<String> {
    if name == "optimal" {
        return Some(
            "**optimal**: the optimal policy and values, from value iteration on the exact model"
                .to_owned(),
        );
    }
    let Some(loaded) = &doc.loaded else {
        let (item, _) = doc.learner_blocks().find(|(_, b)| b.name.value == name)?;
        return Some(format!(
            "```rlgrid\n{}\n```",
            &doc.text[item.span.start..item.span.end]
        ));
    };
    let learner = loaded.scenario.learners.iter().find(|l| l.name == name)?;
    let mut text = format!("**learner {name}**\n");
    for (setting, value) in crate::render::describe::settings(learner) {
        text.push_str(&format!("\n- {setting}: {value}"));
    }
    Some(text)
}
