//! PLY import: any bytes give a clear error or a valid scene that can be picked.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| riss_fuzz::check_ply(data));
