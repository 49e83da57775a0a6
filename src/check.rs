//! check: under construction.
