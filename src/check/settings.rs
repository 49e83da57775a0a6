//! Checking the scenario's own settings: legend entries, rewards, actions, dynamics, wind,
//! discount and the episode limit.

use super::{Checker, Grid, action_alias};
use crate::ast::{self, DynamicsExpr, ItemKind, Number, RewardExprKind, Span, Spanned};
use crate::diagnostic::{Diagnostic, did_you_mean_or_list, suggest};
use crate::render::number::literal;
use crate::scenario::{
    Action, Cell, Declared, Dynamics, EntryReward, Reward, Slip, Tile, TileKind, Wind,
};

/// The top-level settings as they were given (each at most once).
#[derive(Default)]
pub(crate) struct TopSettings {
    pub step_reward: Option<Reward>,
    pub bump_reward: Option<Reward>,
    pub actions: Option<(Vec<Action>, Span)>,
    pub dynamics: Option<DynamicsExpr>,
    pub stay: Option<f64>,
    pub wind_column: Option<(Action, Vec<i64>, bool, Span)>,
    pub wind_row: Option<(Action, Vec<i64>, bool, Span)>,
    pub discount: Option<Spanned<f64>>,
    pub episode_limit: Option<u64>,
}

const TILE_KINDS: [&str; 8] = [
    "floor", "start", "wall", "goal", "hole", "cliff", "teleport", "exit",
];

impl Checker {
    // `first` reports a repeated statement; it must run for its side effect, which a
    // match guard would hide.
    #[allow(clippy::collapsible_match)]
    pub(super) fn check_setting(
        &mut self,
        top: &mut TopSettings,
        kind: &ItemKind,
        keyword: Span,
        span: Span,
    ) {
        match kind {
            ItemKind::StepReward(r) => {
                if self.first("step reward", keyword) {
                    top.step_reward = check_reward(self, r);
                }
            }
            ItemKind::BumpReward(r) => {
                if self.first("bump reward", keyword) {
                    top.bump_reward = check_reward(self, r);
                }
            }
            ItemKind::Actions(words) => {
                if self.first("actions", keyword) {
                    top.actions = self.check_action_list(words).map(|a| (a, span));
                }
            }
            ItemKind::Dynamics(d) => {
                if self.first("dynamics", keyword) {
                    top.dynamics = Some(d.clone());
                }
            }
            ItemKind::StayProbability(p) => {
                if self.first("stay probability", keyword) {
                    top.stay = probability(self, p);
                }
            }
            ItemKind::Wind(w) => self.check_wind(top, w, keyword, span),
            ItemKind::Discount(d) => {
                if self.first("discount", keyword) {
                    top.discount =
                        probability_named(self, d, "the discount").map(|v| Spanned::new(v, d.span));
                }
            }
            ItemKind::EpisodeLimit(n) => {
                if self.first("episode limit", keyword) {
                    top.episode_limit = count(self, n, "an episode limit");
                }
            }
            _ => {}
        }
    }

