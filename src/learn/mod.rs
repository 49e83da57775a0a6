//! learn: under construction.
