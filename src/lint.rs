//! Lints: warnings about a valid scenario that is probably not what was meant, found on
//! the compiled model (reachability follows the model's own outcomes, not a second
//! reading of the dynamics).

use crate::diagnostic::Diagnostic;
use crate::model::Mdp;
use crate::scenario::{Scenario, TileKind};

/// Warnings: no terminal reachable from the start, goals that cannot be reached, and
/// discount 1 without a reachable terminal.
#[must_use]
pub fn lint(scenario: &Scenario, mdp: &Mdp) -> Vec<Diagnostic> {
    let reached = mdp.reachable(None);
    let mut warnings = Vec::new();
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
