//! What the fuzz targets do, shared by the libFuzzer binaries.
//!
//! `load`: arbitrary bytes through parse, check, compile and the lints, then every
//! renderer of diagnostics and scenarios. `run`: the same, then a bounded run: value
//! iteration, each learner cut to a few short episodes, the expectations, the report
//! and the `--update` rewrites. `render`: a scenario blown up with a long run of one
//! character (long lines, long symbols, long strings), through the renderers of
//! diagnostics and `show`, whose output must stay bounded and free of control characters.
//! Limits are small so that one input takes milliseconds.

use rlscript::internal::diagnostic::Style;
use rlscript::internal::learn::Parallelism;
use rlscript::{LoadError, Loaded, Limits};

/// Small limits: a fuzz input must not allocate a big grid or train for long.
pub fn limits() -> Limits {
    Limits {
        max_cells: 4_096,
        max_steps: 1_000_000_000,
        max_episodes: 1_000_000,
        max_sweeps: 2_000,
        max_input_bytes: rlscript::internal::limits::DEFAULT_MAX_INPUT_BYTES,
        max_state_sweeps: 10_000_000,
        max_memory: 256_000_000,
    }
}

/// Load and render; the loaded scenario when it is valid.
pub fn load(data: &[u8]) -> Option<Loaded> {
    match rlscript::load_bytes(data, "fuzz.rlgrid", limits()) {
        Ok(loaded) => {
            let _ = loaded.warnings.render(Style::Plain);
            let _ = rlscript::internal::render::show::show(&loaded.scenario);
            let _ = rlscript::internal::render::export::export_json(&loaded.scenario, &loaded.mdp);
            Some(loaded)
        }
        Err(LoadError::Invalid(d)) => {
            assert!(d.has_errors(), "an invalid file without an error");
            let _ = d.render(Style::Plain);
            None
        }
        Err(_) => unreachable!("no I/O from bytes"),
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
    let report = loaded.run(&rlscript::internal::report::TrainOptions::new(Parallelism::Serial));
    let source = loaded.warnings.source.clone();
    let _ = rlscript::internal::render::text::run_report(&loaded.scenario, &loaded.mdp, &source, &report);
    let rewrites = rlscript::internal::update::plan(&source, &loaded, &report, &report.expectations);
    let _ = rlscript::internal::update::apply(&source, &rewrites);
}

/// The characters a long run may be made of: blanks, a symbol, an escape, a wide one.
const FILLERS: [char; 8] = [' ', 'x', '\\', '.', '\t', 'é', '\u{1b}', '"'];

/// The source a `render` input stands for: bytes 0-2 give a length (up to 200,000), byte 3
/// a filler character, and every `@` of the rest becomes that many fillers.
pub fn blown_up(data: &[u8]) -> Option<String> {
    let [a, b, c, f, rest @ ..] = data else {
        return None;
    };
    let n = (usize::from(*a) << 16 | usize::from(*b) << 8 | usize::from(*c)) % 200_001;
    let run: String = std::iter::repeat_n(FILLERS[usize::from(*f) % FILLERS.len()], n).collect();
    let text = String::from_utf8_lossy(rest);
    Some(if text.contains('@') {
        text.replace('@', &run)
    } else {
        run + &text
    })
}

/// Render the diagnostics (both styles) and `show` of a blown-up source, and check that
/// what a terminal would get is bounded and has no control character but tabs and line
/// ends (colour codes aside).
pub fn render(data: &[u8]) {
    let Some(source) = blown_up(data) else { return };
    let shown = match rlscript::load_str(&source, "fuzz.rlgrid", limits()) {
        Ok(loaded) => {
            let show = rlscript::internal::render::show::show(&loaded.scenario);
            assert_no_control(&show);
            let _ = loaded.warnings.render(Style::Color);
            loaded.warnings.render(Style::Plain)
        }
        Err(LoadError::Invalid(d)) => {
            let _ = d.render(Style::Color);
            d.render(Style::Plain)
        }
        Err(_) => unreachable!("no I/O from text"),
    };
    assert_no_control(&shown);
    assert!(shown.len() < 1 << 20, "{} bytes of diagnostics", shown.len());
    for line in shown.lines() {
        assert!(line.chars().count() < 1_000, "a line of {} characters", line.len());
    }
}

fn assert_no_control(text: &str) {
    let bad = text.chars().find(|&c| c.is_control() && c != '\n' && c != '\t');
    assert!(bad.is_none(), "{bad:?} in the output");
}