    fn check_action_list(&mut self, words: &[Spanned<String>]) -> Option<Vec<Action>> {
        let mut actions = Vec::new();
        let mut ok = true;
        for word in words {
            let named: Vec<Action> = match word.value.as_str() {
                "compass" => vec![Action::Up, Action::Right, Action::Down, Action::Left],
                "king" => Action::ALL[..8].to_vec(),
                name => match Action::from_name(name) {
                    Some(a) => vec![a],
                    None => {
                        ok = false;
                        let names = Action::ALL.map(Action::name);
                        let help = match action_alias(name) {
                            Some(a) => format!("`{name}` is called `{}` here.", a.name()),
                            None => match suggest(name, names) {
                                Some(s) => format!("did you mean `{s}`?"),
                                None => format!(
                                    "actions are {}, or `compass` and `king` for the four and eight moves.",
                                    names.map(|n| format!("`{n}`")).join(", ")
                                ),
                            },
                        };
                        self.error(
                            Diagnostic::error(
                                "rlgrid::check::unknown_action",
                                format!("unknown action `{name}`"),
                                word.span,
                            )
                            .with_label("not an action")
                            .with_help(help),
                        );
                        continue;
                    }
                },
            };
            for a in named {
                if actions.contains(&a) {
                    ok = false;
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::duplicate",
                            format!("action `{}` is listed twice", a.name()),
                            word.span,
                        )
                        .with_help("list each action once."),
                    );
                } else {
                    actions.push(a);
                }
            }
        }
        ok.then_some(actions)
    }

    /// The declared actions, or the compass moves (and `exit` when there are exits).
    pub(super) fn check_actions(&mut self, top: &TopSettings, grid: &Grid) -> Option<Vec<Action>> {
        let has_exit = grid
            .tiles
            .iter()
            .any(|t| matches!(t.kind, TileKind::Exit { .. }));
        let Some((actions, span)) = &top.actions else {
            let mut actions = vec![Action::Up, Action::Right, Action::Down, Action::Left];
            if has_exit {
                actions.push(Action::Exit);
            }
            return Some(actions);
        };
        if has_exit && !actions.contains(&Action::Exit) {
            self.error(
                Diagnostic::error(
                    "rlgrid::check::missing_exit",
                    "the grid has exit tiles but `exit` is not an action",
                    *span,
                )
                .with_help("add `exit` to the actions: on an exit tile it is the only action."),
            );
            return None;
        }
        if actions.iter().all(|a| *a == Action::Exit) {
            self.error(
                Diagnostic::error(
                    "rlgrid::check::no_moves",
                    "no move action is declared",
                    *span,
                )
                .with_help("declare moves such as `actions up right down left`."),
            );
            return None;
        }
        Some(actions.clone())
    }

    fn check_wind(&mut self, top: &mut TopSettings, w: &ast::WindExpr, keyword: Span, span: Span) {
        let direction = match w.direction.value.as_str() {
            "up" => Some(Action::Up),
            "down" => Some(Action::Down),
            "left" => Some(Action::Left),
            "right" => Some(Action::Right),
            other => {
                self.error(
                    Diagnostic::error(
                        "rlgrid::check::bad_wind",
                        format!("wind cannot blow `{other}`"),
                        w.direction.span,
                    )
                    .with_help("the wind blows `up`, `down`, `left` or `right`."),
                );
                None
            }
        };
        let mut strengths = Vec::new();
        for n in &w.strengths {
            match integer(self, n, "a wind strength") {
                Some(v) => strengths.push(v),
                None => return,
            }
        }
        let Some(direction) = direction else { return };
        let entry = Some((direction, strengths, w.stochastic.is_some(), span));
        match w.per.value.as_str() {
            "column" => {
                if self.first("wind per column", keyword) {
                    top.wind_column = entry;
                }
            }
            "row" => {
                if self.first("wind per row", keyword) {
                    top.wind_row = entry;
                }
            }
            other => self.error(
                Diagnostic::error("rlgrid::check::bad_wind", format!("wind per `{other}`?"), w.per.span)
                    .with_help("write `wind up per column ...` (one strength per column) or `wind right per row ...` (one per row)."),
            ),
        }
    }

    /// The dynamics; the wind's sizes are checked only when there is a grid to match.
    pub(super) fn check_dynamics(
        &mut self,
        top: &TopSettings,
        grid: Option<&Grid>,
    ) -> Option<Dynamics> {
        let (slips, declared) = match &top.dynamics {
            None | Some(DynamicsExpr::Deterministic(_)) => {
                (vec![(Slip::Forward, 1.0)], Declared::Deterministic)
            }
            Some(DynamicsExpr::Noise(p)) => {
                let p = probability(self, p)?;
                (
                    vec![
                        (Slip::Forward, 1.0 - p),
                        (Slip::Left, p / 2.0),
                        (Slip::Right, p / 2.0),
                    ],
                    Declared::Noise(p),
                )
            }
            Some(DynamicsExpr::Slippery { success_rate, .. }) => {
                let sr = match success_rate {
                    Some(n) => probability(self, n)?,
                    None => 1.0 / 3.0,
                };
                let side = (1.0 - sr) / 2.0;
                (
                    vec![(Slip::Left, side), (Slip::Forward, sr), (Slip::Right, side)],
                    Declared::Slippery { success_rate: sr },
                )
            }
            Some(DynamicsExpr::Table(entries)) => {
                (self.check_slip_table(entries)?, Declared::Table)
            }
        };
        let slips = slips.into_iter().filter(|(_, p)| *p > 0.0).collect();
        let wind = self.check_wind_sizes(top, grid?);
        Some(Dynamics {
            slips,
            stay_probability: top.stay.unwrap_or(0.0),
            wind: wind?,
            declared,
        })
    }

    fn check_slip_table(
        &mut self,
        entries: &[(Spanned<String>, Number)],
    ) -> Option<Vec<(Slip, f64)>> {
        let mut slips: Vec<(Slip, f64)> = Vec::new();
        let mut ok = true;
        for (name, p) in entries {
            let slip = match name.value.as_str() {
                "forward" | "intended" => Slip::Forward,
                "left" => Slip::Left,
                "right" => Slip::Right,
                "back" | "backward" | "backwards" => Slip::Back,
                "stay" => Slip::Stay,
                other => {
                    ok = false;
                    let mut d = Diagnostic::error("rlgrid::check::unknown_slip", format!("unknown direction `{other}` in the dynamics table"), name.span)
                        .with_help("the directions, relative to the intended move, are `forward`, `left`, `right`, `back` and `stay`.");
                    if let Some(s) = suggest(other, ["forward", "left", "right", "back", "stay"]) {
                        d = d.with_help(format!("did you mean `{s}`?"));
                    }
                    self.error(d);
                    continue;
                }
            };
            if slips.iter().any(|(s, _)| *s == slip) {
                ok = false;
                self.error(
                    Diagnostic::error(
                        "rlgrid::check::duplicate",
                        format!("`{}` is given twice in the dynamics table", name.value),
                        name.span,
                    )
                    .with_help("give each direction once."),
                );
            }
            match probability(self, p) {
                Some(p) => slips.push((slip, p)),
                None => ok = false,
            }
        }
        let total: f64 = slips.iter().map(|(_, p)| p).sum();
        if ok && (total - 1.0).abs() > 1e-9 {
            let span = entries[0].0.span.join(entries[entries.len() - 1].1.span);
            self.error(
                Diagnostic::error(
                    "rlgrid::check::probabilities_sum",
                    format!(
                        "the dynamics probabilities sum to {}, not 1",
                        literal(total)
                    ),
                    span,
                )
                .with_help("make `forward`, `left`, `right`, `back` and `stay` add up to 1."),
            );
            return None;
        }
        ok.then_some(slips)
    }

    fn check_wind_sizes(&mut self, top: &TopSettings, grid: &Grid) -> Option<Option<Wind>> {
        let mut ok = true;
        for (entry, n, what) in [
            (&top.wind_column, grid.cols, "column"),
            (&top.wind_row, grid.rows, "row"),
        ] {
            if let Some((_, strengths, _, span)) = entry {
                if strengths.len() != n {
                    ok = false;
                    self.error(
                        Diagnostic::error(
                            "rlgrid::check::wind_size",
                            format!("{} wind strengths for {n} {what}s", strengths.len()),
                            *span,
                        )
                        .with_help(format!("give one strength per {what}, {n} in all.")),
                    );
                }
            }
        }
        if !ok {
            return None;
        }
        if top.wind_column.is_none() && top.wind_row.is_none() {
            return Some(None);
        }
        let stochastic = [&top.wind_column, &top.wind_row]
            .iter()
            .any(|w| w.as_ref().is_some_and(|w| w.2));
        Some(Some(Wind {
            per_column: top.wind_column.as_ref().map(|(d, s, _, _)| (*d, s.clone())),
            per_row: top.wind_row.as_ref().map(|(d, s, _, _)| (*d, s.clone())),
            stochastic,
        }))
    }
}

