//! The scene features for real meshes, end to end: near-plane clipping against an analytic
//! ray cast, a crease that keeps its edge, a two-sided open mesh without holes, and the fit
//! camera. The reference renderer and the model see the same triangles (the scene crate's).

use std::path::Path;

use shadelsi_reference::{render, RefMethod};
use shadelsi_scene::{parse_full, Loaded};
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use shadelsi_suite::simulate;

fn load(text: &str, dir: &Path) -> Loaded {
    parse_full(
        text,
        "scenes/t.json",
        dir,
        &shadelsi_scene::Limits::builtin(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn coverage_of_reference(l: &Loaded) -> Vec<bool> {
    render(&l.scene, RefMethod::Phong, &Spec::builtin()).covered
}

/// Covered pixels of the chip: the material has ambient > 0, so a covered pixel is never 0.
fn coverage_of_chip(l: &Loaded) -> Vec<bool> {
    let (_, _, fb) = simulate(&Spec::builtin(), &l.scene, Method::KaiCubic);
    fb.iter().map(|&p| p != 0).collect()
}

/// A 2x2 plane tilted back by 60 degrees about x, seen by a perspective camera on +z whose
/// near plane (depth 3.5, world z 0.5) cuts its lower part off.
const CLIPPED: &str = r#"{ "width": 256, "height": 192,
  "camera": { "perspective": { "eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0],
              "fov_y_deg": 40, "near": 3.5, "far": 20 } },
  "light": { "direction": [0, 0.5, 1] },
  "material": { "ambient": 0.2, "diffuse": 0.6, "specular": 0.3, "shininess": 10 },
  "meshes": [ { "plane": { "size": [2, 2], "divisions": [3, 3] },
                "transform": { "rotate_deg": [-60, 0, 0] } } ] }"#;

/// Where the ray through a pixel centre meets the tilted plane of [`CLIPPED`]: +1 clearly
/// visible (on the plane inside its edges, between near and far), -1 clearly not, 0 within
/// `margin` world units of an edge or of the near plane.
fn analytic_hit(i: u32, j: u32, margin: f64) -> i32 {
    let (w, h, eye, near) = (256.0, 192.0, 4.0, 3.5);
    let focal = h / 2.0 / (20f64).to_radians().tan();
    let xc = (f64::from(i) + 0.5 - w / 2.0) / focal;
    let yc = -(f64::from(j) + 0.5 - h / 2.0) / focal;
    // Ray from (0, 0, eye) along (xc, yc, -1): depth t along the view is the parameter.
    let (s, c) = (-60f64).to_radians().sin_cos();
    // Plane through the origin with normal Rx(-60) (0, 0, 1) = (0, -s, c).
    let n = [0.0, -s, c];
    let t = -(n[2] * eye) / (n[0] * xc + n[1] * yc - n[2]);
    let p = [xc * t, yc * t, eye - t];
    // Back to the plane's own coordinates: the inverse rotation about x.
    let (x, y) = (p[0], c * p[1] + s * p[2]);
    let inside = x.abs() < 1.0 - margin && y.abs() < 1.0 - margin && t > near + margin;
    let outside = x.abs() > 1.0 + margin || y.abs() > 1.0 + margin || t < near - margin;
    match (inside, outside) {
        (true, _) => 1,
        (_, true) => -1,
        _ => 0,
    }
}

#[test]
fn a_clipped_mesh_loses_no_pixels_against_an_analytic_clip() {
    let l = load(CLIPPED, Path::new("."));
    assert!(l.counts.clipped > 0, "{:?}", l.counts);
    assert_eq!(l.counts.outside, 0, "{:?}", l.counts);
    let reference = coverage_of_reference(&l);
    let chip = coverage_of_chip(&l);
    let (mut inside, mut near_cut) = (0, 0);
    for j in 0..192 {
        for i in 0..256 {
            let k = (j * 256 + i) as usize;
            let want = analytic_hit(i, j, 0.02);
            if want == 0 {
                continue;
            }
            let visible = want == 1;
            assert_eq!(reference[k], visible, "reference at ({i}, {j})");
            assert_eq!(chip[k], visible, "chip at ({i}, {j})");
            inside += visible as usize;
            // Pixels on the triangles that the near plane cuts (the bottom row of quads).
            near_cut += (visible && analytic_hit(i, j + 40, 0.02) == -1) as usize;
        }
    }
    assert!(inside > 4_000, "{inside} pixels inside");
    assert!(near_cut > 1_000, "{near_cut} pixels near the cut");
    // The near plane maps to depth 1: the cut edge's vertices are at z = 1.
    let m = &l.scene.meshes[0];
    assert!(m.positions.iter().any(|p| (p[2] - 1.0).abs() < 1e-12));
    assert!(m.positions.iter().all(|p| p[2] <= 1.0 + 1e-12));
}

/// Two unit squares folded 90 degrees along the y axis (a box edge), as OBJ without normals.
const FOLD_OBJ: &str = "v -1 -1 0\nv 0 -1 0\nv 0 1 0\nv -1 1 0\nv 0 -1 -1\nv 0 1 -1\n\
                        f 1 2 3 4\nf 2 5 6 3\n";

fn fold_scene(crease: &str) -> String {
    format!(
        r#"{{ "width": 160, "height": 120,
  "camera": {{ "orthographic": {{ "eye": [3, 0.5, 3], "target": [0, 0, 0], "height": 3,
                "near": 1, "far": 10 }} }},
  "light": {{ "direction": [0.3, 0.4, 1] }},
  "material": {{ "ambient": 0.1, "diffuse": 0.7, "specular": 0.4, "shininess": 20 }},
  "meshes": [ {{ "obj": {{ "path": "fold.obj"{crease} }} }} ] }}"#
    )
}

