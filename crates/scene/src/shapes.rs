//! Procedural meshes in object space (Y is the axis of the sphere, torus and cylinder; the
//! plane lies in XY facing +Z). Vertices are shared wherever the surface is smooth, so
//! neighbouring triangles use the same vertex index and the same normal; only the flat
//! cylinder caps have vertices of their own. Every triangle is wound counter-clockwise seen
//! from outside (its geometric normal agrees with its vertex normals).

use std::collections::HashMap;
use std::f64::consts::PI;

use crate::math::{add, cross, dot, normalize, scale, sub, V3};

/// A mesh in object or world space.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct WorldMesh {
    pub positions: Vec<V3>,
    pub normals: Vec<V3>,
    pub triangles: Vec<[u32; 3]>,
    /// Degenerate input triangles already dropped (no normal could be computed).
    pub degenerate: usize,
}

impl WorldMesh {
    fn push(&mut self, p: V3, n: V3) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// Wind every triangle so that its geometric normal points the way its vertex normals do.
    fn orient(&mut self) {
        for t in &mut self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let g = cross(sub(b, a), sub(c, a));
            let n = add(
                add(self.normals[t[0] as usize], self.normals[t[1] as usize]),
                self.normals[t[2] as usize],
            );
            if dot(g, n) < 0.0 {
                t.swap(1, 2);
            }
        }
    }
}

/// Triangle counts, computed before generating so that absurd sizes are refused cheaply.
pub(crate) fn uv_sphere_triangles(segments: u32, rings: u32) -> u64 {
    2 * segments as u64 * (rings as u64 - 1)
}
pub(crate) fn icosphere_triangles(subdivisions: u32) -> u64 {
    20 * 4u64.pow(subdivisions)
}
pub(crate) fn torus_triangles(segments: u32, sides: u32) -> u64 {
    2 * segments as u64 * sides as u64
}
pub(crate) fn cylinder_triangles(segments: u32, caps: bool) -> u64 {
    segments as u64 * if caps { 4 } else { 2 }
}
pub(crate) fn plane_triangles(nx: u32, ny: u32) -> u64 {
    2 * nx as u64 * ny as u64
}

pub(crate) fn uv_sphere(radius: f64, segments: u32, rings: u32) -> WorldMesh {
    let mut m = WorldMesh::default();
    let top = m.push([0.0, radius, 0.0], [0.0, 1.0, 0.0]);
    let mut ring_start = Vec::new();
    for k in 1..rings {
        let phi = PI * k as f64 / rings as f64;
        ring_start.push(m.positions.len() as u32);
        for j in 0..segments {
            let theta = 2.0 * PI * j as f64 / segments as f64;
            let n = [phi.sin() * theta.cos(), phi.cos(), -phi.sin() * theta.sin()];
            m.push(scale(n, radius), n);
        }
    }
    let bottom = m.push([0.0, -radius, 0.0], [0.0, -1.0, 0.0]);
    let s = segments;
    for j in 0..s {
        let j1 = (j + 1) % s;
        let r0 = ring_start[0];
        m.triangles.push([top, r0 + j, r0 + j1]);
        for w in ring_start.windows(2) {
            let (a, b) = (w[0], w[1]);
            m.triangles.push([a + j, b + j, b + j1]);
            m.triangles.push([a + j, b + j1, a + j1]);
        }
        let rl = *ring_start.last().unwrap_or(&r0);
        m.triangles.push([rl + j, bottom, rl + j1]);
    }
    m.orient();
    m
}

