//! The float reference: exact Phong against hand arithmetic, coverage against the raster crate,
//! the cubic against Phong at vertices and edges, and the Mach-band measurement.

use shadelsi_raster::Coverage;
use shadelsi_reference::machband::{machband, shared_edges};
use shadelsi_reference::{render, shaders, RefMethod, NO_MATERIAL};
use shadelsi_scene::math::normalize;
use shadelsi_scene::{halfway, Material, ScreenMesh, ScreenScene};
use shadelsi_setup::Method;
use shadelsi_spec::Spec;

/// Output LSBs of intensity 1 in the built-in spec (`output.pixel_bits` 8).
const FS: f64 = 255.0;

fn material(ambient: f64, diffuse: f64, specular: f64, shininess: f64) -> Material {
    Material {
        ambient,
        diffuse,
        specular,
        shininess,
        ramp: None,
    }
}

fn scene(
    w: u32,
    h: u32,
    light: [f64; 3],
    materials: Vec<Material>,
    meshes: Vec<ScreenMesh>,
) -> ScreenScene {
    let light = normalize(light).unwrap();
    ScreenScene {
        name: "test".into(),
        width: w,
        height: h,
        light,
        halfway: halfway(light),
        materials,
        meshes,
        warnings: vec![],
        notes: vec![],
    }
}

