//! The learning-curves chart: per learner the mean return per episode over runs, a
//! band of one standard deviation, and the optimum for reference (Sutton & Barto,
//! Figure 6.4).

use std::fmt::Write;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{FONT, SvgError};
use crate::render::describe::plural;
use crate::render::number::fixed;
use crate::report::{LearnerReport, RunReport};
use crate::scenario::Scenario;

/// Learner colours, in declaration order: the Okabe–Ito palette, distinguishable with
/// the common colour-vision deficiencies.
pub(super) const PALETTE: [RGBColor; 8] = [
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
/// mean lies far below the rest the y axis is cut above it; the note under the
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
        let title = format!("{} — learning curves", scenario.name);
        let body = super::header(&root, title, curves_note(&data))?;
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
            .training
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
            .then(|| report.training.optimal_evaluation.return_in_episode())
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
    // No more ticks than episodes, so whole-number labels never repeat.
    let x_ticks = data.episodes.clamp(2, 10);
    chart
        .configure_mesh()
        .x_desc("Episodes")
        .y_desc("Sum of rewards during episode")
        .axis_desc_style((FONT, 17))
        .label_style((FONT, 14))
        .x_labels(x_ticks)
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
    (e + 1) as f64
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
        [first, rest @ ..] if rest.iter().all(|r| r == first) => plural(*first, "run"),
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
pub(super) fn decimals_for(span: f64) -> usize {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
