//! Any command words into the chip of the built-in spec, through its driver: never panics, and
//! the fast path, its portable build and the stepped model end every slice in equal state
//! (`shadelsi_suite::fuzz::run`, target `words`, which gives the input's layout;
//! `fuzz/seeds/words/` holds the built-in `triangle` scene's streams in it).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    shadelsi_suite::fuzz::run("words", data, &fixtures, &fixtures);
});
