//! Scenes for shadelsi: the JSON scene format, the built-in scenes, and their reduction to
//! screen-space triangles with unit vertex normals, one directional light and materials.
//!
//! Screen space: x to the right and y downward, in pixels; pixel (i, j) has its centre at
//! (i + 0.5, j + 0.5); z grows toward the viewer. The viewer looks along -z, so V = (0, 0, 1)
//! and H = normalise(L + V). Shading is interpolated in screen space, as the chips of the era
//! did.
//!
//! The format is documented in `docs/scene-format.md`. In short: [`load`] or [`parse`] a JSON
//! scene file, [`builtin`] a named scene (see [`builtin_list`]; each is a JSON file under
//! `crates/scene/scenes/`, parsed by the same code), or [`resolve`] either. Errors
//! ([`SceneError`]) name the file and the place: a line and column for JSON that does not parse
//! or does not fit the format, a field path like `meshes[0].screen_triangles.indices[3][1]`
//! for a value that is not allowed. [`stress_scene`] makes a large synthetic scene for
//! benchmarks, [`span_scene`] one long span with curved normals (for the width sweep).
//!
//! Camera meshes are clipped to the near and far planes (a cut triangle becomes one or two,
//! with normals and depth interpolated) and back-face culled, or drawn with flipped normals
//! when `two_sided`; [`Loaded::counts`] says how many triangles went which way. Every kept
//! camera triangle appears counter-clockwise on screen (negative signed area with y down).
//!
//! The frame size is checked against the chip it is for: the `_for` functions ([`load_for`],
//! [`parse_for`], [`resolve_for`], [`builtin_for`]) take the [`Limits`] of the spec in use
//! (`Limits::from_spec`); [`load`], [`parse`], [`resolve`] and [`builtin`] are the same for
//! the built-in hw-spec. [`Limits`] also holds the resource limits (triangles, spans, file
//! size; only regular files are read): a scene is estimated before anything large is made and
//! refused past them, naming the figure (docs/scene-format.md, Resource limits).
//!
//! This crate must not depend on the raster, setup, hw, reference, trace or CLI crates; it
//! reads the spec it is given through [`Limits`] (the frame limit, the power table's error
//! budget), never the built-in one behind the caller's back.

use std::path::Path;

use serde::{Deserialize, Serialize};

mod build;
mod camera;
mod clip;
mod error;
mod fit;
mod format;
mod jsonpath;
mod limits;
pub mod material_fit;
pub mod math;
mod normals;
mod obj;
mod project;
mod shapes;
mod span_scene;
mod stress;

pub use build::{default_material, max_frame_side, MAX_MESH_TRIANGLES, SCREEN_GUARD_BAND};
pub use error::SceneError;
pub use fit::{Bounds, FitCamera};
pub use limits::{
    estimate_bytes, Limits, BYTES_PER_SPAN, BYTES_PER_TRIANGLE, DEFAULT_MAX_FILE_BYTES,
    DEFAULT_MAX_SPANS, DEFAULT_MAX_TRIANGLES,
};
use math::{add, normalize};
pub use span_scene::span_scene;
pub use stress::stress_scene;

/// A material: `I = ambient + diffuse * max(0, N.L) + specular * max(0, N.H)^shininess`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub ambient: f64,
    pub diffuse: f64,
    pub specular: f64,
    pub shininess: f64,
    /// Optional colour ramp for RGB output: colours (0..=255) at evenly spaced intensities
    /// from 0 to 1, linearly interpolated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<Vec<[u8; 3]>>,
}

impl Material {
    /// Intensity in [0, 1] before clamping, from the two dot products.
    pub fn intensity(&self, nl: f64, nh: f64) -> f64 {
        self.ambient + self.diffuse * nl.max(0.0) + self.specular * nh.max(0.0).powf(self.shininess)
    }
}

/// The 8-bit pixel value of an intensity: nearest integer to 255 * clamp(I, 0, 1).
pub fn pixel_value(i: f64) -> u8 {
    (255.0 * i.clamp(0.0, 1.0)).round() as u8
}

/// A mesh in screen space. Vertices are shared by index within a mesh (kai-smooth uses that
/// adjacency).
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenMesh {
    /// Screen positions (x, y in pixels; z depth in [0, 1], larger is nearer).
    pub positions: Vec<[f64; 3]>,
    /// Unit vertex normals in the screen (camera) frame.
    pub normals: Vec<[f64; 3]>,
    /// Triangles as vertex indices, in input order.
    pub triangles: Vec<[u32; 3]>,
    /// Index into [`ScreenScene::materials`].
    pub material: usize,
}

