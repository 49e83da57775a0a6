//! The rlscript core for the browser: every call the playground makes into the library
//! is in this file, so that the page shows what the CLI prints because it runs the same
//! functions (`check --format json`, `run --format json`, `solve --format json`).
//!
//! The interface is plain `extern "C"`, JSON strings in and out, with no generated glue:
//! JavaScript copies a UTF-8 request into memory from [`rl_alloc`], calls one operation
//! with its pointer and length, reads the answer at [`rl_result_ptr`] / [`rl_result_len`]
//! (valid until the next call) and frees the request with [`rl_free`].
//!
//! A request is `{"text": "...", "file": "name.rlgrid", "options": {...}}`; the answers
//! are built from the core's own JSON strings without re-serialising them, so they are
//! those strings byte for byte (`web/src/rlscript.js` documents each answer).

use std::cell::{Cell, RefCell};
use std::fmt::Write as _;

use rlscript::internal::diagnostic::json::{CheckJson, FileJson};
use rlscript::internal::overrides::{self, Overrides};
use rlscript::internal::render;
use rlscript::{Diagnostics, Limits, LoadError, Loaded, Parallelism, Style};
use serde::Deserialize;

thread_local! {
    /// The answer of the last operation; JavaScript reads it before the next call.
    static RESULT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
    /// The most episodes the run under way can record, for [`observe`].
    static TOTAL_EPISODES: Cell<u64> = const { Cell::new(0) };
}

#[link(wasm_import_module = "env")]
unsafe extern "C" {
    /// JavaScript's progress: `done` of at most `total` episodes recorded (numbers, not
    /// BigInts, on the JavaScript side; exact below 2^53).
    fn rl_progress(done: f64, total: f64);
}

/// The core's episode observer: tells JavaScript how far the run has come.
#[allow(clippy::cast_precision_loss)]
fn observe(done: u64) {
    let total = TOTAL_EPISODES.with(Cell::get);
    // SAFETY: an imported function of two numbers, which the page always provides.
    unsafe { rl_progress(done as f64, total as f64) };
}

/// A request from JavaScript.
#[derive(Debug, Deserialize)]
struct Request {
    text: String,
    /// The name diagnostics and the report give the file (`cliff_walking.rlgrid`).
    #[serde(default = "default_file")]
    file: String,
    #[serde(default)]
    options: RunOptions,
}

fn default_file() -> String {
    String::from("playground.rlgrid")
}

/// The overrides of `rlscript run` (`--seed`, `--episodes`, `--runs`, `--set`,
/// `--learner`), and whether to add what the page draws.
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct RunOptions {
    seed: Option<u64>,
    episodes: Option<u64>,
    runs: Option<u64>,
    set: Vec<String>,
    learners: Vec<String>,
    /// Also what the page draws and edits: [`map`], [`paths`] and [`snapshots`].
    view: bool,
}

/// The browser's limits: the CLI's defaults, with the memory of the model and tables
/// capped at 1.5 GB, below what a 32-bit WebAssembly memory can hold, so that a model
/// too large for the page gets the checker's `memory_limit` diagnostic instead of a trap.
fn limits() -> Limits {
    Limits {
        max_memory: 1_500_000_000,
        ..Limits::default()
    }
}

/// Memory for a request of `len` bytes, owned by JavaScript until [`rl_free`].
#[unsafe(no_mangle)]
pub extern "C" fn rl_alloc(len: usize) -> *mut u8 {
    let mut buffer = Vec::<u8>::with_capacity(len.max(1));
    let ptr = buffer.as_mut_ptr();
    std::mem::forget(buffer);
    ptr
}

/// Free what [`rl_alloc`] gave for `len` bytes.
///
/// # Safety
/// `ptr` and `len` must be those of one earlier [`rl_alloc`], freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rl_free(ptr: *mut u8, len: usize) {
    // SAFETY: the caller passes back exactly what `rl_alloc` made: a Vec's buffer of
    // capacity `len.max(1)` and length 0, which this Vec owns again and drops.
    drop(unsafe { Vec::from_raw_parts(ptr, 0, len.max(1)) });
}

