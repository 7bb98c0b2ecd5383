//! Fuzz target `snl_parse`: see `snell_fuzz::snl_parse` for the properties checked.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| snell_fuzz::snl_parse(data));
