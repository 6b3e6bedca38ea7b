#![no_main]
// The reader behind `emberpath::fuzzing::mask_image`, under the fuzzing budget.
libfuzzer_sys::fuzz_target!(|data: &[u8]| emberpath::fuzzing::mask_image(data));
