#![no_main]
// The reader behind `emberpath::fuzzing::dem_asc`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::dem_asc(data));
