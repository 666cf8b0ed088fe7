//! The raw JSON scene format, as serde reads it. Every struct denies unknown fields, so a
//! misspelt key is an error with its line and column. Every object of the format is read
//! through [`Obj`], which refuses the positional array serde would also take for a struct;
//! vectors are read by [`vec3`], which names a wrong length. Semantic checks (ranges, lengths,
//! indices, names) are done afterwards in `build`, with field paths.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

use crate::math::V3;
use crate::Material;

/// What an object of the format is called in messages ("a camera object").
pub trait Described {
    const WHAT: &'static str;
}

/// A JSON object read as `T`. serde takes a struct written as a positional array too (`[1,
/// 2]` for `{"a": 1, "b": 2}`); a scene's objects are objects, so an array is refused.
#[derive(Debug, Clone, PartialEq)]
pub struct Obj<T>(pub T);

impl<T> std::ops::Deref for Obj<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<'de, T: Deserialize<'de> + Described> Deserialize<'de> for Obj<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct ObjVisitor<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Described> Visitor<'de> for ObjVisitor<T> {
            type Value = Obj<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "{} `{{ ... }}`", T::WHAT)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Obj<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Obj)
            }
        }
        d.deserialize_map(ObjVisitor(PhantomData))
    }
}

macro_rules! described {
    ($($t:ty => $what:literal),* $(,)?) => {
        $(impl Described for $t { const WHAT: &'static str = $what; })*
    };
}

described! {
    SceneFile => "a scene object",
    LightDef => "a light object",
    CameraFile => "a camera object",
    FitDef => "a fit camera object",
    OrthographicDef => "an orthographic camera object",
    PerspectiveDef => "a perspective camera object",
    MeshDef => "a mesh object",
    TransformDef => "a transform object",
    UvSphereDef => "a uv_sphere object",
    IcosphereDef => "an icosphere object",
    TorusDef => "a torus object",
    CylinderDef => "a cylinder object",
    PlaneDef => "a plane object",
    ObjDef => "an obj object",
    ScreenTrianglesDef => "a screen_triangles object",
    Material => "a material object",
}

/// An array of exactly 3 numbers (serde's own `[f64; 3]` says only "trailing characters"
/// for a fourth).
struct Vec3Visitor;

impl<'de> Visitor<'de> for Vec3Visitor {
    type Value = V3;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of 3 numbers `[x, y, z]`")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<V3, A::Error> {
        let mut v = [0.0; 3];
        let mut n = 0usize;
        while let Some(c) = seq.next_element::<f64>()? {
            if let Some(slot) = v.get_mut(n) {
                *slot = c;
            }
            n += 1;
        }
        if n == 3 {
            Ok(v)
        } else {
            Err(de::Error::invalid_length(n, &self))
        }
    }
}

/// A vector field: an array of exactly 3 numbers.
pub fn vec3<'de, D: Deserializer<'de>>(d: D) -> Result<V3, D::Error> {
    d.deserialize_seq(Vec3Visitor)
}

/// A list of vectors, each an array of exactly 3 numbers.
pub fn vec3_list<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<V3>, D::Error> {
    struct One(V3);
    impl<'de> Deserialize<'de> for One {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            vec3(d).map(One)
        }
    }
    Vec::<One>::deserialize(d).map(|v| v.into_iter().map(|o| o.0).collect())
}

/// A whole number 0..=2^32 - 1. JSON's `-0` is the number 0 (serde would call it "floating
/// point -0.0").
pub fn whole<'de, D: Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    struct WholeVisitor;
    impl Visitor<'_> for WholeVisitor {
        type Value = u32;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a whole number 0..=4294967295")
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<u32, E> {
            u32::try_from(v).map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<u32, E> {
            u32::try_from(v).map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<u32, E> {
            if v == 0.0 {
                Ok(0)
            } else {
                Err(E::invalid_value(de::Unexpected::Float(v), &self))
            }
        }
    }
    d.deserialize_any(WholeVisitor)
}

/// A whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a scene object")]
pub struct SceneFile {
    /// Display name; defaults to the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// Frame width in pixels, 1..=2^coord_bits - 1 (4095).
    #[serde(deserialize_with = "whole")]
    pub width: u32,
    /// Frame height in pixels, 1..=2^coord_bits - 1 (4095).
    #[serde(deserialize_with = "whole")]
    pub height: u32,
    /// The camera; a default perspective camera when absent.
    #[serde(default)]
    pub camera: Option<Obj<CameraFile>>,
    /// The one directional light.
    pub light: Obj<LightDef>,
    /// The default material (for meshes that name none).
    #[serde(default)]
    pub material: Option<Obj<Material>>,
    /// Named materials.
    #[serde(default)]
    pub materials: BTreeMap<String, Obj<Material>>,
    /// The meshes, in drawing order.
    pub meshes: Vec<Obj<MeshDef>>,
}

