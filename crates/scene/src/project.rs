//! A camera mesh to screen space: clipping to the near and far planes, back faces culled or
//! (two-sided) flipped, the projection, and the counts of what happened to the triangles.

use std::collections::HashMap;

use crate::build::{inside_frame, screen_area2};
use crate::camera::Camera;
use crate::clip::{clip, cut_point, ClipVertex};
use crate::error::SceneError;
use crate::math::{normalize, scale, V3};
use crate::shapes::WorldMesh;
use crate::{ScreenMesh, TriangleCounts};

/// One camera mesh to project.
pub(crate) struct Job<'a> {
    pub mesh: &'a WorldMesh,
    pub camera: &'a Camera,
    pub material: usize,
    pub two_sided: bool,
    pub width: u32,
    pub height: u32,
}

/// What one input triangle became.
#[derive(Default)]
struct Fate {
    drawn: usize,
    back: usize,
    flipped: usize,
}

/// The output mesh under construction: vertices are shared by (polygon vertex, side).
struct Out<'a> {
    job: &'a Job<'a>,
    depth: Vec<f64>,
    screen: Vec<Option<V3>>,
    front: Vec<u32>,
    back: Vec<u32>,
    cuts: HashMap<(ClipVertex, bool), u32>,
    mesh: ScreenMesh,
}

impl Out<'_> {
    /// Screen position and world normal of a polygon vertex.
    fn attributes(&self, v: ClipVertex) -> (V3, V3) {
        let m = self.job.mesh;
        match v {
            ClipVertex::Input(i) => (
                self.screen[i as usize].unwrap_or_default(),
                m.normals[i as usize],
            ),
            ClipVertex::Cut { a, b, far } => {
                let c = self.job.camera;
                let plane = if far { c.far } else { c.near };
                let (p, n) = cut_point(a, b, plane, &m.positions, &m.normals, &self.depth);
                (c.project(p).unwrap_or_default(), n)
            }
        }
    }

    /// The output index of a polygon vertex on one side, added on first use.
    fn vertex(&mut self, v: ClipVertex, flipped: bool) -> u32 {
        let slot = match v {
            ClipVertex::Input(i) => {
                let table = if flipped { &self.back } else { &self.front };
                let k = table[i as usize];
                if k != u32::MAX {
                    return k;
                }
                None
            }
            ClipVertex::Cut { .. } => self.cuts.get(&(v, flipped)).copied(),
        };
        if let Some(k) = slot {
            return k;
        }
        let k = self.mesh.positions.len() as u32;
        let (p, n) = self.attributes(v);
        let n = if flipped { scale(n, -1.0) } else { n };
        let n = self.job.camera.direction_to_screen(n);
        self.mesh.positions.push(p);
        self.mesh
            .normals
            .push(normalize(n).unwrap_or([0.0, 0.0, 1.0]));
        match v {
            ClipVertex::Input(i) if flipped => self.back[i as usize] = k,
            ClipVertex::Input(i) => self.front[i as usize] = k,
            ClipVertex::Cut { .. } => {
                self.cuts.insert((v, flipped), k);
            }
        }
        k
    }

    /// Fan-triangulate a clipped polygon; each piece is culled, flipped or kept.
    fn polygon(&mut self, poly: &[ClipVertex]) -> Fate {
        let mut fate = Fate::default();
        let pos: Vec<V3> = poly.iter().map(|&v| self.attributes(v).0).collect();
        for k in 1..poly.len().saturating_sub(1) {
            let (a, b, c) = (poly[0], poly[k], poly[k + 1]);
            let area = screen_area2(pos[0], pos[k], pos[k + 1]);
            if area == 0.0 || area.is_nan() {
                continue;
            }
            let flip = area > 0.0;
            if flip && !self.job.two_sided {
                fate.back += 1;
                continue;
            }
            // A flipped back face is wound the other way, so it too is counter-clockwise.
            let tri = if flip { [a, c, b] } else { [a, b, c] };
            let t = tri.map(|v| self.vertex(v, flip));
            self.mesh.triangles.push(t);
            fate.drawn += 1;
            fate.flipped += flip as usize;
        }
        fate
    }
}

/// Project one mesh; its counts are added to `counts`. Returns the mesh, and the numbers of
/// triangles dropped before the near and beyond the far plane and reaching outside the frame.
pub(crate) fn project(job: &Job, counts: &mut TriangleCounts) -> (ScreenMesh, Dropped) {
    let m = job.mesh;
    let camera = job.camera;
    let n = m.positions.len();
    let mut out = Out {
        job,
        depth: m.positions.iter().map(|&p| camera.depth(p)).collect(),
        screen: m.positions.iter().map(|&p| camera.project(p)).collect(),
        front: vec![u32::MAX; n],
        back: if job.two_sided {
            vec![u32::MAX; n]
        } else {
            Vec::new()
        },
        cuts: HashMap::new(),
        mesh: ScreenMesh {
            positions: Vec::new(),
            normals: Vec::new(),
            triangles: Vec::new(),
            material: job.material,
        },
    };
    let mut dropped = Dropped::default();
    counts.read += m.triangles.len() + m.degenerate;
    counts.degenerate += m.degenerate;
    for &t in &m.triangles {
        let d = t.map(|i| out.depth[i as usize]);
        let poly = clip(t, &out.depth, camera.near, camera.far);
        if poly.len < 3 {
            counts.outside += 1;
            if d.iter().all(|&d| d > camera.far) {
                dropped.far += 1;
            } else {
                dropped.near += 1;
            }
            continue;
        }
        let cut = poly
            .vertices()
            .iter()
            .any(|v| matches!(v, ClipVertex::Cut { .. }));
        counts.clipped += cut as usize;
        let before = out.mesh.triangles.len();
        let fate = out.polygon(poly.vertices());
        if fate.drawn > 0 {
            let new = &out.mesh.triangles[before..];
            let w_h = (job.width, job.height);
            let reaches = new
                .iter()
                .flatten()
                .any(|&i| !inside_frame(out.mesh.positions[i as usize], w_h.0, w_h.1));
            dropped.outside_frame += reaches as usize;
            // Only a triangle reaching outside the frame can reach that far: no second walk
            // over the others.
            let lost = reaches
                && new.iter().flatten().any(|&i| {
                    let p = out.mesh.positions[i as usize];
                    p[0].abs().max(p[1].abs()) > WHOLE_PIXELS
                });
            dropped.beyond_precision += lost as usize;
            counts.drawn += fate.drawn;
            counts.flipped += fate.flipped;
        } else if fate.back > 0 {
            counts.back_faces += 1;
        } else {
            counts.degenerate += 1;
        }
    }
    (out.mesh, dropped)
}

