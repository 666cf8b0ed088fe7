//! Spec text into the spec loader: never panics; a spec that validates builds the chip and runs
//! the built-in `triangle` scene with every method it has a mode for, the fast path agreeing
//! with the stepped model (`shadelsi_suite::fuzz::run`, target `spec`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    shadelsi_suite::fuzz::run("spec", data, &fixtures, &fixtures);
});
