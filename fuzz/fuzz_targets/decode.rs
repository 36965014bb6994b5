//! Fuzz target `decode`: the check is [`sonarmap_fuzzing::check_decode`], shared with the replay test
//! (`tests/fuzz_regressions.rs`) so every crash saved in `fuzz/regressions/decode/` stays fixed.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Err(v) = sonarmap_fuzzing::check_decode(data) {
        panic!("{v}");
    }
});