pub(crate) fn icosphere(radius: f64, subdivisions: u32) -> WorldMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let base: [V3; 12] = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut dirs: Vec<V3> = base.iter().map(|&p| normalize(p).unwrap_or(p)).collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut cache: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, dirs: &mut Vec<V3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *cache.entry(key).or_insert_with(|| {
                let m = add(dirs[a as usize], dirs[b as usize]);
                dirs.push(normalize(m).unwrap_or(m));
                (dirs.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for &[a, b, c] in &tris {
            let ab = mid(a, b, &mut dirs);
            let bc = mid(b, c, &mut dirs);
            let ca = mid(c, a, &mut dirs);
            next.push([a, ab, ca]);
            next.push([b, bc, ab]);
            next.push([c, ca, bc]);
            next.push([ab, bc, ca]);
        }
        tris = next;
    }
    let mut m = WorldMesh {
        positions: dirs.iter().map(|&n| scale(n, radius)).collect(),
        normals: dirs,
        triangles: tris,
        degenerate: 0,
    };
    m.orient();
    m
}

pub(crate) fn torus(major: f64, minor: f64, segments: u32, sides: u32) -> WorldMesh {
    let mut m = WorldMesh::default();
    for i in 0..segments {
        let theta = 2.0 * PI * i as f64 / segments as f64;
        let (st, ct) = theta.sin_cos();
        for j in 0..sides {
            let phi = 2.0 * PI * j as f64 / sides as f64;
            let (sp, cp) = phi.sin_cos();
            let n = [cp * ct, sp, cp * st];
            m.push(add([major * ct, 0.0, major * st], scale(n, minor)), n);
        }
    }
    let idx = |i: u32, j: u32| (i % segments) * sides + (j % sides);
    for i in 0..segments {
        for j in 0..sides {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            m.triangles.push([a, b, c]);
            m.triangles.push([a, c, d]);
        }
    }
    m.orient();
    m
}

pub(crate) fn cylinder(radius: f64, height: f64, segments: u32, caps: bool) -> WorldMesh {
    let mut m = WorldMesh::default();
    let h = height / 2.0;
    let ring = |j: u32| {
        let theta = 2.0 * PI * j as f64 / segments as f64;
        [theta.cos(), 0.0, -theta.sin()]
    };
    for j in 0..segments {
        let n = ring(j);
        m.push([radius * n[0], -h, radius * n[2]], n);
        m.push([radius * n[0], h, radius * n[2]], n);
    }
    for j in 0..segments {
        let j1 = (j + 1) % segments;
        let (b0, t0, b1, t1) = (2 * j, 2 * j + 1, 2 * j1, 2 * j1 + 1);
        m.triangles.push([b0, b1, t1]);
        m.triangles.push([b0, t1, t0]);
    }
    if caps {
        for (y, ny) in [(h, 1.0), (-h, -1.0)] {
            let n = [0.0, ny, 0.0];
            let centre = m.push([0.0, y, 0.0], n);
            let first = m.positions.len() as u32;
            for j in 0..segments {
                let d = ring(j);
                m.push([radius * d[0], y, radius * d[2]], n);
            }
            for j in 0..segments {
                m.triangles
                    .push([centre, first + j, first + (j + 1) % segments]);
            }
        }
    }
    m.orient();
    m
}

pub(crate) fn plane(size: [f64; 2], divisions: [u32; 2]) -> WorldMesh {
    let mut m = WorldMesh::default();
    let [nx, ny] = divisions;
    for j in 0..=ny {
        for i in 0..=nx {
            let x = size[0] * (i as f64 / nx as f64 - 0.5);
            let y = size[1] * (j as f64 / ny as f64 - 0.5);
            m.push([x, y, 0.0], [0.0, 0.0, 1.0]);
        }
    }
    let idx = |i: u32, j: u32| j * (nx + 1) + i;
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            m.triangles.push([a, b, c]);
            m.triangles.push([a, c, d]);
        }
    }
    m.orient();
    m
}

/// Area-weighted vertex normals: each vertex gets the sum of the (unnormalised) geometric
/// normals of the triangles around it, gathered over all vertices at the same position, so
/// that vertices split only by texture coordinates still shade smoothly. None where the sum
/// is zero.
pub(crate) fn smooth_normals(positions: &[V3], triangles: &[[u32; 3]]) -> Vec<Option<V3>> {
    let key = |p: V3| p.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
    let mut group: HashMap<[u64; 3], usize> = HashMap::new();
    let groups: Vec<usize> = positions
        .iter()
        .map(|&p| {
            let n = group.len();
            *group.entry(key(p)).or_insert(n)
        })
        .collect();
    let mut acc = vec![[0.0; 3]; group.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let g = cross(sub(b, a), sub(c, a));
        for &i in t {
            let k = groups[i as usize];
            acc[k] = add(acc[k], g);
        }
    }
    groups.iter().map(|&k| normalize(acc[k])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::length;

    fn check(m: &WorldMesh, expected: u64) {
        assert_eq!(m.triangles.len() as u64, expected);
        assert_eq!(m.positions.len(), m.normals.len());
        for n in &m.normals {
            assert!((length(*n) - 1.0).abs() < 1e-12);
        }
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let g = cross(sub(b, a), sub(c, a));
            assert!(length(g) > 0.0, "degenerate triangle");
            for &i in t {
                assert!(dot(g, m.normals[i as usize]) > 0.0, "triangle wound inward");
            }
        }
        // Every edge of a closed smooth mesh is shared by exactly two triangles.
    }

    fn closed(m: &WorldMesh) {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a, b)).or_default() += 1;
                *edges.entry((b, a)).or_default() -= 1;
            }
        }
        assert!(
            edges.values().all(|&v| v == 0),
            "mesh not closed or inconsistently wound"
        );
    }

    #[test]
    fn shapes_are_consistent() {
        let s = uv_sphere(2.0, 8, 6);
        check(&s, uv_sphere_triangles(8, 6));
        closed(&s);
        assert_eq!(s.positions.len(), 2 + 8 * 5);
        let s = icosphere(1.5, 2);
        check(&s, icosphere_triangles(2));
        closed(&s);
        assert_eq!(s.positions.len(), 162);
        let t = torus(1.0, 0.3, 12, 8);
        check(&t, torus_triangles(12, 8));
        closed(&t);
        assert_eq!(t.positions.len(), 96);
        let c = cylinder(1.0, 2.0, 10, true);
        check(&c, cylinder_triangles(10, true));
        assert_eq!(c.positions.len(), 20 + 2 * 11);
        check(
            &cylinder(1.0, 2.0, 10, false),
            cylinder_triangles(10, false),
        );
        check(&plane([2.0, 1.0], [3, 2]), plane_triangles(3, 2));
    }

    #[test]
    fn smooth_normals_of_a_sphere_point_outward() {
        let s = icosphere(1.0, 2);
        let n = smooth_normals(&s.positions, &s.triangles);
        for (i, n) in n.iter().enumerate() {
            assert!(dot(n.unwrap(), s.normals[i]) > 0.99);
        }
    }
}
