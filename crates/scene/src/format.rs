//! The raw JSON scene format, as serde reads it. Every struct denies unknown fields, so a
//! misspelt key is an error with its line and column. Semantic checks (ranges, lengths,
//! indices, names) are done afterwards in `build`, with field paths.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::math::V3;
use crate::Material;

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a scene object")]
pub struct SceneFile {
    /// Display name; defaults to the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// Frame width in pixels, 1..=2^coord_bits - 1 (4095).
    pub width: u32,
    /// Frame height in pixels, 1..=2^coord_bits - 1 (4095).
    pub height: u32,
    /// The camera; a default perspective camera when absent.
    #[serde(default)]
    pub camera: Option<CameraDef>,
    /// The one directional light.
    pub light: LightDef,
    /// The default material (for meshes that name none).
    #[serde(default)]
    pub material: Option<Material>,
    /// Named materials.
    #[serde(default)]
    pub materials: BTreeMap<String, Material>,
    /// The meshes, in drawing order.
    pub meshes: Vec<MeshDef>,
}

/// The directional light.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a light object")]
pub struct LightDef {
    /// Direction from the surface toward the light (normalised on load).
    pub direction: V3,
}

/// A camera: `{"orthographic": {...}}`, `{"perspective": {...}}` or `{"fit": {...}}`.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum CameraDef {
    Orthographic(OrthographicDef),
    Perspective(PerspectiveDef),
    Fit(FitDef),
}

/// A perspective camera placed to frame the meshes' bounding sphere.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a fit camera object")]
pub struct FitDef {
    /// The direction the camera looks along (from the eye toward the meshes).
    pub direction: V3,
    pub up: V3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f64,
    /// Room around the bounding sphere, as a fraction of its radius.
    pub margin: f64,
}

impl Default for FitDef {
    fn default() -> Self {
        FitDef {
            direction: [0.0, 0.0, -1.0],
            up: [0.0, 1.0, 0.0],
            fov_y_deg: 30.0,
            margin: 0.05,
        }
    }
}

/// An orthographic camera.
#[derive(Debug, Clone, Deserialize)]
#[serde(
    default,
    deny_unknown_fields,
    expecting = "an orthographic camera object"
)]
pub struct OrthographicDef {
    pub eye: V3,
    pub target: V3,
    pub up: V3,
    /// World units visible vertically.
    pub height: f64,
    pub near: f64,
    pub far: f64,
}

impl Default for OrthographicDef {
    fn default() -> Self {
        OrthographicDef {
            eye: [0.0, 0.0, 4.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            height: 3.0,
            near: 1.0,
            far: 20.0,
        }
    }
}

/// A perspective camera.
#[derive(Debug, Clone, Deserialize)]
#[serde(
    default,
    deny_unknown_fields,
    expecting = "a perspective camera object"
)]
pub struct PerspectiveDef {
    pub eye: V3,
    pub target: V3,
    pub up: V3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
}

impl Default for PerspectiveDef {
    fn default() -> Self {
        PerspectiveDef {
            eye: [0.0, 0.0, 4.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_deg: 40.0,
            near: 1.0,
            far: 20.0,
        }
    }
}

/// One mesh: exactly one of the kind fields, plus an optional material name and transform.
/// (A struct of options rather than a flattened enum, so that unknown fields are still
/// rejected with their line and column.)
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a mesh object")]
pub struct MeshDef {
    #[serde(default)]
    pub uv_sphere: Option<UvSphereDef>,
    #[serde(default)]
    pub icosphere: Option<IcosphereDef>,
    #[serde(default)]
    pub torus: Option<TorusDef>,
    #[serde(default)]
    pub cylinder: Option<CylinderDef>,
    #[serde(default)]
    pub plane: Option<PlaneDef>,
    #[serde(default)]
    pub obj: Option<ObjDef>,
    #[serde(default)]
    pub screen_triangles: Option<ScreenTrianglesDef>,
    /// Name of an entry of `materials`; the default `material` when absent.
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub transform: Option<TransformDef>,
    /// Draw back faces with flipped normals instead of culling them.
    #[serde(default)]
    pub two_sided: bool,
}

/// Scale, then rotate (about X, then Y, then Z), then translate.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a transform object")]
pub struct TransformDef {
    pub translate: V3,
    pub scale: ScaleDef,
    pub rotate_deg: V3,
}

impl Default for TransformDef {
    fn default() -> Self {
        TransformDef {
            translate: [0.0; 3],
            scale: ScaleDef::Uniform(1.0),
            rotate_deg: [0.0; 3],
        }
    }
}

/// A uniform scale factor or one per axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged, expecting = "a number or an array of three numbers")]
pub enum ScaleDef {
    Uniform(f64),
    PerAxis(V3),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a uv_sphere object")]
pub struct UvSphereDef {
    pub radius: f64,
    /// Divisions around the Y axis.
    pub segments: u32,
    /// Divisions from pole to pole.
    pub rings: u32,
}

impl Default for UvSphereDef {
    fn default() -> Self {
        UvSphereDef {
            radius: 1.0,
            segments: 32,
            rings: 16,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "an icosphere object")]
pub struct IcosphereDef {
    pub radius: f64,
    pub subdivisions: u32,
}

impl Default for IcosphereDef {
    fn default() -> Self {
        IcosphereDef {
            radius: 1.0,
            subdivisions: 2,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a torus object")]
pub struct TorusDef {
    pub major_radius: f64,
    pub minor_radius: f64,
    /// Divisions around the Y axis.
    pub segments: u32,
    /// Divisions around the tube.
    pub sides: u32,
}

impl Default for TorusDef {
    fn default() -> Self {
        TorusDef {
            major_radius: 1.0,
            minor_radius: 0.35,
            segments: 32,
            sides: 16,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a cylinder object")]
pub struct CylinderDef {
    pub radius: f64,
    /// Along Y, centred on the origin.
    pub height: f64,
    pub segments: u32,
    /// Flat discs at both ends.
    pub caps: bool,
}

impl Default for CylinderDef {
    fn default() -> Self {
        CylinderDef {
            radius: 1.0,
            height: 2.0,
            segments: 32,
            caps: true,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a plane object")]
pub struct PlaneDef {
    /// Width along X and height along Y; the plane faces +Z.
    pub size: [f64; 2],
    pub divisions: [u32; 2],
}

impl Default for PlaneDef {
    fn default() -> Self {
        PlaneDef {
            size: [2.0, 2.0],
            divisions: [1, 1],
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "an obj object")]
pub struct ObjDef {
    /// Relative to the directory of the scene file.
    pub path: String,
    /// Compute area-weighted smooth normals even when the file has normals.
    #[serde(default)]
    pub smooth_normals: bool,
    /// Computed normals are split where faces meet at a sharper angle than this (degrees).
    #[serde(default)]
    pub crease_angle_deg: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a screen_triangles object")]
pub struct ScreenTrianglesDef {
    pub positions: Vec<V3>,
    pub normals: Vec<V3>,
    pub indices: Vec<[u32; 3]>,
}
