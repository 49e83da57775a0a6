//! Pictures of a run as SVG, drawn with plotters' SVG backend: the learning curves of
//! every learner on one chart ([`curves_svg`]) and, per learner and for the optimum, the
//! grid as a heat map of the state values with the greedy policy's arrows ([`grid_svg`]).
//!
//! Plotters is built without its font features: an SVG `<text>` element names a font
//! family and the viewer draws it, so nothing here reads a font file or needs a system
//! library. Text widths are only estimated (plotters' naive layout), which is why the
//! layout leaves generous room around labels.
//!
//! Deterministic by construction: no timings, no ids, numbers through [`fixed`], and
//! learners in declaration order, so the same report always gives the same bytes.

use std::fmt::Write;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::expect::episode_return;
use crate::model::Mdp;
use crate::render::text::fixed;
use crate::report::{LearnerReport, RunReport};
use crate::scenario::{Action, Scenario, TileKind};

/// A picture could not be drawn (plotters reported an error while drawing into memory).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot draw the picture: {0}")]
pub struct SvgError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for SvgError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        SvgError(e.to_string())
    }
}

const FONT: &str = "sans-serif";

/// Learner colours, in declaration order: the Okabe–Ito palette, distinguishable with
/// the common colour-vision deficiencies.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// The y axis starts at this quantile of the plotted means when the worst episodes lie
/// far below it (see [`y_range`]).
const LOW_QUANTILE: f64 = 0.05;

/// Curves longer than this are drawn through every k-th episode.
const MAX_POINTS: usize = 1000;

/// The learning curves of every learner on one chart, as in Sutton & Barto's Figure
/// 6.4: the mean over runs of the sum of rewards of each episode, with a translucent
/// band of one standard deviation over runs either side.
///
/// The early episodes of a task like the cliff cost ten or a hundred times what a
/// learned policy does and would flatten every later difference, so when the lowest
/// mean lies far below the rest the y axis is cut (see [`y_range`]); the note under the
/// title says where. Curves of 100 episodes or more are moving averages (the note gives
/// the window). With an undiscounted task the optimum's expected return is drawn as a
/// dashed line for reference.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn curves_svg(report: &RunReport, scenario: &Scenario) -> Result<String, SvgError> {
    const W: u32 = 900;
    const H: u32 = 560;
    let data = CurveData::new(report, scenario);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(64);
        let centre = i32::try_from(W / 2).unwrap_or(0);
        head.draw(&Text::new(
            format!("{} — learning curves", scenario.name),
            (centre, 20),
            text_style(20.0, BLACK, HPos::Center),
        ))?;
        head.draw(&Text::new(
            curves_note(&data),
            (centre, 46),
            text_style(13.0, RGBColor(80, 80, 80), HPos::Center),
        ))?;
        draw_curves(&body, &data)?;
        root.present()?;
    }
    Ok(buf)
}

/// What the curves chart draws, computed before drawing.
struct CurveData<'a> {
    /// The learners with at least one episode, in declaration order.
    learners: Vec<&'a LearnerReport>,
    /// Per learner: the (smoothed) mean and standard deviation per episode.
    curves: Vec<(Vec<f64>, Vec<f64>)>,
    episodes: usize,
    /// Half the moving-average window; 0 for none.
    half: usize,
    /// Every `stride`-th episode is drawn.
    stride: usize,
    /// The optimum's expected return on an undiscounted task.
    optimum: Option<f64>,
    range: YRange,
}

impl<'a> CurveData<'a> {
    fn new(report: &'a RunReport, scenario: &Scenario) -> Self {
        let learners: Vec<&LearnerReport> = report
            .learners
            .iter()
            .filter(|l| !l.result.curves.return_mean.is_empty())
            .collect();
        let episodes = learners
            .iter()
            .map(|l| l.result.curves.return_mean.len())
            .max()
            .unwrap_or(0);
        let optimum = (scenario.discount >= 1.0)
            .then(|| episode_return(&report.optimal_evaluation))
            .flatten()
            .filter(|r| r.is_finite());
        let half = smoothing_half_width(episodes);
        let curves: Vec<(Vec<f64>, Vec<f64>)> =
            learners.iter().map(|l| smoothed_curve(l, half)).collect();
        let means: Vec<f64> = curves
            .iter()
            .flat_map(|(m, _)| m.iter().copied())
            .filter(|m| m.is_finite())
            .collect();
        CurveData {
            learners,
            curves,
            episodes,
            half,
            // At most about MAX_POINTS points per curve: the smoothing window is wider
            // than the stride, so nothing visible is lost and the file stays small.
            stride: episodes.div_ceil(MAX_POINTS).max(1),
            optimum,
            range: y_range(&means, optimum),
        }
    }
}

