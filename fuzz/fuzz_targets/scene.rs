//! Scene text (any bytes that are UTF-8) into the scene parser with the built-in spec's
//! limits: never panics, and an accepted scene is well formed (`shadelsi_suite::fuzz::scene_text`).
//! OBJ paths resolve in `fuzz/fixtures/` (the harness reads no other file).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    shadelsi_suite::fuzz::scene_text(text, &fixtures);
});