/// The right triangle (0,0), (8,0), (0,8) with normals (0,0,1), (0.6,0,0.8), (0,0.8,0.6).
fn hand_scene() -> ScreenScene {
    scene(
        10,
        10,
        [0.0, 0.0, 1.0],
        vec![material(0.1, 0.7, 0.2, 2.0)],
        vec![ScreenMesh {
            positions: vec![[0.0, 0.0, 0.5], [8.0, 0.0, 0.5], [0.0, 8.0, 0.5]],
            normals: vec![[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [0.0, 0.8, 0.6]],
            triangles: vec![[0, 1, 2]],
            material: 0,
        }],
    )
}

#[test]
fn exact_phong_matches_hand_arithmetic() {
    // Light L = (0, 0, 1), so H = normalise(L + V) = (0, 0, 1) and N.H = N.L = N_z / |N|.
    // ka = 0.1, kd = 0.7, ks = 0.2, m = 2: I = 0.1 + 0.7 t + 0.2 t^2 with t = N_z / |N|.
    // Barycentrics of the right triangle: l1 = x / 8, l2 = y / 8, l0 = 1 - l1 - l2.
    // N' = l0 (0,0,1) + l1 (0.6,0,0.8) + l2 (0,0.8,0.6) = (0.6 l1, 0.8 l2, l0 + 0.8 l1 + 0.6 l2).
    let img = render(&hand_scene(), RefMethod::Phong, &Spec::builtin());
    let at = |i: usize, j: usize| img.intensity[j * 10 + i];

    // Pixel (1, 1), centre (1.5, 1.5): l1 = l2 = 0.1875, l0 = 0.625.
    // N' = (0.1125, 0.15, 0.625 + 0.15 + 0.1125 = 0.8875)
    // |N'|^2 = 0.01265625 + 0.0225 + 0.78765625 = 0.8228125, |N'| = 0.907090128
    // t = 0.8875 / 0.907090128 = 0.978403328
    // I = 0.1 + 0.7 * 0.978403328 + 0.2 * 0.957273073 = 0.976336944; 255 I = 248.965921 -> 249
    let t = 0.8875 / 0.8228125f64.sqrt();
    let want = 255.0 * (0.1 + 0.7 * t + 0.2 * t * t);
    assert!((want - 248.965_920_774_889).abs() < 1e-9);
    assert!((at(1, 1) - want).abs() < 1e-9, "{} vs {want}", at(1, 1));
    assert_eq!(img.pixels[10 + 1], 249);

    // Pixel (5, 1), centre (5.5, 1.5): l1 = 0.6875, l2 = 0.1875, l0 = 0.125.
    // N' = (0.4125, 0.15, 0.125 + 0.55 + 0.1125 = 0.7875)
    // |N'|^2 = 0.17015625 + 0.0225 + 0.62015625 = 0.8128125, |N'| = 0.901561146
    // t = 0.7875 / 0.901561146 = 0.873484847
    // I = 0.1 + 0.611439393 + 0.2 * 0.762975779 = 0.864034549; 255 I = 220.328810 -> 220
    let t = 0.7875 / 0.8128125f64.sqrt();
    let want = 255.0 * (0.1 + 0.7 * t + 0.2 * t * t);
    assert!((want - 220.328_809_957_516).abs() < 1e-9);
    assert!((at(5, 1) - want).abs() < 1e-9);
    assert_eq!(img.pixels[10 + 5], 220);

    // Pixel (1, 5), centre (1.5, 5.5): l1 = 0.1875, l2 = 0.6875, l0 = 0.125.
    // N' = (0.1125, 0.55, 0.125 + 0.15 + 0.4125 = 0.6875)
    // |N'|^2 = 0.01265625 + 0.3025 + 0.47265625 = 0.7878125, |N'| = 0.887588024
    // t = 0.6875 / 0.887588024 = 0.774571064
    // I = 0.1 + 0.542199745 + 0.2 * 0.599960333 = 0.762191811; 255 I = 194.358912 -> 194
    let t = 0.6875 / 0.7878125f64.sqrt();
    let want = 255.0 * (0.1 + 0.7 * t + 0.2 * t * t);
    assert!((want - 194.358_911_918_987).abs() < 1e-9);
    assert!((at(1, 5) - want).abs() < 1e-9);
    assert_eq!(img.pixels[5 * 10 + 1], 194);

    // Pixel (7, 7), centre (7.5, 7.5): x + y = 15 > 8, outside: background.
    assert!(!img.covered[7 * 10 + 7]);
    assert_eq!(img.pixels[7 * 10 + 7], 0);
    assert_eq!(img.material[7 * 10 + 7], NO_MATERIAL);
    assert_eq!(img.material[10 + 1], 0);
}

/// Each triangle its own mesh and material, so `material` names the triangle that drew a pixel.
fn triangles_scene(w: u32, h: u32, tris: &[[[f64; 2]; 3]]) -> ScreenScene {
    let meshes = tris
        .iter()
        .enumerate()
        .map(|(k, t)| ScreenMesh {
            positions: t.iter().map(|p| [p[0], p[1], 0.5]).collect(),
            normals: vec![[0.0, 0.0, 1.0]; 3],
            triangles: vec![[0, 1, 2]],
            material: k,
        })
        .collect();
    let mats = tris.iter().map(|_| material(0.1, 0.8, 0.0, 1.0)).collect();
    scene(w, h, [0.0, 0.0, 1.0], mats, meshes)
}

/// The reference covers exactly the raster crate's pixels, each by the one triangle that
/// covers it there; returns the covered count.
fn check_coverage(w: u32, h: u32, tris: &[[[f64; 2]; 3]]) -> usize {
    let s = triangles_scene(w, h, tris);
    let covs: Vec<Coverage> = tris.iter().map(|t| Coverage::new(*t).unwrap()).collect();
    for method in [RefMethod::Phong, RefMethod::Same(Method::KaiCubic)] {
        let img = render(&s, method, &Spec::builtin());
        for j in 0..h {
            for i in 0..w {
                let by: Vec<usize> = (0..tris.len())
                    .filter(|&k| covs[k].covers(i64::from(i), i64::from(j)))
                    .collect();
                assert!(by.len() <= 1, "pixel ({i},{j}) covered by {by:?}");
                let k = (j * w + i) as usize;
                assert_eq!(img.covered[k], by.len() == 1, "pixel ({i},{j})");
                let want = by.first().map_or(NO_MATERIAL, |&t| t as u16);
                assert_eq!(img.material[k], want, "pixel ({i},{j})");
            }
        }
    }
    render(&s, RefMethod::Phong, &Spec::builtin()).covered_count()
}

#[test]
fn shared_diagonal_is_covered_exactly_once() {
    // A square split along its diagonal; the diagonal passes through pixel centres.
    let n = check_coverage(
        12,
        12,
        &[
            [[1.0, 1.0], [9.0, 1.0], [9.0, 9.0]],
            [[1.0, 1.0], [9.0, 9.0], [1.0, 9.0]],
        ],
    );
    assert_eq!(n, 64);
}

#[test]
fn axis_edges_follow_the_top_left_rule() {
    // Edges through pixel centres: the top (y = 0.5) and left (x = 0.5) edges are in, the
    // bottom (y = 2.5) and right (x = 2.5) edges are out.
    let s = triangles_scene(
        8,
        8,
        &[
            [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5]],
            [[0.5, 0.5], [2.5, 2.5], [0.5, 2.5]],
        ],
    );
    let img = render(&s, RefMethod::Phong, &Spec::builtin());
    let covered: Vec<(u32, u32)> = (0..64u32)
        .filter(|&k| img.covered[k as usize])
        .map(|k| (k % 8, k / 8))
        .collect();
    assert_eq!(covered, vec![(0, 0), (1, 0), (0, 1), (1, 1)]);
    check_coverage(
        8,
        8,
        &[
            [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5]],
            [[0.5, 0.5], [2.5, 2.5], [0.5, 2.5]],
        ],
    );
}

