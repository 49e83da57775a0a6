//! `export`: the compiled [`Mdp`] as JSON, laid out like Gymnasium's `env.unwrapped.P`.
//!
//! Takes a scenario and its model, gives one JSON document that Python's `json.load`
//! reads as is. Keys appear in this order (one key per line, one state per line in
//! `allowed` and `P`, so diffs stay readable and the text is stable):
//!
//! - `name`, `rows`, `cols`, `actions` (names in declared order: action index `a` is
//!   `actions[a]`), `n_states`, `n_actions`, `discount`, `episode_limit` (steps, or null);
//! - `initial`: `[[state, probability], ...]` sorted by state;
//! - `terminal`, `walls`: state lists;
//! - `allowed`: per state, the indices of the allowed actions;
//! - `P`: `P[s][a]` is a list of `[probability, next_state, reward, terminated]`, as in
//!   Gymnasium, with the differences that walls, terminal states and disallowed actions
//!   have empty lists and that outcomes leading to the same place with the same reward
//!   are merged (sum Gymnasium's duplicates to compare). A stochastic reward appears as
//!   its mean;
//! - only when some reward is stochastic: `reward_distributions` (`{"kind": "normal",
//!   "mean", "sd"}` or `{"kind": "choice", "values": [[value, probability], ...]}`) and
//!   `stochastic_rewards`: `[[state, action, outcome_index, distribution_index], ...]`
//!   pointing into `P` and `reward_distributions`.
//!
//! Numbers are JSON numbers written in their shortest round-trip form (`0.1`, `1.0`);
//! the checker keeps every reward and probability finite, and a non-finite value would
//! be written as `null` rather than break the document.
//!
//! Written with serde like every other JSON of the crate ([`Num`] for the numbers); the
//! layout is a [`Formatter`] that puts each top-level key on its own line, and each
//! element of `allowed`, `P` and the reward lists too.

use serde::ser::{Serialize, SerializeSeq, Serializer};
use serde_json::ser::Formatter;

use crate::model::{Mdp, Outcome};
use crate::render::json::Num;
use crate::scenario::{Reward, Scenario};

/// The top-level arrays written one element per line.
const ONE_PER_LINE: [&str; 4] = ["allowed", "P", "reward_distributions", "stochastic_rewards"];

/// The model as a JSON document (see the module doc for the layout).
#[must_use]
pub fn export_json(scenario: &Scenario, mdp: &Mdp) -> String {
    let stochastic = !mdp.reward_dists.is_empty();
    let export = Export {
        name: &scenario.name,
        rows: mdp.rows,
        cols: mdp.cols,
        actions: mdp.actions.iter().map(|a| a.name()).collect(),
        n_states: mdp.n_states,
        n_actions: mdp.n_actions,
        discount: Num(mdp.discount),
        episode_limit: mdp.episode_limit,
        initial: mdp.initial.iter().map(|&(s, p)| (s, Num(p))).collect(),
        terminal: states(&mdp.terminal),
        walls: states(&mdp.wall),
        allowed: Allowed(mdp),
        p: Transitions(mdp),
        reward_distributions: stochastic
            .then(|| mdp.reward_dists.iter().map(Distribution::of).collect()),
        stochastic_rewards: stochastic.then_some(StochasticRewards(mdp)),
    };
    let mut out = Vec::with_capacity(64 + mdp.outcomes.len() * 24 + mdp.n_states * 24);
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, Lines::default());
    // Writing into memory cannot fail, and every map key is a string.
    export
        .serialize(&mut serializer)
        .expect("the export serializes");
    // serde_json writes UTF-8 only.
    let mut text = String::from_utf8(out).expect("serde_json writes UTF-8");
    text.push('\n');
    text
}

#[derive(serde::Serialize)]
struct Export<'a> {
    name: &'a str,
    rows: usize,
    cols: usize,
    actions: Vec<&'static str>,
    n_states: usize,
    n_actions: usize,
    discount: Num,
    episode_limit: Option<u64>,
    initial: Vec<(usize, Num)>,
    terminal: Vec<usize>,
    walls: Vec<usize>,
    allowed: Allowed<'a>,
    #[serde(rename = "P")]
    p: Transitions<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reward_distributions: Option<Vec<Distribution>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stochastic_rewards: Option<StochasticRewards<'a>>,
}

fn states(flags: &[bool]) -> Vec<usize> {
    (0..flags.len()).filter(|&s| flags[s]).collect()
}

