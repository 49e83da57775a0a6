#![no_main]
//! Long lines, long symbols and long strings through the renderers of diagnostics and `show`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    rlscript_fuzz::render(data);
});
