//! `rlscript trace`: a traced replicate ([`crate::learn::Trace`]) as text, one line per
//! step with its update written out the way the lecture writes it
//! (`Q((0, 2), north) ← 0.79 + 0.1·[0 + 0.9·0.90 − 0.79] = 0.792`), or as JSON.
//!
//! Parameters (α, γ, ε, rewards) are written [`number::compact`]; table values
//! [`number::worked`] (2 to 4 decimals). `−` is a subtraction, `-` a sign.

use serde::Serialize;

use super::json::{Num, nums};
use super::number::{compact, worked};
use crate::learn::{Choice, Entry, Policy, StepEnd, Target, Trace, TraceLine, TraceStep, Update};
use crate::scenario::{Learner, Scenario};

/// What the trace of one learner was asked for.
#[derive(Debug, Clone, Copy)]
pub struct TraceHeader<'a> {
    pub learner: &'a Learner,
    /// The replicate traced (0-based).
    pub run: u32,
}

/// The trace of one learner as text.
#[must_use]
pub fn trace_text(scenario: &Scenario, header: TraceHeader<'_>, trace: &Trace) -> String {
    let w = Words { scenario };
    let l = header.learner;
    // A predicting learner says which method and which policy, as the report does.
    let algorithm = match &l.prediction {
        Some(p) => format!(
            "{}, predicting {}",
            super::text::predict::method(p.method),
            super::text::predict::target(p)
        ),
        None => l.algorithm.name().to_owned(),
    };
    let mut out = format!(
        "{} ({algorithm}, run {}, seed {})\n",
        l.name, header.run, l.seed
    );
    for line in &trace.log.lines {
        match line {
            TraceLine::Step(step) => out.push_str(&w.step(step)),
            TraceLine::EpisodeEnd { episode, updates } => {
                for u in updates {
                    out.push_str(&format!("  end of episode {episode}: {}\n", w.update(u)));
                }
            }
        }
    }
    let run = &trace.run;
    let episodes = run.episodes.len();
    let plural = |n: u64, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    let mut closing = format!(
        "  {}, {}",
        plural(episodes as u64, "episode"),
        plural(run.steps, "step")
    );
    if trace.log.cut {
        closing.push_str(&format!("; the first {} steps shown", trace.log.steps));
    }
    out.push_str(&closing);
    out.push('\n');
    out
}

struct Words<'a> {
    scenario: &'a Scenario,
}

