//! The integration tests, one binary with a module per concern (one link of the library
//! instead of nine).
//!
//! - `corpus`: every `tests/corpus/*.rlgrid` file, its outcome asserted by prefix, then snapshotted.
//! - `docs`: every ```rlgrid block in `docs/` loads (or fails, for `rlgrid,err`).
//! - `model`, `references`: compiled models against the reference environments.
//! - `learners`, `properties`: learning and planning claims, and property tests.
//! - `scenarios`: every shipped scenario runs and its expectations hold.
//! - `cli`, `test_command`: the binary as a user runs it.
//! - `limits`: the limits on work and memory, up front and while training or solving.

mod cli;
mod corpus;
mod docs;
mod learners;
mod limits;
mod model;
mod properties;
mod references;
mod scenarios;
mod test_command;
