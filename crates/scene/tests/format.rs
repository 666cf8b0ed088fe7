//! The scene format: the raw example, cameras and projection, culling, transforms, OBJ files,
//! materials, resolve() and the stress scene.

use std::path::Path;

use shadelsi_scene::{halfway, load, parse, resolve, stress_scene, SceneError, ScreenScene};

const RAW: &str = r#"{ "width": 64, "height": 48,
  "light": { "direction": [0.3, -0.4, 0.87] },
  "material": { "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 },
  "meshes": [ { "screen_triangles": {
      "positions": [[4.0, 3.5, 0.5], [60.0, 10.0, 0.5], [20.0, 44.0, 0.5]],
      "normals":   [[0.0, 0.0, 1.0], [0.5, 0.0, 0.866], [0.0, 0.6, 0.8]],
      "indices":   [[0, 1, 2]] } } ] }"#;

fn ok(text: &str) -> ScreenScene {
    parse(text, "scenes/t.json", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn len(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() < 1e-9)
}

#[test]
fn raw_example_loads_with_unit_normals() {
    let s = ok(RAW);
    assert_eq!(s.name, "t");
    assert_eq!((s.width, s.height), (64, 48));
    assert_eq!(s.meshes.len(), 1);
    let m = &s.meshes[0];
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.positions[1], [60.0, 10.0, 0.5]);
    for n in &m.normals {
        assert!((len(*n) - 1.0).abs() < 1e-12);
    }
    let n1 = [0.5, 0.0, 0.866];
    assert!(close(m.normals[1], n1.map(|c| c / len(n1))));
    assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
    // Screen-only scene: the light is in the screen frame, just normalised.
    let l = [0.3, -0.4, 0.87];
    assert!(close(s.light, l.map(|c| c / len(l))));
    assert!(close(s.halfway, halfway(s.light)));
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].shininess, 20.0);
    assert_eq!(m.material, 0);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(
        s,
        shadelsi_scene::builtin("triangle")
            .map(|mut t| {
                t.name = "t".into();
                t
            })
            .unwrap()
    );
}

/// A scene with one camera and one mesh.
fn camera_scene(camera: &str, mesh: &str) -> String {
    format!(
        r#"{{ "width": 200, "height": 100, "camera": {camera},
  "light": {{ "direction": [0, 0, 1] }}, "meshes": [ {mesh} ] }}"#
    )
}

const PERSPECTIVE: &str = r#"{ "perspective": { "eye": [0, 0, 5], "target": [0, 0, 0],
  "up": [0, 1, 0], "fov_y_deg": 90, "near": 1, "far": 10 } }"#;

#[test]
fn perspective_projection_lands_on_the_expected_pixel() {
    // fov_y 90 on a 100-pixel-high frame: focal length 50 pixels; centre (100, 50).
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "plane": { "size": [2, 2] }, "transform": { "translate": [0, 0, 2] } }"#,
    ));
    let m = &s.meshes[0];
    assert_eq!(m.triangles.len(), 2);
    // The corner (1, 1, 2) is at distance 3: x = 100 + 50/3, y = 50 - 50/3, z = near/3.
    let want = [100.0 + 50.0 / 3.0, 50.0 - 50.0 / 3.0, 1.0 / 3.0];
    assert!(
        m.positions.iter().any(|&p| close(p, want)),
        "{:?}",
        m.positions
    );
    let want = [100.0 - 50.0 / 3.0, 50.0 + 50.0 / 3.0, 1.0 / 3.0];
    assert!(
        m.positions.iter().any(|&p| close(p, want)),
        "{:?}",
        m.positions
    );
    // The plane faces the camera: screen normal (0, 0, 1).
    assert!(m.normals.iter().all(|&n| close(n, [0.0, 0.0, 1.0])));
    // Front faces appear counter-clockwise on screen: negative signed area with y down.
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        assert!((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < 0.0);
    }
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn orthographic_projection_and_depth() {
    let cam = r#"{ "orthographic": { "eye": [0, 0, 5], "height": 4, "near": 1, "far": 9 } }"#;
    let s = ok(&camera_scene(
        cam,
        r#"{ "plane": { "size": [2, 2] }, "transform": { "translate": [0, 0, 2] } }"#,
    ));
    // 25 pixels per unit; distance 3: z = (9 - 3) / (9 - 1) = 0.75.
    let m = &s.meshes[0];
    assert!(
        m.positions.iter().any(|&p| close(p, [125.0, 25.0, 0.75])),
        "{:?}",
        m.positions
    );
    assert!(
        m.positions.iter().any(|&p| close(p, [75.0, 75.0, 0.75])),
        "{:?}",
        m.positions
    );
}

