//! Mach bands (method.md section 8): where a scanline crosses an edge shared by two triangles,
//! the jump of the intensity and of its x-derivative between the two triangles' own shading
//! functions.
//!
//! An edge is shared when two triangles of the same mesh use the same two vertex indices, both
//! triangles are present (the setup would draw them: nonzero area, finite channels), have the
//! same screen orientation and lie on opposite sides of the edge (so the edge is an interior
//! seam of the surface on screen, not a fold or a silhouette; the scene crate has already culled
//! back faces). Edges used by more than two triangles are skipped. A crossing is the point of
//! the edge on the centre line y = j + 0.5 of a row j of the image, with 0 <= x < width; both
//! ends of the edge are included. Horizontal edges have no crossings. Occlusion is ignored.
//!
//! At a crossing each triangle's intensity I (output LSB, unsaturated, see
//! [`crate::TriShader`]) and its analytic derivative dI/dx (LSB per pixel) are evaluated from
//! that triangle's own polynomials (or, for exact Phong, its own normal interpolation); the
//! reported jumps are |I1 - I2| and |dI1/dx - dI2/dx|.

use crate::{shaders, RefMethod, TriShader};
use serde::Serialize;
use shadelsi_scene::ScreenScene;
use shadelsi_spec::Spec;
use std::collections::HashMap;

/// Mean, 95th percentile (nearest rank) and maximum of a set of values.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Summary {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

impl Summary {
    /// The summary of `v` (all zero when empty).
    pub fn of(v: &mut [f64]) -> Summary {
        if v.is_empty() {
            return Summary::default();
        }
        v.sort_by(|a, b| a.total_cmp(b));
        let n = v.len();
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        Summary {
            mean: v.iter().sum::<f64>() / n as f64,
            p95: v[rank - 1],
            max: v[n - 1],
        }
    }
}

/// One scanline crossing of a shared edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    pub mesh: usize,
    /// The two triangles (indices in the mesh).
    pub triangles: [usize; 2],
    /// The edge's vertex indices (smaller first).
    pub edge: [u32; 2],
    pub x: f64,
    pub y: f64,
    /// |I1 - I2| in LSB.
    pub value_jump: f64,
    /// |dI1/dx - dI2/dx| in LSB per pixel.
    pub deriv_jump: f64,
}

/// Mach-band statistics of one method on one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachStats {
    pub method: RefMethod,
    /// Shared edges found.
    pub shared_edges: u64,
    /// Scanline crossings measured.
    pub crossings: u64,
    /// Jump of dI/dx, LSB per pixel.
    pub deriv: Summary,
    /// Jump of I, LSB.
    pub value: Summary,
}

