//! Writing the pictures of a run to a directory: a [`RunReport`] and its scenario in,
//! SVG files out (drawn by [`crate::render::svg`]).
//!
//! The files are `curves.svg` (every learner's learning curve), `<learner>.svg` per
//! learner and `optimal.svg` (the value-iteration optimum). Learner names are letters,
//! digits, `-` and `_`, so they are safe file names; `optimal` is reserved by the
//! checker, and a learner named `curves` is written to `learner-curves.svg` so it
//! cannot overwrite the chart. Each file is written with [`crate::update::write_atomically`]
//! (a temporary name in the same directory, then a rename), so a reader never sees half a
//! picture.

use std::path::{Path, PathBuf};

use crate::Loaded;
use crate::render::svg::{self, SvgError};
use crate::report::RunReport;

/// Why the pictures could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("`{0}` exists and is not a directory")]
    NotADirectory(String),
    #[error("cannot write `{path}`: {error}")]
    Io { path: String, error: std::io::Error },
    #[error(transparent)]
    Draw(#[from] SvgError),
}

/// Make sure `dir` is a directory, creating it (and its parents) when it is missing.
/// Called before training so a bad directory is reported before the work is done.
///
/// # Errors
/// [`PlotError::NotADirectory`] when `dir` is a file; [`PlotError::Io`] when it cannot be
/// created.
pub fn prepare(dir: &Path) -> Result<(), PlotError> {
    if dir.exists() && !dir.is_dir() {
        return Err(PlotError::NotADirectory(dir.display().to_string()));
    }
    std::fs::create_dir_all(dir).map_err(|error| PlotError::Io {
        path: dir.display().to_string(),
        error,
    })
}

/// The pictures of a run as `(file name, SVG text)`, in the order they are written:
/// the curves (only when a learner ran an episode), the learners in declaration order,
/// the optimum.
///
/// # Errors
/// When a picture cannot be drawn.
pub fn pictures(loaded: &Loaded, report: &RunReport) -> Result<Vec<(String, String)>, SvgError> {
    let (scenario, mdp) = (&loaded.scenario, &loaded.mdp);
    let mut out = Vec::new();
    if report
        .learners
        .iter()
        .any(|l| !l.result.curves.return_mean.is_empty())
    {
        out.push((
            String::from("curves.svg"),
            svg::curves_svg(report, scenario)?,
        ));
    }
    for lr in &report.learners {
        out.push((file_name(&lr.name), svg::learner_svg(scenario, mdp, lr)?));
    }
    out.push((
        String::from("optimal.svg"),
        svg::optimal_svg(scenario, mdp, report)?,
    ));
    Ok(out)
}

/// The file of a learner's picture.
#[must_use]
pub fn file_name(learner: &str) -> String {
    if learner == "curves" {
        format!("learner-{learner}.svg")
    } else {
        format!("{learner}.svg")
    }
}

/// Draw every picture of the run and write it into `dir` (created when missing); the
/// paths written, in order.
///
/// # Errors
/// As [`prepare`], and [`PlotError::Io`] when a file cannot be written.
pub fn write(dir: &Path, loaded: &Loaded, report: &RunReport) -> Result<Vec<PathBuf>, PlotError> {
    prepare(dir)?;
    let mut written = Vec::new();
    for (name, text) in pictures(loaded, report)? {
        let path = dir.join(&name);
        crate::update::write_atomically(&path, text.as_bytes()).map_err(|error| PlotError::Io {
            path: path.display().to_string(),
            error,
        })?;
        written.push(path);
    }
    Ok(written)
}