/// The axes, the bands, the lines, the optimum and the legend.
fn draw_curves(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    data: &CurveData<'_>,
) -> Result<(), SvgError> {
    let range = data.range;
    #[allow(clippy::cast_precision_loss)]
    let x_max = data.episodes.max(2) as f64;
    let mut chart = ChartBuilder::on(area)
        .margin_left(16)
        .margin_right(28)
        .margin_bottom(12)
        .x_label_area_size(48)
        .y_label_area_size(76)
        .build_cartesian_2d(1.0..x_max, range.lo..range.hi)?;
    let y_decimals = decimals_for(range.hi - range.lo);
    let y_fmt = |y: &f64| fixed(*y, y_decimals);
    let x_fmt = |x: &f64| fixed(*x, 0);
    chart
        .configure_mesh()
        .x_desc("Episodes")
        .y_desc("Sum of rewards during episode")
        .axis_desc_style((FONT, 17))
        .label_style((FONT, 14))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .max_light_lines(0)
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    // Every band first, so no band hides another learner's line.
    for (i, (mean, sd)) in data.curves.iter().enumerate() {
        chart.draw_series(std::iter::once(Polygon::new(
            band(mean, sd, data.stride, &range),
            PALETTE[i % PALETTE.len()].mix(0.15).filled(),
        )))?;
    }
    for (i, (l, (mean, _))) in data.learners.iter().zip(&data.curves).enumerate() {
        let style = PALETTE[i % PALETTE.len()].stroke_width(2);
        let points: Vec<(f64, f64)> = mean
            .iter()
            .enumerate()
            .step_by(data.stride)
            .map(|(e, &m)| (episode_x(e), m))
            .collect();
        chart
            .draw_series(
                clip_polyline(&points, range.lo, range.hi)
                    .into_iter()
                    .map(move |segment| PathElement::new(segment, style)),
            )?
            .label(legend_label(l))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    if let Some(best) = data.optimum.filter(|b| (range.lo..=range.hi).contains(b)) {
        let style = RGBColor(90, 90, 90).stroke_width(1);
        chart
            .draw_series(
                dashes(1.0, x_max, best, x_max / 80.0)
                    .map(move |segment| PathElement::new(segment, style)),
            )?
            .label(format!("optimal policy ({})", fixed(best, 2)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 10, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .margin(12)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}

/// The x coordinate of 0-based episode `e` (episodes are numbered from 1).
fn episode_x(e: usize) -> f64 {
    #[allow(clippy::cast_precision_loss)]
    let x = (e + 1) as f64;
    x
}

/// The visible y range and how much of the data lies below it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct YRange {
    lo: f64,
    hi: f64,
    /// The axis was cut above the lowest mean.
    clipped: bool,
}

/// From the lowest mean to the highest mean or the optimum, with a margin so the band
/// and the legend have room. When the lowest mean lies far below the [`LOW_QUANTILE`]
/// quantile q of the means (more than a third of the span from q to the top), the axis
/// is cut instead at q minus half that span, which still shows the curves' rise.
fn y_range(means: &[f64], optimum: Option<f64>) -> YRange {
    let mut sorted: Vec<f64> = means.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (Some(&min), Some(&max)) = (sorted.first(), sorted.last()) else {
        return YRange {
            lo: -1.0,
            hi: 1.0,
            clipped: false,
        };
    };
    let max = optimum.map_or(max, |o| o.max(max));
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss
    )]
    let q = sorted[((sorted.len() - 1) as f64 * LOW_QUANTILE).floor() as usize];
    let clipped = q - min > (max - q) / 3.0;
    let lo = if clipped { q - (max - q) / 2.0 } else { min };
    let span = if max > lo {
        max - lo
    } else {
        lo.abs().max(1.0)
    };
    YRange {
        lo: lo - span * 0.04,
        hi: max + span * 0.12,
        clipped,
    }
}

/// The line under the title: what is drawn and, when the axis is cut, where.
fn curves_note(data: &CurveData<'_>) -> String {
    let runs: Vec<usize> = data.learners.iter().map(|l| l.result.runs.len()).collect();
    let over = match runs.as_slice() {
        [first, rest @ ..] if rest.iter().all(|r| r == first) => {
            format!("{first} run{}", if *first == 1 { "" } else { "s" })
        }
        _ => String::from("runs"),
    };
    let mut note = format!("mean over {over}, band ±1 sd over runs");
    if data.half > 0 {
        let _ = write!(note, ", moving average over {} episodes", 2 * data.half + 1);
    }
    let range = &data.range;
    if range.clipped {
        let _ = write!(
            note,
            "; the y axis is cut at {}: the first episodes lie below it",
            fixed(range.lo, decimals_for(range.hi - range.lo))
        );
    }
    note
}

fn legend_label(l: &LearnerReport) -> String {
    if l.name == l.algorithm {
        l.name.clone()
    } else {
        format!("{} ({})", l.name, l.algorithm)
    }
}

/// Decimals enough to tell ticks apart on an axis spanning `span`.
fn decimals_for(span: f64) -> usize {
    if span >= 20.0 {
        0
    } else if span >= 2.0 {
        1
    } else {
        2
    }
}

/// Curves of many episodes are smoothed with a centred moving average over
/// `2 * half + 1` episodes, `half` being a hundredth of the episodes (no smoothing
/// below 100 episodes).
fn smoothing_half_width(episodes: usize) -> usize {
    episodes / 100
}

/// Mean and standard deviation over runs of each run's moving average of its returns
/// (the plain per-episode statistics when `half` is 0). Smoothing every run before
/// taking the spread makes the band show how far runs differ, rather than how much
/// one episode differs from the next (on the cliff, one fall costs 100).
fn smoothed_curve(l: &LearnerReport, half: usize) -> (Vec<f64>, Vec<f64>) {
    let c = &l.result.curves;
    if half == 0 {
        return (c.return_mean.clone(), c.return_sd.clone());
    }
    let runs: Vec<Vec<f64>> = l
        .result
        .runs
        .iter()
        .map(|r| smooth(&r.episodes.iter().map(|e| e.ret).collect::<Vec<_>>(), half))
        .collect();
    let longest = runs.iter().map(Vec::len).max().unwrap_or(0);
    let mut xs = Vec::with_capacity(runs.len());
    (0..longest)
        .map(|e| {
            xs.clear();
            xs.extend(runs.iter().filter_map(|r| r.get(e)));
            mean_sd(&xs)
        })
        .unzip()
}

/// Mean and sample standard deviation (0 for one value), as [`Curves`] has them.
///
/// [`Curves`]: crate::learn::Curves
fn mean_sd(xs: &[f64]) -> (f64, f64) {
    #[allow(clippy::cast_precision_loss)]
    let n = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / n;
    if xs.len() < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The centred moving average of `xs` over `2 * half + 1` points, fewer at the ends.
fn smooth(xs: &[f64], half: usize) -> Vec<f64> {
    if half == 0 {
        return xs.to_vec();
    }
    let mut prefix = Vec::with_capacity(xs.len() + 1);
    prefix.push(0.0);
    for x in xs {
        prefix.push(prefix[prefix.len() - 1] + x);
    }
    (0..xs.len())
        .map(|i| {
            let from = i.saturating_sub(half);
            let to = (i + half + 1).min(xs.len());
            #[allow(clippy::cast_precision_loss)]
            let n = (to - from) as f64;
            (prefix[to] - prefix[from]) / n
        })
        .collect()
}

/// The mean ± sd band as one polygon, its edges held inside the visible range.
fn band(mean: &[f64], sd: &[f64], stride: usize, range: &YRange) -> Vec<(f64, f64)> {
    let clamp = |y: f64| {
        if y.is_finite() {
            y.clamp(range.lo, range.hi)
        } else {
            range.lo
        }
    };
    let upper = mean
        .iter()
        .zip(sd)
        .enumerate()
        .step_by(stride)
        .map(|(e, (m, sd))| (episode_x(e), clamp(m + sd)));
    let lower: Vec<(f64, f64)> = mean
        .iter()
        .zip(sd)
        .enumerate()
        .step_by(stride)
        .map(|(e, (m, sd))| (episode_x(e), clamp(m - sd)))
        .collect();
    upper.chain(lower.into_iter().rev()).collect()
}

/// The parts of a polyline inside `lo..=hi`, cut where it crosses a bound, so a curve
/// leaves the chart at its edge instead of being drawn along it.
fn clip_polyline(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| (lo..=hi).contains(&y);
    let crossing = |a: (f64, f64), b: (f64, f64), bound: f64| {
        let t = (bound - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), bound)
    };
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut previous: Option<(f64, f64)> = None;
    for &p in points {
        if !p.1.is_finite() {
            if current.len() > 1 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            previous = None;
            continue;
        }
        if let Some(a) = previous {
            match (inside(a.1), inside(p.1)) {
                (true, true) => current.push(p),
                (true, false) => {
                    current.push(crossing(a, p, if p.1 < lo { lo } else { hi }));
                    out.push(std::mem::take(&mut current));
                }
                (false, true) => {
                    current.push(crossing(a, p, if a.1 < lo { lo } else { hi }));
                    current.push(p);
                }
                (false, false) => {
                    // Jumping from below to above (or back) still crosses the chart.
                    if (a.1 < lo) != (p.1 < lo) {
                        let (first, second) = if a.1 < lo { (lo, hi) } else { (hi, lo) };
                        out.push(vec![crossing(a, p, first), crossing(a, p, second)]);
                    }
                }
            }
        } else if inside(p.1) {
            current.push(p);
        }
        previous = Some(p);
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

/// A horizontal dashed line at `y` from `from` to `to`, dashes `dash` long.
fn dashes(from: f64, to: f64, y: f64, dash: f64) -> impl Iterator<Item = Vec<(f64, f64)>> {
    let dash = dash.max(f64::EPSILON);
    std::iter::successors(Some(from), move |x| Some(x + 2.0 * dash))
        .take_while(move |x| *x < to)
        .map(move |x| vec![(x, y), ((x + dash).min(to), y)])
}

fn text_style(size: f64, colour: RGBColor, h: HPos) -> TextStyle<'static> {
    TextStyle {
        font: (FONT, size).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(h, VPos::Center),
    }
}

/// The picture of one learner: see [`grid_svg`].
///
/// # Errors
/// As [`grid_svg`].
pub fn learner_svg(scenario: &Scenario, mdp: &Mdp, lr: &LearnerReport) -> Result<String, SvgError> {
    grid_svg(scenario, mdp, &lr.name, &lr.result.policy, &lr.result.v)
}

/// The picture of the value-iteration optimum: see [`grid_svg`].
///
/// # Errors
/// As [`grid_svg`].
pub fn optimal_svg(scenario: &Scenario, mdp: &Mdp, report: &RunReport) -> Result<String, SvgError> {
    grid_svg(
        scenario,
        mdp,
        "optimal (value iteration)",
        &report.optimal.policy,
        &report.optimal.v,
    )
}

/// Pixel sizes of a grid picture.
struct GridLayout {
    cell: i32,
    left: i32,
    top: i32,
    width: u32,
    height: u32,
}

impl GridLayout {
    const TOP: i32 = 56;
    const BOTTOM: i32 = 44;
    /// The colour bar and its labels, right of the grid.
    const BAR: i32 = 112;

    fn new(scenario: &Scenario, title: &str) -> Self {
        let cols = i32::try_from(scenario.cols).unwrap_or(i32::MAX).max(1);
        let rows = i32::try_from(scenario.rows).unwrap_or(i32::MAX).max(1);
        let cell = (720 / cols).min(480 / rows).clamp(8, 72);
        let block = cell.saturating_mul(cols).saturating_add(Self::BAR);
        let title_width = i32::try_from(title.chars().count())
            .unwrap_or(i32::MAX)
            .saturating_mul(10);
        let width = block.max(title_width).max(420).saturating_add(48);
        let grid_height = cell.saturating_mul(rows).max(160);
        GridLayout {
            cell,
            left: (width - block) / 2,
            top: Self::TOP,
            width: u32::try_from(width).unwrap_or(u32::MAX),
            height: u32::try_from(Self::TOP + grid_height + Self::BOTTOM).unwrap_or(u32::MAX),
        }
    }

    /// The top-left corner of a cell.
    fn corner(&self, row: usize, col: usize) -> (i32, i32) {
        let r = i32::try_from(row).unwrap_or(i32::MAX);
        let c = i32::try_from(col).unwrap_or(i32::MAX);
        (
            self.left.saturating_add(c.saturating_mul(self.cell)),
            self.top.saturating_add(r.saturating_mul(self.cell)),
        )
    }
}

const WALL: RGBColor = RGBColor(48, 48, 48);
const TERMINAL: RGBColor = RGBColor(242, 242, 242);
const GOAL: RGBColor = RGBColor(0, 140, 70);
const HOLE: RGBColor = RGBColor(200, 30, 30);
const NO_VALUE: RGBColor = RGBColor(190, 190, 190);

/// The grid as a heat map of `v` (viridis, from the lowest to the highest value of the
/// states that have one) with an arrow for the greedy action of `policy` on every
/// state with a choice. Walls are dark, goals a green `G` frame, holes and cliffs a red
/// cross, start cells an `S` in the corner, CS188 exits their symbol in a frame; a
/// colour bar with the minimum and maximum sits to the right; the title is
/// `<scenario> — <subject>: greedy policy and state values`. Cells of 48 pixels or more
/// also print their value.
///
/// # Errors
/// When plotters fails to draw (it draws into memory, so this is not expected).
pub fn grid_svg(
    scenario: &Scenario,
    mdp: &Mdp,
    subject: &str,
    policy: &[Option<usize>],
    v: &[f64],
) -> Result<String, SvgError> {
    let title = format!(
        "{} — {subject}: greedy policy and state values",
        scenario.name
    );
    let layout = GridLayout::new(scenario, &title);
    let (lo, hi) = value_range(scenario, v);
    let mut buf = String::new();
    {
        let root =
            SVGBackend::with_string(&mut buf, (layout.width, layout.height)).into_drawing_area();
        root.fill(&WHITE)?;
        root.draw(&Text::new(
            title,
            (i32::try_from(layout.width / 2).unwrap_or(0), 26),
            text_style(18.0, BLACK, HPos::Center),
        ))?;
        for s in 0..scenario.rows * scenario.cols {
            draw_cell(&root, &layout, scenario, mdp, s, policy, v, (lo, hi))?;
        }
        draw_colour_bar(&root, &layout, scenario, lo, hi)?;
        let key_y = i32::try_from(layout.height).unwrap_or(0) - GridLayout::BOTTOM / 2;
        root.draw(&Text::new(
            key(scenario),
            (layout.left, key_y),
            text_style(12.0, RGBColor(80, 80, 80), HPos::Left),
        ))?;
        root.present()?;
    }
    Ok(buf)
}

/// The lowest and highest finite value over states that have one (not walls, goals,
/// holes or cliffs).
fn value_range(scenario: &Scenario, v: &[f64]) -> (f64, f64) {
    let (lo, hi) = (0..v.len())
        .filter(|&s| has_value(&scenario.tile_at(scenario.cell_of(s)).kind))
        .map(|s| v[s])
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if lo <= hi { (lo, hi) } else { (0.0, 0.0) }
}

fn has_value(kind: &TileKind) -> bool {
    !matches!(
        kind,
        TileKind::Wall | TileKind::Goal | TileKind::Hole | TileKind::Cliff
    )
}

/// Matplotlib's viridis at eight evenly spaced points (the stops plotters' `colormaps`
/// feature uses; that feature does not build without `full_palette` in plotters 0.3.7).
const VIRIDIS: [(f64, f64, f64); 8] = [
    (68.0, 1.0, 84.0),
    (70.0, 50.0, 127.0),
    (54.0, 92.0, 141.0),
    (39.0, 127.0, 143.0),
    (31.0, 162.0, 136.0),
    (74.0, 194.0, 110.0),
    (160.0, 219.0, 57.0),
    (254.0, 232.0, 37.0),
];

/// Viridis at `x` between `lo` and `hi` (linear between the stops); the middle colour
/// when they are equal.
fn heat(x: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.5 };
    let scaled = t.clamp(0.0, 1.0) * 7.0;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let i = (scaled.floor() as usize).min(6);
    #[allow(clippy::cast_precision_loss)]
    let f = scaled - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let mix = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Black on light cells, white on dark ones.
fn ink_on(background: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = background;
    let luminance = 0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b);
    if luminance > 120.0 { BLACK } else { WHITE }
}

#[allow(clippy::too_many_arguments)]
fn draw_cell(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    scenario: &Scenario,
    mdp: &Mdp,
    s: usize,
    policy: &[Option<usize>],
    v: &[f64],
    (lo, hi): (f64, f64),
) -> Result<(), SvgError> {
    let cell = scenario.cell_of(s);
    let tile = scenario.tile_at(cell);
    let size = layout.cell;
    let (x0, y0) = layout.corner(cell.row, cell.col);
    let (x1, y1) = (x0 + size, y0 + size);
    let centre = (x0 + size / 2, y0 + size / 2);
    let value = v.get(s).copied().filter(|x| x.is_finite());
    let fill = match tile.kind {
        TileKind::Wall => WALL,
        TileKind::Goal | TileKind::Hole | TileKind::Cliff => TERMINAL,
        _ => value.map_or(NO_VALUE, |x| heat(x, lo, hi)),
    };
    let ink = ink_on(fill);
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], fill.filled()))?;
    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(1)))?;
    let inset = (size / 8).max(1);
    let big = f64::from(size) * 0.42;
    match &tile.kind {
        TileKind::Wall => {}
        TileKind::Goal => {
            root.draw(&Rectangle::new(
                [(x0 + inset, y0 + inset), (x1 - inset, y1 - inset)],
                GOAL.stroke_width(u32::try_from(size / 16).unwrap_or(1).max(2)),
            ))?;
            if size >= 12 {
                root.draw(&Text::new("G", centre, text_style(big, GOAL, HPos::Center)))?;
            }
        }
        TileKind::Hole | TileKind::Cliff => {
            let style = HOLE.stroke_width(u32::try_from(size / 14).unwrap_or(1).max(2));
            let (a, b) = (x0 + inset * 2, x1 - inset * 2);
            let (c, d) = (y0 + inset * 2, y1 - inset * 2);
            root.draw(&PathElement::new(vec![(a, c), (b, d)], style))?;
            root.draw(&PathElement::new(vec![(a, d), (b, c)], style))?;
        }
        TileKind::Exit { success, .. } => {
            // The frame runs along the cell's edge so the value printed inside stays clear.
            let frame = if *success { GOAL } else { HOLE };
            let edge = (size / 24).max(2);
            root.draw(&Rectangle::new(
                [(x0 + edge, y0 + edge), (x1 - edge, y1 - edge)],
                frame.stroke_width(u32::try_from(edge).unwrap_or(2)),
            ))?;
            if size >= 12 {
                root.draw(&Text::new(
                    tile.symbol.clone(),
                    (centre.0, centre.1 - size / 10),
                    text_style(f64::from(size) * 0.3, ink, HPos::Center),
                ))?;
            }
        }
        _ => {
            if let Some(a) = policy.get(s).copied().flatten() {
                draw_action(root, layout, centre, mdp.actions[a], ink)?;
            }
        }
    }
    let small = f64::from(size) * 0.22;
    if size >= 24 && marks_starts(scenario) && scenario.start.0.iter().any(|&(c, _)| c == cell) {
        root.draw(&Text::new(
            "S",
            (x0 + size / 14 + 2, y0 + size / 7 + 1),
            text_style(small.max(10.0), ink, HPos::Left),
        ))?;
    }
    if let TileKind::Teleport { .. } = tile.kind {
        if size >= 24 {
            root.draw(&Text::new(
                tile.symbol.clone(),
                (x1 - size / 14 - 2, y0 + size / 7 + 1),
                text_style(small.max(10.0), ink, HPos::Right),
            ))?;
        }
    }
    if size >= 48 && has_value(&tile.kind) {
        if let Some(x) = value {
            root.draw(&Text::new(
                short_number(x),
                (centre.0, y1 - size / 7),
                text_style(small.min(13.0), ink, HPos::Center),
            ))?;
        }
    }
    Ok(())
}

