//! The words the language server offers and explains: statements, learner settings,
//! algorithms, explorations, tile kinds and expectation forms, each with its one line.
//!
//! One table, kept here until the vocabulary lives on its types (each setting with its
//! meaning and default, each algorithm with its update rule, issue #11); then these entries
//! become calls to those methods. The texts follow `docs/language.md` and `docs/learners.md`.

/// A word with what it means and, for a setting, its default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Entry {
    /// As written in a file.
    pub name: &'static str,
    /// One line.
    pub meaning: &'static str,
    pub default: Option<&'static str>,
}

const fn entry(name: &'static str, meaning: &'static str, default: Option<&'static str>) -> Entry {
    Entry {
        name,
        meaning,
        default,
    }
}

/// The statements of the top level, by their first words.
pub(crate) const STATEMENTS: &[Entry] = &[
    entry(
        "scenario",
        "the scenario's name, a quoted string",
        Some("the file's name"),
    ),
    entry(
        "description",
        "a line about the scenario, a quoted string",
        None,
    ),
    entry(
        "grid",
        "the map: one row of cells per line, row 0 at the top",
        None,
    ),
    entry(
        "tiles",
        "the legend: one `SYMBOL KIND [reward R]` per line",
        None,
    ),
    entry(
        "legend",
        "a built-in legend: `frozen-lake` or `cs188`",
        None,
    ),
    entry(
        "start",
        "the start distribution: `(row, col) probability` per line",
        Some("uniform over the `start` tiles"),
    ),
    entry("step reward", "paid for every move", Some("0")),
    entry(
        "bump reward",
        "paid for a move blocked by a wall or the edge",
        Some("what landing on the current tile pays"),
    ),
    entry(
        "actions",
        "the actions, in order: names, or `compass`, `king`",
        Some("`up right down left`"),
    ),
    entry(
        "dynamics",
        "`deterministic`, `noise P`, `slippery [success rate P]` or a slip table",
        Some("`deterministic`"),
    ),
    entry(
        "stay probability",
        "the probability that a move leaves the agent in place",
        Some("0"),
    ),
    entry(
        "wind",
        "`wind DIRECTION per column|row STRENGTHS [stochastic]`: cells pushed per move",
        None,
    ),
    entry(
        "discount",
        "γ, the weight of the next step's value, in [0, 1]",
        Some("1"),
    ),
    entry(
        "episode limit",
        "`episode limit N steps`: episodes are cut (not ended) after N steps",
        None,
    ),
    entry(
        "learner",
        "`learner NAME {`: a learner and its settings",
        None,
    ),
    entry(
        "expect",
        "`expect SUBJECT CLAIM`: what a learner (or `optimal`) must achieve",
        None,
    ),
];

/// The settings of a learner block.
pub(crate) const SETTINGS: &[Entry] = &[
    entry(
        "algorithm",
        "the learning algorithm",
        Some("from the learner's name"),
    ),
    entry(
        "exploration",
        "how actions are chosen while learning (value-based learners)",
        Some("`epsilon-greedy 0.1`"),
    ),
    entry(
        "step size",
        "α, the step size of the value table: a value, a schedule or `1/N`",
        Some("0.1 (`monte-carlo`: `1/N`)"),
    ),
    entry(
        "policy step size",
        "β, the step size of the softmax preferences (REINFORCE, actor-critic)",
        Some("0.1"),
    ),
    entry(
        "discount",
        "γ for this learner, instead of the scenario's",
        Some("the scenario's"),
    ),
    entry(
        "initial values",
        "the value table's start: a constant or `uniform LOW HIGH`",
        Some("0"),
    ),
    entry(
        "episodes",
        "the most episodes a run trains, whatever the stop rule",
        Some("500"),
    ),
    entry(
        "runs",
        "independent replicates, seeded one after the other",
        Some("1"),
    ),
    entry("seed", "the seed of replicate 0", Some("0")),
    entry(
        "until",
        "a stop rule: `converged within TOL for K episodes`, `success probability P`, `N steps`",
        Some("all episodes"),
    ),
];

