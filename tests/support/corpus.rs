//! The corpus of real meshes (`tests/corpus/`): which meshes, and the scene files that frame
//! them. The framing numbers are computed here from the OBJ files, never typed by hand; the
//! corpus test checks the committed scene files against this and rewrites them only when
//! blessing (`SHADELSI_BLESS=1`).
//!
//! Framing: the model is scaled to unit bounding radius about the centre of its bounding box
//! and moved to the origin; a perspective camera on +z at distance 1.05 / sin(15 deg) (the
//! unit sphere, with 5% room, fills the 30-degree vertical field of view) looks at the origin,
//! with near and far 1.2 in front of and behind the centre.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The corpus meshes: (short name, OBJ file in `tests/corpus/`).
pub const MESHES: [(&str, &str); 4] = [
    ("teapot", "teapot.obj"),
    ("spot", "spot.obj"),
    ("fandisk", "fandisk.obj"),
    ("bunny", "stanford-bunny.obj"),
];

/// Frame sizes: the test suite's and the benchmark's.
pub const TEST_SIZE: (u32, u32) = (640, 480);
/// The benchmark's frame size.
pub const BENCH_SIZE: (u32, u32) = (1920, 1080);

/// Vertical field of view, degrees.
const FOV_Y_DEG: f64 = 30.0;
/// The bounding sphere's radius seen from the eye, as a fraction of the half field of view's
/// sine: 1.05 leaves 5% room around the unit sphere.
const ROOM: f64 = 1.05;
/// Near and far planes, in front of and behind the centre.
const DEPTH_HALF_RANGE: f64 = 1.2;
const LIGHT: [f64; 3] = [-0.4, 0.5, 0.77];

/// `tests/corpus/`.
pub fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("corpus")
}

/// The scene file of mesh `name` at `width` x `height`: `tests/corpus/<name>-<w>x<h>.json`.
pub fn scene_path(name: &str, (width, height): (u32, u32)) -> PathBuf {
    dir().join(format!("{name}-{width}x{height}.json"))
}

/// Centre of the bounding box of the OBJ's vertices and the largest distance of a vertex from
/// it. Reads only `v` lines (every vertex, used or not).
pub fn bounds(obj_text: &str) -> Result<([f64; 3], f64), String> {
    let mut pts: Vec<[f64; 3]> = Vec::new();
    for (k, line) in obj_text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() != Some("v") {
            continue;
        }
        let mut p = [0.0; 3];
        for c in &mut p {
            *c = it
                .next()
                .and_then(|t| t.parse().ok())
                .ok_or_else(|| format!("line {}: expected `v x y z`", k + 1))?;
        }
        pts.push(p);
    }
    if pts.is_empty() {
        return Err("no vertices".into());
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &pts {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let c = [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]));
    let r = pts
        .iter()
        .map(|p| (0..3).map(|i| (p[i] - c[i]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    Ok((c, r))
}

/// The scene JSON that frames mesh `name` (OBJ `obj`, whose text is `obj_text`) at `size`.
pub fn scene_json(
    name: &str,
    obj: &str,
    obj_text: &str,
    size: (u32, u32),
) -> Result<Value, String> {
    let (c, r) = bounds(obj_text).map_err(|e| format!("{obj}: {e}"))?;
    let s = 1.0 / r;
    let dist = ROOM / (FOV_Y_DEG / 2.0).to_radians().sin();
    Ok(json!({
        "name": format!("corpus-{name}"),
        "width": size.0,
        "height": size.1,
        "camera": { "perspective": {
            "eye": [0.0, 0.0, dist], "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0],
            "fov_y_deg": FOV_Y_DEG,
            "near": dist - DEPTH_HALF_RANGE, "far": dist + DEPTH_HALF_RANGE } },
        "light": { "direction": LIGHT },
        "material": { "ambient": 0.08, "diffuse": 0.65, "specular": 0.5, "shininess": 30 },
        "meshes": [ { "obj": { "path": obj },
                      "transform": { "scale": s, "translate": c.map(|v| -v * s) } } ]
    }))
}
