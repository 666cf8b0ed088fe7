//! Clipping a triangle to the depth range near <= d <= far (d the distance along the view
//! direction), before projection, so that a near plane through a model cuts its triangles
//! instead of dropping them. The clipped polygon has 3 to 5 vertices; each is an input vertex
//! or the point where an input edge crosses a plane. A crossing is named by its edge (lower
//! index first) and plane, so two triangles sharing an edge share the new vertex too.

use crate::math::{add, normalize, scale, sub, V3};

/// A vertex of a clipped polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum ClipVertex {
    Input(u32),
    /// Where the edge (a, b), a < b, crosses the near (`far` false) or the far plane.
    Cut {
        a: u32,
        b: u32,
        far: bool,
    },
}

/// Up to 5 polygon vertices (a triangle cut by two planes).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Polygon {
    pub v: [ClipVertex; 6],
    pub len: usize,
}

impl Polygon {
    fn push(&mut self, c: ClipVertex) {
        self.v[self.len] = c;
        self.len += 1;
    }
    pub fn vertices(&self) -> &[ClipVertex] {
        &self.v[..self.len]
    }
}

/// The original edge two consecutive polygon vertices lie on (None for two crossings, which
/// lie on one plane and so are never cut by the other).
fn edge_of(p: ClipVertex, q: ClipVertex) -> Option<(u32, u32)> {
    let e = match (p, q) {
        (ClipVertex::Input(i), ClipVertex::Input(j)) => (i, j),
        (ClipVertex::Cut { a, b, .. }, ClipVertex::Input(_))
        | (ClipVertex::Input(_), ClipVertex::Cut { a, b, .. }) => (a, b),
        _ => return None,
    };
    Some((e.0.min(e.1), e.0.max(e.1)))
}

/// Clip triangle `t` to near <= d <= far given the depth of every vertex.
pub(crate) fn clip(t: [u32; 3], depth: &[f64], near: f64, far: f64) -> Polygon {
    let d = |c: ClipVertex| match c {
        ClipVertex::Input(i) => depth[i as usize],
        ClipVertex::Cut { far: false, .. } => near,
        ClipVertex::Cut { far: true, .. } => far,
    };
    let mut poly = Polygon {
        v: [ClipVertex::Input(0); 6],
        len: 0,
    };
    for i in t {
        poly.push(ClipVertex::Input(i));
    }
    for is_far in [false, true] {
        let inside = |c: ClipVertex| if is_far { d(c) <= far } else { d(c) >= near };
        let src = poly;
        poly.len = 0;
        let vs = src.vertices();
        for k in 0..vs.len() {
            let (p, q) = (vs[(k + vs.len() - 1) % vs.len()], vs[k]);
            let (pin, qin) = (inside(p), inside(q));
            if pin != qin {
                if let Some((a, b)) = edge_of(p, q) {
                    poly.push(ClipVertex::Cut { a, b, far: is_far });
                }
            }
            if qin {
                poly.push(q);
            }
        }
    }
    poly
}

/// Position and (unit) normal of a crossing: the edge's attributes interpolated linearly in
/// world space at the parameter where the depth reaches the plane.
pub(crate) fn cut_point(
    a: u32,
    b: u32,
    plane: f64,
    positions: &[V3],
    normals: &[V3],
    depth: &[f64],
) -> (V3, V3) {
    let (a, b) = (a as usize, b as usize);
    let t = (plane - depth[a]) / (depth[b] - depth[a]);
    let lerp = |p: V3, q: V3| add(p, scale(sub(q, p), t));
    let p = lerp(positions[a], positions[b]);
    let n = normalize(lerp(normals[a], normals[b])).unwrap_or(normals[a]);
    (p, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_with_one_vertex_before_the_near_plane_becomes_a_quad() {
        let depth = [0.5, 2.0, 3.0];
        let p = clip([0, 1, 2], &depth, 1.0, 10.0);
        let want = [
            ClipVertex::Cut {
                a: 0,
                b: 2,
                far: false,
            },
            ClipVertex::Cut {
                a: 0,
                b: 1,
                far: false,
            },
            ClipVertex::Input(1),
            ClipVertex::Input(2),
        ];
        assert_eq!(p.vertices(), &want);
        // Two before the plane: a triangle; none: the input unchanged; all: nothing.
        assert_eq!(clip([0, 1, 2], &[0.5, 0.6, 3.0], 1.0, 10.0).len, 3);
        let all_in = clip([0, 1, 2], &[2.0, 3.0, 4.0], 1.0, 10.0);
        assert_eq!(all_in.vertices(), &[0, 1, 2].map(ClipVertex::Input));
        assert_eq!(clip([0, 1, 2], &[0.1, 0.2, 0.3], 1.0, 10.0).len, 0);
        // Cut by both planes: a pentagon.
        assert_eq!(clip([0, 1, 2], &[0.5, 20.0, 5.0], 1.0, 10.0).len, 5);
    }

    #[test]
    fn a_crossing_lies_on_the_plane_with_interpolated_normal() {
        let pos = [[0.0, 0.0, 0.0], [0.0, 0.0, 4.0]];
        let nrm = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let depth = [0.0, 4.0];
        let (p, n) = cut_point(0, 1, 1.0, &pos, &nrm, &depth);
        assert_eq!(p, [0.0, 0.0, 1.0]);
        let s = 1.0 / (0.75f64 * 0.75 + 0.25 * 0.25).sqrt();
        assert!((n[0] - 0.75 * s).abs() < 1e-15 && (n[1] - 0.25 * s).abs() < 1e-15);
    }
}
