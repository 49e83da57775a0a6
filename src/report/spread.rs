//! Figures over runs: each run's greedy policy has its exact figures, and a learner
//! reports their mean, sample standard deviation, minimum and maximum.

use super::RunEvaluation;
use crate::plan::Evaluation;

/// A figure over runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The mean of the runs' figures, kept within `min..=max` (so that a bound every run
    /// meets, the mean meets too, whatever the rounding of the sum).
    pub mean: f64,
    /// Sample standard deviation (divisor `n - 1`); 0 for one run.
    pub sd: f64,
    /// The smallest of the runs' figures.
    pub min: f64,
    /// The largest of the runs' figures.
    pub max: f64,
}

impl Spread {
    /// The spread of `values`, summed in order; `None` when a value is missing (the
    /// figure is undefined in that run), when there is none, or when the values have no
    /// mean (NaN, or both infinities). Never NaN: an infinite value among finite ones
    /// gives an infinite standard deviation.
    #[must_use]
    pub fn of(values: impl IntoIterator<Item = Option<f64>>) -> Option<Spread> {
        let values: Option<Vec<f64>> = values.into_iter().collect();
        let values = values.filter(|v| !v.is_empty())?;
        // runs are counted in u32
        let n = values.len() as f64;
        let sum: f64 = values.iter().sum();
        if sum.is_nan() {
            return None;
        }
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = (sum / n).max(min).min(max);
        let sd = if min == max {
            0.0
        } else {
            let squares: f64 = values.iter().map(|x| (x - mean) * (x - mean)).sum();
            let sd = (squares / (n - 1.0)).sqrt();
            if sd.is_nan() { f64::INFINITY } else { sd }
        };
        Some(Spread { mean, sd, min, max })
    }
}

/// A learner's figures over its runs: `None` where the figure is undefined in some run
/// (a policy that may never end an episode).
/// The figures of a learner's runs: the mean, spread and extremes of each, over the runs that have it.
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// Probability of reaching a goal in an episode ([`Evaluation::success_in_episode`]).
    pub success: Option<Spread>,
    /// The expected return of an episode ([`Evaluation::return_in_episode`]).
    pub expected_return: Option<Spread>,
    /// The expected length of an episode ([`episode_length`]).
    pub expected_length: Option<Spread>,
    /// The optimum's expected return minus the run's ([`RunEvaluation::gap`]).
    pub gap: Option<Spread>,
}

impl Figures {
    /// The figures of `runs`.
    #[must_use]
    pub fn of(runs: &[RunEvaluation]) -> Figures {
        let each = |f: &dyn Fn(&RunEvaluation) -> Option<f64>| Spread::of(runs.iter().map(f));
        Figures {
            success: each(&|r| Some(r.evaluation.success_in_episode())),
            expected_return: each(&|r| r.evaluation.return_in_episode()),
            expected_length: each(&|r| episode_length(&r.evaluation)),
            gap: each(&|r| r.gap),
        }
    }
}

/// The expected length of an episode as the model runs it: within the episode limit
/// when there is one; `None` when it is infinite.
#[must_use]
pub fn episode_length(e: &Evaluation) -> Option<f64> {
    match &e.within_limit {
        Some(h) => Some(h.expected_length),
        None => e.expected_length,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_stays_within_the_runs() {
        // Summed in order, seven 0.1s make 0.7, and 0.7 / 7 is 0.09999999999999999.
        let s = Spread::of([Some(0.1); 7]).expect("seven values");
        assert_eq!(s.mean.to_bits(), 0.1f64.to_bits(), "{}", s.mean);
        assert!(s.sd.abs() < 1e-15);
        let s = Spread::of([Some(1.0), Some(3.0)]).expect("two values");
        assert_eq!((s.mean, s.min, s.max), (2.0, 1.0, 3.0));
        assert!((s.sd - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn infinities_give_no_nan() {
        let inf = f64::INFINITY;
        let s = Spread::of([Some(inf), Some(inf)]).expect("defined");
        assert_eq!((s.mean, s.sd), (inf, 0.0));
        let s = Spread::of([Some(1.0), Some(inf)]).expect("defined");
        assert_eq!((s.mean, s.sd, s.min, s.max), (inf, inf, 1.0, inf));
        assert_eq!(Spread::of([Some(-inf), Some(inf)]), None);
        assert_eq!(Spread::of([Some(f64::NAN)]), None);
    }

    #[test]
    fn one_undefined_run_leaves_the_figure_undefined() {
        assert_eq!(Spread::of([Some(1.0), None]), None);
        assert_eq!(Spread::of([]), None);
    }
}
