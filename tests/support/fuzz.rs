//! The properties of the fuzz harness, shared by its cargo-fuzz targets (`fuzz/`, nightly) and
//! the bounded proptest run in the suite (`tests/fuzz_props.rs`, stable); docs/fuzzing.md says
//! how to run both. Each function takes one raw input and panics only when a property breaks:
//! a panic inside the code under test is the finding, and so is a failed `assert!` here.
//!
//! * [`scene_text`]: any text into the scene parser with the built-in spec's limits.
//! * [`obj_bytes`]: any bytes as the OBJ file of a one-mesh scene.
//! * [`spec_text`]: any text into the spec loader; a spec that validates builds the chip and
//!   runs the built-in `triangle` scene with every method it has a mode for.
//! * [`words`]: any command words into the chip through its driver, the fast path and the
//!   stepped model ending in equal [`ChipState`](shadelsi_hw::ChipState).
//! * [`promise`]: an accepted scene keeps the 1-LSB and coverage promise against the f64
//!   reference of each method (what `shadelsi compare --against same` checks).
//!
//! [`run`] takes a target's raw input as cargo-fuzz hands it (the layout of each target's
//! bytes is there); the targets and the suite's replay of `fuzz/regressions/` call it.

use std::path::Path;

use serde_json::Value;
use shadelsi_hw::{Chip, Driver, NoProbe};
use shadelsi_lab::compare::{compare, Against};
use shadelsi_scene::{Limits, Loaded, ScreenScene};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;

/// The name the fuzzed scene text goes by in messages.
pub const SCENE_FILE: &str = "fuzz.json";
/// The OBJ file name [`obj_bytes`] writes and its scene refers to.
pub const OBJ_FILE: &str = "fuzz.obj";
/// Clocks a run of fuzzed words may take before the driver hands back (a bound on the work
/// one input costs; a stream that long is cut, the states still compared).
pub const MAX_CLOCKS: u64 = 1 << 16;
/// Slices a run is compared after, at most (the last runs to the end or to [`MAX_CLOCKS`]).
pub const MAX_SLICES: usize = 64;

/// The cargo-fuzz targets, by the name of their directory under `fuzz/seeds/`.
pub const TARGETS: [&str; 4] = ["scene", "spec", "words", "obj"];

/// One input of target `target` (one of [`TARGETS`]), as raw bytes:
/// * `scene`, `spec`: the text (bytes that are not UTF-8 are skipped); OBJ paths of a scene
///   resolve in `fixtures` (`fuzz/fixtures/`);
/// * `words`: bytes 0 and 1 the frame memory's width and height (1 + b % 64), bytes 2 and 3
///   two slice lengths (1 + 5 b and 1 + b clocks), then the words, 8 bytes each,
///   little-endian (a short last word padded with zeros);
/// * `obj`: byte 0 the flags of [`obj_scene_text`], then the OBJ file, written to `scratch`.
pub fn run(target: &str, data: &[u8], fixtures: &Path, scratch: &Path) {
    match target {
        "scene" => {
            if let Ok(text) = std::str::from_utf8(data) {
                scene_text(text, fixtures);
            }
        }
        "spec" => {
            if let Ok(text) = std::str::from_utf8(data) {
                spec_text(text);
            }
        }
        "words" => {
            if data.len() < 4 {
                return;
            }
            let mem = (1 + u32::from(data[0]) % 64, 1 + u32::from(data[1]) % 64);
            let slices = [1 + u64::from(data[2]) * 5, 1 + u64::from(data[3])];
            let w: Vec<u64> = data[4..]
                .chunks(8)
                .map(|c| {
                    let mut b = [0u8; 8];
                    b[..c.len()].copy_from_slice(c);
                    u64::from_le_bytes(b)
                })
                .collect();
            words(mem, &w, &slices);
        }
        "obj" => {
            if let Some((&flags, obj)) = data.split_first() {
                obj_bytes(obj, flags, scratch);
            }
        }
        other => panic!("no fuzz target `{other}`, expected one of {TARGETS:?}"),
    }
}