/// The distinct exact-Phong pixel values of a scene.
fn distinct_values(l: &Loaded) -> Vec<u8> {
    let img = render(&l.scene, RefMethod::Phong, &Spec::builtin());
    let mut v: Vec<u8> = img
        .pixels
        .iter()
        .zip(&img.covered)
        .filter(|(_, &c)| c)
        .map(|(&p, _)| p)
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

#[test]
fn a_crease_keeps_its_edge() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("fold.obj"), FOLD_OBJ).unwrap();
    // Each flat face has one normal: exact Phong gives one value per face, two in all.
    let creased = load(&fold_scene(r#", "crease_angle_deg": 30"#), dir.path());
    let v = distinct_values(&creased);
    assert_eq!(v.len(), 2, "{v:?}");
    assert!(v[1] - v[0] > 20, "the edge is not sharp: {v:?}");
    // Smooth normals across the fold smear it: a ramp of values.
    let smooth = load(&fold_scene(""), dir.path());
    let v = distinct_values(&smooth);
    assert!(v.len() > 10, "{v:?}");
    // Above the fold's 90 degrees the crease angle keeps it smooth.
    let wide = load(&fold_scene(r#", "crease_angle_deg": 95"#), dir.path());
    assert_eq!(distinct_values(&wide), v);
}

/// An open tube (no caps), its axis tilted 30 degrees toward the viewer, so its inside shows through
/// the upper opening.
fn tube(two_sided: bool) -> String {
    format!(
        r#"{{ "width": 200, "height": 200,
  "camera": {{ "orthographic": {{ "eye": [0, 0, 5], "height": 3.2, "near": 1, "far": 10 }} }},
  "light": {{ "direction": [-0.3, 0.5, 1] }},
  "material": {{ "ambient": 0.2, "diffuse": 0.6, "specular": 0.3, "shininess": 10 }},
  "meshes": [ {{ "cylinder": {{ "radius": 0.6, "height": 2, "segments": 24, "caps": false }},
                "transform": {{ "rotate_deg": [30, 0, 0] }}, "two_sided": {two_sided} }} ] }}"#
    )
}

/// Pixel centres more than `margin` pixels inside the convex hull of the points.
fn inside_hull(points: &[[f64; 3]], w: u32, h: u32, margin: f64) -> Vec<bool> {
    let mut p: Vec<[f64; 2]> = points.iter().map(|v| [v[0], v[1]]).collect();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    // Andrew's monotone chain.
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let pts: Vec<[f64; 2]> = if pass == 0 {
            p.clone()
        } else {
            p.iter().rev().copied().collect()
        };
        for q in pts {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let n = hull.len();
    let mut out = vec![false; (w * h) as usize];
    for j in 0..h {
        for i in 0..w {
            let c = [f64::from(i) + 0.5, f64::from(j) + 0.5];
            out[(j * w + i) as usize] = (0..n).all(|k| {
                let (a, b) = (hull[k], hull[(k + 1) % n]);
                let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                cross(a, b, c) / len > margin
            });
        }
    }
    out
}

#[test]
fn a_two_sided_open_mesh_has_no_holes() {
    let two = load(&tube(true), Path::new("."));
    assert!(
        two.counts.flipped > 0 && two.counts.back_faces == 0,
        "{:?}",
        two.counts
    );
    let m = &two.scene.meshes[0];
    let hull = inside_hull(&m.positions, 200, 200, 1.5);
    let inside = hull.iter().filter(|&&x| x).count();
    assert!(inside > 5_000, "{inside}");
    for (name, cov) in [
        ("reference", coverage_of_reference(&two)),
        ("chip", coverage_of_chip(&two)),
    ] {
        let holes = hull.iter().zip(&cov).filter(|(&h, &c)| h && !c).count();
        assert_eq!(holes, 0, "{name}: {holes} holes inside the silhouette");
    }
    // Flipped back faces face the viewer: every drawn vertex normal has z >= 0 or belongs
    // to a front face; with culling the inside shows the background.
    let one = load(&tube(false), Path::new("."));
    let cov = coverage_of_reference(&one);
    let holes = hull.iter().zip(&cov).filter(|(&h, &c)| h && !c).count();
    assert!(
        holes > 500,
        "culled: only {holes} holes, the test does not look inside"
    );
}

#[test]
fn a_fit_camera_frames_the_bounding_sphere() {
    let text = r#"{ "width": 320, "height": 200,
  "camera": { "fit": { "direction": [0, 0, -1], "fov_y_deg": 30, "margin": 0.05 } },
  "light": { "direction": [0, 0, 1] },
  "meshes": [ { "icosphere": { "radius": 2, "subdivisions": 3 },
                "transform": { "translate": [5, 1, -3] } } ] }"#;
    let l = load(text, Path::new("."));
    let b = l.bounds.all.unwrap();
    for (k, c) in [5.0, 1.0, -3.0].iter().enumerate() {
        assert!((b.centre[k] - c).abs() < 1e-9, "{b:?}");
    }
    assert!((b.radius - 2.0).abs() < 1e-9, "{b:?}");
    assert!(l.scene.warnings.is_empty(), "{:?}", l.scene.warnings);
    let p = &l.scene.meshes[0].positions;
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for v in p {
        for k in 0..2 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    // Centred, and the sphere's silhouette spans the height less the margin: its angular
    // radius is asin(sin(15 deg) / 1.05), so tan of that over tan(15 deg) of the height.
    assert!(((lo[0] + hi[0]) / 2.0 - 160.0).abs() < 0.5, "{lo:?} {hi:?}");
    assert!(((lo[1] + hi[1]) / 2.0 - 100.0).abs() < 0.5, "{lo:?} {hi:?}");
    let a = ((15f64).to_radians().sin() / 1.05).asin();
    let want = 200.0 * a.tan() / (15f64).to_radians().tan();
    assert!(
        (hi[1] - lo[1] - want).abs() < 0.02 * want,
        "{} vs {want}",
        hi[1] - lo[1]
    );
    // The fit the bounds report is the camera the scene used.
    let f = l.bounds.fit.unwrap();
    assert!(
        (f.eye[2] - (-3.0 + 2.1 / (15f64).to_radians().sin())).abs() < 1e-9,
        "{f:?}"
    );
}
