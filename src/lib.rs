//! rlscript: a small declarative language for reproducible tabular reinforcement learning.
//!
//! The phases, each handing the next a new type:
//! source -> [`syntax`] (the only module that touches pest) -> [`ast`] (byte-offset spans)
//! -> [`check`] -> [`scenario::Scenario`] (cannot be invalid) -> [`model::Mdp`] (flat arrays)
//! -> [`learn`] / [`plan`] -> [`report`] -> [`render`] (the only place that formats numbers).

pub mod ast;
pub mod check;
pub mod cli;
pub mod diagnostic;
pub mod expect;
pub mod learn;
pub mod model;
pub mod plan;
pub mod render;
pub mod report;
pub mod rng;
pub mod scenario;
pub mod syntax;
