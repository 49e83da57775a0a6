//! What the fuzz targets do, shared by the libFuzzer binaries.
//!
//! `load`: arbitrary bytes through parse, check, compile and the lints, then every
//! renderer of diagnostics and scenarios. `run`: the same, then a bounded run: value
//! iteration, each learner cut to a few short episodes, the expectations, the report
//! and the `--update` rewrites. Limits are small so that one input takes milliseconds.

use rlscript::diagnostic::Style;
use rlscript::learn::Parallelism;
use rlscript::{LoadError, Loaded, Limits};

/// Small limits: a fuzz input must not allocate a big grid or train for long.
pub fn limits() -> Limits {
    Limits {
        max_cells: 4_096,
        max_steps: 1_000_000_000,
        max_episodes: 1_000_000,
        max_sweeps: 2_000,
        max_state_sweeps: 10_000_000,
        max_memory: 256_000_000,
    }
}

/// Load and render; the loaded scenario when it is valid.
pub fn load(data: &[u8]) -> Option<Loaded> {
    match rlscript::load_bytes(data, "fuzz.rlgrid", limits()) {
        Ok(loaded) => {
            let _ = loaded.warnings.render(Style::Plain);
            let _ = rlscript::render::show::show(&loaded.scenario);
            let _ = rlscript::render::export::export_json(&loaded.scenario, &loaded.mdp);
            Some(loaded)
        }
        Err(LoadError::Invalid(d)) => {
            assert!(d.has_errors(), "an invalid file without an error");
            let _ = d.render(Style::Plain);
            None
        }
        Err(LoadError::Io { .. }) => unreachable!("no I/O from bytes"),
    }
}

/// Load, then run for a bounded number of steps.
pub fn run(data: &[u8]) {
    let Some(mut loaded) = load(data) else { return };
    let limit = loaded.mdp.episode_limit.unwrap_or(200).min(200);
    loaded.mdp.episode_limit = Some(limit);
    loaded.scenario.episode_limit = Some(limit);
    for learner in &mut loaded.scenario.learners {
        learner.runs = learner.runs.min(2);
        learner.max_episodes = learner.max_episodes.min(20);
    }
    let report = rlscript::report::run(&loaded, "fuzz.rlgrid", Parallelism::Serial);
    let source = loaded.warnings.source.clone();
    let _ = rlscript::render::text::run_report(&loaded.scenario, &loaded.mdp, &source, &report);
    let rewrites = rlscript::update::plan(&source, &loaded, &report, &report.expectations);
    let _ = rlscript::update::apply(&source, &rewrites);
}
