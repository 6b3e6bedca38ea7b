#![no_main]
// The reader behind `emberpath::fuzzing::movingai_scen`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::movingai_scen(data));