/// "a" or "an" before a word, by its first letter (enough for our own names).
pub(crate) fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Check one legend entry.
pub(super) fn check_tile(cx: &mut Checker, entry: &ast::TileEntry) -> Option<Tile> {
    let kind_name = entry.kind.value.as_str();
    let reward = match &entry.reward {
        Some(r) => Some((check_reward(cx, &r.value)?, r.plus_step)),
        None => None,
    };
    let needs_reward = |cx: &mut Checker, what: &str| {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::missing_reward",
                format!("{} `{kind_name}` tile needs a reward", article(kind_name)),
                entry.kind.span,
            )
            .with_help(format!(
                "write e.g. `{} {kind_name} {what}reward 10`.",
                entry.symbol.value
            )),
        );
    };
    if entry.to.is_some() && kind_name != "teleport" {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::misplaced",
                "only a `teleport` tile leads `to` a cell",
                entry.to.as_ref().map_or(entry.span, |t| t.span),
            )
            .with_help("remove `to (row, col)`, or make the tile a `teleport`."),
        );
        return None;
    }
    if let Some(span) = entry.back_to_start {
        if kind_name != "cliff" {
            cx.error(
                Diagnostic::error(
                    "rlgrid::check::misplaced",
                    "only a `cliff` tile sends the agent back to start",
                    span,
                )
                .with_help(
                    "use kind `cliff` for a tile that sends the agent back to a start tile.",
                ),
            );
            return None;
        }
    }
    let entry_reward = match &reward {
        None => EntryReward::Step,
        Some((r, None)) => EntryReward::Instead(r.clone()),
        Some((r, Some(_))) => EntryReward::PlusStep(r.clone()),
    };
    let kind = match kind_name {
        "floor" => TileKind::Floor,
        "start" => TileKind::Start,
        "goal" => TileKind::Goal,
        "hole" => TileKind::Hole,
        "cliff" => TileKind::Cliff,
        "wall" => {
            if let Some(r) = &entry.reward {
                cx.error(Diagnostic::error("rlgrid::check::misplaced", "a wall is never entered, so it pays no reward", r.value.span).with_help("a blocked move pays `bump reward` (or the step reward); remove this reward."));
                return None;
            }
            TileKind::Wall
        }
        "teleport" | "exit" => {
            let Some((r, plus)) = reward else {
                needs_reward(
                    cx,
                    if kind_name == "teleport" {
                        "to (0, 0) "
                    } else {
                        ""
                    },
                );
                return None;
            };
            if let Some(span) = plus {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::misplaced",
                        format!(
                            "{} `{kind_name}` pays its reward instead of the step reward",
                            article(kind_name)
                        ),
                        span,
                    )
                    .with_help("remove `plus step reward`."),
                );
                return None;
            }
            if kind_name == "exit" {
                let success = r.mean() > 0.0;
                TileKind::Exit { reward: r, success }
            } else {
                let Some(to) = &entry.to else {
                    cx.error(
                        Diagnostic::error(
                            "rlgrid::check::missing_target",
                            "a `teleport` needs a target",
                            entry.kind.span,
                        )
                        .with_help(format!(
                            "write e.g. `{} teleport to (4, 1) reward 10`.",
                            entry.symbol.value
                        )),
                    );
                    return None;
                };
                let (row, col) = (&to.value.0, &to.value.1);
                let cell = match (integer(cx, row, "a row"), integer(cx, col, "a column")) {
                    #[allow(clippy::cast_sign_loss, clippy::cast_possible_truncation)]
                    (Some(r), Some(c)) if r >= 0 && c >= 0 => Cell {
                        row: r as usize,
                        col: c as usize,
                    },
                    _ => {
                        cx.error(Diagnostic::error(
                            "rlgrid::check::cell_outside",
                            "a teleport target must be a cell (row, col) of the grid",
                            to.span,
                        ));
                        return None;
                    }
                };
                TileKind::Teleport {
                    to: cell,
                    reward: r,
                }
            }
        }
        other => {
            let mut d = Diagnostic::error(
                "rlgrid::check::unknown_tile_kind",
                format!("unknown tile kind `{other}`"),
                entry.kind.span,
            )
            .with_label("not a tile kind");
            d = d.with_help(did_you_mean_or_list(other, &TILE_KINDS, "tile kinds are"));
            cx.error(d);
            return None;
        }
    };
    // Teleports and exits pay through their own action, never on entry.
    let entry_reward = if matches!(kind, TileKind::Teleport { .. } | TileKind::Exit { .. }) {
        EntryReward::Step
    } else {
        entry_reward
    };
    Some(Tile {
        symbol: entry.symbol.value.clone(),
        kind,
        entry: entry_reward,
    })
}

