//! The meshes' bounds and the `fit` camera that frames them: a perspective camera looking
//! along a given direction at the centre of the bounding box, far enough back that a sphere
//! around every vertex (plus a margin) fits the narrower field of view.

use serde::Serialize;

use crate::format::FitDef;
use crate::math::{length, normalize, scale, sub, V3};
use crate::project::Pending;
use crate::shapes::WorldMesh;
use crate::{MeshBounds, SceneBounds};

/// An axis-aligned box and the sphere around its centre that holds every vertex.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    pub min: V3,
    pub max: V3,
    /// The centre of the box.
    pub centre: V3,
    /// The largest distance of a vertex from `centre`.
    pub radius: f64,
}

/// A perspective camera, as a scene file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitCamera {
    pub eye: V3,
    pub target: V3,
    pub up: V3,
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
}

/// The bounds of the vertices that triangles use, over several meshes; None when empty.
pub(crate) fn bounds_of<'a>(meshes: impl Iterator<Item = &'a WorldMesh> + Clone) -> Option<Bounds> {
    let used = |m: &'a WorldMesh| {
        m.triangles
            .iter()
            .flatten()
            .map(|&i| m.positions[i as usize])
    };
    let mut it = meshes.clone().flat_map(used).peekable();
    let first = *it.peek()?;
    let (mut min, mut max) = (first, first);
    for p in it {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    let centre = [0, 1, 2].map(|k| 0.5 * (min[k] + max[k]));
    let radius = meshes
        .flat_map(used)
        .map(|p| length(sub(p, centre)))
        .fold(0.0, f64::max);
    Some(Bounds {
        min,
        max,
        centre,
        radius,
    })
}

/// Why a fit is impossible: (field suffix, message).
pub(crate) type FitProblem = (&'static str, String);

/// The camera that frames `b` in a `width` x `height` frame. The bounding sphere, enlarged by
/// the margin, touches the narrower side of the view; near and far enclose it.
pub(crate) fn fit(
    def: &FitDef,
    b: &Bounds,
    width: u32,
    height: u32,
) -> Result<FitCamera, FitProblem> {
    let dir =
        normalize(def.direction).ok_or(("direction", "zero-length view direction".to_string()))?;
    let fov = def.fov_y_deg;
    if !(fov.is_finite() && fov > 0.0 && fov < 180.0) {
        return Err((
            "fov_y_deg",
            format!("must be between 0 and 180 degrees (exclusive), got {fov}"),
        ));
    }
    if !(def.margin.is_finite() && def.margin >= 0.0) {
        return Err(("margin", format!("must be 0 or more, got {}", def.margin)));
    }
    if b.radius.is_nan() || b.radius <= 0.0 {
        return Err(("", "the meshes have no extent to frame".to_string()));
    }
    let half_v = (fov / 2.0).to_radians();
    let half_h = (f64::from(width) / f64::from(height) * half_v.tan()).atan();
    let r = b.radius * (1.0 + def.margin);
    let d = r / half_v.min(half_h).sin();
    Ok(FitCamera {
        eye: sub(b.centre, scale(dir, d)),
        target: b.centre,
        up: def.up,
        fov_y_deg: fov,
        near: d - r,
        far: d + r,
    })
}

/// The bounds of each camera mesh and of all (`all`), and the camera `def` makes of them.
pub(crate) fn scene_bounds(
    pending: &[Pending],
    all: Option<Bounds>,
    def: &FitDef,
    width: u32,
    height: u32,
) -> SceneBounds {
    let meshes = pending
        .iter()
        .filter_map(|p| match p {
            Pending::World { mesh, label, .. } => Some(MeshBounds {
                mesh: label.clone(),
                triangles: mesh.triangles.len(),
                bounds: bounds_of(std::iter::once(mesh)),
            }),
            Pending::Screen(_) => None,
        })
        .collect();
    SceneBounds {
        meshes,
        all,
        fit: all.and_then(|b| fit(def, &b, width, height).ok()),
    }
}
