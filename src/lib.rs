//! rlscript: a small declarative language for reproducible tabular reinforcement learning.
//!
//! A `.rlgrid` file declares a gridworld, its rewards and dynamics, the learners to train and
//! what should come out of them. The library takes such a file through one pipeline, and
//! this page is its whole public API:
//!
//! | step | entry point | gives |
//! | --- | --- | --- |
//! | load from text or a file | [`load_str`], [`load_bytes`], [`load_path`] | [`Loaded`] or a [`LoadError`] |
//! | check | (part of loading; [`Scenario::from_str`] keeps only the scenario) | [`Scenario`], [`Diagnostics`] |
//! | compile | (part of loading) | [`Mdp`], its [`Outcome`]s of each (s, a) |
//! | solve | [`Loaded::solve`]; [`evaluate_policy`] for any policy | [`Solved`], [`Evaluation`] |
//! | train | [`Loaded::train`] with [`TrainOptions`] | [`Training`] |
//! | evaluate expectations | [`RunReport::new`] (or [`Loaded::run`]: train, then judge) | [`RunReport`] |
//! | render | [`run_text`], [`run_json`], [`solve_text`], [`solve_json`], [`curves_csv`], [`model_json`], [`show_text`] | `String` |
//!
//! Loading never panics on bad input: every mistake of the file is a [`Diagnostic`] at its
//! span, rendered with [`Diagnostics::render`]. Training prints nothing and is reproducible:
//! a seed gives the same result bit for bit on any number of threads. Only the render
//! functions format numbers.
//!
//! # Example
//!
//! The cliff of Sutton & Barto (Example 6.6), from its text: train Q-learning and SARSA,
//! judge the file's expectations, render the report as text and as JSON, and solve.
//!
//! ```
//! use rlscript::{Limits, Parallelism, RunReport, SolveOptions, TrainOptions};
//!
//! let source = std::fs::read_to_string("scenarios/cliff_walking.rlgrid")?;
//! let mut loaded = rlscript::load_str(&source, "cliff_walking.rlgrid", Limits::default())?;
//! // Fewer runs than the file's 50, to keep the example quick; the figures stay exact.
//! for learner in &mut loaded.scenario.learners {
//!     learner.runs = 2;
//! }
//!
//! // Train every learner (the optimum first), then judge the expectations.
//! let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
//! let report = RunReport::new(&loaded, training);
//! assert!(report.passed());
//! let judged = report.expectations.len();
//!
//! // Render: the report of `rlscript run` as text and as JSON.
//! let text = rlscript::run_text(&loaded.scenario, &loaded.mdp, &source, &report);
//! assert!(text.contains(&format!("{judged} passed, 0 failed")));
//! let json: serde_json::Value =
//!     serde_json::from_str(&rlscript::run_json(&loaded.scenario, &loaded.mdp, &source, &report))?;
//! assert_eq!(json["learners"][0]["name"], "q-learning");
//!
//! // Solve: value iteration and the exact evaluation of its greedy policy.
//! let optimum = loaded.solve(&SolveOptions::default())?;
//! assert!(optimum.solution.converged);
//! assert_eq!(optimum.evaluation.return_in_episode(), Some(-13.0));
//! let text = rlscript::solve_text(
//!     &loaded.scenario,
//!     &loaded.mdp,
//!     "cliff_walking.rlgrid",
//!     &optimum.solution,
//!     &optimum.evaluation,
//! );
//! assert!(text.contains("optimal"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A file with mistakes gives every one of them, each at its line and column:
//!
//! ```
//! use rlscript::{Limits, LoadError, Style};
//!
//! let source = "grid {\n  S.G\n}\ntiles {\n  S start\n  . flor\n  G goal\n}\n";
//! let Err(LoadError::Invalid(diagnostics)) = rlscript::load_str(source, "bad.rlgrid", Limits::default())
//! else {
//!     panic!("`flor` is not a tile kind");
//! };
//! assert_eq!(diagnostics.items[0].code, "rlgrid::check::unknown_tile_kind");
//! assert!(diagnostics.render(Style::Plain).contains("did you mean `floor`?"));
//! ```
//!
//! # Cargo features
//!
//! All on by default: `cli` (the `rlscript` binary), `svg` (the SVG pictures) and
//! `parallel` (threads for replicates and large sweeps; results are bit-identical without
//! it). This API needs none of them, and builds for `wasm32-unknown-unknown`.
//!
//! Everything else the crate holds sits in a hidden `internal` module for the binary, the
//! benchmarks, the fuzz targets and the tests: it is not part of the API and may change in
//! any release. `docs/architecture.md` draws the pipeline and names the module of each
//! kind of change; `docs/library.md` walks through these entry points.

