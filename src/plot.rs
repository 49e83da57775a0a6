//! Writing the pictures of a run to a directory: a [`RunReport`] and its scenario in,
//! SVG files out (drawn by [`crate::render::svg`]).
//!
//! The files are `curves.svg` (every learner's learning curve), `cumulative.svg` (the
//! cumulative reward over steps), `optimal-action.svg` (a `states` file's % optimal
//! action), `sweep-SETTING.svg` per swept setting, `<learner>.svg` per learner and
//! `optimal.svg` (the value-iteration optimum). Learner names are letters, digits, `-`
//! and `_`, so they are safe file names; `optimal` is reserved by the checker, and a
//! learner named like a chart (`curves`, `sweep-x`, in any case) is written to
//! `learner-curves.svg` so it cannot overwrite the chart. Two pictures whose names differ only in case would be
//! one file on a case-insensitive file system: [`prepare`] refuses them before training,
//! with every other reason a picture could not be written. Each file is written with
//! [`crate::files::write_atomically`], so a reader never sees half a picture.

use std::path::{Path, PathBuf};

use crate::Loaded;
use crate::diagnostic::Style;
use crate::files::{self, FileError, shown};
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
    File(#[from] FileError),
    #[error(transparent)]
    Draw(#[from] SvgError),
}

impl PlotError {
    /// As the command line prints it.
    #[must_use]
    pub fn render(&self, style: Style) -> String {
        match self {
            PlotError::File(e) => e.render(style),
            other => format!("error: {other}\n"),
        }
    }
}

/// Make sure `dir` is a directory, creating it (and its parents) when it is missing, and
/// that every picture can be written there without overwriting another or `scenario`.
/// Called before training so a bad directory is reported before the work is done.
///
/// # Errors
/// [`PlotError::NotADirectory`] when `dir` is a file; [`PlotError::Io`] when it cannot be
/// created; [`PlotError::File`] when two pictures would share a file, or one cannot be
/// written.
pub fn prepare(dir: &Path, loaded: &Loaded, scenario: &Path) -> Result<(), PlotError> {
    make_dir(dir)?;
    let names = file_names(loaded);
    for (i, (file, owner)) in names.iter().enumerate() {
        if let Some((earlier, first)) = names[..i]
            .iter()
            .find(|(earlier, _)| earlier.eq_ignore_ascii_case(file))
        {
            return Err(PlotError::File(FileError::collision(
                first.clone(),
                owner.clone(),
                earlier,
                file,
                "rename one of the learners",
            )));
        }
        files::prepare(&dir.join(file), Some(scenario))?;
    }
    Ok(())
}

/// Refuse another output of the run (`what` it is, at `path`) that is one of the pictures.
///
/// # Errors
/// [`PlotError::File`] with the collision.
pub fn refuse_overlap(
    dir: &Path,
    loaded: &Loaded,
    path: &Path,
    what: &str,
) -> Result<(), PlotError> {
    match file_names(loaded)
        .into_iter()
        .find(|(file, _)| files::same_place(&dir.join(file), path))
    {
        Some((file, owner)) => Err(PlotError::File(FileError::collision(
            what.to_owned(),
            owner,
            &shown(path),
            &shown(&dir.join(file)),
            "write it elsewhere, or under another name",
        ))),
        None => Ok(()),
    }
}

fn make_dir(dir: &Path) -> Result<(), PlotError> {
    if dir.exists() && !dir.is_dir() {
        return Err(PlotError::NotADirectory(shown(dir)));
    }
    std::fs::create_dir_all(dir).map_err(|error| PlotError::Io {
        path: shown(dir),
        error,
    })
}

/// Every file a run may write, with what it draws in words: the chart, the learners, the
/// optimum.
fn file_names(loaded: &Loaded) -> Vec<(String, String)> {
    let chart = (
        String::from("curves.svg"),
        String::from("the learning curves"),
    );
    let learners = loaded
        .scenario
        .learners
        .iter()
        .map(|l| (file_name(&l.name), format!("learner `{}`", l.name)));
    let optimum = (String::from("optimal.svg"), String::from("the optimum"));
    let mut charts = vec![(
        String::from("cumulative.svg"),
        String::from("the cumulative reward"),
    )];
    if loaded.scenario.explicit.is_some() {
        charts.push((
            String::from(OPTIMAL_ACTION),
            String::from("the % optimal action"),
        ));
    }
    for sweep in loaded.scenario.sweeps() {
        let what = format!("the sweep of `{}`", sweep.setting);
        charts.push((sweep_file_name(sweep.setting), what));
    }
    charts.dedup_by(|a, b| a.0 == b.0);
    std::iter::once(chart)
        .chain(charts)
        .chain(learners)
        .chain(std::iter::once(optimum))
        .collect()
}

/// The % optimal action chart, drawn for a `states` file (a bandit's Figure 2.2).
const OPTIMAL_ACTION: &str = "optimal-action.svg";

/// The chart of the sweeps of `setting`: `sweep-step-size.svg`.
fn sweep_file_name(setting: &str) -> String {
    format!("sweep-{}.svg", setting.replace(' ', "-"))
}

/// The pictures of a run as `(file name, SVG text)`, in the order they are written:
/// the curves (only when a learner ran an episode), the cumulative reward (only when a
/// learner stopped `until N steps` noted it), the % optimal action (a `states` file whose
/// learners chose actions), one chart per swept setting, the learners in declaration
/// order, the optimum.
///
/// # Errors
/// When a picture cannot be drawn.
pub fn pictures(loaded: &Loaded, report: &RunReport) -> Result<Vec<(String, String)>, SvgError> {
    let (scenario, mdp) = (&loaded.scenario, &loaded.mdp);
    let mut out = Vec::new();
    if report
        .training
        .learners
        .iter()
        .any(|l| !l.result.curves.return_mean.is_empty())
    {
        out.push((
            String::from("curves.svg"),
            svg::curves_svg(report, scenario)?,
        ));
    }
    if let Some(chart) = svg::cumulative_svg(report, scenario)? {
        out.push((String::from("cumulative.svg"), chart));
    }
    if scenario.explicit.is_some() {
        if let Some(chart) = svg::optimal_action_svg(report, scenario, mdp)? {
            out.push((String::from(OPTIMAL_ACTION), chart));
        }
    }
    for table in crate::report::sweep_tables(scenario, &report.training) {
        let file = sweep_file_name(table.setting);
        // Two tables of one setting (swept over different values) share its file name:
        // the first is drawn.
        if !out.iter().any(|(name, _)| *name == file) {
            out.push((file, svg::sweep_svg(&table, scenario)?));
        }
    }
    for lr in &report.training.learners {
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
    let lower = learner.to_ascii_lowercase();
    let chart = ["curves", "cumulative", "optimal-action"].contains(&lower.as_str());
    if chart || lower.starts_with("sweep-") {
        format!("learner-{learner}.svg")
    } else {
        format!("{learner}.svg")
    }
}

/// Draw every picture of the run and write it into `dir` (created when missing; call
/// [`prepare`] before training for its checks); the paths written, in order.
///
/// # Errors
/// [`PlotError::Io`] when `dir` cannot be made, [`PlotError::File`] when a file cannot be
/// written.
pub fn write(dir: &Path, loaded: &Loaded, report: &RunReport) -> Result<Vec<PathBuf>, PlotError> {
    make_dir(dir)?;
    let mut written = Vec::new();
    for (name, text) in pictures(loaded, report)? {
        let path = dir.join(&name);
        files::write_atomically(&path, text.as_bytes(), None)?;
        written.push(path);
    }
    Ok(written)
}

/// The pictures of `rlscript watch --plot DIR` for `learner`: the animated greedy path
/// over training, and the value map of the run's final table with its greedy path.
fn watch_file_names(learner: &str) -> [String; 2] {
    [format!("{learner}-training.svg"), file_name(learner)]
}

/// As [`prepare`], for the pictures of `rlscript watch --plot DIR`.
///
/// # Errors
/// As [`prepare`].
pub fn prepare_watch(dir: &Path, learner: &str, scenario: &Path) -> Result<(), PlotError> {
    make_dir(dir)?;
    for file in watch_file_names(learner) {
        files::prepare(&dir.join(file), Some(scenario))?;
    }
    Ok(())
}

/// Draw the pictures of a watched run and write them into `dir` (call [`prepare_watch`]
/// before training); the paths written, in order.
///
/// # Errors
/// As [`write`].
pub fn write_watch(
    dir: &Path,
    loaded: &Loaded,
    watched: &crate::watch::Watched,
) -> Result<Vec<PathBuf>, PlotError> {
    make_dir(dir)?;
    let (scenario, mdp) = (&loaded.scenario, &loaded.mdp);
    let [animated, map] = watch_file_names(&watched.learner);
    let mut pictures = vec![(animated, svg::animation_svg(scenario, mdp, watched))];
    if let Some(last) = watched.frames.last() {
        let subject = format!("{} after {} episodes", watched.learner, last.episode);
        let picture = svg::grid_svg(scenario, mdp, &subject, &last.policy, &last.v, None)?;
        pictures.push((map, picture));
    }
    let mut written = Vec::new();
    for (name, text) in pictures {
        let path = dir.join(&name);
        files::write_atomically(&path, text.as_bytes(), None)?;
        written.push(path);
    }
    Ok(written)
}