/// Start cells get an `S` unless there are so many (a start anywhere) that the marks
/// would only clutter the picture; the key says so then.
fn marks_starts(scenario: &Scenario) -> bool {
    let starts = scenario.start.0.len();
    starts <= 4 || starts * 4 <= scenario.rows * scenario.cols
}

/// A value in at most about six characters: fewer decimals for larger numbers.
fn short_number(x: f64) -> String {
    let decimals = if x.abs() >= 99.95 {
        0
    } else if x.abs() >= 9.995 {
        1
    } else {
        2
    };
    fixed(x, decimals)
}

/// An arrow (shaft and head) along the action's move, a ring for `stay`; nothing for
/// `exit` (its cell shows the exit's symbol).
fn draw_action(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    centre: (i32, i32),
    action: Action,
    ink: RGBColor,
) -> Result<(), SvgError> {
    let size = f64::from(layout.cell);
    if size < 14.0 {
        return Ok(());
    }
    // With a value printed under it the arrow sits a little higher.
    let lift = if layout.cell >= 48 { size * 0.1 } else { 0.0 };
    let (cx, cy) = (f64::from(centre.0), f64::from(centre.1) - lift);
    let (dr, dc) = action.delta();
    if (dr, dc) == (0, 0) {
        if action == Action::Stay {
            #[allow(clippy::cast_possible_truncation)]
            let radius = (size * 0.16).round() as i32;
            root.draw(&Circle::new(
                (round(cx), round(cy)),
                radius,
                ink.stroke_width(2),
            ))?;
        }
        return Ok(());
    }
    #[allow(clippy::cast_precision_loss)]
    let (dx, dy) = (dc as f64, dr as f64);
    let norm = dx.hypot(dy);
    let (ux, uy) = (dx / norm, dy / norm);
    let (px, py) = (-uy, ux);
    let half = size * 0.26;
    let head = size * 0.17;
    let width = size * 0.11;
    let tail = (cx - ux * half, cy - uy * half);
    let tip = (cx + ux * half, cy + uy * half);
    let base = (tip.0 - ux * head, tip.1 - uy * head);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let shaft = (size * 0.05).round().max(2.0) as u32;
    root.draw(&PathElement::new(
        vec![pixel(tail), pixel(base)],
        ink.stroke_width(shaft),
    ))?;
    root.draw(&Polygon::new(
        vec![
            pixel(tip),
            pixel((base.0 + px * width, base.1 + py * width)),
            pixel((base.0 - px * width, base.1 - py * width)),
        ],
        ink.filled(),
    ))?;
    Ok(())
}

