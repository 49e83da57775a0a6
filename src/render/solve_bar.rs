//! The progress bar of `rlscript solve` on stderr: sweeps (or updates) done and the
//! stopping rule's current change, then that the policy is being evaluated, drawn by a watcher thread from a
//! [`SweepProgress`] that value iteration writes (planning itself prints nothing). As
//! training's bar ([`super::progress`]) it appears only once the solve has lasted
//! [`super::progress::DELAY`], and only where the caller allows it (a terminal).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::number::scientific;
use super::progress::DELAY;
use crate::Loaded;
use crate::plan::SweepProgress;
use crate::report::{SolveError, SolveOptions, Solved};

const POLL: Duration = Duration::from_millis(100);

/// Solve `loaded` ([`Loaded::solve`]), with the bar when `show`.
///
/// # Errors
/// As [`Loaded::solve`].
pub fn solve(show: bool, loaded: &Loaded, options: &SolveOptions) -> Result<Solved, SolveError> {
    if !show {
        return loaded.solve(options);
    }
    let progress = SweepProgress::default();
    let unit = if options.method.counts_updates(options.iterations.is_some()) {
        "updates"
    } else {
        "sweeps"
    };
    let finished = AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| watch(unit, &progress, &finished));
        let out = loaded.solve_observed(options, Some(&progress));
        finished.store(true, Ordering::Release);
        out
    })
}

fn watch(unit: &str, progress: &SweepProgress, finished: &AtomicBool) {
    let started = Instant::now();
    let mut bar: Option<ProgressBar> = None;
    while !finished.load(Ordering::Acquire) {
        std::thread::sleep(POLL);
        if started.elapsed() < DELAY {
            continue;
        }
        let bar = bar.get_or_insert_with(|| {
            let style = ProgressStyle::with_template("{spinner} value iteration: {msg}, {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_spinner());
            ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
                .with_style(style)
                .with_elapsed(started.elapsed())
        });
        let mut message = line(
            unit,
            progress.done.load(Ordering::Relaxed),
            progress.last_change(),
        );
        if progress.swept.load(Ordering::Relaxed) {
            message.push_str(", evaluating the policy");
        }
        bar.set_message(message);
        bar.tick();
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
}

/// The bar's message: `1234 sweeps, change 3.2e-7`.
fn line(unit: &str, done: u64, change: f64) -> String {
    format!("{done} {unit}, change {}", scientific(change, 1))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_line_gives_the_sweeps_and_the_change() {
        assert_eq!(
            super::line("sweeps", 1751, 3.21e-7),
            "1751 sweeps, change 3.2e-7"
        );
    }
}
