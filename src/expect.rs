//! expect: under construction.
