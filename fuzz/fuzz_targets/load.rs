#![no_main]
//! Arbitrary bytes through parse, check, compile and the renderers.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = rlscript_fuzz::load(data);
});
