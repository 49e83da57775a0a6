//! The averaged learning curves as CSV (`rlscript run --curve-csv FILE`, documented in
//! `docs/json.md`): `episode,<learner>_return_mean,<learner>_return_sd,...`, one row per
//! training episode, numbers in full precision, an empty cell where a learner has no such
//! episode or the value is not finite.

use std::fmt::Write;

use crate::render::describe::literal;
use crate::report::RunReport;

/// The CSV text, header included.
#[must_use]
pub fn curves_csv(report: &RunReport) -> String {
    let mut out = String::from("episode");
    for l in &report.learners {
        let _ = write!(out, ",{0}_return_mean,{0}_return_sd", l.name);
    }
    out.push('\n');
    let rows = report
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
        for l in &report.learners {
            let c = &l.result.curves;
            let _ = write!(
                out,
                ",{},{}",
                cell(&c.return_mean, e),
                cell(&c.return_sd, e)
            );
        }
        out.push('\n');
    }
    out
}
