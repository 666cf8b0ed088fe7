//! A large synthetic scene for setup benchmarks.

use std::f64::consts::PI;

use crate::math::normalize;
use crate::{halfway, Material, ScreenMesh, ScreenScene};

/// A screen-space grid of about `triangles` front-facing triangles (2 to 2^27) filling a
/// `width` x `height` frame (each clamped to 1..=[`crate::max_frame_side`]), displaced into a bumpy surface so
/// that the normals vary from triangle to triangle. Cells are as square as the frame allows;
/// every triangle is wound like a camera front face (counter-clockwise on screen).
pub fn stress_scene(triangles: usize, width: u32, height: u32) -> ScreenScene {
    let width = width.clamp(1, crate::max_frame_side());
    let height = height.clamp(1, crate::max_frame_side());
    let (w, h) = (width as f64, height as f64);
    let cells = (triangles.clamp(2, 1 << 27) / 2) as f64;
    let nx = ((cells * w / h).sqrt().round() as usize).max(1);
    let ny = ((cells / nx as f64).round() as usize).max(1);
    // Bumps about six across the frame, slopes up to about 40 degrees.
    let k = 2.0 * PI / (w.max(h) / 6.0);
    let (kx, ky) = (k, k);
    let amp = 0.8 / k;
    let mut positions = Vec::with_capacity((nx + 1) * (ny + 1));
    let mut normals = Vec::with_capacity(positions.capacity());
    for j in 0..=ny {
        for i in 0..=nx {
            let x = w * i as f64 / nx as f64;
            let y = h * j as f64 / ny as f64;
            let (sx, cx) = (kx * x).sin_cos();
            let (sy, cy) = (ky * y).sin_cos();
            // Surface z = amp * sx * sy (toward the viewer); normal ~ (-dz/dx, -dz/dy, 1).
            let n = [-amp * kx * cx * sy, -amp * ky * sx * cy, 1.0];
            positions.push([x, y, 0.5 + 0.25 * sx * sy]);
            normals.push(normalize(n).unwrap_or([0.0, 0.0, 1.0]));
        }
    }
    let idx = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut tris = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            tris.push([a, c, b]);
            tris.push([a, d, c]);
        }
    }
    let light = normalize([-0.4, -0.5, 0.77]).unwrap_or([0.0, 0.0, 1.0]);
    ScreenScene {
        name: format!("stress-{}", tris.len()),
        width,
        height,
        light,
        halfway: halfway(light),
        materials: vec![Material {
            ambient: 0.1,
            diffuse: 0.6,
            specular: 0.5,
            shininess: 20.0,
            ramp: None,
        }],
        meshes: vec![ScreenMesh {
            positions,
            normals,
            triangles: tris,
            material: 0,
        }],
        warnings: Vec::new(),
        notes: Vec::new(),
    }
}
