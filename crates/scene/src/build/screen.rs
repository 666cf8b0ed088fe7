//! `screen_triangles` meshes: checked (depths, normals, indices, the guard band around the
//! frame) and kept as they are, already in screen space.

use super::Ctx;
use crate::error::SceneError;
use crate::format::ScreenTrianglesDef;
use crate::math::V3;
use crate::ScreenMesh;

/// Signed doubled area in screen coordinates (y down): negative for a triangle that appears
/// counter-clockwise on the screen, which is how a front face (counter-clockwise seen from
/// outside) appears.
pub(crate) fn screen_area2(a: V3, b: V3, c: V3) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// How far outside the frame a screen position may be, in pixels (2^24). A triangle is
/// rasterised by 64-bit edge functions, products of coordinate differences: within this band
/// they resolve the pixel centres with room to spare; at 1e20 the centres vanish, and at 1e154
/// the area overflows.
pub const SCREEN_GUARD_BAND: f64 = 16_777_216.0;

/// A number as written in messages: `1e154`, not 155 digits.
fn short(v: f64) -> String {
    if v.abs() >= 1e9 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn within_guard_band(c: f64, side: u32) -> bool {
    (-SCREEN_GUARD_BAND..=f64::from(side) + SCREEN_GUARD_BAND).contains(&c)
}

pub(crate) fn inside_frame(p: V3, width: u32, height: u32) -> bool {
    p[0] >= 0.0 && p[0] <= width as f64 && p[1] >= 0.0 && p[1] <= height as f64
}

#[allow(clippy::too_many_arguments)]
pub(super) fn screen_triangles(
    cx: &Ctx,
    base: &str,
    st: &ScreenTrianglesDef,
    material: usize,
    width: u32,
    height: u32,
    label: &str,
    warnings: &mut Vec<String>,
) -> Result<ScreenMesh, SceneError> {
    let f = format!("{base}.screen_triangles");
    let mut positions = Vec::with_capacity(st.positions.len());
    for (k, &p) in st.positions.iter().enumerate() {
        let pf = format!("{f}.positions[{k}]");
        cx.vector(&pf, p)?;
        for (axis, side) in [(0, width), (1, height)] {
            if !within_guard_band(p[axis], side) {
                return Err(cx.err(
                    format!("{pf}[{axis}]"),
                    format!(
                        "{} is too far outside the {width}x{height} frame: a screen position \
                         must be within {SCREEN_GUARD_BAND} pixels of it (beyond that, the \
                         64-bit arithmetic of the triangle's area and edges cannot place the \
                         pixel centres, and the triangle would be lost)",
                        short(p[axis])
                    ),
                ));
            }
        }
        if !(0.0..=1.0).contains(&p[2]) {
            return Err(cx.err(
                format!("{pf}[2]"),
                format!("depth {} is outside [0, 1] (1 is nearest)", p[2]),
            ));
        }
        positions.push(p);
    }
    if st.normals.len() != st.positions.len() {
        return Err(cx.err(
            format!("{f}.normals"),
            format!(
                "{} normals for {} positions (one normal per position)",
                st.normals.len(),
                st.positions.len()
            ),
        ));
    }
    let mut normals = Vec::with_capacity(st.normals.len());
    for (k, &n) in st.normals.iter().enumerate() {
        normals.push(cx.unit(&format!("{f}.normals[{k}]"), n, "normal")?);
    }
    let nv = positions.len();
    let (mut zero, mut outside) = (0usize, 0usize);
    for (t, tri) in st.indices.iter().enumerate() {
        for (k, &i) in tri.iter().enumerate() {
            if i as usize >= nv {
                return Err(cx.err(
                    format!("{f}.indices[{t}][{k}]"),
                    format!("vertex index {i} out of range ({nv} vertices)"),
                ));
            }
        }
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        if screen_area2(a, b, c) == 0.0 {
            zero += 1;
        }
        if ![a, b, c].iter().all(|&p| inside_frame(p, width, height)) {
            outside += 1;
        }
    }
    if zero > 0 {
        warnings.push(format!(
            "{label}: {zero} triangles have zero area (they cover no pixel)"
        ));
    }
    if outside > 0 {
        warnings.push(format!(
            "{label}: {outside} triangles reach outside the {width}x{height} frame (the \
             rasteriser clips them)"
        ));
    }
    Ok(ScreenMesh {
        positions,
        normals,
        triangles: st.indices.clone(),
        material,
    })
}
