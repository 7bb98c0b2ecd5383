//! Fuzz target `nff_parse`: see `snell_fuzz::nff_parse` for the properties checked.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| snell_fuzz::nff_parse(data));
