//! Fuzz target `parse_render`: see `snell_fuzz::parse_render` for the properties checked.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| snell_fuzz::parse_render(data));