/// Per state, the indices of its allowed actions; serialized as it goes, so the largest
/// models are not copied first.
struct Allowed<'a>(&'a Mdp);

impl Serialize for Allowed<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mdp = self.0;
        s.collect_seq((0..mdp.n_states).map(|st| mdp.allowed_actions(st).collect::<Vec<_>>()))
    }
}

/// `P[s][a]`: `[probability, next_state, reward, terminated]` per outcome.
struct Transitions<'a>(&'a Mdp);

impl Serialize for Transitions<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mdp = self.0;
        let outcome = |o: Outcome| (Num(o.prob), o.next, Num(o.reward), o.terminated);
        let state = |st: usize| {
            (0..mdp.n_actions)
                .map(|a| mdp.outcomes(st, a).iter().map(outcome).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        };
        s.collect_seq((0..mdp.n_states).map(state))
    }
}

/// `[state, action, outcome_index, distribution_index]` of every stochastic reward.
struct StochasticRewards<'a>(&'a Mdp);

impl Serialize for StochasticRewards<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mdp = self.0;
        let mut seq = s.serialize_seq(None)?;
        for st in 0..mdp.n_states {
            for a in 0..mdp.n_actions {
                for (i, o) in mdp.outcomes(st, a).iter().enumerate() {
                    if o.reward_dist != Outcome::CONSTANT_REWARD {
                        seq.serialize_element(&(st, a, i, o.reward_dist))?;
                    }
                }
            }
        }
        seq.end()
    }
}

#[derive(serde::Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum Distribution {
    Constant { value: Num },
    Normal { mean: Num, sd: Num },
    Choice { values: Vec<(Num, Num)> },
}

impl Distribution {
    fn of(dist: &Reward) -> Distribution {
        match dist {
            Reward::Constant(r) => Distribution::Constant { value: Num(*r) },
            Reward::Normal { mean, sd } => Distribution::Normal {
                mean: Num(*mean),
                sd: Num(*sd),
            },
            Reward::Choice(items) => Distribution::Choice {
                values: items.iter().map(|&(v, p)| (Num(v), Num(p))).collect(),
            },
        }
    }
}

/// What a `[` or `{` opened.
#[derive(Clone, Copy, PartialEq)]
enum Open {
    /// The document: one key per line.
    Top,
    /// A top-level array of [`ONE_PER_LINE`]: one element per line.
    Lines,
    /// Anything else: on one line, `, ` between elements and entries.
    Inline,
}

/// The export's layout as a serde_json formatter (module docs).
#[derive(Default)]
struct Lines {
    open: Vec<Open>,
    /// The top-level key being written, and whether it is being written now.
    key: String,
    in_top_key: bool,
}

impl Lines {
    fn innermost(&self) -> Open {
        self.open.last().copied().unwrap_or(Open::Inline)
    }
}

impl Formatter for Lines {
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        let lines = self.innermost() == Open::Top && ONE_PER_LINE.contains(&self.key.as_str());
        self.open
            .push(if lines { Open::Lines } else { Open::Inline });
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        match self.open.pop() {
            Some(Open::Lines) => w.write_all(b"\n  ]"),
            _ => w.write_all(b"]"),
        }
    }

    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        match (self.innermost(), first) {
            (Open::Lines, true) => w.write_all(b"\n    "),
            (Open::Lines, false) => w.write_all(b",\n    "),
            (_, true) => Ok(()),
            (_, false) => w.write_all(b", "),
        }
    }

    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.open.push(if self.open.is_empty() {
            Open::Top
        } else {
            Open::Inline
        });
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        match self.open.pop() {
            Some(Open::Top) => w.write_all(b"\n}"),
            _ => w.write_all(b"}"),
        }
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        match (self.innermost(), first) {
            (Open::Top, first) => {
                self.in_top_key = true;
                self.key.clear();
                w.write_all(if first { b"\n  " } else { b",\n  " })
            }
            (_, true) => Ok(()),
            (_, false) => w.write_all(b", "),
        }
    }

    fn end_object_key<W: ?Sized + std::io::Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        self.in_top_key = false;
        Ok(())
    }

    fn write_string_fragment<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        fragment: &str,
    ) -> std::io::Result<()> {
        if self.in_top_key {
            self.key.push_str(fragment);
        }
        w.write_all(fragment.as_bytes())
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, _: &mut W) -> std::io::Result<()> {
        Ok(())
    }
}