/// A reward expression: finite numbers, a positive standard deviation, probabilities that sum to 1.
pub(crate) fn check_reward(cx: &mut Checker, r: &ast::RewardExpr) -> Option<Reward> {
    match &r.kind {
        RewardExprKind::Constant(v) => {
            bounded(cx, &Spanned::new(*v, r.span), "a reward").map(Reward::Constant)
        }
        RewardExprKind::Normal { mean, sd } => {
            let mean = bounded(cx, mean, "a mean")?;
            let s = bounded(cx, sd, "a standard deviation")?;
            if s <= 0.0 {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::out_of_range",
                        "a standard deviation must be positive",
                        sd.span,
                    )
                    .with_help("use a number above 0, or a constant reward."),
                );
                return None;
            }
            Some(Reward::Normal { mean, sd: s })
        }
        RewardExprKind::Choice(items) => {
            let mut out = Vec::new();
            for (v, p) in items {
                out.push((bounded(cx, v, "a reward")?, probability(cx, p)?));
            }
            let total: f64 = out.iter().map(|(_, p)| p).sum();
            if (total - 1.0).abs() > 1e-9 {
                cx.error(
                    Diagnostic::error(
                        "rlgrid::check::probabilities_sum",
                        format!(
                            "the choice's probabilities sum to {}, not 1",
                            literal(total)
                        ),
                        r.span,
                    )
                    .with_help("make the probabilities after `with` add up to 1."),
                );
                return None;
            }
            Some(Reward::Choice(out))
        }
    }
}