/// Where the last answer starts.
#[unsafe(no_mangle)]
pub extern "C" fn rl_result_ptr() -> *const u8 {
    RESULT.with(|r| r.borrow().as_ptr())
}

/// How many bytes the last answer has.
#[unsafe(no_mangle)]
pub extern "C" fn rl_result_len() -> usize {
    RESULT.with(|r| r.borrow().len())
}

/// `rlscript check --format json` of the text: `{"schema": 1, "files": [one file]}`.
///
/// # Safety
/// `ptr` and `len` must describe `len` initialised bytes from [`rl_alloc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rl_check(ptr: *const u8, len: usize) {
    // SAFETY: as the caller promises.
    let answer = with_request(unsafe { request_bytes(ptr, len) }, |r| check(&r));
    set_result(answer);
}

/// `rlscript run --format json` with the request's overrides (see [`run`]).
///
/// # Safety
/// As [`rl_check`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rl_run(ptr: *const u8, len: usize) {
    // SAFETY: as the caller promises.
    let answer = with_request(unsafe { request_bytes(ptr, len) }, |r| run(&r));
    set_result(answer);
}

/// `rlscript solve --format json` (see [`solve`]).
///
/// # Safety
/// As [`rl_check`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rl_solve(ptr: *const u8, len: usize) {
    // SAFETY: as the caller promises.
    let answer = with_request(unsafe { request_bytes(ptr, len) }, |r| solve(&r));
    set_result(answer);
}

/// The grid's cells as written, for the page's cell editing (see [`cells`]).
///
/// # Safety
/// As [`rl_check`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rl_cells(ptr: *const u8, len: usize) {
    // SAFETY: as the caller promises.
    let answer = with_request(unsafe { request_bytes(ptr, len) }, |r| cells(&r));
    set_result(answer);
}

/// # Safety
/// `ptr` must point at `len` initialised bytes that stay alive while they are read.
unsafe fn request_bytes<'a>(ptr: *const u8, len: usize) -> &'a [u8] {
    if len == 0 {
        return &[];
    }
    // SAFETY: as the caller promises.
    unsafe { std::slice::from_raw_parts(ptr, len) }
}

fn set_result(answer: String) {
    RESULT.with(|r| *r.borrow_mut() = answer.into_bytes());
}

/// Parse the request and answer it; a request that is not ours is a programming error of
/// the page, answered as `{"error": "..."}`.
fn with_request(bytes: &[u8], answer: impl FnOnce(Request) -> String) -> String {
    match serde_json::from_slice::<Request>(bytes) {
        Ok(request) => answer(request),
        Err(e) => format!(
            "{{\"error\":{}}}",
            json_string(&format!("bad request: {e}"))
        ),
    }
}

fn json_string(text: &str) -> String {
    serde_json::Value::String(text.to_owned()).to_string()
}

/// Load as `rlscript check` and `run` do: the bytes of the file, the same limits.
fn load(request: &Request) -> Result<Loaded, Diagnostics> {
    match rlscript::load_bytes(request.text.as_bytes(), &request.file, limits()) {
        Ok(loaded) => Ok(loaded),
        Err(LoadError::Invalid(diagnostics)) => Err(diagnostics),
        // Only a path can fail to be read; text in memory always is.
        Err(e) => Err(Diagnostics {
            file_name: request.file.clone(),
            source: String::new(),
            items: vec![rlscript::Diagnostic::error(
                "rlgrid::io::unreadable",
                e.to_string(),
                rlscript::internal::ast::Span::new(0, 0),
            )],
        }),
    }
}

/// The CLI's `out_json`: DEL and the C1 controls escaped as on stdout.
fn cli_json(json: String) -> String {
    render::terminal::json_visible(json)
}

/// `check --format json` of one file: its errors, or its warnings when it loads.
fn check(request: &Request) -> String {
    let file = match load(request) {
        Ok(loaded) => FileJson::new(&loaded.warnings),
        Err(diagnostics) => FileJson::new(&diagnostics),
    };
    cli_json(CheckJson::new(vec![file]).to_json())
}