/// A scene reduced to what the host setup and the reference renderer need.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenScene {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Unit direction from the surface toward the light.
    pub light: [f64; 3],
    /// Unit halfway vector normalise(L + V), V = (0, 0, 1).
    pub halfway: [f64; 3],
    pub materials: Vec<Material>,
    pub meshes: Vec<ScreenMesh>,
    /// Warnings produced while building (culled or degenerate input, and so on).
    pub warnings: Vec<String>,
    /// Information that is no cause for concern (how many back faces were culled, say).
    pub notes: Vec<String>,
}

impl ScreenScene {
    /// Total triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }
}

/// What happened to the input triangles while the scene was built (over all meshes).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct TriangleCounts {
    /// Triangles in the input (OBJ faces after triangulation, procedural, screen).
    pub read: usize,
    /// Triangles handed to the setup and the reference; a clipped triangle may give two.
    pub drawn: usize,
    /// Input triangles culled as back faces (seen from behind).
    pub back_faces: usize,
    /// Input triangles wholly before the near or beyond the far plane (outside the frustum).
    pub outside: usize,
    /// Input triangles cut by the near or far plane (and kept in part).
    pub clipped: usize,
    /// Input triangles skipped as degenerate: no computable normal, or no area on screen.
    pub degenerate: usize,
    /// Drawn triangles that are back faces of two-sided meshes, drawn with flipped normals.
    pub flipped: usize,
}

impl std::fmt::Display for TriangleCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "read {}, drawn {}; culled {} back-facing, {} outside the near/far range; \
             clipped {} at near/far; skipped {} degenerate",
            self.read, self.drawn, self.back_faces, self.outside, self.clipped, self.degenerate
        )?;
        if self.flipped > 0 {
            write!(f, "; {} back faces drawn two-sided", self.flipped)?;
        }
        Ok(())
    }
}

/// One camera mesh's world-space bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshBounds {
    /// `meshes[i] (kind)`.
    pub mesh: String,
    pub triangles: usize,
    /// None for a mesh without triangles.
    pub bounds: Option<Bounds>,
}

/// The world-space bounds of a scene's camera meshes (screen-space meshes are left out), and
/// the camera that `"camera": {"fit": {...}}` makes of them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneBounds {
    pub meshes: Vec<MeshBounds>,
    pub all: Option<Bounds>,
    /// The fit camera: the scene's own `fit` settings, or the defaults.
    pub fit: Option<FitCamera>,
}

/// A scene with what its build counted and measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub scene: ScreenScene,
    pub counts: TriangleCounts,
    pub bounds: SceneBounds,
}

/// The halfway vector for a light direction, with V = (0, 0, 1).
pub fn halfway(light: [f64; 3]) -> [f64; 3] {
    normalize(add(light, [0.0, 0.0, 1.0])).unwrap_or([0.0, 0.0, 1.0])
}

/// The scene used when none is named.
pub const DEFAULT_SCENE: &str = "default";

/// Built-in scenes: name, one-line description, JSON text.
const BUILTINS: &[(&str, &str, &str)] = &[
    (
        "default",
        "smooth icosphere (2 subdivisions) with a clear specular highlight, perspective",
        include_str!("../scenes/default.json"),
    ),
    (
        "coarse",
        "coarse icosphere (1 subdivision), orthographic, filling the frame: Mach bands plain",
        include_str!("../scenes/coarse.json"),
    ),
    (
        "torus",
        "tilted torus whose near side hides part of its far side (depth test)",
        include_str!("../scenes/torus.json"),
    ),
    (
        "matte",
        "capped cylinder on its side, no specular term (the diffuse-only cubic mode)",
        include_str!("../scenes/matte.json"),
    ),
    (
        "two-materials",
        "two overlapping spheres with different materials (shininess 8 and 60)",
        include_str!("../scenes/two-materials.json"),
    ),
    (
        "triangle",
        "one screen-space triangle, 64x48: the raw example of the format",
        include_str!("../scenes/triangle.json"),
    ),
];

/// Built-in scene names with a one-line description each.
pub fn builtin_list() -> Vec<(&'static str, &'static str)> {
    BUILTINS.iter().map(|&(n, d, _)| (n, d)).collect()
}

/// The JSON text of a built-in scene (an example of the format).
pub fn builtin_json(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|b| b.0 == name).map(|b| b.2)
}

/// A built-in scene by name, parsed from its JSON text by [`parse`], for the built-in spec.
pub fn builtin(name: &str) -> Option<ScreenScene> {
    builtin_for(name, &Limits::builtin())
}

/// A built-in scene by name, checked against `limits`.
pub fn builtin_for(name: &str, limits: &Limits) -> Option<ScreenScene> {
    let text = builtin_json(name)?;
    parse_for(text, &format!("scenes/{name}.json"), Path::new("."), limits).ok()
}

