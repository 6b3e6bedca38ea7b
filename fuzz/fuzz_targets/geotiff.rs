#![no_main]
// The reader behind `emberpath::fuzzing::geotiff`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::geotiff(data));