#![warn(missing_docs)]

#[doc(hidden)]
mod art;
#[doc(hidden)]
mod ast;
#[doc(hidden)]
mod check;
#[cfg(feature = "cli")]
#[doc(hidden)]
mod cli;
mod diagnostic;
#[doc(hidden)]
mod exact;
mod expect;
#[doc(hidden)]
mod files;
#[doc(hidden)]
mod format;
mod learn;
mod limits;
#[doc(hidden)]
mod lint;
mod load;
#[cfg(feature = "lsp")]
#[doc(hidden)]
mod lsp;
#[doc(hidden)]
mod model;
#[doc(hidden)]
mod overrides;
mod parallel;
#[doc(hidden)]
mod plan;
#[cfg(feature = "svg")]
#[doc(hidden)]
mod plot;
mod render;
mod report;
#[doc(hidden)]
mod rng;
#[doc(hidden)]
mod scenario;
#[doc(hidden)]
mod sim;
#[doc(hidden)]
mod syntax;
#[cfg(feature = "tui")]
#[doc(hidden)]
mod tui;
#[doc(hidden)]
mod update;
#[doc(hidden)]
mod vocab;
// `rlscript watch` (#13): its frames.
#[doc(hidden)]
mod watch;

pub(crate) use load::grid_keyword;

// Load, check and compile.
pub use diagnostic::{Diagnostic, Diagnostics, Severity, Style};
pub use limits::Limits;
pub use load::{LoadError, Loaded, load_bytes, load_path, load_str};
pub use model::{Mdp, Outcome};
pub use scenario::Scenario;

// Solve and evaluate a policy exactly.
pub use plan::{Evaluation, Policy, Solution, evaluate as evaluate_policy};
pub use report::{SolveError, SolveOptions, Solved};

// Train, and judge the expectations.
pub use expect::{ExpectationResult, Observed};
pub use learn::{Parallelism, TrainResult};
pub use report::{
    LearnerReport, Progress, RunEvaluation, RunReport, RunWarning, TrainOptions, Training,
};

// Render: the only functions that format numbers.
pub use render::csv::curves_csv;
pub use render::export::export_json as model_json;
pub use render::json::{run_json, solve_json};
pub use render::show::show as show_text;
pub use render::text::{run_report as run_text, solve_report as solve_text};

/// Unstable: the crate's modules as the `rlscript` binary, the benchmarks, the fuzz targets,
/// the tests and the front-end bindings use them. Not part of the API; anything here may
/// change or go in any release. What a front end needs for good belongs in the crate root.
#[doc(hidden)]
pub mod internal {
    #![allow(missing_docs)]

    macro_rules! reexport {
        ($($(#[$attr:meta])* $module:ident),* $(,)?) => {
            $(
                $(#[$attr])*
                pub mod $module {
                    pub use crate::$module::*;
                }
            )*
        };
    }

    reexport!(
        art,
        ast,
        check,
        #[cfg(feature = "cli")]
        cli,
        diagnostic,
        expect,
        files,
        format,
        learn,
        limits,
        lint,
        load,
        #[cfg(feature = "lsp")]
        lsp,
        model,
        overrides,
        plan,
        #[cfg(feature = "svg")]
        plot,
        render,
        report,
        rng,
        scenario,
        sim,
        syntax,
        #[cfg(feature = "tui")]
        tui,
        update,
        vocab,
        // `rlscript watch` (#13).
        watch,
    );
}

/// `docs/library.md`, whose Rust blocks are doctests of this API.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
struct LibraryGuide;
