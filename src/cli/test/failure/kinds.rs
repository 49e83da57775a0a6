//! The failure views of `values`, `path` and `metrics` snapshots: the body as written
//! beside the result (`learned`, or `optimal` for the optimum), drawn as `--update` would write it, each differing cell marked
//! `*`; for values, `old → new` for every cell beyond its precision; for metrics, `→ new`
//! after each line that differs.

use super::{moves, side_by_side};
use crate::Loaded;
use crate::expect::GreedyPath;
use crate::render::number::fixed;
use crate::scenario::{Action, Metric, MetricLine, PolicyArt, ValueCell, ValuesArt};
use crate::update::{body_cells, value_rows, written_decimals};

/// The label, help and text after the diagnostic.
type Parts = (String, String, String);

/// At most this many `old → new` lines; the rest are counted.
const MAX_CHANGES: usize = 10;

/// The help line's last sentence: true whether the review command exists or not.
const ACCEPT: &str = "If the new result is right, run `rlscript test --update` to accept it.";

/// The body of the claim at `body` as written, cut into cells.
fn written(loaded: &Loaded, body: crate::ast::Span) -> Vec<Vec<String>> {
    let source = &loaded.warnings.source;
    body_cells(source.get(body.start..body.end).unwrap_or_default())
}

fn empty(what: &str, found: &str, learned: &[Vec<String>]) -> Parts {
    (
        String::from("the snapshot is empty"),
        format!(
            "run `rlscript test --update` to fill the snapshot in with the {found} {what}, then review and commit it."
        ),
        format!(
            "  {found} {what}:\n{}\n\n",
            side_by_side(None, learned, &[])
        ),
    )
}

fn stale(
    reason: &str,
    drawn: &[Vec<String>],
    learned: &[Vec<String>],
    differing: &[usize],
    found: &str,
) -> Parts {
    (
        String::from("the snapshot no longer fits the map"),
        format!("{reason}: the map changed since the snapshot was taken. {ACCEPT}"),
        format!(
            "  snapshot | {found}\n{}\n\n",
            side_by_side(Some(drawn), learned, differing)
        ),
    )
}

fn cells(n: usize) -> &'static str {
    if n == 1 {
        "cell differs"
    } else {
        "cells differ"
    }
}

pub(super) fn values(
    loaded: &Loaded,
    body: crate::ast::Span,
    art: Option<&ValuesArt>,
    values: &[f64],
    differing: &[usize],
    found: &str,
) -> Parts {
    let scenario = &loaded.scenario;
    let old = written(loaded, body);
    let Some(art) = art else {
        return empty("values", found, &value_rows(scenario, values, None, &[]));
    };
    let learned = value_rows(scenario, values, Some(art), &old);
    if let Some(misfit) = &art.misfit {
        return stale(&misfit.reason, &misfit.drawn, &learned, differing, found);
    }
    let decimals = written_decimals(Some(art)) as usize;
    let old_cells: Vec<&String> = old.iter().flatten().collect();
    let changes: Vec<String> = differing
        .iter()
        .filter_map(|&s| {
            let ValueCell::Value { decimals, .. } = art.cells.get(s)? else {
                return None;
            };
            let at = crate::scenario::Cell {
                row: s / scenario.cols,
                col: s % scenario.cols,
            };
            let new = if values[s].is_finite() {
                fixed(values[s], *decimals as usize)
            } else {
                String::from("no value")
            };
            // The cell as the file names cells (`cells (x, y) from bottom left`, or the default).
            let at = scenario.place_name(at);
            Some(format!("  {at}  {} → {new}", old_cells.get(s)?))
        })
        .collect();
    let mut list: String = changes
        .iter()
        .take(MAX_CHANGES)
        .map(|l| format!("{l}\n"))
        .collect();
    if changes.len() > MAX_CHANGES {
        list.push_str(&format!("  and {} more\n", changes.len() - MAX_CHANGES));
    }
    let n = differing.len();
    (
        format!("{n} {} beyond the snapshot's precision", cells(n)),
        format!(
            "snapshot | {found}: cells marked `*` differ by more than one unit in their last written decimal ({} at {decimals} decimals). {ACCEPT}",
            fixed(
                crate::scenario::precision(u32::try_from(decimals).unwrap_or(0)),
                decimals
            )
        ),
        format!(
            "  snapshot | {found}\n{}\n\n{list}\n",
            side_by_side(Some(&old), &learned, differing)
        ),
    )
}

