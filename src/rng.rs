//! rng: under construction.