#[test]
fn normals_point_up_on_screen_with_negative_y() {
    // A plane rotated to face +y (up), seen from the front and a bit above.
    let cam = r#"{ "perspective": { "eye": [0, 3, 5] } }"#;
    let s = ok(&camera_scene(
        cam,
        r#"{ "plane": {}, "transform": { "rotate_deg": [-90, 0, 0] } }"#,
    ));
    let m = &s.meshes[0];
    assert_eq!(m.triangles.len(), 2);
    for n in &m.normals {
        assert!(n[1] < -0.5 && n[2] > 0.0, "{n:?}");
    }
}

#[test]
fn culling_drops_back_faces() {
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "plane": {}, "transform": { "rotate_deg": [0, 180, 0] } }"#,
    ));
    assert_eq!(s.triangle_count(), 0);
    // Culling is information, not a warning.
    assert!(
        s.notes
            .iter()
            .any(|w| w.contains("culled 2 of 2 triangles as back faces")),
        "{:?}",
        s.notes
    );
    assert!(
        s.warnings.iter().all(|w| !w.contains("culled")),
        "{:?}",
        s.warnings
    );
    // A closed sphere: about half its triangles face the camera, and every kept one is
    // counter-clockwise on screen.
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "icosphere": { "subdivisions": 2 } }"#,
    ));
    let n = s.triangle_count();
    assert!(n > 40 && n < 160, "{n}");
    let m = &s.meshes[0];
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        assert!((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) < 0.0);
    }
    // Only vertices of kept triangles are kept.
    assert!(m.positions.len() < 162);
    // A mirroring scale keeps the front faces.
    let s2 = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "icosphere": { "subdivisions": 2 }, "transform": { "scale": [-1, 1, 1] } }"#,
    ));
    assert_eq!(s2.triangle_count(), n);
    // Screen-space triangles are never culled, whatever their winding.
    let s = ok(&RAW.replace("[[0, 1, 2]]", "[[0, 1, 2], [0, 2, 1]]"));
    assert_eq!(s.triangle_count(), 2);
}

#[test]
fn near_and_far_planes_drop_triangles_wholly_outside() {
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "plane": {}, "transform": { "translate": [0, 0, 4.5] } }"#,
    ));
    assert_eq!(s.triangle_count(), 0);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("dropped 2 of 2 triangles wholly nearer than the near plane")),
        "{:?}",
        s.warnings
    );
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "plane": {}, "transform": { "translate": [0, 0, -6] } }"#,
    ));
    assert_eq!(s.triangle_count(), 0);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("beyond the far plane")),
        "{:?}",
        s.warnings
    );
    // Behind the eye entirely.
    let s = ok(&camera_scene(
        PERSPECTIVE,
        r#"{ "plane": {}, "transform": { "translate": [0, 0, 8] } }"#,
    ));
    assert_eq!(s.triangle_count(), 0);
}