/// Load a scene file for the built-in spec. OBJ paths in it are relative to the file's
/// directory.
pub fn load(path: &Path) -> Result<ScreenScene, SceneError> {
    load_for(path, &Limits::builtin())
}

/// Load a scene file, checked against `limits`. OBJ paths in it are relative to the file's
/// directory.
pub fn load_for(path: &Path, limits: &Limits) -> Result<ScreenScene, SceneError> {
    load_full(path, limits).map(|l| l.scene)
}

/// [`load_for`], with the triangle counts and bounds.
pub fn load_full(path: &Path, limits: &Limits) -> Result<Loaded, SceneError> {
    let file = path.display().to_string();
    let read_err = |msg: String| SceneError::Read {
        file: file.clone(),
        source: std::io::Error::other(msg),
    };
    let bytes = limits::read_regular(path, limits.max_file_bytes).map_err(read_err)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        read_err(format!(
            "not UTF-8 text (at byte {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    parse_full(&text, &file, base, limits)
}

/// Parse scene text for the built-in spec. `file` names the text in messages (and gives the
/// default scene name, its stem); OBJ paths are relative to `base_dir`.
pub fn parse(text: &str, file: &str, base_dir: &Path) -> Result<ScreenScene, SceneError> {
    parse_for(text, file, base_dir, &Limits::builtin())
}

/// Parse scene text, checked against `limits` (see [`parse`]).
pub fn parse_for(
    text: &str,
    file: &str,
    base_dir: &Path,
    limits: &Limits,
) -> Result<ScreenScene, SceneError> {
    parse_full(text, file, base_dir, limits).map(|l| l.scene)
}

/// [`parse_for`], with the triangle counts and bounds.
pub fn parse_full(
    text: &str,
    file: &str,
    base_dir: &Path,
    limits: &Limits,
) -> Result<Loaded, SceneError> {
    // serde would also take a struct written as an array; a scene is an object.
    if let Some((i, c)) = text.char_indices().find(|(_, c)| !c.is_whitespace()) {
        if c != '{' {
            let line = text[..i].matches('\n').count() + 1;
            let column = text[..i]
                .rsplit('\n')
                .next()
                .map_or(0, |l| l.chars().count())
                + 1;
            return Err(SceneError::Format {
                file: file.to_string(),
                line,
                column,
                field: None,
                message: "expected a scene object `{ ... }`".to_string(),
            });
        }
    }
    let raw: format::SceneFile =
        serde_json::from_str(text).map_err(|e| json_error(&e, text, file))?;
    let stem = Path::new(file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| file.to_string());
    build::build(raw, file, base_dir, &stem, limits)
}

/// A built-in scene name, else a scene file path, for the built-in spec. Built-in names win
/// over files of the same name.
pub fn resolve(name_or_path: &str) -> Result<ScreenScene, SceneError> {
    resolve_for(name_or_path, &Limits::builtin())
}

/// A built-in scene name, else a scene file path, checked against `limits`.
pub fn resolve_for(name_or_path: &str, limits: &Limits) -> Result<ScreenScene, SceneError> {
    resolve_full(name_or_path, limits).map(|l| l.scene)
}

/// [`resolve_for`], with the triangle counts and bounds.
pub fn resolve_full(name_or_path: &str, limits: &Limits) -> Result<Loaded, SceneError> {
    if let Some(text) = builtin_json(name_or_path) {
        // A built-in scene too large for a narrow spec is an error, not an unknown name.
        let file = format!("scenes/{name_or_path}.json");
        return parse_full(text, &file, Path::new("."), limits);
    }
    let path = Path::new(name_or_path);
    if path.is_file() {
        return load_full(path, limits);
    }
    Err(SceneError::UnknownScene {
        name: name_or_path.to_string(),
        builtins: BUILTINS.iter().map(|b| b.0.to_string()).collect(),
    })
}

fn json_error(e: &serde_json::Error, text: &str, file: &str) -> SceneError {
    let (line, column) = (e.line(), e.column());
    let message = shadelsi_spec::json_message(e);
    if message.starts_with("number out of range") {
        if let Some(bad) = jsonpath::first_nonfinite_number(text) {
            return SceneError::Field {
                file: file.to_string(),
                field: bad.path,
                message: format!(
                    "number `{}` is out of range (not a finite 64-bit float) at line {}, \
                     column {}",
                    bad.text, bad.line, bad.column
                ),
            };
        }
    }
    match e.classify() {
        serde_json::error::Category::Data => SceneError::Format {
            file: file.to_string(),
            line,
            column,
            field: jsonpath::path_at(text, line, column),
            message,
        },
        _ => SceneError::Syntax {
            file: file.to_string(),
            line,
            column,
            message,
        },
    }
}