/// The shared edges of every mesh, as defined in the module documentation: (mesh, edge vertex
/// indices (smaller first), the two triangles). `sh` from [`crate::shaders`].
pub fn shared_edges(
    scene: &ScreenScene,
    sh: &[Vec<Option<TriShader>>],
) -> Vec<(usize, [u32; 2], [usize; 2])> {
    let mut out = Vec::new();
    for (mi, mesh) in scene.meshes.iter().enumerate() {
        let mut map: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        for (t, tri) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if a == b {
                    continue;
                }
                map.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let pos = |i: u32| mesh.positions[i as usize];
        let area2 = |t: usize| {
            let [a, b, c] = mesh.triangles[t].map(pos);
            (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        };
        let mut edges: Vec<_> = map.into_iter().filter(|(_, v)| v.len() == 2).collect();
        edges.sort_unstable_by_key(|(k, _)| *k);
        for ((a, b), ts) in edges {
            let (t1, t2) = (ts[0], ts[1]);
            if sh[mi][t1].is_none() || sh[mi][t2].is_none() {
                continue;
            }
            let (s1, s2) = (area2(t1), area2(t2));
            // Same orientation (a NaN area fails too).
            if s1 * s2 <= 0.0 || (s1 * s2).is_nan() {
                continue;
            }
            let third = |t: usize| {
                mesh.triangles[t]
                    .into_iter()
                    .find(|&v| v != a && v != b)
                    .map(pos)
            };
            let (Some(c1), Some(c2)) = (third(t1), third(t2)) else {
                continue;
            };
            let (pa, pb) = (pos(a), pos(b));
            let side =
                |q: [f64; 3]| (pb[0] - pa[0]) * (q[1] - pa[1]) - (pb[1] - pa[1]) * (q[0] - pa[0]);
            let sides = side(c1) * side(c2);
            if sides >= 0.0 || sides.is_nan() {
                continue;
            }
            out.push((mi, [a, b], [t1, t2]));
        }
    }
    out
}

/// Every crossing of every shared edge, for `method`.
pub fn crossings(scene: &ScreenScene, method: RefMethod) -> (u64, Vec<Crossing>) {
    // Jumps in output LSB of the built-in spec (the table compares methods, not chips).
    let sh = shaders(scene, method, Spec::builtin().output.full_scale());
    let edges = shared_edges(scene, &sh);
    let mut out = Vec::new();
    let (w, h) = (f64::from(scene.width), i64::from(scene.height));
    for &(mi, [a, b], [t1, t2]) in &edges {
        let mesh = &scene.meshes[mi];
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let dy = pb[1] - pa[1];
        if dy == 0.0 {
            continue;
        }
        let (ylo, yhi) = (pa[1].min(pb[1]), pa[1].max(pb[1]));
        let j0 = ((ylo - 0.5).ceil() as i64).max(0);
        let j1 = ((yhi - 0.5).floor() as i64).min(h - 1);
        let (Some(s1), Some(s2)) = (sh[mi][t1].as_ref(), sh[mi][t2].as_ref()) else {
            continue;
        };
        for j in j0..=j1 {
            let y = j as f64 + 0.5;
            let x = pa[0] + (y - pa[1]) * (pb[0] - pa[0]) / dy;
            if !(0.0..w).contains(&x) {
                continue;
            }
            let (v1, d1) = s1.intensity_dx(x, y);
            let (v2, d2) = s2.intensity_dx(x, y);
            out.push(Crossing {
                mesh: mi,
                triangles: [t1, t2],
                edge: [a, b],
                x,
                y,
                value_jump: (v1 - v2).abs(),
                deriv_jump: (d1 - d2).abs(),
            });
        }
    }
    (edges.len() as u64, out)
}

/// The Mach-band statistics of `method` on `scene`.
pub fn machband(scene: &ScreenScene, method: RefMethod) -> MachStats {
    let (shared, cs) = crossings(scene, method);
    let mut dv: Vec<f64> = cs.iter().map(|c| c.deriv_jump).collect();
    let mut vv: Vec<f64> = cs.iter().map(|c| c.value_jump).collect();
    MachStats {
        method,
        shared_edges: shared,
        crossings: cs.len() as u64,
        deriv: Summary::of(&mut dv),
        value: Summary::of(&mut vv),
    }
}

/// The Mach-band table of one scene: one row per method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MachTable {
    pub scene: String,
    pub rows: Vec<MachStats>,
}

/// The table of `methods` on `scene`.
pub fn table(scene: &ScreenScene, methods: &[RefMethod]) -> MachTable {
    MachTable {
        scene: scene.name.clone(),
        rows: methods.iter().map(|&m| machband(scene, m)).collect(),
    }
}

impl std::fmt::Display for MachTable {
    /// A plain-text table: method, crossings, then mean/p95/max of the derivative jump
    /// (LSB/px) and of the value jump (LSB).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{:<11} {:>9} | {:>10} {:>10} {:>10} | {:>10} {:>10} {:>10}",
            "method",
            "crossings",
            "dI/dx mean",
            "dI/dx p95",
            "dI/dx max",
            "I mean",
            "I p95",
            "I max"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:<11} {:>9} | {:>10} {:>10} {:>10} | {:>10} {:>10} {:>10}",
                r.method.name(),
                r.crossings,
                fmt_num(r.deriv.mean),
                fmt_num(r.deriv.p95),
                fmt_num(r.deriv.max),
                fmt_num(r.value.mean),
                fmt_num(r.value.p95),
                fmt_num(r.value.max)
            )?;
        }
        Ok(())
    }
}

/// A number for a table: 4 significant digits, scientific below 1e-3.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else if v.abs() < 10.0 {
        format!("{v:.4}")
    } else if v.abs() < 1000.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.0}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_nearest_rank() {
        let mut v: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = Summary::of(&mut v);
        assert_eq!(s.p95, 95.0);
        assert_eq!(s.max, 100.0);
        assert!((s.mean - 50.5).abs() < 1e-12);
        assert_eq!(Summary::of(&mut []), Summary::default());
        let mut one = [3.0];
        assert_eq!(Summary::of(&mut one).p95, 3.0);
    }
}