/// `{"ok": false, "diagnostics": <check JSON>, "rendered": "<the text on stderr>"}`.
fn invalid(all: &[Diagnostics]) -> String {
    let files = all.iter().map(FileJson::new).collect();
    let rendered: String = all.iter().map(|d| d.render(Style::Plain)).collect();
    format!(
        "{{\"ok\":false,\"diagnostics\":{},\"rendered\":{}}}",
        cli_json(CheckJson::new(files).to_json()),
        json_string(&rendered)
    )
}

/// `run --format json`, as `{"ok": true, "report": <the run JSON>, "warnings": <check
/// JSON of the file's warnings and the run's>, "rendered": "<stderr>", "text": "<the
/// text report>"}`, and with `view` also `"map"`, `"paths"` and `"snapshots"`; or
/// [`invalid`].
fn run(request: &Request) -> String {
    let loaded = match load(request) {
        Ok(loaded) => loaded,
        Err(diagnostics) => return invalid(&[diagnostics]),
    };
    let options = &request.options;
    let wanted = Overrides {
        seed: options.seed,
        episodes: options.episodes,
        runs: options.runs,
        set: options.set.clone(),
        learners: options.learners.clone(),
    };
    let applied = match overrides::apply(loaded, &wanted, limits()) {
        Ok(applied) => applied,
        Err(diagnostics) => return invalid(&diagnostics),
    };
    let l = &applied.loaded;
    TOTAL_EPISODES.with(|t| t.set(rlscript::internal::report::Progress::total_episodes(l)));
    rlscript::internal::learn::EPISODE_OBSERVER.get_or_init(|| observe);
    let report = l.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Serial,
    ));
    let source = &l.warnings.source;
    let run_warnings = render::warnings::diagnostics(l, &report.training.warnings);
    let warnings = [&l.warnings, &run_warnings];
    let rendered: String = warnings
        .iter()
        .filter(|d| !d.items.is_empty())
        .map(|d| d.render(Style::Plain))
        .collect();
    let mut out = format!(
        "{{\"ok\":true,\"report\":{},\"warnings\":{},\"rendered\":{},\"text\":{}",
        cli_json(render::json::run_json(&l.scenario, &l.mdp, source, &report)),
        cli_json(CheckJson::new(warnings.iter().map(|d| FileJson::new(d)).collect()).to_json()),
        json_string(&rendered),
        json_string(&render::text::run_report(
            &l.scenario,
            &l.mdp,
            source,
            &report
        )),
    );
    if options.view {
        let _ = write!(
            out,
            ",\"map\":{},\"paths\":{},\"snapshots\":{}",
            map(l),
            paths(l, &report),
            snapshots(l, &report)
        );
    }
    out.push('}');
    out
}

/// The tiles the map is drawn with: `{"kinds": [kind per cell], "symbols": [symbol per
/// cell], "starts": [cells]}`, cells row-major as states are.
fn map(l: &Loaded) -> String {
    use rlscript::internal::scenario::TileKind;
    let scenario = &l.scenario;
    let tiles: Vec<_> = scenario.cells.iter().map(|&t| &scenario.tiles[t]).collect();
    let kinds: Vec<&str> = tiles
        .iter()
        .map(|t| match &t.kind {
            TileKind::Floor => "floor",
            TileKind::Start => "start",
            TileKind::Wall => "wall",
            TileKind::Goal => "goal",
            TileKind::Hole => "hole",
            TileKind::Cliff => "cliff",
            TileKind::Teleport { .. } => "teleport",
            TileKind::Exit { success: true, .. } => "exit-success",
            TileKind::Exit { success: false, .. } => "exit-failure",
        })
        .collect();
    let symbols: Vec<&str> = tiles.iter().map(|t| t.symbol.as_str()).collect();
    let starts: Vec<usize> = scenario
        .start
        .0
        .iter()
        .map(|&(cell, _)| scenario.state_of(cell))
        .collect();
    serde_json::json!({ "kinds": kinds, "symbols": symbols, "starts": starts }).to_string()
}

