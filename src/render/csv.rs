//! The averaged learning curves as CSV (`rlscript run --curve-csv FILE`, documented in
//! `docs/json.md`): `episode,<learner>_return_mean,<learner>_return_sd,
//! <learner>_success_rate,<learner>_episode_length,...`, one row per training episode
//! (the mean and sample sd of its return, the share of runs whose episode reached a goal,
//! and its mean length in steps, over the runs that have it: [`crate::learn::Curves`]),
//! numbers in full precision, an empty cell where a learner has no such episode or the
//! value is not finite. With `--per-run` each learner's columns are
//! followed by one per run, `<learner>_run<k>_return` (`k` from 1): that run's return.
//! A predicting learner has one more column after its length, `<learner>_rms_error`: the
//! mean over runs of the RMS error of its values against the policy's exact values.

use std::fmt::Write;

use crate::render::number::literal;
use crate::report::RunReport;

/// The CSV text, header included.
#[must_use]
pub fn curves_csv(report: &RunReport) -> String {
    curves_csv_with(report, false)
}

/// The CSV text, with each run's return per episode when `per_run`.
#[must_use]
pub fn curves_csv_with(report: &RunReport, per_run: bool) -> String {
    let mut out = String::from("episode");
    for l in &report.training.learners {
        let _ = write!(
            out,
            ",{0}_return_mean,{0}_return_sd,{0}_success_rate,{0}_episode_length",
            l.name
        );
        if l.result.prediction.is_some() {
            let _ = write!(out, ",{}_rms_error", l.name);
        }
        if per_run {
            for k in 1..=l.result.runs.len() {
                let _ = write!(out, ",{}_run{k}_return", l.name);
            }
        }
    }
    out.push('\n');
    let rows = report
        .training
        .learners
        .iter()
        .map(|l| l.result.curves.return_mean.len())
        .max()
        .unwrap_or(0);
    let cell = |xs: &[f64], e: usize| {
        xs.get(e)
            .filter(|x| x.is_finite())
            .map_or(String::new(), |&x| literal(x))
    };
    for e in 0..rows {
        let _ = write!(out, "{}", e + 1);
        for l in &report.training.learners {
            let c = &l.result.curves;
            let _ = write!(
                out,
                ",{},{},{},{}",
                cell(&c.return_mean, e),
                cell(&c.return_sd, e),
                cell(&c.success_rate, e),
                cell(&c.length_mean, e)
            );
            if let Some(p) = &l.result.prediction {
                let _ = write!(out, ",{}", cell(&p.rms_error, e));
            }
            if per_run {
                for run in &l.result.runs {
                    let ret = run.episodes.get(e).map(|ep| ep.ret);
                    let text = ret.filter(|x| x.is_finite()).map_or(String::new(), literal);
                    let _ = write!(out, ",{text}");
                }
            }
        }
        out.push('\n');
    }
    out
}

/// The cumulative reward over steps (`docs/json.md`): a `step` column, then per learner
/// stopped `until N steps` the mean over runs of the reward collected up to that step;
/// one row per step that is a point of some learner's curve, the cell left empty where it
/// is not that learner's (or no run reached it). Step 0, where every total is 0, first.
#[must_use]
pub fn cumulative_csv(report: &RunReport) -> String {
    let learners: Vec<_> = report
        .training
        .learners
        .iter()
        .filter(|l| l.result.cumulative.every != 0)
        .collect();
    let mut out = String::from("step");
    for l in &learners {
        let _ = write!(out, ",{}_cumulative_reward", l.name);
    }
    out.push('\n');
    let mut steps = std::collections::BTreeSet::new();
    steps.insert(0u64);
    for l in &learners {
        let c = &l.result.cumulative;
        steps.extend((1..=c.mean.len() as u64).map(|k| k * c.every));
    }
    for step in steps {
        let _ = write!(out, "{step}");
        for l in &learners {
            let cell = l.result.cumulative.at(step).filter(|x| x.is_finite());
            let _ = write!(out, ",{}", cell.map_or(String::new(), literal));
        }
        out.push('\n');
    }
    out
}
