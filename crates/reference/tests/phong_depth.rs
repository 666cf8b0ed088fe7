//! Exact Phong computes its own barycentrics and depth (`shadelsi_reference::affine`), not the
//! setup's. Its depth must still equal the setup's depth polynomial to the last bit, or exact
//! Phong and the chip's methods would resolve depth ties differently and cover different
//! pixels.

use shadelsi_reference::{shaders, RefMethod};
use shadelsi_setup::Method;

#[test]
fn exact_phong_depth_equals_the_setups_to_the_last_bit() {
    let mut checked = 0u64;
    for (name, _) in shadelsi_scene::builtin_list() {
        let scene = shadelsi_scene::builtin(name).unwrap();
        let fs = shadelsi_spec::Spec::builtin().output.full_scale();
        let phong = shaders(&scene, RefMethod::Phong, fs);
        let same = shaders(&scene, RefMethod::Same(Method::Gouraud), fs);
        for (mi, mesh) in scene.meshes.iter().enumerate() {
            for t in 0..mesh.triangles.len() {
                let (Some(a), Some(b)) = (&phong[mi][t], &same[mi][t]) else {
                    assert_eq!(
                        phong[mi][t].is_some(),
                        same[mi][t].is_some(),
                        "{name}: mesh {mi} triangle {t}: skipped by one and not the other"
                    );
                    continue;
                };
                let p = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
                // Pixel centres over the triangle's bounding box, and its vertices.
                let (x0, x1) = (
                    p.map(|v| v[0]).iter().cloned().fold(f64::MAX, f64::min),
                    p.map(|v| v[0]).iter().cloned().fold(f64::MIN, f64::max),
                );
                let (y0, y1) = (
                    p.map(|v| v[1]).iter().cloned().fold(f64::MAX, f64::min),
                    p.map(|v| v[1]).iter().cloned().fold(f64::MIN, f64::max),
                );
                let mut pts: Vec<(f64, f64)> = p.iter().map(|v| (v[0], v[1])).collect();
                let mut y = y0.floor() + 0.5;
                while y <= y1 {
                    let mut x = x0.floor() + 0.5;
                    while x <= x1 {
                        pts.push((x, y));
                        x += 1.0;
                    }
                    y += 1.0;
                }
                for (x, y) in pts {
                    let (za, zb) = (a.z.eval(x, y), b.z.eval(x, y));
                    assert_eq!(
                        za.to_bits(),
                        zb.to_bits(),
                        "{name}: mesh {mi} triangle {t} at ({x}, {y}): phong {za}, setup {zb}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 10_000, "only {checked} points");
}