pub(super) fn path(
    loaded: &Loaded,
    body: crate::ast::Span,
    art: Option<&PolicyArt>,
    (path, drawn): (&GreedyPath, &[Option<Action>]),
    differing: &[usize],
    found: &str,
) -> Parts {
    let learned = crate::art::path_rows(&loaded.scenario, drawn);
    let Some(art) = art else {
        return empty("path", found, &learned);
    };
    if let Some(misfit) = &art.misfit {
        return stale(&misfit.reason, &misfit.drawn, &learned, differing, found);
    }
    let n = differing.len();
    let end = if path.looped {
        "it loops and never ends"
    } else if path.reached_goal {
        "it reaches a goal"
    } else {
        "it does not reach a goal"
    };
    (
        format!("{n} {} from the snapshot's path", cells(n)),
        format!(
            "snapshot | {found}: cells marked `*` differ; the greedy path is `{}` ({} moves), {end}. {ACCEPT}",
            moves(path),
            path.moves.len()
        ),
        format!(
            "  snapshot | {found}\n{}\n\n",
            side_by_side(Some(&written(loaded, body)), &learned, differing)
        ),
    )
}

pub(super) fn metrics(
    lines: Option<&[MetricLine]>,
    figures: &[Option<f64>],
    differing: &[Metric],
    found: &str,
) -> Parts {
    let figure = |m: Metric| {
        let at = Metric::ALL.iter().position(|&x| x == m).unwrap_or(0);
        figures.get(at).copied().flatten()
    };
    let text = |x: Option<f64>, decimals: u32| {
        x.map_or_else(
            || String::from("undefined"),
            |x| fixed(x, decimals as usize),
        )
    };
    let Some(lines) = lines else {
        let learned: String = Metric::ALL
            .iter()
            .map(|&m| format!("  {:<19} {}\n", m.name(), text(figure(m), 4)))
            .collect();
        return (
            String::from("the snapshot is empty"),
            format!(
                "run `rlscript test --update` to fill the snapshot in with the {found} metrics, then review and commit it.",
            ),
            format!("  {found} metrics:\n{learned}\n"),
        );
    };
    let width = lines
        .iter()
        .map(|l| l.metric.name().len())
        .max()
        .unwrap_or(0);
    let view: String = lines
        .iter()
        .map(|l| {
            let old = text(l.value, l.decimals);
            let name = l.metric.name();
            if differing.contains(&l.metric) {
                let new = text(figure(l.metric), l.decimals);
                format!(
                    "* {name:<width$}  {old} → {new}  (± {})\n",
                    l.tolerance_text
                )
            } else {
                format!("  {name:<width$}  {old}  (± {})\n", l.tolerance_text)
            }
        })
        .collect();
    let n = differing.len();
    let names: Vec<String> = differing
        .iter()
        .map(|m| format!("`{}`", m.name()))
        .collect();
    (
        format!(
            "{n} {} beyond {} tolerance",
            if n == 1 {
                "metric differs"
            } else {
                "metrics differ"
            },
            if n == 1 { "its" } else { "their" }
        ),
        format!(
            "{} differ{} from the snapshot by more than the tolerance written. {ACCEPT}",
            names.join(", "),
            if n == 1 { "s" } else { "" }
        ),
        format!("  snapshot → {found}\n{view}\n"),
    )
}
