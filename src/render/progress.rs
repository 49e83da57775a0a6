//! The progress bar of `rlscript run`, `test` and `plot` on stderr: one bar over every run
//! of every learner, drawn by a watcher thread from [`Progress`]'s counters (training
//! itself prints nothing). It appears only once training has lasted [`DELAY`], so quick
//! runs stay silent.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::Loaded;
use crate::learn::Parallelism;
use crate::overrides::Overrides;
use crate::report::{PartialReport, Partition, Progress, TrainOptions, Training};

/// Train every learner of `loaded` ([`Loaded::train`]), with the bar when `show`.
pub fn train(show: bool, loaded: &Loaded, parallelism: Parallelism) -> Training {
    let progress = Progress::default();
    let names: Vec<String> = loaded
        .scenario
        .learners
        .iter()
        .map(|l| l.name.clone())
        .collect();
    with_bar(
        show,
        Progress::total_episodes(loaded),
        &names,
        &progress,
        || {
            loaded.train(&TrainOptions {
                parallelism,
                progress: Some(&progress),
            })
        },
    )
}

/// Train the learners of `partition` ([`Loaded::train_partition`]), with the bar when
/// `show`; `overrides` is recorded in the part.
pub fn train_partition(
    show: bool,
    loaded: &Loaded,
    parallelism: Parallelism,
    partition: Partition,
    overrides: Overrides,
) -> PartialReport {
    let progress = Progress::default();
    let held = |i: &usize| partition.holds(*i);
    let learners = &loaded.scenario.learners;
    let names: Vec<String> = (0..learners.len())
        .filter(held)
        .map(|i| learners[i].name.clone())
        .collect();
    let total = (0..learners.len())
        .filter(held)
        .map(|i| {
            learners[i]
                .max_episodes
                .saturating_mul(u64::from(learners[i].runs.max(1)))
        })
        .fold(0, u64::saturating_add);
    let options = TrainOptions {
        parallelism,
        progress: Some(&progress),
    };
    with_bar(show, total, &names, &progress, || {
        loaded.train_partition(partition, &options, overrides)
    })
}

/// Training shorter than this shows no bar.
pub const DELAY: Duration = Duration::from_secs(1);
const POLL: Duration = Duration::from_millis(50);

/// Run `work` (which updates `progress`); while it runs, draw a bar on stderr when `show`.
/// `total` is the most episodes `work` can count; `names` the learners in training order.
pub fn with_bar<T: Send>(
    show: bool,
    total: u64,
    names: &[String],
    progress: &Progress,
    work: impl FnOnce() -> T + Send,
) -> T {
    if !show {
        return work();
    }
    let finished = AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| watch(total, names, progress, &finished));
        let out = work();
        finished.store(true, Ordering::Release);
        out
    })
}

fn watch(total: u64, names: &[String], progress: &Progress, finished: &AtomicBool) {
    let started = Instant::now();
    let mut bar: Option<ProgressBar> = None;
    while !finished.load(Ordering::Acquire) {
        std::thread::sleep(POLL);
        if started.elapsed() < DELAY {
            continue;
        }
        let bar = bar.get_or_insert_with(|| {
            let style = ProgressStyle::with_template(
                "{msg:>16} [{bar:32}] {pos}/{len} episodes, {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
                .with_style(style)
                .with_elapsed(started.elapsed())
        });
        let learner = progress.learners_done.load(Ordering::Relaxed);
        if let Some(name) = names.get(learner) {
            bar.set_message(name.clone());
        }
        bar.set_position(progress.episodes_done.load(Ordering::Relaxed).min(total));
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
}
