//! The JSON of `rlscript run --partition K/N`: a [`PartialReport`] as serde writes it, one
//! line, its numbers exact ([`crate::exact`]) so that `rlscript merge` rebuilds the whole
//! run's report bit for bit. Its layout is in `docs/json.md`.

use crate::report::PartialReport;

/// The part as JSON text.
#[must_use]
pub fn partial_json(part: &PartialReport) -> String {
    // Plain structs, strings and exact numbers: serializing cannot fail.
    serde_json::to_string(part).unwrap_or_else(|e| unreachable!("a partial report serializes: {e}"))
}
