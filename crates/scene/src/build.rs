//! From the parsed file to a [`ScreenScene`]: semantic checks with field paths, procedural
//! and OBJ meshes, transforms, the camera, culling, and the projection to screen space.

use std::collections::BTreeMap;
use std::path::Path;

use crate::camera::{Camera, Projection};
use crate::error::SceneError;
use crate::fit::{bounds_of, fit, scene_bounds, Bounds};
use crate::format::{
    CameraDef, CylinderDef, FitDef, IcosphereDef, MeshDef, Obj, ObjDef, PlaneDef, ScaleDef,
    SceneFile, ScreenTrianglesDef, TorusDef, TransformDef, UvSphereDef,
};
use crate::math::{normalize, V3};
use crate::project::{project_all, Pending};
use crate::shapes::{self, WorldMesh};
use crate::{halfway, Loaded, Material, SceneBounds, ScreenMesh, ScreenScene, TriangleCounts};

/// Largest frame side of the built-in hw-spec, `2^coord_bits - 1` (4095 for 12-bit screen
/// coordinates); for [`crate::stress_scene`], which is made for the built-in chip.
pub fn max_frame_side() -> u32 {
    crate::Limits::builtin().max_side()
}
/// A warning when the hw-spec's error budget does not keep the chip within 1 LSB of its
/// method for this material (`Spec::error_bound`: for the built-in spec and specular 1, from
/// shininess 500 or so, and any shininess between 0 and 1, whose power curve is infinitely
/// steep at 0).
fn glossy_warning(spec: &shadelsi_spec::Spec, label: &str, m: &Material) -> Option<String> {
    let b = spec.error_bound(m.specular, m.shininess).total();
    (b >= 1.0).then(|| {
        format!(
            "{label}: specular {} with shininess {} is beyond what the power table keeps within \
             1 LSB of the method (predicted bound {b:.2} LSB; the built-in hw-spec promises 1 LSB \
             for specular up to 1 with shininess 0 or 1 to 256)",
            m.specular, m.shininess
        )
    })
}

/// Largest segment, ring, side and division count of a procedural mesh.
const MAX_COUNT: u32 = 4096;
/// Most subdivisions of an icosphere.
const MAX_SUBDIVISIONS: u32 = 8;

/// Most triangles one procedural mesh may have.
pub const MAX_MESH_TRIANGLES: u64 = 1 << 22;

/// Material used by meshes that name none when the file has no top-level `material`.
pub fn default_material() -> Material {
    Material {
        ambient: 0.1,
        diffuse: 0.7,
        specular: 0.4,
        shininess: 20.0,
        ramp: None,
    }
}

struct Ctx<'a> {
    file: &'a str,
    limits: &'a crate::Limits,
    /// Triangles of the meshes taken so far, against `limits.max_triangles`.
    triangles: std::cell::Cell<u64>,
}