#[test]
fn transform_order_is_scale_rotate_x_y_z_translate() {
    let cam = r#"{ "orthographic": { "eye": [0, 0, 5], "height": 10, "near": 1, "far": 9 } }"#;
    // Plane corner (1, 1, 0): scale x by 2 -> (2, 1, 0); rotate Z by 90 -> (-1, 2, 0);
    // translate (1, 0, 0) -> (0, 2, 0). 10 pixels per unit: screen (100, 30).
    let s = ok(&camera_scene(
        cam,
        r#"{ "plane": {}, "transform": { "scale": [2, 1, 1], "rotate_deg": [0, 0, 90], "translate": [1, 0, 0] } }"#,
    ));
    let m = &s.meshes[0];
    assert!(
        m.positions.iter().any(|&p| close(p, [100.0, 30.0, 0.5])),
        "{:?}",
        m.positions
    );
    // X then Y: (0, 0, 1) normal, rotate X by -90 -> (0, 1, 0); then Y by 90 keeps it up.
    // Seen from above-front it is up on screen.
    let cam = r#"{ "perspective": { "eye": [0, 3, 5] } }"#;
    let s = ok(&camera_scene(
        cam,
        r#"{ "plane": {}, "transform": { "rotate_deg": [-90, 90, 0] } }"#,
    ));
    assert!(s.meshes[0].normals.iter().all(|n| n[1] < -0.5));
}

#[test]
fn light_is_world_space_with_a_camera() {
    // Camera on +x looking at the origin: a light from +x points at the viewer.
    let s = ok(r#"{ "width": 64, "height": 48,
        "camera": { "perspective": { "eye": [5, 0, 0] } },
        "light": { "direction": [2, 0, 0] },
        "meshes": [ { "icosphere": {} } ] }"#);
    assert!(close(s.light, [0.0, 0.0, 1.0]), "{:?}", s.light);
    assert!(close(s.halfway, [0.0, 0.0, 1.0]));
    // World up is screen -y.
    let s = ok(r#"{ "width": 64, "height": 48,
        "light": { "direction": [0, 1, 0] },
        "meshes": [ { "icosphere": {} } ] }"#);
    assert!(close(s.light, [0.0, -1.0, 0.0]), "{:?}", s.light);
    // A screen-space mesh in a camera scene keeps its normals; the light is still world.
    let text = RAW.replace(
        r#""meshes": ["#,
        r#""camera": { "perspective": { "eye": [5, 0, 0] } }, "meshes": ["#,
    );
    let s = ok(&text);
    let l = [0.3, -0.4, 0.87].map(|c| c / len([0.3, -0.4, 0.87]));
    assert!(close(s.light, [-l[2], -l[1], l[0]]), "{:?}", s.light);
    assert_eq!(s.meshes[0].normals[0], [0.0, 0.0, 1.0]);
}

