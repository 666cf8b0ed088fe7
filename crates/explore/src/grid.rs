//! The grid file: base specs, variants of them, methods and scenes; its points are every
//! (base spec, variant, method, scene), in that nesting order, numbered from 0.
//!
//! ```json
//! {
//!   "specs": [{ "id": "paper" }, { "id": "mine", "file": "my-spec.json" }],
//!   "variants": [
//!     { "id": "base" },
//!     { "id": "queue8", "set": { "timing.span_queue": 8 } },
//!     { "id": "d30", "frac": { "d": 30 } }
//!   ],
//!   "methods": ["gouraud", "kai-cubic"],
//!   "scenes": ["torus", "../../tests/corpus/teapot-1920x1080.json"],
//!   "area": true
//! }
//! ```
//!
//! A variant that gives the same spec as one before it (the same [`variant::spec_hash`], e.g.
//! `bus.width` 64 on a base whose bus is already 64 bits) is not a point of its own: it is
//! listed in [`Grid::same_as`] instead, so no point is measured twice.
//!
//! A spec without `file` is the built-in one. Files (specs, and scenes whose entry ends in
//! `.json` or holds a `/`) are relative to the grid file's directory; any other scene entry is a
//! built-in scene name. A method is any name `shadelsi_setup::Method::parse` knows.

use crate::variant::{self, VariantDef};
use crate::ExploreError;
use serde::Deserialize;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use std::path::{Path, PathBuf};

/// A base spec of the grid file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseDef {
    pub id: String,
    /// The spec file, relative to the grid file; none: the built-in spec.
    #[serde(default)]
    pub file: Option<String>,
}

fn yes() -> bool {
    true
}

/// The grid file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridFile {
    pub specs: Vec<BaseDef>,
    /// The variants applied to every base spec; none: the base spec alone (`base`).
    #[serde(default)]
    pub variants: Vec<VariantDef>,
    pub methods: Vec<String>,
    pub scenes: Vec<String>,
    /// Measure yosys cells and flip-flops per spec (when yosys is installed).
    #[serde(default = "yes")]
    pub area: bool,
    /// kai-adaptive's bound (none: `shadelsi_setup::adaptive::DEFAULT_BOUND`).
    #[serde(default)]
    pub adaptive_bound: Option<crate::point::BoundDef>,
}

/// A scene of the grid: its name in the records and what to load.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneRef {
    /// The built-in name, or the file's stem.
    pub name: String,
    /// The built-in name or the resolved file path, for `shadelsi_scene::resolve_for`.
    pub source: String,
}

/// One spec of the grid: a base with a variant applied (or why that variant is invalid).
#[derive(Debug, Clone)]
pub struct GridSpec {
    /// `base/variant`.
    pub id: String,
    pub base: String,
    pub variant: VariantDef,
    pub spec: Result<Spec, String>,
    /// The spec's hash ([`variant::spec_hash`]) when it is valid.
    pub hash: Option<String>,
}

/// A loaded grid: every spec variant built, every method and scene resolved.
#[derive(Debug, Clone)]
pub struct Grid {
    pub file: String,
    pub specs: Vec<GridSpec>,
    pub methods: Vec<Method>,
    pub scenes: Vec<SceneRef>,
    pub area: bool,
    /// Variants left out as the same spec as one before them: (`base/variant`, the id of the
    /// spec kept), in grid order.
    pub same_as: Vec<(String, String)>,
}

/// One point of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Point {
    /// Position in the grid's point list.
    pub index: usize,
    pub spec: usize,
    pub method: usize,
    pub scene: usize,
}

fn field(file: &str, field: String, msg: impl Into<String>) -> ExploreError {
    ExploreError::Field {
        file: file.to_string(),
        field,
        msg: msg.into(),
    }
}

fn check_ids<'a>(
    file: &str,
    what: &str,
    ids: impl Iterator<Item = &'a str>,
) -> Result<(), ExploreError> {
    let mut seen: Vec<&str> = Vec::new();
    for (i, id) in ids.enumerate() {
        let ok = !id.is_empty()
            && id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c));
        if !ok {
            return Err(field(
                file,
                format!("{what}[{i}].id"),
                format!("expected letters, digits and - _ . +, got `{id}`"),
            ));
        }
        if seen.contains(&id) {
            return Err(field(
                file,
                format!("{what}[{i}].id"),
                format!("`{id}` is used twice"),
            ));
        }
        seen.push(id);
    }
    Ok(())
}

fn scene_ref(dir: &Path, entry: &str) -> SceneRef {
    if entry.ends_with(".json") || entry.contains('/') {
        let p: PathBuf = dir.join(entry);
        let name = Path::new(entry)
            .file_stem()
            .map_or_else(|| entry.to_string(), |s| s.to_string_lossy().into_owned());
        SceneRef {
            name,
            source: p.display().to_string(),
        }
    } else {
        SceneRef {
            name: entry.to_string(),
            source: entry.to_string(),
        }
    }
}

