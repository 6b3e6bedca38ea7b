#![no_main]
// The reader behind `emberpath::fuzzing::sidecar_json`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::sidecar_json(data));