fn round(x: f64) -> i32 {
    // Pixel coordinates of a picture at most a few thousand pixels wide.
    #[allow(clippy::cast_possible_truncation)]
    let r = x.round() as i32;
    r
}

fn pixel((x, y): (f64, f64)) -> (i32, i32) {
    (round(x), round(y))
}

/// A vertical viridis bar right of the grid, highest value on top, with the minimum
/// and maximum written beside it.
fn draw_colour_bar(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    layout: &GridLayout,
    scenario: &Scenario,
    lo: f64,
    hi: f64,
) -> Result<(), SvgError> {
    const STEPS: i32 = 64;
    let rows = i32::try_from(scenario.rows).unwrap_or(i32::MAX);
    let cols = i32::try_from(scenario.cols).unwrap_or(i32::MAX);
    let height = layout.cell.saturating_mul(rows).max(160);
    let x0 = layout.left + layout.cell.saturating_mul(cols) + 24;
    let x1 = x0 + 18;
    let y0 = layout.top;
    for i in 0..STEPS {
        let top = y0 + height * i / STEPS;
        let bottom = y0 + height * (i + 1) / STEPS;
        let t = 1.0 - (f64::from(i) + 0.5) / f64::from(STEPS);
        root.draw(&Rectangle::new(
            [(x0, top), (x1, bottom)],
            heat(lo + t * (hi - lo), lo, hi).filled(),
        ))?;
    }
    root.draw(&Rectangle::new(
        [(x0, y0), (x1, y0 + height)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))?;
    let label =
        |text: String, y: i32| Text::new(text, (x1 + 6, y), text_style(13.0, BLACK, HPos::Left));
    root.draw(&label(short_number(hi), y0 + 6))?;
    root.draw(&label(short_number(lo), y0 + height - 6))?;
    root.draw(&Text::new(
        "V(s)",
        (x0 + 9, y0 - 12),
        text_style(13.0, BLACK, HPos::Center),
    ))?;
    Ok(())
}

/// The line under the grid explaining the marks that occur in it.
fn key(scenario: &Scenario) -> String {
    let has = |f: fn(&TileKind) -> bool| scenario.tiles.iter().any(|t| f(&t.kind));
    let start = if marks_starts(scenario) {
        String::from("S: start")
    } else {
        format!(
            "start: any of {} cells (not marked)",
            scenario.start.0.len()
        )
    };
    let mut parts = vec![String::from("arrows: greedy action"), start];
    if has(|k| matches!(k, TileKind::Goal)) {
        parts.push(String::from("G: goal"));
    }
    if has(|k| matches!(k, TileKind::Cliff)) {
        parts.push(String::from("red ×: cliff"));
    }
    if has(|k| matches!(k, TileKind::Hole)) {
        parts.push(String::from("red ×: hole"));
    }
    if has(|k| matches!(k, TileKind::Exit { .. })) {
        parts.push(String::from("framed: exit"));
    }
    if has(|k| matches!(k, TileKind::Wall)) {
        parts.push(String::from("dark: wall"));
    }
    parts.join(" · ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::Parallelism;
    use crate::{Limits, Loaded};

    /// Start, wall, hole, goal and three floor cells; two learners of a few episodes.
    const TINY: &str = r#"scenario "tiny"
grid {
  S.H
  W.G
}
tiles {
  . floor
  S start
  W wall
  H hole reward -10
  G goal
}
step reward -1
actions up right down left
dynamics deterministic
discount 1
learner q {
  algorithm q-learning
  exploration epsilon-greedy 0.1
  step size 0.5
  episodes 30
  runs 3
  seed 7
}
learner s {
  algorithm sarsa
  exploration epsilon-greedy 0.1
  step size 0.5
  episodes 30
  runs 3
  seed 7
}
"#;

    fn tiny(parallelism: Parallelism) -> (Loaded, RunReport) {
        let loaded = crate::load_str(TINY, "tiny.rlgrid", Limits::default()).unwrap();
        let report = crate::report::run(&loaded, "tiny.rlgrid", parallelism);
        (loaded, report)
    }

    fn count(svg: &str, element: &str) -> usize {
        svg.matches(&format!("<{element} ")).count()
    }

    /// The contents of the `<text>` elements, trimmed.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text ")
            .skip(1)
            .filter_map(|t| {
                let body = t.split_once('>')?.1;
                Some(body.split_once("</text>")?.0.trim().to_owned())
            })
            .collect()
    }

    fn assert_texts(svg: &str, expected: &[&str]) {
        let texts = texts(svg);
        for e in expected {
            assert!(texts.iter().any(|t| t == e), "no `{e}` in {texts:?}");
        }
    }

    #[test]
    fn pictures_are_the_same_bytes_whatever_the_threads() {
        let (l1, r1) = tiny(Parallelism::Serial);
        let (l2, r2) = tiny(Parallelism::Threads(3));
        assert_eq!(
            curves_svg(&r1, &l1.scenario).unwrap(),
            curves_svg(&r2, &l2.scenario).unwrap()
        );
        for (a, b) in r1.learners.iter().zip(&r2.learners) {
            assert_eq!(
                learner_svg(&l1.scenario, &l1.mdp, a).unwrap(),
                learner_svg(&l2.scenario, &l2.mdp, b).unwrap()
            );
        }
    }

    #[test]
    fn the_grid_picture_has_a_mark_for_every_cell() {
        let (loaded, report) = tiny(Parallelism::Serial);
        let svg = optimal_svg(&loaded.scenario, &loaded.mdp, &report).unwrap();
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<svg").count(), 1);
        // The background, a fill and an outline per cell, the goal's frame, the colour
        // bar's 64 steps and its outline.
        assert_eq!(count(&svg, "rect"), 1 + 2 * 6 + 1 + 64 + 1);
        // Three floor cells with an arrow each: a shaft and a head; the hole's cross.
        assert_eq!(count(&svg, "polygon"), 3);
        assert_eq!(count(&svg, "polyline"), 3 + 2);
        assert_texts(
            &svg,
            &[
                "tiny — optimal (value iteration): greedy policy and state values",
                "G",
                "S",
                "V(s)",
                "-1.00",
                "-3.00",
            ],
        );
        // No ids, no timestamps: nothing that would differ between two runs.
        assert!(!svg.contains(" id="));
    }

    #[test]
    fn the_curves_chart_has_a_line_a_band_and_a_legend_entry_per_learner() {
        let (loaded, report) = tiny(Parallelism::Serial);
        let svg = curves_svg(&report, &loaded.scenario).unwrap();
        assert!(svg.starts_with("<svg "));
        assert_texts(
            &svg,
            &[
                "tiny — learning curves",
                "Episodes",
                "Sum of rewards during episode",
                "q (q-learning)",
                "s (sarsa)",
                "optimal policy (-3.00)",
            ],
        );
        // One band per learner, plus the legend's box.
        assert_eq!(count(&svg, "polygon"), 2);
        assert!(count(&svg, "polyline") >= 2 + 2);
    }

    #[test]
    fn clipping_cuts_a_curve_at_the_bottom_edge() {
        let points = [
            (1.0, -100.0),
            (2.0, -10.0),
            (3.0, -5.0),
            (4.0, -50.0),
            (5.0, -1.0),
        ];
        let parts = clip_polyline(&points, -20.0, 0.0);
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0].first(), Some(&(1.0 + 80.0 / 90.0, -20.0)));
        assert_eq!(parts[0][1..3], [(2.0, -10.0), (3.0, -5.0)]);
        assert_eq!(parts[0].last().map(|p| p.1), Some(-20.0));
        assert_eq!(parts[1].len(), 2);
    }

    #[test]
    fn the_axis_is_cut_only_when_the_worst_means_are_far_below() {
        let mut means: Vec<f64> = (0..100).map(|i| -20.0 - f64::from(i % 5)).collect();
        means[0] = -2000.0;
        let r = y_range(&means, None);
        assert!(r.clipped && r.lo > -40.0, "{r:?}");
        let flat: Vec<f64> = (0..100).map(|i| -f64::from(i)).collect();
        let r = y_range(&flat, None);
        assert!(!r.clipped && r.lo < -99.0, "{r:?}");
    }

    #[test]
    fn ink_contrasts_with_the_colour_map() {
        assert_eq!(ink_on(heat(0.0, 0.0, 1.0)), WHITE);
        assert_eq!(ink_on(heat(1.0, 0.0, 1.0)), BLACK);
    }
}
