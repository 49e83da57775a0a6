//! Expanding swept learner blocks: `step size 0.1 to 1.0 by 0.1` (both ends included) or
//! `step size 0.1, 0.5, 1.0` makes one block per value, named `sarsa[step size=0.5]`,
//! which `check::learner` then checks as any other. Every point keeps the block's seed,
//! so the points see common random numbers (`docs/learners.md`, "Sweeps").
//!
//! A range's value i is FROM + i·BY rounded to the most decimals FROM, TO and BY are
//! written with, so `0.1 to 1.0 by 0.1` gives 0.3 and not 0.30000000000000004; it has
//! round((TO − FROM)/BY) + 1 points, and a BY that does not divide TO − FROM is a mistake.

use super::{Checker, SweepError};
use crate::ast::{LearnerBlock, ScheduleExpr, Setting, SettingValue, Spanned, SweepValues};
use crate::limits::MAX_SWEEP_POINTS;
use crate::render::number::literal;
use crate::scenario::{SweepPoint, same_value};
use crate::vocab::LearnerSetting as Key;

/// One point of a sweep: its block (named as the swept block, so defaults that read the
/// name still apply), its place and its name.
pub(super) type Point = (LearnerBlock, SweepPoint, String);

/// The block's points, or `None` when the block sweeps nothing. An empty list: the sweep
/// itself was a mistake (reported).
pub(super) fn expand(cx: &mut Checker, block: &LearnerBlock) -> Option<Vec<Point>> {
    let mut swept = block
        .settings
        .iter()
        .enumerate()
        .filter(|(_, s)| s.sweep.is_some());
    let (at, setting) = swept.next()?;
    let label = label(setting);
    if let Some((_, second)) = swept.next() {
        let first = label.unwrap_or("step size");
        let span = second.sweep.as_ref().map_or(second.span, |s| s.span);
        cx.report(SweepError::SecondSweep { first }, span);
        return Some(Vec::new());
    }
    let sweep = setting.sweep.as_ref()?;
    let Some(label) = label else {
        let name = setting.key.value.name().to_owned();
        cx.report(SweepError::NotSweepable { setting: name }, sweep.span);
        return Some(Vec::new());
    };
    let Some(values) = values(cx, &sweep.values, sweep.span) else {
        return Some(Vec::new());
    };
    let points = values
        .into_iter()
        .enumerate()
        .map(|(index, (value, span))| {
            let mut point = block.clone();
            let name = format!("{}[{label}={}]", block.name.value, literal(value));
            let number = Spanned::new(value, span);
            let s = &mut point.settings[at];
            s.sweep = None;
            s.value = match &s.value {
                SettingValue::NamedSchedule(word, _) => {
                    SettingValue::NamedSchedule(word.clone(), Some(ScheduleExpr::Constant(number)))
                }
                _ => SettingValue::Schedule(ScheduleExpr::Constant(number)),
            };
            let point_of = SweepPoint {
                of: block.name.value.clone(),
                setting: label,
                value,
                index,
            };
            (point, point_of, name)
        })
        .collect();
    Some(points)
}

/// How the points of a swept setting name it; `None` where the setting has no number to
/// sweep.
fn label(setting: &Setting) -> Option<&'static str> {
    Some(match setting.key.value {
        Key::StepSize => "step size",
        Key::Steps => "steps",
        Key::Lambda => "lambda",
        Key::PlanningSteps => "planning steps",
        Key::Exploration => match &setting.value {
            SettingValue::NamedSchedule(word, _) if word.value == "epsilon-greedy" => "epsilon",
            SettingValue::NamedSchedule(word, _) if word.value == "softmax" => "temperature",
            _ => return None,
        },
        _ => return None,
    })
}

/// The values of a sweep with the span each point's diagnostics point at.
fn values(
    cx: &mut Checker,
    values: &SweepValues,
    span: crate::ast::Span,
) -> Option<Vec<(f64, crate::ast::Span)>> {
    match values {
        SweepValues::List(items) => {
            let mut out: Vec<(f64, crate::ast::Span)> = Vec::with_capacity(items.len());
            for item in items {
                let value = item.value.0;
                if out.iter().any(|&(v, _)| same_value(v, value)) {
                    cx.report(SweepError::DuplicateValue { value }, item.span);
                    return None;
                }
                out.push((value, item.span));
            }
            if out.len() as u64 > MAX_SWEEP_POINTS {
                let points = out.len() as u64;
                cx.report(SweepError::TooManyPoints { points }, span);
                return None;
            }
            Some(out)
        }
        SweepValues::Range { from, to, by } => {
            let texts = [&from.value.1, &to.value.1, &by.value.1];
            let range = range(from.value.0, to.value.0, by.value.0, decimals(&texts));
            match range {
                Ok(points) => Some(points.into_iter().map(|v| (v, span)).collect()),
                Err(e) => {
                    let at = match e {
                        SweepError::StepNotPositive { .. } => by.span,
                        SweepError::DoesNotDivide { .. } | SweepError::Backwards { .. } => to.span,
                        _ => span,
                    };
                    cx.report(e, at);
                    None
                }
            }
        }
    }
}

