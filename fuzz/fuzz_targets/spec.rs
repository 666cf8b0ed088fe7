//! Spec text into the spec loader: never panics; a spec that validates builds the chip and runs
//! the built-in `triangle` scene with every method it has a mode for, the fast path agreeing
//! with the stepped model (`shadelsi_suite::fuzz::spec_text`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        shadelsi_suite::fuzz::spec_text(text);
    }
});
