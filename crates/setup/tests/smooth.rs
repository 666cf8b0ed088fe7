//! kai-smooth (method.md section 8): the normal field's screen-space gradient is continuous at
//! every vertex that has a shared gradient, i.e. the same from every incident triangle.

mod common;

use common::{Rng, FS};
use shadelsi_scene::math::V3;
use shadelsi_scene::{Material, ScreenMesh};
use shadelsi_setup::{channels, prepare, triangle_channels, vertex_gradients, Method, TriInput};

/// The screen-space gradient of each normal component (rows x, y, z; columns d/dx, d/dy) of
/// triangle `t`'s normal field at its vertex `corner`, for `method`.
fn normal_gradient(
    mesh: &ScreenMesh,
    grads: &[Option<[V3; 2]>],
    t: usize,
    corner: usize,
    method: Method,
) -> Option<[[f64; 2]; 3]> {
    let idx = mesh.triangles[t];
    let p = idx.map(|i| mesh.positions[i as usize]);
    let n = idx.map(|i| mesh.normals[i as usize]);
    let g = idx.map(|i| grads[i as usize].as_ref());
    // d = 255 kd L.n with 255 kd = 1, s = H.n: with L and H unit axes they are components.
    let m = Material {
        ambient: 0.0,
        diffuse: 1.0 / 255.0,
        specular: 1.0,
        shininess: 1.0,
        ramp: None,
    };
    let at = p[corner];
    let comp = |light: V3, halfway: V3| {
        let ch = channels(
            &TriInput {
                p,
                n,
                material: &m,
                light,
                halfway,
                full_scale: FS,
            },
            method,
            g,
        )?;
        Some((
            ch.d.gradient(at[0], at[1]),
            ch.s.expect("s").gradient(at[0], at[1]),
        ))
    };
    let (gx, gy) = comp([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])?;
    let (gz, _) = comp([0.0, 0.0, 1.0], [0.0, 0.0, 1.0])?;
    Some([gx, gy, gz])
}

/// For every vertex with a gradient: the largest difference between its incident triangles'
/// normal gradients at it, and between those and the vertex gradient itself. Returns the
/// largest jump and the number of vertices checked.
fn gradient_jumps(mesh: &ScreenMesh, method: Method) -> (f64, f64, usize) {
    let grads = vertex_gradients(&mesh.positions, &mesh.normals, &mesh.triangles);
    let mut at_vertex: Vec<Vec<[[f64; 2]; 3]>> = vec![Vec::new(); mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for (corner, &v) in tri.iter().enumerate() {
            if grads[v as usize].is_some() {
                if let Some(g) = normal_gradient(mesh, &grads, t, corner, method) {
                    at_vertex[v as usize].push(g);
                }
            }
        }
    }
    let (mut jump, mut to_shared, mut checked) = (0.0f64, 0.0f64, 0);
    for (v, gs) in at_vertex.iter().enumerate() {
        let Some(gv) = grads[v] else { continue };
        if gs.len() < 2 {
            continue;
        }
        checked += 1;
        for a in gs {
            for r in 0..3 {
                for c in 0..2 {
                    to_shared = to_shared.max((a[r][c] - gv[c][r]).abs());
                    for b in gs {
                        jump = jump.max((a[r][c] - b[r][c]).abs());
                    }
                }
            }
        }
    }
    (jump, to_shared, checked)
}

fn fan(rng: &mut Rng, spokes: usize) -> ScreenMesh {
    let c = [200.0, 150.0];
    let mut positions = vec![[c[0], c[1], 0.5]];
    let axis = rng.unit_near([0.0, 0.0, 1.0], 0.5);
    let mut normals = vec![rng.unit_near(axis, 0.3)];
    for k in 0..spokes {
        let a = (k as f64 + rng.range(-0.3, 0.3)) * std::f64::consts::TAU / spokes as f64;
        let r = rng.range(20.0, 90.0);
        positions.push([c[0] + r * a.cos(), c[1] + r * a.sin(), 0.5]);
        normals.push(rng.unit_near(axis, 0.5));
    }
    let triangles = (0..spokes as u32)
        .map(|k| [0, 1 + k, 1 + (k + 1) % spokes as u32])
        .collect();
    ScreenMesh {
        positions,
        normals,
        triangles,
        material: 0,
    }
}