/// The directional light.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a light object")]
pub struct LightDef {
    /// Direction from the surface toward the light (normalised on load).
    #[serde(deserialize_with = "vec3")]
    pub direction: V3,
}

/// A camera as written: exactly one of `orthographic`, `perspective` or `fit` (checked in
/// `build`, which names the field; serde's enum would say only "expected value" for `{}`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a camera object")]
pub struct CameraFile {
    #[serde(default)]
    pub orthographic: Option<Obj<OrthographicDef>>,
    #[serde(default)]
    pub perspective: Option<Obj<PerspectiveDef>>,
    #[serde(default)]
    pub fit: Option<Obj<FitDef>>,
}

impl CameraFile {
    /// The one camera kind, or a message saying what was found.
    pub fn kind(&self) -> Result<CameraDef, String> {
        const ONE: &str = "a camera has exactly one of `orthographic`, `perspective` or `fit`";
        let mut found = Vec::new();
        if let Some(o) = &self.orthographic {
            found.push(("orthographic", CameraDef::Orthographic(o.0.clone())));
        }
        if let Some(p) = &self.perspective {
            found.push(("perspective", CameraDef::Perspective(p.0.clone())));
        }
        if let Some(f) = &self.fit {
            found.push(("fit", CameraDef::Fit(f.0.clone())));
        }
        match found.len() {
            0 => Err(format!("{ONE}; found none")),
            1 => Ok(found.remove(0).1),
            _ => Err(format!(
                "{ONE}; found both `{}` and `{}`",
                found[0].0, found[1].0
            )),
        }
    }
}

/// The camera kind, once checked.
#[derive(Debug, Clone)]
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
    #[serde(deserialize_with = "vec3")]
    pub direction: V3,
    #[serde(deserialize_with = "vec3")]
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
    #[serde(deserialize_with = "vec3")]
    pub eye: V3,
    #[serde(deserialize_with = "vec3")]
    pub target: V3,
    #[serde(deserialize_with = "vec3")]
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
    #[serde(deserialize_with = "vec3")]
    pub eye: V3,
    #[serde(deserialize_with = "vec3")]
    pub target: V3,
    #[serde(deserialize_with = "vec3")]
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
    pub uv_sphere: Option<Obj<UvSphereDef>>,
    #[serde(default)]
    pub icosphere: Option<Obj<IcosphereDef>>,
    #[serde(default)]
    pub torus: Option<Obj<TorusDef>>,
    #[serde(default)]
    pub cylinder: Option<Obj<CylinderDef>>,
    #[serde(default)]
    pub plane: Option<Obj<PlaneDef>>,
    #[serde(default)]
    pub obj: Option<Obj<ObjDef>>,
    #[serde(default)]
    pub screen_triangles: Option<Obj<ScreenTrianglesDef>>,
    /// Name of an entry of `materials`; the default `material` when absent.
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub transform: Option<Obj<TransformDef>>,
    /// Draw back faces with flipped normals instead of culling them.
    #[serde(default)]
    pub two_sided: bool,
}

/// Scale, then rotate (about X, then Y, then Z), then translate.
#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a transform object")]
pub struct TransformDef {
    #[serde(deserialize_with = "vec3")]
    pub translate: V3,
    pub scale: ScaleDef,
    #[serde(deserialize_with = "vec3")]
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
    #[serde(deserialize_with = "vec3")]
    PerAxis(V3),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(default, deny_unknown_fields, expecting = "a uv_sphere object")]
pub struct UvSphereDef {
    pub radius: f64,
    /// Divisions around the Y axis.
    #[serde(deserialize_with = "whole")]
    pub segments: u32,
    /// Divisions from pole to pole.
    #[serde(deserialize_with = "whole")]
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
    #[serde(deserialize_with = "whole")]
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
    #[serde(deserialize_with = "whole")]
    pub segments: u32,
    /// Divisions around the tube.
    #[serde(deserialize_with = "whole")]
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
    #[serde(deserialize_with = "whole")]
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
    #[serde(deserialize_with = "vec3_list")]
    pub positions: Vec<V3>,
    #[serde(deserialize_with = "vec3_list")]
    pub normals: Vec<V3>,
    pub indices: Vec<[u32; 3]>,
}