/// Beyond 2^53 pixels a 64-bit float no longer holds whole pixels, and the rasteriser's edge
/// functions lose the pixel centres near the frame (a ground plane seen with `near` 1e-11
/// loses 6 of its 153,600 pixels, with 1e-13 all of them).
const WHOLE_PIXELS: f64 = (1u64 << f64::MANTISSA_DIGITS) as f64;

/// Triangles of one mesh dropped wholly before the near plane or beyond the far plane, and
/// kept triangles reaching outside the frame or beyond [`WHOLE_PIXELS`] (for the warnings).
#[derive(Debug, Default)]
pub(crate) struct Dropped {
    pub near: usize,
    pub far: usize,
    pub outside_frame: usize,
    pub beyond_precision: usize,
}

/// A mesh read but not yet projected.
pub(crate) enum Pending {
    Screen(ScreenMesh),
    World {
        mesh: WorldMesh,
        base: String,
        label: String,
        material: usize,
        two_sided: bool,
    },
}

/// The warnings and notes of one projected mesh, from its counts.
fn mesh_messages(
    label: &str,
    job: &Job,
    before: &TriangleCounts,
    after: &TriangleCounts,
    dropped: &Dropped,
    warnings: &mut Vec<String>,
    notes: &mut Vec<String>,
) {
    let total = job.mesh.triangles.len();
    let camera = job.camera;
    let culled = after.back_faces - before.back_faces;
    if culled > 0 {
        notes.push(format!(
            "{label}: culled {culled} of {total} triangles as back faces"
        ));
    }
    let clipped = after.clipped - before.clipped;
    if clipped > 0 {
        notes.push(format!(
            "{label}: clipped {clipped} of {total} triangles at the near or far plane"
        ));
    }
    if dropped.near > 0 {
        warnings.push(format!(
            "{label}: dropped {} of {total} triangles wholly nearer than the near plane ({})",
            dropped.near, camera.near
        ));
    }
    if dropped.far > 0 {
        warnings.push(format!(
            "{label}: dropped {} of {total} triangles wholly beyond the far plane ({})",
            dropped.far, camera.far
        ));
    }
    let (width, height) = (job.width, job.height);
    if dropped.outside_frame > 0 {
        warnings.push(format!(
            "{label}: {} triangles reach outside the {width}x{height} frame (the \
             rasteriser clips them)",
            dropped.outside_frame
        ));
    }
    if dropped.beyond_precision > 0 {
        warnings.push(format!(
            "{label}: {} triangles reach beyond 2^53 pixels of the frame, where a 64-bit float \
             no longer holds whole pixels: some of their pixels may be lost (the near plane, {}, \
             is very close to the eye: raise it)",
            dropped.beyond_precision, camera.near
        ));
    }
    if after.drawn == before.drawn && total > 0 {
        warnings.push(format!("{label}: no triangle is visible"));
    }
}

impl Pending {
    /// The world mesh of a camera mesh.
    pub fn world(&self) -> Option<&WorldMesh> {
        match self {
            Pending::World { mesh, .. } => Some(mesh),
            Pending::Screen(_) => None,
        }
    }
}

/// Project every camera mesh (screen meshes pass through), in the file's order, adding to the
/// counts and the messages. `file` names the scene in errors.
pub(crate) fn project_all(
    file: &str,
    pending: Vec<Pending>,
    camera: Option<&Camera>,
    (width, height): (u32, u32),
    counts: &mut TriangleCounts,
    warnings: &mut Vec<String>,
    notes: &mut Vec<String>,
) -> Result<Vec<ScreenMesh>, SceneError> {
    let mut meshes = Vec::new();
    for p in pending {
        let (wm, base, label, material, two_sided) = match p {
            Pending::Screen(m) => {
                meshes.push(m);
                continue;
            }
            Pending::World {
                mesh,
                base,
                label,
                material,
                two_sided,
            } => (mesh, base, label, material, two_sided),
        };
        let camera =
            camera.ok_or_else(|| SceneError::field_err(file, &base, "internal: no camera"))?;
        let job = Job {
            mesh: &wm,
            camera,
            material,
            two_sided,
            width,
            height,
        };
        let before = *counts;
        let (mesh, dropped) = project(&job, counts);
        if mesh.positions.iter().flatten().any(|c| !c.is_finite()) {
            return Err(SceneError::field_err(
                file,
                &base,
                "the transformed coordinates are too large (not finite in screen space)",
            ));
        }
        mesh_messages(&label, &job, &before, counts, &dropped, warnings, notes);
        meshes.push(mesh);
    }
    Ok(meshes)
}
