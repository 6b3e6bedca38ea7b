#![no_main]
// The reader behind `emberpath::fuzzing::scenario_toml`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::scenario_toml(data));
