//! The averaged learning curves as CSV (`rlscript run --curve-csv FILE`, documented in
//! `docs/json.md`): `episode,<learner>_return_mean,<learner>_return_sd,
//! <learner>_success_rate,<learner>_episode_length,...`, one row per training episode
//! (the mean and sample sd of its return, the share of runs whose episode reached a goal,
//! and its mean length in steps, over the runs that have it: [`crate::learn::Curves`]),
//! numbers in full precision, an empty cell where a learner has no such episode or the
//! value is not finite. With `--per-run` each learner's columns are
//! followed by one per run, `<learner>_run<k>_return` (`k` from 1): that run's return.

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