/// What `rlscript test --update` would write for each failing (or empty) `policy
/// snapshot`: `[{"line": its line, "text": the whole file with only that body
/// rewritten}]`.
fn snapshots(l: &Loaded, report: &rlscript::internal::report::RunReport) -> String {
    let source = &l.warnings.source;
    let rewrites = rlscript::internal::update::plan(source, l, report, &report.expectations);
    let accepted: Vec<_> = rewrites
        .iter()
        .filter_map(|rw| {
            let e = l.scenario.expectations.get(rw.index)?;
            let line = source.get(..e.span.start)?.matches('\n').count() + 1;
            let text = rlscript::internal::update::apply(source, std::slice::from_ref(rw));
            Some(serde_json::json!({ "line": line, "text": text }))
        })
        .collect();
    serde_json::Value::Array(accepted).to_string()
}

/// The greedy path from the start, as `path` expectations read it: of the optimum's
/// policy and of each learner's majority policy, `{"cells": [states], "moves": [names],
/// "reached_goal": b, "looped": b}`.
fn paths(l: &Loaded, report: &rlscript::internal::report::RunReport) -> String {
    let path = |policy: &[Option<usize>]| {
        let p = rlscript::internal::expect::greedy_path(&l.scenario, &l.mdp, policy);
        serde_json::json!({
            "cells": p.cells,
            "moves": p.moves.iter().map(|m| m.name()).collect::<Vec<_>>(),
            "reached_goal": p.reached_goal,
            "looped": p.looped,
        })
    };
    let learners: Vec<_> = report
        .training
        .learners
        .iter()
        .map(|lr| path(&lr.result.majority.policy))
        .collect();
    serde_json::json!({ "optimal": path(&report.training.optimal.policy), "learners": learners })
        .to_string()
}

/// `solve --format json` (without `--discount` or `--iterations`), as `{"ok": true,
/// "solution": <the solve JSON>}`, or [`invalid`].
fn solve(request: &Request) -> String {
    match load(request) {
        Ok(l) => {
            // The default options cannot be refused: the scenario's discount was checked.
            let solution = match l.solve(&rlscript::internal::report::SolveOptions::default()) {
                Ok(solved) => solved.solution,
                Err(e) => {
                    return format!("{{\"ok\":false,\"error\":{}}}", json_string(&e.to_string()));
                }
            };
            format!(
                "{{\"ok\":true,\"solution\":{}}}",
                cli_json(render::json::solve_json(&l.mdp, &solution))
            )
        }
        Err(diagnostics) => invalid(&[diagnostics]),
    }
}

/// The grid's cells as written: `{"rows": [[{"text", "start", "end"}...]...],
/// "symbols": [the legend's symbols in order]}` (byte offsets into the text), or `null`
/// when the file does not load.
fn cells(request: &Request) -> String {
    let Ok(loaded) = load(request) else {
        return String::from("null");
    };
    let (file, _) = rlscript::internal::syntax::parse(&request.text);
    let grid = file.items.iter().find_map(|item| match &item.kind {
        rlscript::internal::ast::ItemKind::Grid(block) => Some(block),
        _ => None,
    });
    let Some(grid) = grid else {
        return String::from("null");
    };
    let rows: Vec<Vec<serde_json::Value>> =
        rlscript::internal::check::cut_rows(&grid.lines, &mut Vec::new())
            .iter()
            .map(|row| {
                row.iter()
                    .map(|cell| {
                        serde_json::json!({
                            "text": cell.value, "start": cell.span.start, "end": cell.span.end
                        })
                    })
                    .collect()
            })
            .collect();
    let symbols: Vec<&str> = loaded
        .scenario
        .tiles
        .iter()
        .map(|t| t.symbol.as_str())
        .collect();
    serde_json::json!({ "rows": rows, "symbols": symbols }).to_string()
}
