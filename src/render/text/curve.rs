//! The learning curve of the text report: a sparkline of the mean return per episode,
//! one bar per bucket of episodes, with the range its bars span.

use super::grid;
use crate::render::number::fixed;

/// The learning curve as a sparkline with the range its bars span: one line, or two when
/// the range would not fit after bars of a useful length within `width`.
pub(super) fn lines(curve: &[f64], width: Option<usize>) -> Vec<String> {
    const LEAD: &str = "  return per episode  ";
    /// Bars when the width allows; fewer make a curve hard to read.
    const MOST: usize = 48;
    const FEWEST: usize = 16;
    if curve.is_empty() {
        return Vec::new();
    }
    let lead = LEAD.chars().count();
    let line = |spark: &Sparkline| format!("{LEAD}{}  {}", spark.bars, spark.range());
    let spark = sparkline(curve, MOST);
    let Some(limit) = width else {
        return vec![line(&spark)];
    };
    let fits = |spark: &Sparkline| grid::visible_width(&line(spark)) <= limit;
    if fits(&spark) {
        return vec![line(&spark)];
    }
    let room = limit.saturating_sub(lead + 2 + spark.range().chars().count());
    if room >= FEWEST {
        // The range's text can grow by a character when the buckets change.
        let narrower = sparkline(curve, room.saturating_sub(1));
        if fits(&narrower) {
            return vec![line(&narrower)];
        }
    }
    let spark = sparkline(curve, limit.saturating_sub(lead).clamp(FEWEST, MOST));
    vec![
        format!("{LEAD}{}", spark.bars),
        format!("{}{}", " ".repeat(lead), spark.range()),
    ]
}

/// A learning curve in one line of bars.
pub(crate) struct Sparkline {
    pub(crate) bars: String,
    /// Episodes per bar.
    bucket: usize,
    /// The values of the lowest bar `▁` and of the highest `█`; equal for a flat curve,
    /// drawn as one bar throughout.
    low: f64,
    high: f64,
}

impl Sparkline {
    /// The range the bars span, and what a bar is.
    pub(crate) fn range(&self) -> String {
        let what = if self.bucket == 1 {
            String::from("one episode a bar")
        } else {
            format!("{}-episode means", self.bucket)
        };
        if self.low == self.high {
            return format!("(flat at {}, {what})", fixed(self.low, 1));
        }
        format!(
            "(▁ {} to █ {}, {what})",
            fixed(self.low, 1),
            fixed(self.high, 1)
        )
    }
}

/// A curve whose bucket means move less than this share of its magnitude is flat: drawn
/// as one bar throughout rather than magnified into noise.
const FLAT: f64 = 0.01;

/// One bar per bucket of episodes, scaled from the lowest bucket mean (`▁`) to the highest
/// (`█`); a flat curve (see [`FLAT`]) is one bar, `▄`, throughout.
pub(crate) fn sparkline(values: &[f64], width: usize) -> Sparkline {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let bucket = values.len().div_ceil(width.max(1)).max(1);
    let means: Vec<f64> = values
        .chunks(bucket)
        .map(|c| {
            let n = c.len() as f64;
            c.iter().sum::<f64>() / n
        })
        .collect();
    let finite = || means.iter().copied().filter(|m| m.is_finite());
    let (mut low, mut high) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
        (lo.min(m), hi.max(m))
    });
    if low > high {
        (low, high) = (0.0, 0.0);
    }
    if high - low <= FLAT * low.abs().max(high.abs()) {
        let middle = low / 2.0 + high / 2.0;
        return Sparkline {
            bars: means.iter().map(|_| BARS[3]).collect(),
            bucket,
            low: middle,
            high: middle,
        };
    }
    let bars = means
        .iter()
        .map(|&m| {
            let t = ((m - low) / (high - low)).clamp(0.0, 1.0);
            BARS[((t * 7.0).round() as usize).min(7)]
        })
        .collect();
    Sparkline {
        bars,
        bucket,
        low,
        high,
    }
}

#[cfg(test)]
mod tests {
    use super::sparkline;

    #[test]
    fn a_flat_curve_is_drawn_flat_and_the_range_is_stated() {
        // Float noise and a wobble of a thousandth are not magnified into bars.
        let flat: Vec<f64> = (0..100).map(|i| -13.0 + f64::from(i % 3) * 1e-3).collect();
        let spark = sparkline(&flat, 20);
        let first = spark.bars.chars().next().unwrap();
        assert!(spark.bars.chars().all(|c| c == first), "{}", spark.bars);
        assert_eq!(spark.range(), "(flat at -13.0, 5-episode means)");
        assert_eq!(sparkline(&[0.0; 10], 5).bars, "▄▄▄▄▄");
        // A rising curve spans every bar, and says from what to what.
        let rising: Vec<f64> = (0..=70).map(f64::from).collect();
        let spark = sparkline(&rising, 71);
        assert!(spark.bars.starts_with('▁') && spark.bars.ends_with('█'));
        assert_eq!(spark.range(), "(▁ 0.0 to █ 70.0, one episode a bar)");
        assert_eq!(
            sparkline(&rising, 8).range(),
            "(▁ 4.0 to █ 66.5, 9-episode means)"
        );
    }
}