impl Ctx<'_> {
    /// Count `n` more triangles for mesh `base`, before they are made: refused past the
    /// per-mesh limit or the scene's limit.
    fn take_triangles(&self, base: &str, n: u64) -> Result<(), SceneError> {
        if n > MAX_MESH_TRIANGLES {
            return Err(self.err(
                base,
                format!(
                    "would make {n} triangles, more than the limit of {MAX_MESH_TRIANGLES} per \
                     mesh"
                ),
            ));
        }
        let total = self.triangles.get().saturating_add(n);
        self.within_triangle_limit(base, total)?;
        self.triangles.set(total);
        Ok(())
    }

    fn within_triangle_limit(&self, base: &str, total: u64) -> Result<(), SceneError> {
        let max = self.limits.max_triangles;
        if total > max {
            return Err(self.err(
                base,
                format!(
                    "would bring the scene to {total} triangles (about {} MiB), more than the \
                     limit of {max} (raise it with --max-triangles)",
                    crate::estimate_bytes(total, 0) >> 20
                ),
            ));
        }
        Ok(())
    }

    /// Refuse, before any mesh is made, a scene whose procedural meshes alone pass the
    /// triangle limit (their counts are in the file), naming the mesh where the total does.
    fn procedural_total(&self, defs: &[Obj<MeshDef>]) -> Result<(), SceneError> {
        let mut total = 0u64;
        for (i, d) in defs.iter().enumerate() {
            total = total.saturating_add(procedural_triangles(d));
            self.within_triangle_limit(&format!("meshes[{i}]"), total)?;
        }
        Ok(())
    }

    fn err(&self, field: impl Into<String>, message: impl std::fmt::Display) -> SceneError {
        SceneError::field_err(self.file, field, message)
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("{v} is not a finite number")))
        }
    }

    fn positive(&self, field: &str, v: f64) -> Result<f64, SceneError> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be greater than 0, got {v}")))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<f64, SceneError> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be 0 or more, got {v}")))
        }
    }

    fn count(&self, field: &str, v: u32, lo: u32, hi: u32) -> Result<u32, SceneError> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be {lo}..={hi}, got {v}")))
        }
    }

    fn vector(&self, field: &str, v: V3) -> Result<V3, SceneError> {
        for (k, c) in v.iter().enumerate() {
            self.finite(&format!("{field}[{k}]"), *c)?;
        }
        Ok(v)
    }

    fn unit(&self, field: &str, v: V3, what: &str) -> Result<V3, SceneError> {
        self.vector(field, v)?;
        normalize(v).ok_or_else(|| self.err(field, format!("zero-length {what}")))
    }

    fn material(&self, field: &str, m: &Material) -> Result<(), SceneError> {
        self.non_negative(&format!("{field}.ambient"), m.ambient)?;
        self.non_negative(&format!("{field}.diffuse"), m.diffuse)?;
        self.non_negative(&format!("{field}.specular"), m.specular)?;
        self.non_negative(&format!("{field}.shininess"), m.shininess)?;
        if let Some(r) = &m.ramp {
            if r.len() < 2 {
                return Err(self.err(
                    format!("{field}.ramp"),
                    format!(
                        "a colour ramp needs at least 2 colours (for intensity 0 and 1), got {}",
                        r.len()
                    ),
                ));
            }
        }
        Ok(())
    }

    fn camera(
        &self,
        def: Option<CameraDef>,
        bounds: Option<&Bounds>,
        width: u32,
        height: u32,
    ) -> Result<Camera, SceneError> {
        let mut def = def.unwrap_or_else(|| CameraDef::Perspective(Default::default()));
        let fitted = matches!(def, CameraDef::Fit(_));
        if let CameraDef::Fit(fd) = &def {
            let f = |s: &str| format!("camera.fit{}{s}", if s.is_empty() { "" } else { "." });
            self.vector(&f("direction"), fd.direction)?;
            self.vector(&f("up"), fd.up)?;
            let b = bounds.ok_or_else(|| self.err(f(""), "there are no meshes to frame"))?;
            let c = fit(fd, b, width, height).map_err(|(field, m)| self.err(f(field), m))?;
            def = CameraDef::Perspective(crate::format::PerspectiveDef {
                eye: c.eye,
                target: c.target,
                up: c.up,
                fov_y_deg: c.fov_y_deg,
                near: c.near,
                far: c.far,
            });
        }
        let (base, eye, target, up, near, far) = match &def {
            CameraDef::Perspective(p) => {
                ("camera.perspective", p.eye, p.target, p.up, p.near, p.far)
            }
            CameraDef::Orthographic(o) => {
                ("camera.orthographic", o.eye, o.target, o.up, o.near, o.far)
            }
            CameraDef::Fit(_) => return Err(self.err("camera.fit", "internal: not resolved")),
        };
        let base = if fitted { "camera.fit" } else { base };
        let f = |s: &str| format!("{base}.{s}");
        self.vector(&f("eye"), eye)?;
        self.vector(&f("target"), target)?;
        self.vector(&f("up"), up)?;
        self.finite(&f("near"), near)?;
        self.finite(&f("far"), far)?;
        let (right, true_up, forward) =
            Camera::frame(eye, target, up).map_err(|(field, msg)| self.err(f(field), msg))?;
        let projection = match &def {
            CameraDef::Perspective(p) => {
                self.positive(&f("near"), near)?;
                let fov = self.finite(&f("fov_y_deg"), p.fov_y_deg)?;
                if !(fov > 0.0 && fov < 180.0) {
                    return Err(self.err(
                        f("fov_y_deg"),
                        format!("must be between 0 and 180 degrees (exclusive), got {fov}"),
                    ));
                }
                let focal = height as f64 / 2.0 / (fov.to_radians() / 2.0).tan();
                Projection::Perspective { focal }
            }
            CameraDef::Orthographic(o) => {
                let h = self.positive(&f("height"), o.height)?;
                Projection::Orthographic {
                    scale: height as f64 / h,
                }
            }
            CameraDef::Fit(_) => return Err(self.err(base, "internal: not resolved")),
        };
        if far <= near {
            return Err(self.err(
                f("far"),
                format!("must be greater than near ({near}), got {far}"),
            ));
        }
        Ok(Camera {
            eye,
            right,
            up: true_up,
            forward,
            near,
            far,
            projection,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
        })
    }
}

