//! Checking the scenario's own settings: legend entries, rewards, actions, dynamics, wind,
//! discount, the episode limit and the sweep windows.

use super::{Checker, DrawnMisuse, Grid, NumberError, SettingError, Sum, TileError};
use crate::ast::{self, DynamicsExpr, ItemKind, Number, RewardExprKind, Span, Spanned};
use crate::scenario::{
    Action, Cell, Declared, Dynamics, EntryReward, Reward, Slip, SweepWindows, Tile, TileKind, Wind,
};
use crate::vocab::TileKindName;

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
    /// `sweep windows`, with the spans of its two numbers.
    pub sweep_windows: SweepWindows,
    pub sweep_spans: (Option<Span>, Option<Span>),
}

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
            ItemKind::SweepWindows(w) => {
                if self.first("sweep windows", keyword) {
                    // A window too long for a point's episodes is the lint's: overrides
                    // (`--episodes`) and stop rules change the episodes, not the file.
                    let mut window = |n: &Option<Number>| {
                        let k = count(self, n.as_ref()?, "a sweep window")?;
                        Some(usize::try_from(k).unwrap_or(usize::MAX))
                    };
                    top.sweep_windows = SweepWindows {
                        first: window(&w.first),
                        last: window(&w.last),
                    };
                    top.sweep_spans = (
                        w.first.as_ref().map(|n| n.span),
                        w.last.as_ref().map(|n| n.span),
                    );
                }
            }
            _ => {}
        }
    }

    fn check_action_list(&mut self, words: &[Spanned<String>]) -> Option<Vec<Action>> {
        let mut actions = Vec::new();
        let mut ok = true;
        for word in words {
            let named: Vec<Action> = match Action::family(&word.value) {
                Some(family) => family.to_vec(),
                None => match Action::from_name(&word.value) {
                    Some(a) => vec![a],
                    None => {
                        ok = false;
                        let name = word.value.clone();
                        self.report(SettingError::UnknownAction { name }, word.span);
                        continue;
                    }
                },
            };
            for a in named {
                if actions.contains(&a) {
                    ok = false;
                    self.report(SettingError::DuplicateAction { action: a }, word.span);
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
            self.report(SettingError::MissingExit, *span);
            return None;
        }
        if actions.iter().all(|a| *a == Action::Exit) {
            self.report(SettingError::NoMoves, *span);
            return None;
        }
        Some(actions.clone())
    }

    fn check_wind(&mut self, top: &mut TopSettings, w: &ast::WindExpr, keyword: Span, span: Span) {
        let compass = Action::from_name(&w.direction.value).filter(|a| Action::COMPASS.contains(a));
        let direction = match compass {
            Some(a) => Some(a),
            None => {
                let direction = w.direction.value.clone();
                self.report(SettingError::WindDirection { direction }, w.direction.span);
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
            other => {
                let per = other.to_owned();
                self.report(SettingError::WindPer { per }, w.per.span);
            }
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
                    let name_text = other.to_owned();
                    self.report(SettingError::UnknownSlip { name: name_text }, name.span);
                    continue;
                }
            };
            if slips.iter().any(|(s, _)| *s == slip) {
                ok = false;
                let twice = SettingError::DuplicateSlip {
                    name: name.value.clone(),
                };
                self.report(twice, name.span);
            }
            match probability(self, p) {
                Some(p) => slips.push((slip, p)),
                None => ok = false,
            }
        }
        let total: f64 = slips.iter().map(|(_, p)| p).sum();
        if ok && (total - 1.0).abs() > 1e-9 {
            let span = entries[0].0.span.join(entries[entries.len() - 1].1.span);
            let what = Sum::Dynamics;
            self.report(SettingError::ProbabilitiesSum { what, total }, span);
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
                    let count = strengths.len();
                    self.report(SettingError::WindSize { count, n, what }, *span);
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

/// Check one legend entry.
pub(super) fn check_tile(cx: &mut Checker, entry: &ast::TileEntry) -> Option<Tile> {
    let written = entry.kind.value.as_str();
    let name = TileKindName::from_name(written);
    let reward = match &entry.reward {
        Some(r) => Some((check_reward(cx, &r.value)?, r.plus_step)),
        None => None,
    };
    if !modifiers_fit(cx, entry, name) {
        return None;
    }
    let entry_reward = match &reward {
        None => EntryReward::Step,
        Some((r, None)) => EntryReward::Instead(r.clone()),
        Some((r, Some(_))) => EntryReward::PlusStep(r.clone()),
    };
    let Some(name) = name else {
        let name = written.to_owned();
        cx.report(TileError::UnknownKind { name }, entry.kind.span);
        return None;
    };
    let kind = match name {
        TileKindName::Floor => TileKind::Floor,
        TileKindName::Start => TileKind::Start,
        TileKindName::Goal => TileKind::Goal,
        TileKindName::Hole => TileKind::Hole,
        TileKindName::Cliff => TileKind::Cliff,
        TileKindName::Wall => {
            if let Some(r) = &entry.reward {
                cx.report(TileError::WallReward, r.value.span);
                return None;
            }
            TileKind::Wall
        }
        TileKindName::Teleport | TileKindName::Exit => paying_kind(cx, entry, name, reward)?,
    };
    // Teleports and exits pay through their own action, never on entry.
    let entry_reward = if name.needs_reward() {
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

/// Whether `to (row, col)` and `then back to start` are on the only kinds they belong to.
fn modifiers_fit(cx: &mut Checker, entry: &ast::TileEntry, name: Option<TileKindName>) -> bool {
    if entry.to.is_some() && name != Some(TileKindName::Teleport) {
        let span = entry.to.as_ref().map_or(entry.span, |t| t.span);
        cx.report(TileError::ToOnNonTeleport, span);
        return false;
    }
    if let Some(span) = entry.back_to_start {
        if name != Some(TileKindName::Cliff) {
            cx.report(TileError::BackToStartOnNonCliff, span);
            return false;
        }
    }
    true
}

/// A teleport or an exit: the kinds that pay through their own action.
fn paying_kind(
    cx: &mut Checker,
    entry: &ast::TileEntry,
    name: TileKindName,
    reward: Option<(Reward, Option<Span>)>,
) -> Option<TileKind> {
    let Some((r, plus)) = reward else {
        let symbol = entry.symbol.value.clone();
        cx.report(
            TileError::MissingReward { kind: name, symbol },
            entry.kind.span,
        );
        return None;
    };
    if let Some(span) = plus {
        cx.report(TileError::PlusStepOnPaying { kind: name }, span);
        return None;
    }
    if name == TileKindName::Exit {
        let success = r.mean() > 0.0;
        return Some(TileKind::Exit { reward: r, success });
    }
    let to = teleport_target(cx, entry)?;
    Some(TileKind::Teleport { to, reward: r })
}

fn teleport_target(cx: &mut Checker, entry: &ast::TileEntry) -> Option<Cell> {
    let Some(to) = &entry.to else {
        let symbol = entry.symbol.value.clone();
        cx.report(TileError::MissingTarget { symbol }, entry.kind.span);
        return None;
    };
    let (row, col) = (&to.value.0, &to.value.1);
    match (integer(cx, row, "a row"), integer(cx, col, "a column")) {
        (Some(r), Some(c)) if r >= 0 && c >= 0 => Some(Cell {
            row: r as usize,
            col: c as usize,
        }),
        _ => {
            cx.report(TileError::TargetNotACell, to.span);
            None
        }
    }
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
                cx.report(SettingError::NonPositiveSd, sd.span);
                return None;
            }
            Some(Reward::Normal { mean, sd: s })
        }
        RewardExprKind::DrawnNormal { mean, .. } => {
            cx.report(SettingError::Drawn(DrawnMisuse::OutsideStates), mean.span);
            None
        }
        RewardExprKind::Choice(items) => {
            let mut out = Vec::new();
            for (v, p) in items {
                out.push((bounded(cx, v, "a reward")?, probability(cx, p)?));
            }
            let total: f64 = out.iter().map(|(_, p)| p).sum();
            if (total - 1.0).abs() > 1e-9 {
                let what = Sum::Choice;
                cx.report(SettingError::ProbabilitiesSum { what, total }, r.span);
                return None;
            }
            Some(Reward::Choice(out))
        }
    }
}

/// A `states` block's reward: what [`check_reward`] allows, or `normal(drawn R, sd)`, a
/// normal whose mean each run draws once from `R`. Returns the average problem's reward
/// (the normal about `R`'s mean) and `R` when the mean is drawn.
pub(crate) fn check_outcome_reward(
    cx: &mut Checker,
    r: &ast::RewardExpr,
) -> Option<(Reward, Option<Reward>)> {
    let RewardExprKind::DrawnNormal { mean, sd } = &r.kind else {
        return check_reward(cx, r).map(|reward| (reward, None));
    };
    match &mean.kind {
        RewardExprKind::DrawnNormal { mean: inner, .. } => {
            cx.report(SettingError::Drawn(DrawnMisuse::Nested), inner.span);
            return None;
        }
        RewardExprKind::Constant(_) => {
            cx.report(SettingError::Drawn(DrawnMisuse::Constant), mean.span);
            return None;
        }
        RewardExprKind::Normal { .. } | RewardExprKind::Choice(_) => {}
    }
    let from = check_reward(cx, mean)?;
    let s = bounded(cx, sd, "a standard deviation")?;
    if s <= 0.0 {
        cx.report(SettingError::NonPositiveSd, sd.span);
        return None;
    }
    let average = Reward::Normal {
        mean: from.mean(),
        sd: s,
    };
    Some((average, Some(from)))
}

/// The largest size of a reward, an initial value or a real-valued setting. Returns are
/// sums of up to billions of rewards and reports take means of them: bounded inputs keep
/// every sum finite and its `f64` rounding small, so no report shows `inf` or NaN.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// A finite number of size at most [`MAX_MAGNITUDE`].
pub(crate) fn bounded(cx: &mut Checker, n: &Number, what: &'static str) -> Option<f64> {
    let v = finite(cx, n, what)?;
    within_magnitude(cx, v, n.span, what)
}

/// `v` when its size is at most [`MAX_MAGNITUDE`]; otherwise an error at `span`.
pub(crate) fn within_magnitude(
    cx: &mut Checker,
    v: f64,
    span: Span,
    what: &'static str,
) -> Option<f64> {
    if v.abs() <= MAX_MAGNITUDE {
        return Some(v);
    }
    cx.report(NumberError::TooLarge { what, value: v }, span);
    None
}

pub(crate) fn finite(cx: &mut Checker, n: &Number, what: &'static str) -> Option<f64> {
    if n.value.is_finite() {
        Some(n.value)
    } else {
        cx.report(NumberError::NotFinite { what }, n.span);
        None
    }
}

pub(crate) fn probability(cx: &mut Checker, n: &Number) -> Option<f64> {
    probability_named(cx, n, "a probability")
}

pub(crate) fn probability_named(cx: &mut Checker, n: &Number, what: &'static str) -> Option<f64> {
    let v = finite(cx, n, what)?;
    if (0.0..=1.0).contains(&v) {
        Some(v)
    } else {
        cx.report(NumberError::NotProbability { what, value: v }, n.span);
        None
    }
}

/// A whole number.
pub(crate) fn integer(cx: &mut Checker, n: &Number, what: &'static str) -> Option<i64> {
    let v = finite(cx, n, what)?;
    let in_range = v.abs() <= (1u64 << 53) as f64;
    if !in_range {
        cx.report(NumberError::BeyondExact { what }, n.span);
        return None;
    }
    if v.fract() != 0.0 {
        cx.report(NumberError::NotInteger { what, value: v }, n.span);
        return None;
    }
    Some(v as i64)
}

/// A whole number of at least 1.
pub(crate) fn count(cx: &mut Checker, n: &Number, what: &'static str) -> Option<u64> {
    let v = integer(cx, n, what)?;
    if v < 1 {
        cx.report(NumberError::BelowOne { what, value: v }, n.span);
        return None;
    }
    Some(v as u64)
}