/// Largest procedural counts a fuzzed scene may ask for. The parser accepts up to 2^22
/// triangles a mesh (seconds and gigabytes per input); the harness keeps to inputs that cost
/// milliseconds. Bounding the work is the resource-limit finding of issue 18 (h18b), not a
/// property checked here.
const MAX_SUBDIVISIONS: u64 = 3;
const MAX_COUNT: u64 = 64;
const MAX_MESHES: usize = 8;

/// Whether a scene's JSON stays within the harness's work bounds and reads no file but the
/// harness's own: every `path` is a plain file name (no directory, not hidden), so a mutated
/// path never reaches `/dev/zero` or the machine's files.
pub fn scene_is_bounded(v: &Value) -> bool {
    match v {
        Value::Object(m) => m.iter().all(|(k, v)| {
            let ok = match (k.as_str(), v) {
                ("subdivisions", Value::Number(n)) => {
                    n.as_u64().is_some_and(|n| n <= MAX_SUBDIVISIONS)
                }
                ("segments" | "rings" | "sides", Value::Number(n)) => {
                    n.as_u64().is_some_and(|n| n <= MAX_COUNT)
                }
                ("divisions", Value::Array(a)) => {
                    a.iter().all(|n| n.as_u64().is_some_and(|n| n <= MAX_COUNT))
                }
                ("meshes", Value::Array(a)) => a.len() <= MAX_MESHES,
                ("path", Value::String(p)) => plain_file_name(p),
                ("path", _) => true,
                _ => true,
            };
            ok && scene_is_bounded(v)
        }),
        Value::Array(a) => a.iter().all(scene_is_bounded),
        _ => true,
    }
}

fn plain_file_name(p: &str) -> bool {
    !p.is_empty()
        && !p.starts_with('.')
        && p.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

/// Scene text into the parser (the built-in spec's limits, OBJ paths relative to `base_dir`).
/// Never panics; returns the scene when it is accepted. Text outside the work bounds
/// ([`scene_is_bounded`]) is skipped (None).
pub fn scene_text(text: &str, base_dir: &Path) -> Option<Loaded> {
    if let Ok(v) = serde_json::from_str::<Value>(text) {
        if !scene_is_bounded(&v) {
            return None;
        }
    }
    let loaded = shadelsi_scene::parse_full(text, SCENE_FILE, base_dir, &Limits::builtin()).ok()?;
    check_scene(&loaded.scene);
    Some(loaded)
}

/// What an accepted scene must be: indices in range, unit normals, finite positions, a
/// material for every mesh (the setup and the reference index with them unchecked).
pub fn check_scene(s: &ScreenScene) {
    for (i, m) in s.meshes.iter().enumerate() {
        assert!(
            m.material < s.materials.len(),
            "mesh {i}: material {}",
            m.material
        );
        assert_eq!(m.positions.len(), m.normals.len(), "mesh {i}: normals");
        for t in &m.triangles {
            assert!(
                t.iter().all(|&v| (v as usize) < m.positions.len()),
                "mesh {i}: triangle {t:?} of {} vertices",
                m.positions.len()
            );
        }
        for p in &m.positions {
            assert!(p.iter().all(|c| c.is_finite()), "mesh {i}: position {p:?}");
        }
        for n in &m.normals {
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!(
                (len - 1.0).abs() < 1e-9,
                "mesh {i}: normal {n:?} of length {len}"
            );
        }
    }
}

/// The scene [`obj_bytes`] wraps an OBJ file in: a fit camera framing it, a small frame. The
/// low bits of `flags` choose computed normals, a crease angle and two-sided drawing.
pub fn obj_scene_text(flags: u8) -> String {
    let smooth = flags & 1 != 0;
    let crease = if flags & 2 != 0 {
        r#", "crease_angle_deg": 30"#
    } else {
        ""
    };
    let two_sided = flags & 4 != 0;
    format!(
        r#"{{ "width": 64, "height": 48, "camera": {{ "fit": {{}} }},
  "light": {{ "direction": [-0.4, 0.5, 0.77] }},
  "meshes": [ {{ "obj": {{ "path": "{OBJ_FILE}", "smooth_normals": {smooth}{crease} }},
               "two_sided": {two_sided} }} ] }}"#
    )
}