impl Grid {
    /// Read and check a grid file.
    pub fn load(path: &Path) -> Result<Grid, ExploreError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ExploreError::io(path, format!("cannot read: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Grid::parse(&text, &path.display().to_string(), dir)
    }

    /// Parse and check grid text; `file` names it in errors, `dir` is where its relative
    /// paths start.
    pub fn parse(text: &str, file: &str, dir: &Path) -> Result<Grid, ExploreError> {
        let g: GridFile = serde_json::from_str(text).map_err(|e| ExploreError::Json {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            msg: shadelsi_spec::json_message(&e),
        })?;
        for (what, n) in [
            ("specs", g.specs.len()),
            ("methods", g.methods.len()),
            ("scenes", g.scenes.len()),
        ] {
            if n == 0 {
                return Err(field(file, what.into(), "expected at least one entry"));
            }
        }
        check_ids(file, "specs", g.specs.iter().map(|s| s.id.as_str()))?;
        let variants = if g.variants.is_empty() {
            vec![VariantDef::base()]
        } else {
            g.variants.clone()
        };
        check_ids(file, "variants", variants.iter().map(|v| v.id.as_str()))?;
        for (i, v) in variants.iter().enumerate() {
            v.check()
                .map_err(|(f, m)| field(file, format!("variants[{i}].{f}"), m))?;
        }
        let bound = match g.adaptive_bound {
            None => shadelsi_setup::adaptive::DEFAULT_BOUND,
            Some(b) => b.bound().ok_or_else(|| {
                field(
                    file,
                    "adaptive_bound".into(),
                    "expected mean and edge in 0..=65.535 LSB",
                )
            })?,
        };
        let methods = g
            .methods
            .iter()
            .enumerate()
            .map(|(i, m)| {
                Method::parse(m)
                    .map(|m| match m {
                        Method::KaiAdaptive(_) => Method::KaiAdaptive(bound),
                        m => m,
                    })
                    .ok_or_else(|| {
                        field(
                            file,
                            format!("methods[{i}]"),
                            format!("unknown method `{m}`, expected one of {}", Method::names()),
                        )
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let scenes: Vec<SceneRef> = g.scenes.iter().map(|s| scene_ref(dir, s)).collect();
        for (i, s) in scenes.iter().enumerate() {
            if scenes[..i].iter().any(|t| t.name == s.name) {
                return Err(field(
                    file,
                    format!("scenes[{i}]"),
                    format!("two scenes are named `{}`", s.name),
                ));
            }
            // Bad scene input is the grid's error, found before any point runs.
            shadelsi_scene::resolve(&s.source)
                .map_err(|e| field(file, format!("scenes[{i}]"), e.to_string()))?;
        }
        let mut specs: Vec<GridSpec> = Vec::new();
        let mut same_as = Vec::new();
        for (i, b) in g.specs.iter().enumerate() {
            let base = match &b.file {
                None => Spec::builtin(),
                Some(f) => Spec::load(&dir.join(f))
                    .map_err(|e| field(file, format!("specs[{i}].file"), e.to_string()))?,
            };
            for (vi, v) in variants.iter().enumerate() {
                for (path, value) in &v.set {
                    variant::check_set(&base, path, value).map_err(|m| {
                        field(
                            file,
                            format!("variants[{vi}].set.{path}"),
                            format!("{m} (base spec `{}`)", b.id),
                        )
                    })?;
                }
                let id = format!("{}/{}", b.id, v.id);
                let spec = variant::apply(&base, v, &id);
                let hash = spec.as_ref().ok().map(variant::spec_hash);
                if let Some(kept) = specs.iter().find(|s| hash.is_some() && s.hash == hash) {
                    same_as.push((id, kept.id.clone()));
                    continue;
                }
                specs.push(GridSpec {
                    id,
                    base: b.id.clone(),
                    variant: v.clone(),
                    spec,
                    hash,
                });
            }
        }
        Ok(Grid {
            file: file.to_string(),
            specs,
            methods,
            scenes,
            area: g.area,
            same_as,
        })
    }

    /// Every point, in order: spec (base, then variant), method, scene.
    pub fn points(&self) -> Vec<Point> {
        let mut v = Vec::new();
        for spec in 0..self.specs.len() {
            for method in 0..self.methods.len() {
                for scene in 0..self.scenes.len() {
                    v.push(Point {
                        index: v.len(),
                        spec,
                        method,
                        scene,
                    });
                }
            }
        }
        v
    }

    /// The key of a point in the JSON Lines file (see [`crate::point::Record::key`]).
    /// kai-adaptive's bound of method `m` (other methods: none).
    pub fn bound(&self, m: usize) -> Option<shadelsi_setup::adaptive::Bound> {
        match self.methods[m] {
            Method::KaiAdaptive(b) => Some(b),
            _ => None,
        }
    }

    pub fn key(&self, p: &Point) -> String {
        let s = &self.specs[p.spec];
        crate::point::key(
            &s.id,
            s.hash.as_deref(),
            &crate::point::method_key(self.methods[p.method].name(), self.bound(p.method)),
            &self.scenes[p.scene].name,
        )
    }
}
