//! The integration tests, one binary with a module per concern (one link of the library
//! instead of nine).
//!
//! - `corpus`: every `tests/corpus/*.rlgrid` file, its outcome asserted by prefix, then snapshotted.
//! - `docs`: every ```rlgrid block in `docs/` loads (or fails, for `rlgrid,err`), and the
//!   marked output excerpts of README.md and `docs/` match the binary.
//! - `model`, `references`: compiled models against the reference environments.
//! - `cs188_async`: `solve --method in-place|prioritized` against CS188's q4 and q5 cases.
//! - `learners`, `properties`: learning and planning claims, and property tests.
//! - `many_runs`: learners of several runs reported and judged by their runs' own policies.
//! - `scenarios`: every shipped scenario runs and its expectations hold.
//! - `cli`, `test_command`: the binary as a user runs it; `numbers`: the figures it reports.
//! - `stale_snapshot`: a map change fails a pinned policy snapshot, `--update` rewrites it.
//! - `snapshot_kinds`: values, path and metrics snapshots, and the diffs a review shows.
//! - `review`: `test --review` in a pseudo-terminal, keys typed; `test_watch`: `test --watch`
//!   as a child process, a file edited under it.
//! - `test_formats`: `test --format junit` parsed back, `test --partition K/N` shares.
//! - `charts`: the sweep and % optimal action charts of `run --plot`.
//! - `partition`: `run --partition K/N` and `merge` give the single run's report exactly.
//! - `files`: the file system under `--update`, `--curve-csv`, `--plot`, `check` and `test DIR`.
//! - `limits`: the limits on work and memory, up front and while training or solving.
//! - `growth`: `check`, `run` and `test` take time linear in the size of the file.
//! - `format`: `rlscript fmt` keeps the meaning of every file and is idempotent.
//! - `lsp`: `rlscript lsp` driven over stdio with JSON-RPC, as an editor drives it.
//! - `output`: write errors, closed pipes, caps on diagnostics, control characters.
//! - `watch`: `rlscript watch`'s run, its terminal view on a `TestBackend`, its pictures.
//! - `play`: `rlscript play` through its model on a test terminal, and in a pseudo-terminal.
//! - `prediction`: predicting learners: the random walk's exact values, threads, the binary.
//! - `trace`: `rlscript trace`, the lecture's worked updates, the same run as `run`.

mod changing;
mod charts;
mod cli;
mod corpus;
mod cs188_async;
mod diagnostics_json;
mod docs;
mod files;
mod format;
mod growth;
mod learners;
mod limits;
#[cfg(feature = "lsp")]
mod lsp;
mod many_runs;
mod model;
mod numbers;
mod output;
mod partition;
#[cfg(feature = "tui")]
mod play;
mod prediction;
mod properties;
mod references;
mod review;
mod scenarios;
mod snapshot_kinds;
mod stale_snapshot;
mod sweeps;
mod test_command;
mod test_formats;
#[cfg(feature = "test-watch")]
mod test_watch;
mod trace;
#[cfg(feature = "tui")]
mod watch;
