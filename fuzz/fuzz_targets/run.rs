#![no_main]
//! Arbitrary bytes loaded, then solved, trained and reported for a bounded number of steps.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    rlscript_fuzz::run(data);
});