#[test]
fn a_fan_around_a_vertex_has_no_gaps() {
    // Seven triangles around (10.3, 9.7), rim on a circle of radius 8 (a convex polygon).
    let c = [10.3, 9.7];
    let rim: Vec<[f64; 2]> = (0..7)
        .map(|k| {
            let a = 0.4 + k as f64 * std::f64::consts::TAU / 7.0;
            [c[0] + 8.0 * a.cos(), c[1] + 8.0 * a.sin()]
        })
        .collect();
    let tris: Vec<[[f64; 2]; 3]> = (0..7).map(|k| [c, rim[k], rim[(k + 1) % 7]]).collect();
    let n = check_coverage(21, 20, &tris);
    // Every pixel centre strictly inside the polygon is covered.
    let img = render(
        &triangles_scene(21, 20, &tris),
        RefMethod::Phong,
        &Spec::builtin(),
    );
    let mut inside = 0;
    for j in 0..20 {
        for i in 0..21 {
            let p = [i as f64 + 0.5, j as f64 + 0.5];
            let strictly_in = (0..7).all(|k| {
                let (a, b) = (rim[k], rim[(k + 1) % 7]);
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > 1e-9
            });
            if strictly_in {
                inside += 1;
                assert!(img.covered[j * 21 + i], "gap at ({i},{j})");
            }
        }
    }
    assert!(inside > 150 && n >= inside, "inside {inside}, covered {n}");
}

/// A curved triangle for the method comparisons: normals 40 degrees apart.
fn curved_scene(specular: f64) -> ScreenScene {
    let n = |v: [f64; 3]| normalize(v).unwrap();
    scene(
        64,
        48,
        [0.3, -0.4, 0.87],
        vec![material(0.1, 0.7, specular, 20.0)],
        vec![ScreenMesh {
            positions: vec![[4.0, 3.5, 0.5], [60.0, 10.0, 0.5], [20.0, 44.0, 0.5]],
            normals: vec![
                n([-0.25, -0.2, 1.0]),
                n([0.45, 0.0, 0.9]),
                n([0.0, 0.55, 0.85]),
            ],
            triangles: vec![[0, 1, 2]],
            material: 0,
        }],
    )
}

#[test]
fn analytic_derivatives_match_finite_differences() {
    let s = curved_scene(0.5);
    for m in RefMethod::all() {
        let sh = shaders(&s, m, FS);
        let t = sh[0][0].as_ref().unwrap();
        for &(x, y) in &[(20.0, 15.0), (30.5, 12.25), (18.0, 30.0)] {
            let h = 1e-5;
            let fd = (t.intensity(x + h, y) - t.intensity(x - h, y)) / (2.0 * h);
            let (v, d) = t.intensity_dx(x, y);
            assert!((v - t.intensity(x, y)).abs() < 1e-12);
            assert!(
                (d - fd).abs() < 1e-5 * (1.0 + d.abs()),
                "{m} at ({x},{y}): {d} vs {fd}"
            );
        }
    }
}