/// The decimals the points of a range are rounded to: the most any of its numbers is
/// written with; `None` when one has an exponent or is a fraction.
fn decimals(texts: &[&String]) -> Option<i32> {
    let mut most = 0;
    for t in texts {
        if t.contains(['e', 'E', '/']) {
            return None;
        }
        let d = t.split_once('.').map_or(0, |(_, frac)| frac.len());
        most = most.max(i32::try_from(d).ok()?);
    }
    Some(most)
}

/// `from to to by by`, both ends included, each point rounded to `decimals`.
fn range(from: f64, to: f64, by: f64, decimals: Option<i32>) -> Result<Vec<f64>, SweepError> {
    if by.is_nan() || by <= 0.0 || !by.is_finite() {
        return Err(SweepError::StepNotPositive { by });
    }
    if to < from {
        return Err(SweepError::Backwards { from, to });
    }
    let steps = (to - from) / by;
    let n = steps.round();
    if n + 1.0 > MAX_SWEEP_POINTS as f64 {
        // A count this large is not exact in any case; say how many there would be.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let points = (n as u64).saturating_add(1);
        return Err(SweepError::TooManyPoints { points });
    }
    let round = |x: f64| match decimals {
        Some(d) if d <= 15 => {
            let scale = 10f64.powi(d);
            (x * scale).round() / scale
        }
        _ => x,
    };
    if (steps - n).abs() > 1e-9 * steps.abs().max(1.0) {
        let last = round(from + steps.floor() * by);
        return Err(SweepError::DoesNotDivide { to, by, last });
    }
    // `n` is at most MAX_SWEEP_POINTS, checked above.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = n as u64;
    Ok((0..=n).map(|i| round(from + i as f64 * by)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_range_has_both_ends_and_no_float_drift() {
        let points = range(0.1, 1.0, 0.1, Some(1)).unwrap();
        assert_eq!(
            points,
            vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
        );
        // Unrounded, the third point would be 0.30000000000000004.
        assert_ne!(0.1 + 2.0 * 0.1, 0.3);
        assert_eq!(range(1.0, 1.0, 0.5, Some(1)).unwrap(), vec![1.0]);
        assert_eq!(
            range(2.0, 8.0, 2.0, Some(0)).unwrap(),
            vec![2.0, 4.0, 6.0, 8.0]
        );
        assert_eq!(
            range(0.05, 0.2, 0.05, Some(2)).unwrap(),
            vec![0.05, 0.1, 0.15, 0.2]
        );
    }

    #[test]
    fn a_step_that_does_not_divide_says_where_it_ends() {
        assert_eq!(
            range(0.1, 1.0, 0.2, Some(1)),
            Err(SweepError::DoesNotDivide {
                to: 1.0,
                by: 0.2,
                last: 0.9
            })
        );
        assert_eq!(
            range(0.1, 1.0, 0.0, Some(1)),
            Err(SweepError::StepNotPositive { by: 0.0 })
        );
        assert_eq!(
            range(0.1, 1.0, -0.1, Some(1)),
            Err(SweepError::StepNotPositive { by: -0.1 })
        );
        assert_eq!(
            range(1.0, 0.1, 0.1, Some(1)),
            Err(SweepError::Backwards { from: 1.0, to: 0.1 })
        );
        assert_eq!(
            range(0.0, 1.0, 0.0001, Some(4)),
            Err(SweepError::TooManyPoints { points: 10_001 })
        );
        assert_eq!(range(0.0, 999.0, 1.0, Some(0)).unwrap().len(), 1000);
    }

    #[test]
    fn decimals_come_from_the_text() {
        let t = |s: &[&str]| {
            decimals(
                &s.iter()
                    .map(|x| (*x).to_owned())
                    .collect::<Vec<_>>()
                    .iter()
                    .collect::<Vec<_>>(),
            )
        };
        assert_eq!(t(&["0.1", "1.0", "0.05"]), Some(2));
        assert_eq!(t(&["1", "10", "1"]), Some(0));
        assert_eq!(t(&["1e-3", "1", "1"]), None);
    }
}