impl Words<'_> {
    fn state(&self, s: usize) -> String {
        self.scenario.place_name(self.scenario.cell_of(s))
    }

    fn action(&self, a: usize) -> &'static str {
        self.scenario.actions.get(a).map_or("?", |x| x.name())
    }

    fn step(&self, step: &TraceStep) -> String {
        let end = match step.end {
            StepEnd::Continues => "",
            StepEnd::Truncated => " (cut)",
            StepEnd::Ended => " (end)",
        };
        let mut line = format!(
            "  {}.{} {} {}{}, r {} → {}{end}",
            step.episode,
            step.t,
            self.state(step.state),
            self.action(step.action),
            step.choice
                .map_or(String::new(), |c| format!(" ({})", choice(c))),
            compact(step.reward),
            self.state(step.next),
        );
        // Dyna's and prioritized sweeping's updates from the model are summed up on the
        // step's line and listed below it, those that changed nothing left out.
        let (planning, direct): (Vec<&Update>, Vec<&Update>) = step
            .updates
            .iter()
            .partition(|u| matches!(u, Update::Planned { .. } | Update::Queued { .. }));
        for (i, u) in direct.iter().enumerate() {
            line.push_str(if i == 0 { ": " } else { "; " });
            line.push_str(&self.update(u));
        }
        if !planning.is_empty() {
            line.push_str(if direct.is_empty() { ": " } else { "; " });
            line.push_str(&planning_summary(&planning));
        }
        line.push('\n');
        for u in planning {
            let unchanged =
                matches!(*u, Update::Planned { old, new, .. } if old.to_bits() == new.to_bits());
            if !unchanged {
                line.push_str(&format!("      {}\n", self.update(u)));
            }
        }
        line
    }

    fn entry(&self, e: Entry) -> String {
        match e {
            Entry::Q { state, action } => {
                format!("Q({}, {})", self.state(state), self.action(action))
            }
            Entry::Double {
                table,
                state,
                action,
            } => format!("Q{table}({}, {})", self.state(state), self.action(action)),
            Entry::V { state } => format!("V({})", self.state(state)),
        }
    }

    fn update(&self, u: &Update) -> String {
        match *u {
            Update::Value {
                entry,
                old,
                alpha,
                target,
                new,
            } => {
                let (target, note) = self.target(target);
                // `− (-0.50)`, not `− -0.50`.
                let subtracted = if old < 0.0 {
                    format!("({})", worked(old))
                } else {
                    worked(old)
                };
                format!(
                    "{} ← {} + {}·[{target} − {subtracted}] = {}{note}",
                    self.entry(entry),
                    worked(old),
                    compact(alpha),
                    worked(new)
                )
            }
            Update::Preference {
                state,
                action,
                old,
                beta,
                weight,
                signal,
                prob,
                new,
            } => format!(
                "θ({}, {}) ← {} + {}·{}·{}·(1 − {}) = {}",
                self.state(state),
                self.action(action),
                worked(old),
                compact(beta),
                worked(weight),
                worked(signal),
                worked(prob),
                worked(new)
            ),
            Update::TdError {
                entry,
                old,
                target,
                delta,
                alpha: _,
                trace,
            } => {
                let (target, note) = self.target(target);
                let z = self.entry(entry).replacen('Q', "z", 1);
                format!(
                    "δ = {target} − {} = {}{note}, {z} = {}",
                    factor(old),
                    worked(delta),
                    worked(trace)
                )
            }
            Update::Eligible {
                entry,
                old,
                alpha,
                delta,
                trace,
                new,
            } => format!(
                "{} ← {} + {}·{}·{} = {}",
                self.entry(entry),
                worked(old),
                compact(alpha),
                factor(delta),
                worked(trace),
                worked(new)
            ),
            Update::Traces { cut: true, .. } => String::from("traces cut to 0"),
            Update::Traces { decay, pairs, .. } => format!(
                "traces ×{} ({pairs} pair{} left)",
                compact(decay),
                if pairs == 1 { "" } else { "s" }
            ),
            Update::Planned {
                entry,
                old,
                alpha,
                target,
                bonus,
                new,
            } => {
                let (target, note) = self.target(target);
                let bonus = if bonus == 0.0 {
                    String::new()
                } else {
                    format!(" + {} (bonus κ√τ)", worked(bonus))
                };
                format!(
                    "plan: {} ← {} + {}·[{target}{bonus} − {}] = {}{note}",
                    self.entry(entry),
                    worked(old),
                    compact(alpha),
                    factor(old),
                    worked(new)
                )
            }
            Update::Queued { entry, priority } => {
                format!(
                    "queue: {}, priority {}",
                    self.entry(entry),
                    worked(priority)
                )
            }
        }
    }

    /// The target as written inside the brackets, and a note naming what it read.
    fn target(&self, t: Target) -> (String, String) {
        match t {
            Target::Reward { reward } => (compact(reward), String::new()),
            Target::Max {
                reward,
                gamma,
                next,
                action,
                value,
            } => (
                format!("{} + {}·{}", compact(reward), compact(gamma), worked(value)),
                format!(
                    "  (max_a Q({}, a) at {})",
                    self.state(next),
                    self.action(action)
                ),
            ),
            Target::Next {
                reward,
                gamma,
                next,
                action,
                value,
            } => (
                format!("{} + {}·{}", compact(reward), compact(gamma), worked(value)),
                format!(
                    "  (next action {}: Q({}, {}))",
                    self.action(action),
                    self.state(next),
                    self.action(action)
                ),
            ),
            Target::Expected {
                reward,
                gamma,
                next,
                value,
            } => (
                format!("{} + {}·{}", compact(reward), compact(gamma), worked(value)),
                format!("  (Σ_a π(a|{0}) Q({0}, a))", self.state(next)),
            ),
            Target::Double {
                reward,
                gamma,
                next,
                table,
                action,
                value,
            } => (
                format!("{} + {}·{}", compact(reward), compact(gamma), worked(value)),
                format!(
                    "  (Q{table}({}, {}), the other table's value of this one's argmax)",
                    self.state(next),
                    self.action(action)
                ),
            ),
            Target::Bootstrap {
                reward,
                gamma,
                next,
                value,
            } => (
                format!("{} + {}·{}", compact(reward), compact(gamma), worked(value)),
                format!("  (V({}))", self.state(next)),
            ),
            Target::Return { t, g } => (worked(g), format!("  (G_{t})")),
            Target::NStep {
                t,
                rewards,
                sum,
                discount,
                tail,
            } => {
                let counted = format!("{rewards} reward{}", if rewards == 1 { "" } else { "s" });
                match tail {
                    None => (
                        worked(sum),
                        format!("  ({counted} from step {t} to the end)"),
                    ),
                    Some(tail) => {
                        let read = match tail.action {
                            Some(a) => format!("Q({}, {})", self.state(tail.next), self.action(a)),
                            None if tail.state_value => format!("V({})", self.state(tail.next)),
                            None => format!("Σ_a π(a|{0}) Q({0}, a)", self.state(tail.next)),
                        };
                        (
                            format!(
                                "{} + {}·{}",
                                worked(sum),
                                compact(discount),
                                worked(tail.value)
                            ),
                            format!("  ({counted} from step {t}, then {read})"),
                        )
                    }
                }
            }
        }
    }
}