#[test]
fn cubic_is_phong_at_vertices_and_close_along_edges() {
    for specular in [0.0, 0.5] {
        let s = curved_scene(specular);
        let cubic = shaders(&s, RefMethod::Same(Method::KaiCubic), FS);
        let phong = shaders(&s, RefMethod::Phong, FS);
        let bishop = shaders(&s, RefMethod::Same(Method::Bishop), FS);
        let (c, p, b) = (
            cubic[0][0].as_ref().unwrap(),
            phong[0][0].as_ref().unwrap(),
            bishop[0][0].as_ref().unwrap(),
        );
        let pos = &s.meshes[0].positions;
        // At the vertices: value and x-derivative equal exact Phong (both edge derivatives at a
        // vertex are the Phong ones, method.md sections 4 and 6).
        for v in pos {
            let (cv, cd) = c.intensity_dx(v[0], v[1]);
            let (pv, pd) = p.intensity_dx(v[0], v[1]);
            assert!((cv - pv).abs() < 1e-9, "value at {v:?}: {cv} vs {pv}");
            assert!(
                (cd - pd).abs() < 1e-9 * (1.0 + pd.abs()),
                "d/dx at {v:?}: {cd} vs {pd}"
            );
        }
        // Along the edges: the largest value error of the cubic (LSB) and of Bishop's Taylor.
        let (mut worst_c, mut worst_b) = (0.0f64, 0.0f64);
        for k in 0..3 {
            let (a, e) = (pos[k], pos[(k + 1) % 3]);
            for i in 0..=100 {
                let t = i as f64 / 100.0;
                let (x, y) = (a[0] + (e[0] - a[0]) * t, a[1] + (e[1] - a[1]) * t);
                let pv = p.intensity(x, y);
                worst_c = worst_c.max((c.intensity(x, y) - pv).abs());
                worst_b = worst_b.max((b.intensity(x, y) - pv).abs());
            }
        }
        eprintln!("specular {specular}: largest edge error, cubic {worst_c:.4} LSB, bishop {worst_b:.4} LSB");
        if specular == 0.0 {
            // Diffuse only, normals about 40 degrees apart (method.md section 5 gives 0.44 LSB
            // of normal error at 30 degrees and 6.6 at 60): the cubic is within 2 LSB of Phong
            // along the edges and closer than Bishop's Taylor expansion about the centroid.
            assert!(worst_c < 2.0, "cubic edge error {worst_c}");
            assert!(worst_c < worst_b, "cubic {worst_c} vs bishop {worst_b}");
        } else {
            // With a shininess-20 highlight the cubic's short normal (first order in A, no
            // square root) is amplified 20 times by the power: measured 14.4 LSB against
            // Bishop's 7.0 on this triangle. Recorded, not a claim the cubic wins.
            assert!(worst_c < 20.0, "cubic edge error {worst_c}");
        }
    }
}

#[test]
fn kai_smooth_gradient_is_continuous_at_vertices() {
    // At the end points of shared edges both triangles' intensity derivatives agree for
    // kai-smooth (one gradient per vertex), and not for kai-cubic.
    let s = shadelsi_scene::builtin("default").expect("built-in default scene");
    let mut worst = [0.0f64; 2];
    for (k, m) in [Method::KaiSmooth, Method::KaiCubic]
        .into_iter()
        .enumerate()
    {
        let sh = shaders(&s, RefMethod::Same(m), FS);
        let grads = shadelsi_setup::prepare(&s, Method::KaiSmooth);
        for (mi, edge, [t1, t2]) in shared_edges(&s, &sh) {
            for v in edge {
                if grads[mi][v as usize].is_none() {
                    continue;
                }
                let p = s.meshes[mi].positions[v as usize];
                let d1 = sh[mi][t1].as_ref().unwrap().intensity_dx(p[0], p[1]).1;
                let d2 = sh[mi][t2].as_ref().unwrap().intensity_dx(p[0], p[1]).1;
                worst[k] = worst[k].max((d1 - d2).abs());
            }
        }
    }
    eprintln!(
        "largest dI/dx jump at shared vertices: kai-smooth {:.3e}, kai-cubic {:.3e} LSB/px",
        worst[0], worst[1]
    );
    assert!(worst[0] < 1e-6, "kai-smooth {}", worst[0]);
    assert!(worst[1] > 1e-2, "kai-cubic {}", worst[1]);
}