fn grid(rng: &mut Rng, nx: usize, ny: usize) -> ScreenMesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            positions.push([
                30.0 * i as f64 + rng.range(-8.0, 8.0),
                25.0 * j as f64 + rng.range(-8.0, 8.0),
                0.5,
            ]);
            normals.push(rng.unit_near([0.0, 0.0, 1.0], 0.7));
        }
    }
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    ScreenMesh {
        positions,
        normals,
        triangles,
        material: 0,
    }
}

const JUMP: f64 = 1e-9;

#[test]
fn smooth_normal_gradient_is_continuous_on_fans_and_grids() {
    let mut rng = Rng::new(20);
    for case in 0..50 {
        let mesh = if case % 2 == 0 {
            fan(&mut rng, 3 + case % 7)
        } else {
            grid(&mut rng, 4, 3)
        };
        let (jump, to_shared, checked) = gradient_jumps(&mesh, Method::KaiSmooth);
        assert!(checked >= 1, "case {case}: no vertex checked");
        assert!(
            jump <= JUMP,
            "case {case}: gradient jump {jump:e} per pixel"
        );
        assert!(
            to_shared <= JUMP,
            "case {case}: gradient differs from the vertex gradient by {to_shared:e}"
        );
        // The test has teeth: the Phong-derived points of kai-cubic do jump.
        let (cubic_jump, _, _) = gradient_jumps(&mesh, Method::KaiCubic);
        assert!(
            cubic_jump > 1e-5,
            "case {case}: kai-cubic jump {cubic_jump:e}"
        );
    }
}

#[test]
fn smooth_gradient_is_continuous_in_the_builtin_scenes() {
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene = shadelsi_scene::builtin(name).expect("built-in scene");
        let mut checked = 0;
        for mesh in &scene.meshes {
            let (jump, to_shared, c) = gradient_jumps(mesh, Method::KaiSmooth);
            checked += c;
            assert!(jump <= JUMP, "{name}: gradient jump {jump:e} per pixel");
            assert!(
                to_shared <= JUMP,
                "{name}: off the vertex gradient by {to_shared:e}"
            );
        }
        // The same through the setup's own path, on the d and s channels: d is in output LSB
        // (255 kd L.n), so its jump bound scales by 255 kd.
        let grads = prepare(&scene, Method::KaiSmooth);
        for (mi, mesh) in scene.meshes.iter().enumerate() {
            let kd = 255.0 * scene.materials[mesh.material].diffuse;
            let mut seen: Vec<Vec<([f64; 2], [f64; 2])>> = vec![Vec::new(); mesh.positions.len()];
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let Some(ch) = triangle_channels(&scene, &grads, Method::KaiSmooth, FS, mi, t)
                else {
                    continue;
                };
                for &v in tri {
                    if grads[mi][v as usize].is_none() {
                        continue;
                    }
                    let p = mesh.positions[v as usize];
                    let gd = ch.d.gradient(p[0], p[1]);
                    let gs = ch.s.as_ref().expect("s").gradient(p[0], p[1]);
                    seen[v as usize].push((gd, gs));
                }
            }
            for gs in seen.iter().filter(|g| g.len() >= 2) {
                for a in gs {
                    for b in gs {
                        for c in 0..2 {
                            let jd = (a.0[c] - b.0[c]).abs();
                            let js = (a.1[c] - b.1[c]).abs();
                            assert!(jd <= JUMP * kd, "{name}: d gradient jump {jd:e} LSB/px");
                            assert!(js <= JUMP, "{name}: s gradient jump {js:e} per px");
                        }
                    }
                }
            }
        }
        if name == "coarse" || name == "default" {
            assert!(checked > 10, "{name}: only {checked} vertices checked");
        }
    }
}