/// A value after `−` or `·`: `(-0.50)`, not `-0.50`.
fn factor(x: f64) -> String {
    if x < 0.0 {
        format!("({})", worked(x))
    } else {
        worked(x)
    }
}

/// What the updates from the model did, in a few words.
fn planning_summary(planning: &[&Update]) -> String {
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    let mut updates = 0;
    let mut changed = 0;
    let mut queued = 0;
    for u in planning {
        match **u {
            Update::Planned { old, new, .. } => {
                updates += 1;
                if old.to_bits() != new.to_bits() {
                    changed += 1;
                }
            }
            Update::Queued { .. } => queued += 1,
            _ => {}
        }
    }
    let mut out = format!(
        "planning: {}, {changed} changing a value",
        plural(updates, "update")
    );
    if queued > 0 {
        out.push_str(&format!(", {} queued", plural(queued, "pair")));
    }
    out
}

fn choice(c: Choice) -> String {
    let how = if c.greedy { "greedy" } else { "exploratory" };
    match c.policy {
        Policy::Given => String::from("given"),
        Policy::Greedy => String::from("greedy"),
        Policy::EpsilonGreedy(e) => format!("{how}, ε {}", compact(e)),
        Policy::Softmax(t) => format!("{how}, temperature {}", compact(t)),
        Policy::Uniform => format!("{how}, uniform"),
        Policy::Ucb(c) => format!("{how}, ucb {}", compact(c)),
        Policy::Optimistic { reward, tries } => {
            format!("{how}, optimistic {} until {tries} tries", compact(reward))
        }
        Policy::Preferences(p) => format!("{how}, π {}", worked(p)),
        Policy::Other => how.to_owned(),
    }
}

/// The trace of every learner asked for, as one JSON document (`docs/json.md`).
#[must_use]
pub fn trace_json(scenario: &Scenario, traces: &[(TraceHeader<'_>, Trace)]) -> String {
    let doc = TraceDoc {
        schema: super::json::SCHEMA,
        scenario: &scenario.name,
        actions: scenario.actions.iter().map(|a| a.name()).collect(),
        learners: traces
            .iter()
            .map(|(h, t)| LearnerTrace {
                learner: &h.learner.name,
                algorithm: h.learner.algorithm.name(),
                run: h.run,
                seed: h.learner.seed,
                episodes: t.run.episodes.len(),
                steps: t.run.steps,
                cut: t.log.cut,
                lines: &t.log.lines,
                q: nums(&t.q),
            })
            .collect(),
    };
    // Plain structs, strings and numbers: serialising them cannot fail.
    serde_json::to_string_pretty(&doc).unwrap_or_default()
}

#[derive(Serialize)]
struct TraceDoc<'a> {
    schema: u32,
    scenario: &'a str,
    actions: Vec<&'static str>,
    learners: Vec<LearnerTrace<'a>>,
}

#[derive(Serialize)]
struct LearnerTrace<'a> {
    learner: &'a str,
    algorithm: &'static str,
    run: u32,
    seed: u64,
    episodes: usize,
    steps: u64,
    cut: bool,
    lines: &'a [TraceLine],
    q: Vec<Num>,
}
