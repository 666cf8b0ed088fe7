//! Any bytes as the OBJ file of a one-mesh scene (the first byte chooses computed normals, a
//! crease angle and two-sided drawing): never panics, and an accepted scene is well formed
//! (`shadelsi_suite::fuzz::run`, target `obj`).
//!
//! The scene crate runs tobj under `catch_unwind` and reports a panic inside it as a bad file.
//! libFuzzer's panic hook aborts before any unwinding, so this target's hook lets a panic in
//! tobj's own source unwind to that guard (it still prints it) and aborts on any other.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::{Once, OnceLock};

fn dir() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    // In memory where there is a /dev/shm: rewriting a file on ext4 flushes it (auto_da_alloc),
    // a few milliseconds an input.
    DIR.get_or_init(|| {
        tempfile::tempdir_in("/dev/shm")
            .or_else(|_| tempfile::tempdir())
            .expect("a temporary directory")
    })
    .path()
}

fn let_tobj_unwind() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let in_tobj = info.location().is_some_and(|l| l.file().contains("/tobj-"));
            if in_tobj {
                eprintln!("tobj panicked (caught by the scene crate): {info}");
            } else {
                abort(info);
            }
        }));
    });
}

fuzz_target!(|data: &[u8]| {
    let_tobj_unwind();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    shadelsi_suite::fuzz::run("obj", data, &fixtures, dir());
});