/// The largest size of a reward, an initial value or a real-valued setting. Returns are
/// sums of up to billions of rewards and reports take means of them: bounded inputs keep
/// every sum finite and its `f64` rounding small, so no report shows `inf` or NaN.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// A finite number of size at most [`MAX_MAGNITUDE`].
pub(crate) fn bounded(cx: &mut Checker, n: &Number, what: &str) -> Option<f64> {
    let v = finite(cx, n, what)?;
    within_magnitude(cx, v, n.span, what)
}

/// `v` when its size is at most [`MAX_MAGNITUDE`]; otherwise an error at `span`.
pub(crate) fn within_magnitude(cx: &mut Checker, v: f64, span: Span, what: &str) -> Option<f64> {
    if v.abs() <= MAX_MAGNITUDE {
        return Some(v);
    }
    cx.error(
        Diagnostic::error(
            "rlgrid::check::too_large",
            format!("{what} must be between -1e12 and 1e12, not {}", literal(v)),
            span,
        )
        .with_label("too large")
        .with_help("rewards, initial values and settings are at most 1e12 in size, so that returns and their means stay finite and exact; scale the numbers down."),
    );
    None
}

pub(crate) fn finite(cx: &mut Checker, n: &Number, what: &str) -> Option<f64> {
    if n.value.is_finite() {
        Some(n.value)
    } else {
        cx.error(
            Diagnostic::error("rlgrid::check::bad_number", format!("{what} must be a finite number"), n.span)
                .with_label("too large or not a number")
                .with_help("write a number within about ±1.8e308; fractions like `1/3` need a non-zero denominator."),
        );
        None
    }
}

pub(crate) fn probability(cx: &mut Checker, n: &Number) -> Option<f64> {
    probability_named(cx, n, "a probability")
}

pub(crate) fn probability_named(cx: &mut Checker, n: &Number, what: &str) -> Option<f64> {
    let v = finite(cx, n, what)?;
    if (0.0..=1.0).contains(&v) {
        Some(v)
    } else {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::out_of_range",
                format!("{what} must be between 0 and 1, not {}", literal(v)),
                n.span,
            )
            .with_label("outside [0, 1]")
            .with_help(format!("{what} is a number from 0 to 1.")),
        );
        None
    }
}

/// A whole number.
pub(crate) fn integer(cx: &mut Checker, n: &Number, what: &str) -> Option<i64> {
    let v = finite(cx, n, what)?;
    #[allow(clippy::cast_precision_loss)]
    let in_range = v.abs() <= (1u64 << 53) as f64;
    if !in_range {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::out_of_range",
                format!("{what} is too large"),
                n.span,
            )
            .with_label("more than 2^53")
            .with_help(
                "whole numbers go up to 9007199254740992 (2^53), beyond which they are not exact.",
            ),
        );
        return None;
    }
    if v.fract() != 0.0 {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::not_integer",
                format!("{what} must be a whole number, not {}", literal(v)),
                n.span,
            )
            .with_help("write a whole number such as `3`."),
        );
        return None;
    }
    #[allow(clippy::cast_possible_truncation)]
    Some(v as i64)
}

/// A whole number of at least 1.
pub(crate) fn count(cx: &mut Checker, n: &Number, what: &str) -> Option<u64> {
    let v = integer(cx, n, what)?;
    if v < 1 {
        cx.error(
            Diagnostic::error(
                "rlgrid::check::out_of_range",
                format!("{what} must be at least 1, not {v}"),
                n.span,
            )
            .with_label("zero or negative")
            .with_help(format!("{what} is a whole number of at least 1.")),
        );
        return None;
    }
    #[allow(clippy::cast_sign_loss)]
    Some(v as u64)
}