#[test]
fn default_camera_sees_the_unit_sphere_inside_the_frame() {
    let s = ok(
        r#"{ "width": 160, "height": 120, "light": { "direction": [0, 0, 1] },
        "meshes": [ { "uv_sphere": {} } ] }"#,
    );
    assert!(s.triangle_count() > 100);
    for p in &s.meshes[0].positions {
        assert!(
            p[0] > 0.0 && p[0] < 160.0 && p[1] > 0.0 && p[1] < 120.0,
            "{p:?}"
        );
        assert!(p[2] > 0.0 && p[2] <= 1.0);
    }
    let w: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| !w.contains("culled"))
        .collect();
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn every_mesh_kind_builds() {
    for mesh in [
        r#"{ "uv_sphere": { "radius": 1, "segments": 8, "rings": 6 } }"#,
        r#"{ "icosphere": { "radius": 1, "subdivisions": 0 } }"#,
        r#"{ "torus": { "major_radius": 1, "minor_radius": 0.3, "segments": 12, "sides": 8 }, "transform": { "rotate_deg": [40, 0, 0] } }"#,
        r#"{ "cylinder": { "radius": 0.7, "height": 1.5, "segments": 12, "caps": true }, "transform": { "rotate_deg": [30, 0, 0] } }"#,
        r#"{ "cylinder": { "caps": false }, "transform": { "scale": 0.6 } }"#,
        r#"{ "plane": { "size": [2, 1], "divisions": [4, 2] } }"#,
    ] {
        let s = ok(&camera_scene(PERSPECTIVE, mesh));
        assert!(s.triangle_count() > 0, "{mesh}");
        for m in &s.meshes {
            for n in &m.normals {
                assert!((len(*n) - 1.0).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn materials_default_first_then_named_in_name_order() {
    let s = ok(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
        "materials": {
          "b": { "ambient": 0, "diffuse": 1, "specular": 0, "shininess": 1 },
          "a": { "ambient": 0, "diffuse": 1, "specular": 1, "shininess": 50,
                 "ramp": [[0, 0, 0], [255, 128, 0]] } },
        "meshes": [ { "icosphere": {}, "material": "b" }, { "icosphere": {}, "material": "a" },
                    { "icosphere": {} } ] }"#,
    );
    assert_eq!(s.materials.len(), 3);
    assert_eq!(s.materials[0], shadelsi_scene::default_material());
    assert_eq!(s.materials[1].shininess, 50.0);
    assert_eq!(s.materials[1].ramp.as_ref().unwrap()[1], [255, 128, 0]);
    let idx: Vec<usize> = s.meshes.iter().map(|m| m.material).collect();
    assert_eq!(idx, vec![2, 1, 0]);
}

const QUAD_WITH_NORMALS: &str = "# a unit quad facing +z, with normals\n\
    mtllib missing.mtl\n\
    o quad\n\
    usemtl red\n\
    v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
    vn 0 0 2\n\
    f 1//1 2//1 3//1 4//1\n\
    o tri\n\
    v -1 -1 0.5\nv 1 -1 0.5\nv 0 1 0.5\n\
    vn 0 0 1\n\
    f 5//2 6//2 7//2\n";

/// A roof: two triangles meeting along a ridge on the y axis, no normals.
const ROOF: &str = "v 0 -1 0\nv 0 1 0\nv -1 -1 -1\nv -1 1 -1\nv 1 -1 -1\nv 1 1 -1\n\
    f 3 1 2\nf 3 2 4\nf 1 5 2\nf 5 6 2\n";

fn obj_scene(dir: &Path, obj: &str, extra: &str) -> ScreenScene {
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(dir.join("models/m.obj"), obj).unwrap();
    let scene = dir.join("s.json");
    std::fs::write(
        &scene,
        format!(
            r#"{{ "width": 200, "height": 100,
  "camera": {{ "orthographic": {{ "eye": [0, 0, 5], "height": 4, "near": 1, "far": 9 }} }},
  "light": {{ "direction": [0, 0, 1] }},
  "meshes": [ {{ "obj": {{ "path": "models/m.obj"{extra} }} }} ] }}"#
        ),
    )
    .unwrap();
    load(&scene).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn obj_with_normals_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let s = obj_scene(dir.path(), QUAD_WITH_NORMALS, "");
    assert_eq!(s.name, "s");
    assert_eq!(s.meshes.len(), 1, "all models merge into one mesh");
    let m = &s.meshes[0];
    assert_eq!(m.triangles.len(), 3);
    assert_eq!(m.positions.len(), 7);
    // The file's normals, normalised, in the screen frame.
    assert!(
        m.normals.iter().all(|&n| close(n, [0.0, 0.0, 1.0])),
        "{:?}",
        m.normals
    );
    // Corner (1, 1, 0): 25 pixels per unit, distance 5 -> z = 0.5.
    assert!(
        m.positions.iter().any(|&p| close(p, [125.0, 25.0, 0.5])),
        "{:?}",
        m.positions
    );
    // The quad's two triangles share the diagonal's vertices.
    let (a, b) = (m.triangles[0], m.triangles[1]);
    assert_eq!(a.iter().filter(|i| b.contains(i)).count(), 2);
}

#[test]
fn obj_without_normals_gets_smooth_area_weighted_normals() {
    let dir = tempfile::tempdir().unwrap();
    let s = obj_scene(dir.path(), ROOF, "");
    let m = &s.meshes[0];
    assert_eq!(m.triangles.len(), 4);
    let r = 0.5f64.sqrt();
    for (p, n) in m.positions.iter().zip(&m.normals) {
        // Screen x 100 is the ridge: normal straight at the viewer; the eaves lean out.
        let want = if (p[0] - 100.0).abs() < 1e-9 {
            [0.0, 0.0, 1.0]
        } else if p[0] < 100.0 {
            [-r, 0.0, r]
        } else {
            [r, 0.0, r]
        };
        assert!(close(*n, want), "{p:?} {n:?}");
    }
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // smooth_normals overrides the file's normals.
    let s = obj_scene(
        dir.path(),
        &QUAD_WITH_NORMALS.replace("vn 0 0 2", "vn 1 0 1"),
        r#", "smooth_normals": true"#,
    );
    assert!(s.meshes[0]
        .normals
        .iter()
        .all(|&n| close(n, [0.0, 0.0, 1.0])));
}

#[test]
fn bad_obj_file_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    let text = r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
        "meshes": [ { "obj": { "path": "bad.obj" } } ] }"#;
    let e = parse(text, "x.json", dir.path()).unwrap_err();
    assert_eq!(e.field(), Some("meshes[0].obj.path"));
    assert!(
        e.to_string()
            .contains("`bad.obj`: line 2: face index `2` out of range (1 vertices in the file)"),
        "{e}"
    );
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\n").unwrap();
    let e = parse(text, "x.json", dir.path()).unwrap_err();
    assert!(e.to_string().contains("has no faces"), "{e}");
}