/// The algorithms, each with its update rule.
pub(crate) const ALGORITHMS: &[Entry] = &[
    entry(
        "q-learning",
        "Q(S, A) ← Q(S, A) + α [R + γ max_a Q(S', a) − Q(S, A)]",
        None,
    ),
    entry(
        "sarsa",
        "Q(S, A) ← Q(S, A) + α [R + γ Q(S', A') − Q(S, A)], A' the action taken next",
        None,
    ),
    entry(
        "expected-sarsa",
        "Q(S, A) ← Q(S, A) + α [R + γ Σ_a π(a | S') Q(S', a) − Q(S, A)]",
        None,
    ),
    entry(
        "double-q",
        "Q1(S, A) ← Q1(S, A) + α [R + γ Q2(S', argmax_a Q1(S', a)) − Q1(S, A)], or the same with Q1 and Q2 swapped",
        None,
    ),
    entry(
        "monte-carlo",
        "Q(S_t, A_t) ← Q(S_t, A_t) + α [G_t − Q(S_t, A_t)] at the end of each episode (`first-visit` or `every-visit`)",
        None,
    ),
    entry(
        "reinforce",
        "θ(S_t, b) ← θ(S_t, b) + β γ^t (G_t − b(S_t)) (1[b = A_t] − π(b | S_t)), softmax policy (`with baseline`: b = v)",
        None,
    ),
    entry(
        "actor-critic",
        "δ = R + γ v(S') − v(S); v(S) ← v(S) + α δ; θ(S, b) ← θ(S, b) + β I δ (1[b = A] − π(b | S))",
        None,
    ),
];

/// The explorations, each with its rule.
pub(crate) const EXPLORATIONS: &[Entry] = &[
    entry(
        "greedy",
        "an action of maximal value, exact ties broken uniformly at random",
        None,
    ),
    entry(
        "epsilon-greedy",
        "with probability ε a uniformly random allowed action, otherwise greedy",
        Some("ε 0.1"),
    ),
    entry(
        "softmax",
        "π(a) ∝ exp((Q(a) − max Q) / T), `softmax temperature T`",
        None,
    ),
    entry(
        "uniform",
        "a uniformly random allowed action, whatever the values",
        None,
    ),
];

/// The tile kinds of a legend entry.
pub(crate) const TILE_KINDS: &[Entry] = &[
    entry("floor", "an ordinary cell", None),
    entry("start", "a floor cell an episode may start on", None),
    entry(
        "wall",
        "never entered: a move into it leaves the agent in place",
        None,
    ),
    entry("goal", "ends the episode, a success", None),
    entry("hole", "ends the episode, a failure", None),
    entry(
        "cliff",
        "entering it sends the agent back to a start cell; the episode goes on",
        None,
    ),
    entry(
        "teleport",
        "`teleport to (row, col)`: every action moves the agent there",
        None,
    ),
    entry(
        "exit",
        "only the `exit` action, which pays the tile's reward and ends the episode (CS188)",
        None,
    ),
];

/// The claims after `expect SUBJECT`, as inserted.
pub(crate) const EXPECTATIONS: &[&str] = &[
    "policy is optimal",
    "policy snapshot { }",
    "path reaches goal",
    "path length <= ",
    "path avoids ",
    "path is \"\"",
    "action at (0, 0) is ",
    "mean return over last 100 episodes > ",
    "mean length over last 100 episodes < ",
    "success rate over last 100 episodes >= ",
    "success probability >= ",
    "expected return >= ",
    "value at (0, 0) == ",
    "episodes to converge <= ",
    "gap to optimum <= ",
];

/// The entry called `name` in `table`.
pub(crate) fn find(table: &[Entry], name: &str) -> Option<Entry> {
    table.iter().find(|e| e.name == name).copied()
}

/// The hover text of an entry: its name, its line and its default.
pub(crate) fn describe(what: &str, e: Entry) -> String {
    let default = e
        .default
        .map(|d| format!("\n\ndefault: {d}"))
        .unwrap_or_default();
    format!("**{}** ({what})\n\n{}{default}", e.name, e.meaning)
}