/// One mesh's kind, borrowed from its definition.
enum Kind<'a> {
    UvSphere(&'a UvSphereDef),
    Icosphere(&'a IcosphereDef),
    Torus(&'a TorusDef),
    Cylinder(&'a CylinderDef),
    Plane(&'a PlaneDef),
    Obj(&'a ObjDef),
    Screen(&'a ScreenTrianglesDef),
}

/// A lower bound on a mesh's triangles from its counts alone (counts out of range are
/// clamped into it; their own check names them later): 0 for OBJ and screen meshes.
fn procedural_triangles(m: &MeshDef) -> u64 {
    const MAX: u32 = MAX_COUNT;
    let mut n = 0;
    if let Some(d) = m.uv_sphere.as_deref() {
        n += shapes::uv_sphere_triangles(d.segments.clamp(3, MAX), d.rings.clamp(2, MAX));
    }
    if let Some(d) = m.icosphere.as_deref() {
        n += shapes::icosphere_triangles(d.subdivisions.min(MAX_SUBDIVISIONS));
    }
    if let Some(d) = m.torus.as_deref() {
        n += shapes::torus_triangles(d.segments.clamp(3, MAX), d.sides.clamp(3, MAX));
    }
    if let Some(d) = m.cylinder.as_deref() {
        n += shapes::cylinder_triangles(d.segments.clamp(3, MAX), d.caps);
    }
    if let Some(d) = m.plane.as_deref() {
        n += shapes::plane_triangles(d.divisions[0].clamp(1, MAX), d.divisions[1].clamp(1, MAX));
    }
    n
}

/// The kinds present in a mesh definition, with their field names.
fn kinds(m: &MeshDef) -> Vec<(&'static str, Kind<'_>)> {
    let mut v = Vec::new();
    if let Some(d) = m.uv_sphere.as_deref() {
        v.push(("uv_sphere", Kind::UvSphere(d)));
    }
    if let Some(d) = m.icosphere.as_deref() {
        v.push(("icosphere", Kind::Icosphere(d)));
    }
    if let Some(d) = m.torus.as_deref() {
        v.push(("torus", Kind::Torus(d)));
    }
    if let Some(d) = m.cylinder.as_deref() {
        v.push(("cylinder", Kind::Cylinder(d)));
    }
    if let Some(d) = m.plane.as_deref() {
        v.push(("plane", Kind::Plane(d)));
    }
    if let Some(d) = m.obj.as_deref() {
        v.push(("obj", Kind::Obj(d)));
    }
    if let Some(d) = m.screen_triangles.as_deref() {
        v.push(("screen_triangles", Kind::Screen(d)));
    }
    v
}

const KINDS: &str =
    "`uv_sphere`, `icosphere`, `torus`, `cylinder`, `plane`, `obj` or `screen_triangles`";

/// The whole scene: the frame, the materials, the light, every mesh (a fit camera needs
/// their bounds), then the camera and the projection to screen space.
pub(crate) fn build(
    sf: SceneFile,
    file: &str,
    base_dir: &Path,
    default_name: &str,
    limits: &crate::Limits,
) -> Result<Loaded, SceneError> {
    let cx = Ctx {
        file,
        limits,
        triangles: std::cell::Cell::new(0),
    };
    let (width, height) = frame_size(&cx, &sf, limits)?;
    let table = material_table(&cx, &sf, limits)?;
    let light = cx.unit("light.direction", sf.light.direction, "light direction")?;
    let camera = match &sf.camera {
        Some(c) => Some(c.kind().map_err(|m| cx.err("camera", m))?),
        None => None,
    };

    let mut warnings = table.gloss_warnings;
    let (pending, mut counts) = gather_meshes(
        &cx,
        &sf.meshes,
        &table.by_name,
        (width, height),
        base_dir,
        &mut warnings,
    )?;
    let view = project_scene(
        &cx,
        &sf,
        camera,
        pending,
        (width, height),
        &mut counts,
        &mut warnings,
    )?;

    check_spans(&cx, &view.meshes, height)?;
    let light = match &view.camera {
        Some(c) => normalize(c.direction_to_screen(light)).unwrap_or(light),
        None => light,
    };
    let scene = ScreenScene {
        name: sf.name.unwrap_or_else(|| default_name.to_string()),
        width,
        height,
        light,
        halfway: halfway(light),
        materials: table.materials,
        meshes: view.meshes,
        warnings,
        notes: view.notes,
    };
    Ok(Loaded {
        scene,
        counts,
        bounds: view.bounds,
    })
}

/// The spans the triangles will make (their rows within the frame), refused past the limit
/// before the setup makes them.
fn check_spans(cx: &Ctx, meshes: &[ScreenMesh], height: u32) -> Result<(), SceneError> {
    let spans = span_estimate(meshes, height);
    let max = cx.limits.max_spans;
    if spans > max {
        let triangles: usize = meshes.iter().map(|m| m.triangles.len()).sum();
        return Err(cx.err(
            "meshes",
            format!(
                "the {triangles} triangles would make about {spans} spans (about {} MiB), more \
                 than the limit of {max} (raise it with --max-spans)",
                crate::estimate_bytes(triangles as u64, spans) >> 20
            ),
        ));
    }
    Ok(())
}

/// An upper bound on the spans of the triangles: the pixel rows each one reaches within the
/// frame (a row's centre at j + 0.5).
pub(crate) fn span_estimate(meshes: &[ScreenMesh], height: u32) -> u64 {
    let mut spans = 0u64;
    for m in meshes {
        for t in &m.triangles {
            let ys = t.map(|i| m.positions[i as usize][1]);
            let lo = ys.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let j0 = (lo - 0.5).ceil().max(0.0);
            let j1 = (hi - 0.5).floor().min(f64::from(height) - 1.0);
            if j1 >= j0 {
                spans = spans.saturating_add((j1 - j0) as u64 + 1);
            }
        }
    }
    spans
}

/// The frame's width and height, each within what the chip's screen coordinates reach.
fn frame_size(cx: &Ctx, sf: &SceneFile, limits: &crate::Limits) -> Result<(u32, u32), SceneError> {
    let max = limits.max_side();
    for (field, v) in [("width", sf.width), ("height", sf.height)] {
        if !(1..=max).contains(&v) {
            return Err(cx.err(
                field,
                format!(
                    "{v} is out of range: must be 1..={max} (the chip's screen coordinates are \
                     {} bits)",
                    limits.coord_bits
                ),
            ));
        }
    }
    Ok((sf.width, sf.height))
}

/// The file's materials, checked: index 0 is the default, then the named ones in name order.
struct MaterialTable {
    materials: Vec<Material>,
    /// Index into `materials` of each named material.
    by_name: BTreeMap<String, usize>,
    /// One warning per material the hw-spec's error budget does not keep within 1 LSB.
    gloss_warnings: Vec<String>,
}

fn material_table(
    cx: &Ctx,
    sf: &SceneFile,
    limits: &crate::Limits,
) -> Result<MaterialTable, SceneError> {
    let mut materials = Vec::new();
    match &sf.material {
        Some(m) => {
            cx.material("material", m)?;
            materials.push(m.0.clone());
        }
        None => materials.push(default_material()),
    }
    let mut by_name = BTreeMap::new();
    for (name, m) in &sf.materials {
        cx.material(&format!("materials.{name}"), m)?;
        by_name.insert(name.clone(), materials.len());
        materials.push(m.0.clone());
    }
    let labels = std::iter::once("material".to_string())
        .chain(sf.materials.keys().map(|n| format!("materials.{n}")));
    if let Some((field, msg)) = labels
        .clone()
        .zip(&materials)
        .find_map(|(label, m)| crate::material_fit::check(limits, &label, m))
    {
        return Err(cx.err(field, msg));
    }
    let gloss_warnings = labels
        .zip(&materials)
        .filter_map(|(label, m)| glossy_warning(limits.spec(), &label, m))
        .collect();
    Ok(MaterialTable {
        materials,
        by_name,
        gloss_warnings,
    })
}

/// Every mesh of the file in order, checked and built: screen meshes final, the others in
/// world space awaiting the camera. Screen meshes are counted here (all read, all drawn).
fn gather_meshes(
    cx: &Ctx,
    defs: &[Obj<MeshDef>],
    by_name: &BTreeMap<String, usize>,
    frame: (u32, u32),
    base_dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Pending>, TriangleCounts), SceneError> {
    let mut pending = Vec::new();
    let mut counts = TriangleCounts::default();
    if defs.is_empty() {
        warnings.push("the scene has no meshes".to_string());
    }
    cx.procedural_total(defs)?;
    for (i, def) in defs.iter().enumerate() {
        let p = pending_mesh(cx, i, def, by_name, frame, base_dir, warnings)?;
        if let Pending::Screen(mesh) = &p {
            counts.read += mesh.triangles.len();
            counts.drawn += mesh.triangles.len();
        }
        pending.push(p);
    }
    Ok((pending, counts))
}

/// One mesh (`meshes[i]`): its one kind, its material, its triangles.
fn pending_mesh(
    cx: &Ctx,
    i: usize,
    def: &MeshDef,
    by_name: &BTreeMap<String, usize>,
    (width, height): (u32, u32),
    base_dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Pending, SceneError> {
    let base = format!("meshes[{i}]");
    let mut kinds = kinds(def);
    let (kind, what) = match kinds.as_slice() {
        [_] => kinds.remove(0),
        [] => return Err(cx.err(base, format!("a mesh needs one of {KINDS}; found none"))),
        [(a, _), (b, _), ..] => {
            return Err(cx.err(
                base,
                format!("a mesh has exactly one of {KINDS}; found both `{a}` and `{b}`"),
            ))
        }
    };
    let material = mesh_material(cx, &base, def, by_name)?;
    let label = format!("{base} ({kind})");

    if let Kind::Screen(st) = what {
        if def.transform.is_some() {
            return Err(cx.err(
                format!("{base}.transform"),
                "screen_triangles are already in screen space and take no transform",
            ));
        }
        cx.take_triangles(&base, st.indices.len() as u64)?;
        let mesh = screen_triangles(cx, &base, st, material, width, height, &label, warnings)?;
        return Ok(Pending::Screen(mesh));
    }

    let mut wm = world_mesh(cx, &base, &label, what, base_dir, warnings)?;
    if let Some(t) = &def.transform {
        transform(cx, &format!("{base}.transform"), &mut wm, t)?;
    }
    if wm.positions.iter().flatten().any(|c| !c.is_finite()) {
        let field = match def.transform {
            Some(_) => format!("{base}.transform"),
            None => base.clone(),
        };
        return Err(cx.err(
            field,
            "the coordinates are too large (not finite after the transform)",
        ));
    }
    Ok(Pending::World {
        mesh: wm,
        base,
        label,
        material,
        two_sided: def.two_sided,
    })
}

/// The index of a mesh's material: 0 (the default) when it names none.
fn mesh_material(
    cx: &Ctx,
    base: &str,
    def: &MeshDef,
    by_name: &BTreeMap<String, usize>,
) -> Result<usize, SceneError> {
    let Some(name) = &def.material else {
        return Ok(0);
    };
    by_name.get(name).copied().ok_or_else(|| {
        let known: Vec<String> = by_name.keys().map(|k| format!("`{k}`")).collect();
        cx.err(
            format!("{base}.material"),
            format!(
                "unknown material `{name}` (named materials: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ),
        )
    })
}

/// The camera (when any mesh is in world space), the scene's bounds, and the meshes in
/// screen space.
struct View {
    camera: Option<Camera>,
    bounds: SceneBounds,
    meshes: Vec<ScreenMesh>,
    notes: Vec<String>,
}

fn project_scene(
    cx: &Ctx,
    sf: &SceneFile,
    camera_def: Option<CameraDef>,
    pending: Vec<Pending>,
    (width, height): (u32, u32),
    counts: &mut TriangleCounts,
    warnings: &mut Vec<String>,
) -> Result<View, SceneError> {
    // Light and normals are in world space when a camera is involved.
    let world = sf.camera.is_some() || sf.meshes.iter().any(|m| m.screen_triangles.is_none());
    let all = bounds_of(pending.iter().filter_map(Pending::world));
    let fit_def = match &camera_def {
        Some(CameraDef::Fit(f)) => f.clone(),
        _ => FitDef::default(),
    };
    let camera = if world {
        Some(cx.camera(camera_def, all.as_ref(), width, height)?)
    } else {
        None
    };
    let bounds = scene_bounds(&pending, all, &fit_def, width, height);
    let mut notes = Vec::new();
    let meshes = project_all(
        cx.file,
        pending,
        camera.as_ref(),
        (width, height),
        counts,
        warnings,
        &mut notes,
    )?;
    Ok(View {
        camera,
        bounds,
        meshes,
        notes,
    })
}

/// The mesh of a procedural or OBJ kind, in object space, its fields checked.
fn world_mesh(
    cx: &Ctx,
    base: &str,
    label: &str,
    what: Kind,
    base_dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<WorldMesh, SceneError> {
    let file = cx.file;
    Ok(match what {
        Kind::Screen(_) => return Err(cx.err(base, "internal: a screen mesh has no world mesh")),
        Kind::UvSphere(d) => {
            let f = |s: &str| format!("{base}.uv_sphere.{s}");
            let r = cx.positive(&f("radius"), d.radius)?;
            let s = cx.count(&f("segments"), d.segments, 3, MAX_COUNT)?;
            let n = cx.count(&f("rings"), d.rings, 2, MAX_COUNT)?;
            cx.take_triangles(base, shapes::uv_sphere_triangles(s, n))?;
            shapes::uv_sphere(r, s, n)
        }
        Kind::Icosphere(d) => {
            let f = |s: &str| format!("{base}.icosphere.{s}");
            let r = cx.positive(&f("radius"), d.radius)?;
            let n = cx.count(&f("subdivisions"), d.subdivisions, 0, MAX_SUBDIVISIONS)?;
            cx.take_triangles(base, shapes::icosphere_triangles(n))?;
            shapes::icosphere(r, n)
        }
        Kind::Torus(d) => {
            let f = |s: &str| format!("{base}.torus.{s}");
            let big = cx.positive(&f("major_radius"), d.major_radius)?;
            let small = cx.positive(&f("minor_radius"), d.minor_radius)?;
            let s = cx.count(&f("segments"), d.segments, 3, MAX_COUNT)?;
            let t = cx.count(&f("sides"), d.sides, 3, MAX_COUNT)?;
            cx.take_triangles(base, shapes::torus_triangles(s, t))?;
            shapes::torus(big, small, s, t)
        }
        Kind::Cylinder(d) => {
            let f = |s: &str| format!("{base}.cylinder.{s}");
            let r = cx.positive(&f("radius"), d.radius)?;
            let h = cx.positive(&f("height"), d.height)?;
            let s = cx.count(&f("segments"), d.segments, 3, MAX_COUNT)?;
            cx.take_triangles(base, shapes::cylinder_triangles(s, d.caps))?;
            shapes::cylinder(r, h, s, d.caps)
        }
        Kind::Plane(d) => {
            let f = |s: &str| format!("{base}.plane.{s}");
            let w = cx.positive(&format!("{}[0]", f("size")), d.size[0])?;
            let h = cx.positive(&format!("{}[1]", f("size")), d.size[1])?;
            let nx = cx.count(
                &format!("{}[0]", f("divisions")),
                d.divisions[0],
                1,
                MAX_COUNT,
            )?;
            let ny = cx.count(
                &format!("{}[1]", f("divisions")),
                d.divisions[1],
                1,
                MAX_COUNT,
            )?;
            cx.take_triangles(base, shapes::plane_triangles(nx, ny))?;
            shapes::plane([w, h], [nx, ny])
        }
        Kind::Obj(d) => {
            let max = cx.limits.max_file_bytes;
            let (m, w) = crate::obj::load(file, &format!("{base}.obj"), base_dir, d, max)?;
            cx.take_triangles(base, m.triangles.len() as u64)?;
            warnings.extend(w.into_iter().map(|w| format!("{label}: {w}")));
            m
        }
    })
}

fn rotate(v: V3, rad: V3) -> V3 {
    let (sx, cx) = rad[0].sin_cos();
    let (sy, cy) = rad[1].sin_cos();
    let (sz, cz) = rad[2].sin_cos();
    // About X, then Y, then Z.
    let v = [v[0], cx * v[1] - sx * v[2], sx * v[1] + cx * v[2]];
    let v = [cy * v[0] + sy * v[2], v[1], -sy * v[0] + cy * v[2]];
    [cz * v[0] - sz * v[1], sz * v[0] + cz * v[1], v[2]]
}

/// Scale, rotate (X, then Y, then Z), translate. Normals by the inverse transpose; a
/// mirroring scale reverses the winding so that front faces stay front faces.
fn transform(cx: &Ctx, base: &str, m: &mut WorldMesh, t: &TransformDef) -> Result<(), SceneError> {
    let translate = cx.vector(&format!("{base}.translate"), t.translate)?;
    let rot = cx
        .vector(&format!("{base}.rotate_deg"), t.rotate_deg)?
        .map(f64::to_radians);
    let s = match t.scale {
        ScaleDef::Uniform(s) => {
            let f = format!("{base}.scale");
            cx.finite(&f, s)?;
            if s == 0.0 {
                return Err(cx.err(f, "a scale of 0 flattens the mesh"));
            }
            [s; 3]
        }
        ScaleDef::PerAxis(v) => {
            for (k, c) in v.iter().enumerate() {
                let f = format!("{base}.scale[{k}]");
                cx.finite(&f, *c)?;
                if *c == 0.0 {
                    return Err(cx.err(f, "a scale of 0 flattens the mesh"));
                }
            }
            v
        }
    };
    for p in &mut m.positions {
        let q = rotate([p[0] * s[0], p[1] * s[1], p[2] * s[2]], rot);
        *p = [
            q[0] + translate[0],
            q[1] + translate[1],
            q[2] + translate[2],
        ];
    }
    for n in &mut m.normals {
        let q = rotate([n[0] / s[0], n[1] / s[1], n[2] / s[2]], rot);
        *n = normalize(q).unwrap_or(*n);
    }
    if s[0] * s[1] * s[2] < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    Ok(())
}

mod screen;
use screen::screen_triangles;
pub use screen::SCREEN_GUARD_BAND;
pub(crate) use screen::{inside_frame, screen_area2};

#[cfg(test)]
mod tests;
