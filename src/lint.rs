//! Lints: warnings about a valid scenario that is probably not what was meant, found on
//! the compiled model (reachability follows the model's own outcomes, not a second
//! reading of the dynamics).

use crate::diagnostic::{Diagnostic, backticked};
use crate::model::Mdp;
use crate::scenario::{Scenario, TileKind};

/// Warnings: no terminal reachable from the start, goals that cannot be reached,
/// discount 1 without a reachable terminal, and sweep windows longer than a sweep's episodes.
#[must_use]
pub fn lint(scenario: &Scenario, mdp: &Mdp) -> Vec<Diagnostic> {
    let reached = mdp.reachable(None);
    let mut warnings = sweep_windows(scenario);
    // Reached terminal states first: on a large grid that spares a pass over every
    // outcome (a goal is reachable in almost every scenario).
    let ends = (0..mdp.n_states).any(|s| reached[s] && mdp.terminal[s])
        || (0..mdp.n_states).any(|s| {
            reached[s]
                && (0..mdp.n_actions).any(|a| mdp.outcomes(s, a).iter().any(|o| o.terminated))
        });
    // A continuing task (discount below 1, episodes cut by a limit, as Sutton & Barto's
    // A/B grid) never ends by design; without a limit, or undiscounted, it is a mistake.
    let continuing = scenario.discount < 1.0 && scenario.episode_limit.is_some();
    if !ends && !continuing {
        warnings.push(
            Diagnostic::warning(
                "rlgrid::lint::no_terminal",
                "no terminal tile can be reached from a start tile",
                scenario.spans.grid,
            )
            .with_label("episodes in this grid never end")
            .with_help("episodes end only at the `episode limit`; add a reachable goal, hole or exit if they should end."),
        );
        if scenario.discount >= 1.0 {
            if let Some(span) = scenario.spans.discount {
                warnings.push(
                    Diagnostic::warning(
                        "rlgrid::lint::undiscounted_forever",
                        "discount 1 with no reachable terminal: returns can grow without bound",
                        span,
                    )
                    .with_help("use a discount below 1 for a continuing task."),
                );
            }
        }
    }
    if scenario.discount >= 1.0 {
        if let Some(s) = crate::plan::endless_reward(mdp) {
            warnings.push(
                Diagnostic::warning(
                    "rlgrid::lint::unbounded_return",
                    format!(
                        "discount 1 and a loop that pays forever from {}: returns grow without bound",
                        scenario.place_name(scenario.cell_of(s))
                    ),
                    scenario.spans.discount.unwrap_or(scenario.spans.grid),
                )
                .with_label("undiscounted")
                .with_help("the optimum's return is reported as unbounded (`+inf`); use a discount below 1, or make the loop cost something."),
            );
        }
    }
    // A reached state is entered, so the pass over the outcomes is needed only when a
    // goal was not reached.
    let goals = &scenario.spans.goal_cells;
    let entered = if goals.iter().all(|&(s, _)| reached[s]) {
        reached
    } else {
        entered(mdp, &reached)
    };
    for &(state, span) in goals {
        if !entered[state] {
            let what = match scenario.tiles[scenario.cells[state]].kind {
                TileKind::Exit { .. } => "exit",
                _ => "goal",
            };
            warnings.push(
                Diagnostic::warning(
                    "rlgrid::lint::unreachable_goal",
                    format!("this {what} cannot be reached from a start tile"),
                    span,
                )
                .with_label("unreachable")
                .with_help(format!(
                    "walls, holes or cliffs cut it off; open a path or remove the {what}."
                )),
            );
        }
    }
    warnings
}

/// A declared sweep window longer than the episodes the points of a sweep train (at most):
/// the table then averages all of them, which is allowed (overrides and stop rules change
/// the episodes, not the file) but is not what the window says. One warning per window,
/// naming every sweep too short for it.
fn sweep_windows(scenario: &Scenario) -> Vec<Diagnostic> {
    let windows = scenario.sweep_windows;
    let spans = &scenario.spans;
    let sweeps = scenario.sweeps();
    let mut warnings = Vec::new();
    for (end, window, span) in [
        ("first", windows.first, spans.sweep_first),
        ("last", windows.last, spans.sweep_last),
    ] {
        let (Some(k), Some(span)) = (window, span) else {
            continue;
        };
        // Per sweep, the most episodes one of its points may train.
        let short: Vec<(&str, u64)> = sweeps
            .iter()
            .map(|w| {
                let most = w
                    .learners
                    .iter()
                    .map(|&i| scenario.learners[i].max_episodes);
                (w.of.as_str(), most.max().unwrap_or(0))
            })
            .filter(|&(_, n)| n < k as u64)
            .collect();
        let Some(fewest) = short.iter().map(|&(_, n)| n).min() else {
            continue;
        };
        let of = if short.iter().all(|&(_, n)| n == fewest) {
            let names: Vec<&str> = short.iter().map(|&(of, _)| of).collect();
            format!("the {} of {}", episodes(fewest), backticked(names))
        } else {
            let named = short
                .iter()
                .map(|(of, n)| format!("`{of}` ({})", episodes(*n)));
            format!("the episodes of {}", named.collect::<Vec<_>>().join(", "))
        };
        warnings.push(
            Diagnostic::warning(
                "rlgrid::lint::long_sweep_window",
                format!("the sweep window `{end} {k}` is longer than {of}"),
                span,
            )
            .with_label(format!("more than {}", episodes(fewest)))
            .with_help(format!(
                "the sweep table averages all the episodes of those points instead; declare `{end} {fewest}` or fewer, or train more `episodes`."
            )),
        );
    }
    warnings
}

/// `1 episode`, `300 episodes`.
fn episodes(n: u64) -> String {
    crate::render::describe::plural(usize::try_from(n).unwrap_or(usize::MAX), "episode")
}

/// States entered by some outcome from a reached state (or started in): one pass, so
/// the lint costs the same however many goals there are.
fn entered(mdp: &Mdp, reached: &[bool]) -> Vec<bool> {
    let mut entered = vec![false; mdp.n_states];
    for &(s, _) in &mdp.initial {
        entered[s] = true;
    }
    for s in (0..mdp.n_states).filter(|&s| reached[s]) {
        for a in 0..mdp.n_actions {
            for o in mdp.outcomes(s, a) {
                entered[o.next as usize] = true;
            }
        }
    }
    entered
}
