//! Hover: what the thing under the cursor is.
//!
//! A cell of the grid: its tile, what entering it pays and whether it ends the episode
//! (`render::show::tile_meaning`, the words of `rlscript show`). A cell `(r, c)`: the tile
//! there. A statement: what it means and its default; a setting: also the values it takes;
//! an algorithm or an exploration: its rule; a tile kind: what it does (`vocab`, which reads
//! the core's [`crate::vocab`]). A learner named in an `expect`: its settings as the report
//! lists them (`render::describe::settings`).

use super::document::Document;
use super::vocab::{self, STATEMENTS};
use crate::ast::{ClaimExpr, ItemKind, Rhs, Span};
use crate::render::show::tile_meaning;
use crate::scenario::{Algorithm, Cell};
use crate::vocab::{ExplorationName, LearnerSetting, TileKindName};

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
            let at = crate::render::describe::cell(s.coords, Cell { row: r, col: c });
            return format!(
                "`{}` at {at}: {}\n\n{ends}",
                tile.symbol,
                tile_meaning(s.coords, tile)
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
            // By the parse forms, so an alias (`boltzmann`, `qlearning`) shows its word.
            if contains(setting.key.span, at) {
                vocab::setting(setting.key.value)
            } else if setting.key.value == LearnerSetting::Algorithm {
                vocab::algorithm(&Algorithm::from_name(word)?)
            } else if setting.key.value == LearnerSetting::Exploration {
                vocab::exploration(ExplorationName::from_name(word)?)
            } else {
                return None;
            }
        }
        ItemKind::Tiles(entries) => {
            let entry = entries.iter().find(|e| contains(e.kind.span, at))?;
            vocab::tile_kind(TileKindName::from_name(&entry.kind.value)?)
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
    contains(span, at).then(|| (span, vocab::statement(entry)))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every learner setting, some that do not apply to `sarsa`: hover reads the AST.
    const LEARNER: &str = "scenario \"words\"
grid {
  S G
}
tiles {
  S start
  G goal
}
learner l {
  algorithm ALGORITHM
  exploration EXPLORATION 0.1
  step size 0.1
  policy step size 0.1
  discount 0.9
  initial values 0
  episodes 10
  runs 1
  seed 0
  until 100 steps
  steps 4
  lambda 0.9
  traces accumulating
  planning steps 5
  kappa 0.001
  theta 0.0001
  predict random
}
";

    /// The hover text in the middle of the first `word` that follows `before` in `text`.
    fn hover_on(text: &str, before: &str, word: &str) -> String {
        let uri = "file:///words.rlgrid".parse().unwrap();
        let doc = Document::new(uri, text.to_owned());
        let start = text.find(&format!("{before}{word}")).unwrap() + before.len();
        let at = start + word.len() / 2;
        hover(&doc, at).map(|(_, text)| text).unwrap_or_default()
    }

    fn learner(algorithm: &str, exploration: &str) -> String {
        LEARNER
            .replace("ALGORITHM", algorithm)
            .replace("EXPLORATION", exploration)
    }

    #[test]
    fn every_setting_algorithm_and_exploration_shows_the_core_s_words() {
        let text = learner("sarsa", "softmax");
        for s in LearnerSetting::ALL {
            let shown = hover_on(&text, "\n  ", s.name());
            assert!(shown.starts_with(&format!("**{}** (learner setting)", s.name())));
            assert!(
                shown.contains(s.meaning()) && shown.contains(s.range()),
                "{shown}"
            );
            assert!(shown.ends_with(&format!("default: {}", s.default_value())));
        }
        for a in Algorithm::ALL {
            let shown = hover_on(&learner(a.name(), "softmax"), "algorithm ", a.name());
            assert!(shown.starts_with(&format!("**{}** (algorithm)", a.name())));
            assert!(shown.contains(a.update_rule()), "{shown}");
            assert!(shown.ends_with(a.options_help()), "{shown}");
        }
        for e in ExplorationName::ALL {
            let shown = hover_on(&learner("sarsa", e.name()), "exploration ", e.name());
            assert!(shown.starts_with(&format!("**{}** (exploration)", e.name())));
            assert!(shown.contains(e.rule()), "{shown}");
        }
    }

    #[test]
    fn an_alias_shows_the_word_it_stands_for() {
        let shown = hover_on(
            &learner("qlearning", "boltzmann"),
            "exploration ",
            "boltzmann",
        );
        let softmax = ExplorationName::Softmax;
        assert!(shown.starts_with("**softmax** (exploration)"), "{shown}");
        assert!(shown.contains(softmax.rule()) && shown.ends_with("takes a temperature."));
        let shown = hover_on(
            &learner("qlearning", "boltzmann"),
            "algorithm ",
            "qlearning",
        );
        assert!(shown.starts_with("**q-learning** (algorithm)"), "{shown}");
    }

    #[test]
    fn every_tile_kind_shows_its_meaning() {
        for k in TileKindName::ALL {
            let data = match k {
                TileKindName::Teleport => " to (0, 0) reward 1",
                TileKindName::Exit => " reward 1",
                _ => "",
            };
            let text = LEARNER.replace("  G goal\n", &format!("  G {}{data}\n", k.name()));
            let shown = hover_on(&text, "  G ", k.name());
            assert_eq!(
                shown,
                format!("**{}** (tile kind)\n\n{}", k.name(), k.meaning())
            );
        }
    }
}