#[test]
fn machband_measurements() {
    // What the crossings measure (numbers in docs/results.md): kai-smooth's derivative jump
    // is continuous at vertices only, so along edges it is reduced, not removed; Gouraud's
    // jump is larger than kai-cubic's on the coarse sphere in mean and 95th percentile.
    let smooth = shadelsi_scene::builtin("default").unwrap();
    let ks = machband(&smooth, RefMethod::Same(Method::KaiSmooth));
    let kc = machband(&smooth, RefMethod::Same(Method::KaiCubic));
    eprintln!(
        "default: kai-smooth {:?}\n         kai-cubic  {:?}",
        ks.deriv, kc.deriv
    );
    assert!(ks.crossings > 100);
    assert!(ks.deriv.mean < kc.deriv.mean);
    // Values are continuous across shared edges for every method but Bishop's Taylor.
    assert!(ks.value.max < 1e-6 && kc.value.max < 1e-6);
    let b = machband(&smooth, RefMethod::Same(Method::Bishop));
    assert!(b.value.max > 0.1, "bishop value jump {:?}", b.value);

    let coarse = shadelsi_scene::builtin("coarse").unwrap();
    let g = machband(&coarse, RefMethod::Same(Method::Gouraud));
    let c = machband(&coarse, RefMethod::Same(Method::KaiCubic));
    eprintln!(
        "coarse: gouraud {:?}\n        kai-cubic {:?}",
        g.deriv, c.deriv
    );
    assert_eq!(g.crossings, c.crossings);
    assert!(g.deriv.mean > c.deriv.mean);
    assert!(g.deriv.p95 > c.deriv.p95);
}

#[test]
fn same_method_reference_uses_the_output_rule() {
    // 255 ka + max(0, d) + 255 ks clamp(s, 0, 1)^m from the setup's polynomials.
    let s = curved_scene(0.5);
    let m = &s.materials[0];
    // kai-adaptive's channels come from its plan (tests/adaptive.rs checks its reference).
    for method in Method::ALL
        .into_iter()
        .filter(|m| !matches!(m, Method::KaiAdaptive(_)))
    {
        let grads = shadelsi_setup::prepare(&s, method);
        let ch = shadelsi_setup::triangle_channels(&s, &grads, method, FS, 0, 0).unwrap();
        let img = render(&s, RefMethod::Same(method), &Spec::builtin());
        for j in 0..48u32 {
            for i in 0..64u32 {
                let k = (j * 64 + i) as usize;
                if !img.covered[k] {
                    continue;
                }
                let (x, y) = (f64::from(i) + 0.5, f64::from(j) + 0.5);
                let spec = ch.s.map_or(0.0, |p| {
                    255.0 * m.specular * p.eval(x, y).clamp(0.0, 1.0).powf(m.shininess)
                });
                let want = 255.0 * m.ambient + ch.d.eval(x, y).max(0.0) + spec;
                assert!((img.intensity[k] - want).abs() < 1e-9, "{method} ({i},{j})");
                assert_eq!(img.pixels[k], want.clamp(0.0, 255.0).round() as u8);
            }
        }
    }
}

#[test]
fn rgb_uses_the_ramp() {
    let mut s = hand_scene();
    s.materials[0].ramp = Some(vec![[0, 0, 0], [255, 0, 0], [255, 255, 255]]);
    let img = render(&s, RefMethod::Phong, &Spec::builtin());
    let rgb = img.rgb();
    // Pixel (1,1) is 249: t = 249/255 * 2 = 1.952941, between red and white: (255, 243, 243).
    let k = (10 + 1) * 3;
    assert_eq!(&rgb[k..k + 3], &[255, 243, 243]);
    // Background black.
    let k = (7 * 10 + 7) * 3;
    assert_eq!(&rgb[k..k + 3], &[0, 0, 0]);
    // No ramp: grey.
    let g = render(&hand_scene(), RefMethod::Phong, &Spec::builtin()).rgb();
    assert_eq!(&g[33..36], &[249, 249, 249]);
}