/// Any bytes as the OBJ file of a one-mesh scene (written to `dir`/[`OBJ_FILE`]). Never
/// panics; returns the scene when it is accepted.
pub fn obj_bytes(bytes: &[u8], flags: u8, dir: &Path) -> Option<Loaded> {
    let path = dir.join(OBJ_FILE);
    std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    let text = obj_scene_text(flags);
    let loaded = shadelsi_scene::parse_full(&text, SCENE_FILE, dir, &Limits::builtin()).ok()?;
    check_scene(&loaded.scene);
    Some(loaded)
}

/// Spec text into the loader. Never panics; a spec that validates builds a chip and runs the
/// built-in `triangle` scene with every method the spec has a mode for, the fast path and the
/// stepped model agreeing. Returns whether the spec validated.
pub fn spec_text(text: &str) -> bool {
    let Ok(spec) = Spec::parse(text, "fuzz-spec.json") else {
        return false;
    };
    let limits = Limits::from_spec(&spec);
    let side = limits.max_side().min(64);
    // A spec whose frame is too small for the 64x48 scene still builds a chip.
    let Some(scene) = shadelsi_scene::builtin_for("triangle", &limits) else {
        agree(&spec, (side, side), &[], &[u64::MAX]);
        return true;
    };
    for m in Method::ALL {
        let Ok(s) = setup(&spec, &scene, m, SetupOptions::default()) else {
            continue;
        };
        let size = (scene.width, scene.height);
        agree(&spec, size, &s.words, &[u64::MAX]);
        agree(&spec, size, &s.words, &[1, 7, 300]);
    }
    true
}

/// Fuzzed command words into a chip of the built-in spec, with frame memory `mem` (each side
/// 1 or more), run whole and in `slices`: see [`agree`].
pub fn words(mem: (u32, u32), words: &[u64], slices: &[u64]) {
    let spec = Spec::builtin();
    agree(&spec, mem, words, &[u64::MAX]);
    if !slices.is_empty() {
        agree(&spec, mem, words, slices);
    }
}

/// `words` run through a chip of `spec` three ways in the same slices (cycled, at most
/// [`MAX_SLICES`] of them), at most [`MAX_CLOCKS`] clocks: the fast path as `Driver::run`
/// picks it, its portable build, and clock by clock. After every slice the three states (and snapshots) must be equal, as
/// `tests/fast_path.rs` checks on real streams.
pub fn agree(spec: &Spec, (w, h): (u32, u32), words: &[u64], slices: &[u64]) {
    let mut fast = (Chip::new(spec, w, h), Driver::new(words));
    let mut portable = (Chip::new(spec, w, h), Driver::new(words).portable());
    let mut stepped = (Chip::new(spec, w, h), Driver::new(words));
    let mut left = MAX_CLOCKS;
    for (i, &n) in slices.iter().cycle().enumerate() {
        // After MAX_SLICES slices the rest in one (each comparison costs the whole state).
        let n = if i + 1 < MAX_SLICES {
            n.clamp(1, left)
        } else {
            left
        };
        left -= n;
        let done = stepped.1.run_stepped(&mut stepped.0, &mut NoProbe, n);
        for (run, build) in [(&mut fast, "fast path"), (&mut portable, "portable")] {
            let d = run.1.run(&mut run.0, &mut NoProbe, n);
            let at = stepped.0.counters().clocks;
            let place = format!("{build}, slice {i} ({n} clocks) ending at clock {at}");
            assert_eq!(d, done, "{place}: done");
            assert_eq!(run.1.sent(), stepped.1.sent(), "{place}: words sent");
            assert!(run.0.state() == stepped.0.state(), "{place}: state differs");
            assert_eq!(run.0.snapshot(), stepped.0.snapshot(), "{place}: snapshot");
        }
        if done || left == 0 {
            break;
        }
    }
}

/// The promise of an accepted scene: for every method, the chip raises no error, drains,
/// covers exactly the reference's pixels and is within 1 LSB of its method in f64.
pub fn promise(spec: &Spec, scene: &ScreenScene) -> Result<(), String> {
    for m in Method::ALL {
        let c = compare(spec, scene, m, Against::Same).map_err(|e| e.to_string())?;
        if let Some(why) = c.failure() {
            return Err(format!("{}: {why}", m.name()));
        }
    }
    Ok(())
}
