//! Scene text into the scene parser with the built-in spec's limits: never panics, and an
//! accepted scene is well formed (`shadelsi_suite::fuzz::run`, target `scene`). OBJ paths
//! resolve in `fuzz/fixtures/` (the harness reads no other file).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    shadelsi_suite::fuzz::run("scene", data, &fixtures, &fixtures);
});