#[test]
fn resolve_names_and_paths() {
    assert_eq!(resolve("torus").unwrap().name, "torus");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mine.json");
    std::fs::write(&p, RAW).unwrap();
    let s = resolve(p.to_str().unwrap()).unwrap();
    assert_eq!(s.name, "mine");
    let e = resolve("no-such-scene").unwrap_err();
    assert!(matches!(e, SceneError::UnknownScene { .. }));
    let msg = e.to_string();
    assert!(msg.starts_with("`no-such-scene` is neither a built-in scene nor an existing file"));
    for (name, _) in shadelsi_scene::builtin_list() {
        assert!(msg.contains(name), "{msg}");
    }
}

#[test]
fn stress_scene_fills_the_frame_with_front_faces() {
    for (n, w, h) in [
        (100_000, 1920, 1080),
        (5000, 1920, 1080),
        (1, 64, 48),
        (20_000, 640, 480),
    ] {
        let s = stress_scene(n, w, h);
        let count = s.triangle_count();
        assert!(count >= 2);
        if n > 1000 {
            assert!(
                (count as f64 - n as f64).abs() / (n as f64) < 0.05,
                "{n}: {count}"
            );
        }
        let m = &s.meshes[0];
        let mut area = 0.0;
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let a2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!(a2 < 0.0);
            area -= a2 / 2.0;
        }
        assert!(
            (area - (w * h) as f64).abs() < 1e-6 * area,
            "fills the frame"
        );
        for (p, nrm) in m.positions.iter().zip(&m.normals) {
            assert!(p[0] >= 0.0 && p[0] <= w as f64 && p[1] >= 0.0 && p[1] <= h as f64);
            assert!(p[2] > 0.0 && p[2] < 1.0);
            assert!((len(*nrm) - 1.0).abs() < 1e-12 && nrm[2] > 0.0);
        }
        assert!((len(s.light) - 1.0).abs() < 1e-12);
    }
}

/// The complete example in docs/scene-format.md parses (with a stand-in OBJ file).
#[test]
fn documented_example_parses() {
    let doc = include_str!("../../../docs/scene-format.md");
    let start = doc.rfind("```json\n").expect("a json block") + "```json\n".len();
    let end = start + doc[start..].find("```").expect("end of the block");
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("models")).unwrap();
    std::fs::write(dir.path().join("models/teapot.obj"), ROOF).unwrap();
    let s = parse(&doc[start..end], "example.json", dir.path()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "example");
    assert_eq!(s.meshes.len(), 4);
    assert_eq!(s.materials.len(), 3);
    let bad: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| !w.contains("culled"))
        .collect();
    assert!(bad.is_empty(), "{bad:?}");
}
