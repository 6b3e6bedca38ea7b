#![no_main]
// The reader behind `emberpath::fuzzing::osm_gz`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::osm_gz(data));
