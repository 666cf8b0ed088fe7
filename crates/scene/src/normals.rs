//! Computed normals split at creases: a corner's normal averages only the faces around its
//! vertex that meet its own face at no more than the crease angle, so a CAD part's sharp edges
//! stay sharp instead of being smeared across.

use std::collections::HashMap;

use crate::math::{add, cross, dot, normalize, sub, V3};

/// A mesh with its vertices split where the crease-split normals differ.
pub(crate) struct Split {
    pub positions: Vec<V3>,
    /// None for a vertex whose normal cannot be computed (only in degenerate triangles).
    pub normals: Vec<Option<V3>>,
    pub triangles: Vec<[u32; 3]>,
}

/// Area-weighted normals gathered over all vertices at the same position, but at each corner
/// only from the faces whose normal is within `crease_deg` of the corner's own face. Corners
/// at one position with the same normal share one vertex; the others get vertices of their own.
pub(crate) fn crease_split(positions: &[V3], triangles: &[[u32; 3]], crease_deg: f64) -> Split {
    let key = |p: V3| p.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
    let mut group_of: HashMap<[u64; 3], usize> = HashMap::new();
    let groups: Vec<usize> = positions
        .iter()
        .map(|&p| {
            let n = group_of.len();
            *group_of.entry(key(p)).or_insert(n)
        })
        .collect();
    let face: Vec<V3> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            cross(sub(b, a), sub(c, a))
        })
        .collect();
    let unit: Vec<Option<V3>> = face.iter().map(|&g| normalize(g)).collect();
    // The faces around each position, each once, in triangle order.
    let mut around: Vec<Vec<u32>> = vec![Vec::new(); group_of.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for (k, &i) in tri.iter().enumerate() {
            let g = groups[i as usize];
            if !tri[..k].iter().any(|&j| groups[j as usize] == g) {
                around[g].push(t as u32);
            }
        }
    }
    let cos_limit = crease_deg.to_radians().cos();
    let mut out = Split {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::with_capacity(triangles.len()),
    };
    let mut vertex_of: HashMap<(usize, Option<[u64; 3]>), u32> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        let mut new = [0u32; 3];
        for (k, &i) in tri.iter().enumerate() {
            let g = groups[i as usize];
            let n = unit[t].and_then(|ut| {
                let sum = around[g]
                    .iter()
                    .filter(|&&s| unit[s as usize].is_some_and(|us| dot(us, ut) >= cos_limit))
                    .fold([0.0; 3], |acc, &s| add(acc, face[s as usize]));
                normalize(sum)
            });
            let id = (g, n.map(key));
            new[k] = *vertex_of.entry(id).or_insert_with(|| {
                out.positions.push(positions[i as usize]);
                out.normals.push(n);
                (out.positions.len() - 1) as u32
            });
        }
        out.triangles.push(new);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two squares folded 90 degrees along the y axis: one in the xy plane (normal +z), one
    /// in the yz plane (normal +x).
    fn fold() -> (Vec<V3>, Vec<[u32; 3]>) {
        let p = vec![
            [-1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
            [0.0, 1.0, -1.0],
        ];
        let t = vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]];
        (p, t)
    }

    #[test]
    fn a_fold_sharper_than_the_crease_angle_is_split() {
        let (p, t) = fold();
        let s = crease_split(&p, &t, 30.0);
        // The two fold vertices are split in two: 6 + 2.
        assert_eq!(s.positions.len(), 8);
        for (k, tri) in s.triangles.iter().enumerate() {
            let want = if k < 2 {
                [0.0, 0.0, 1.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            for &i in tri {
                let n = s.normals[i as usize].unwrap();
                assert!(dot(n, want) > 1.0 - 1e-12, "triangle {k}: {n:?}");
            }
        }
        // At 100 degrees the fold is smooth: no split; vertex 1 averages its three faces,
        // (0, 0, 1) + 2 (1, 0, 0).
        let s = crease_split(&p, &t, 100.0);
        assert_eq!(s.positions.len(), 6);
        let n = s.normals[s.triangles[0][1] as usize].unwrap();
        let want = normalize([2.0, 0.0, 1.0]).unwrap();
        assert!(dot(n, want) > 1.0 - 1e-12, "{n:?}");
    }
}
