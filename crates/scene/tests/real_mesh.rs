//! The real-mesh features at the scene level: what the counts say, the errors of the new
//! fields, and that clipped neighbours share their new vertex.

use std::path::Path;

use shadelsi_scene::{parse_full, Limits, Loaded, SceneError};

fn load(text: &str) -> Result<Loaded, SceneError> {
    parse_full(text, "scenes/x.json", Path::new("."), &Limits::builtin())
}

fn scene(camera: &str, mesh: &str) -> String {
    format!(
        r#"{{ "width": 200, "height": 100, "camera": {camera},
  "light": {{ "direction": [0, 0, 1] }}, "meshes": [ {mesh} ] }}"#
    )
}

const CAMERA: &str = r#"{ "perspective": { "eye": [0, 0, 4], "near": 3.5, "far": 20 } }"#;

#[test]
fn counts_say_what_became_of_each_triangle() {
    // A closed sphere in full view: about half culled, none clipped.
    let l = load(&scene(
        CAMERA,
        r#"{ "icosphere": { "radius": 0.5, "subdivisions": 1 } }"#,
    ))
    .unwrap();
    let c = l.counts;
    assert_eq!(c.read, 80);
    assert_eq!(
        c.read,
        c.drawn + c.back_faces + c.degenerate + c.outside,
        "{c:?}"
    );
    assert!(
        c.back_faces > 30 && c.clipped == 0 && c.outside == 0,
        "{c:?}"
    );
    assert_eq!(c.drawn, l.scene.triangle_count());
    // The near plane (world z 0.5) through a sphere of radius 1: clipped and dropped ones.
    let l = load(&scene(
        CAMERA,
        r#"{ "icosphere": { "radius": 1, "subdivisions": 2 } }"#,
    ))
    .unwrap();
    let c = l.counts;
    assert!(c.clipped > 0 && c.outside > 0, "{c:?}");
    assert!(
        l.scene.notes.iter().any(|n| n.contains("clipped")),
        "{:?}",
        l.scene.notes
    );
    // Edge-on: a plane seen exactly from the side covers no area, skipped as degenerate.
    let l = load(&scene(
        CAMERA,
        r#"{ "plane": {}, "transform": { "rotate_deg": [0, 90, 0] } }"#,
    ))
    .unwrap();
    assert_eq!(
        (l.counts.degenerate, l.counts.back_faces),
        (2, 0),
        "{:?}",
        l.counts
    );
}

#[test]
fn clipped_neighbours_share_the_cut_vertex() {
    // A plane tilted through the near plane: its cut edge is shared by the cut triangles.
    let l = load(&scene(
        CAMERA,
        r#"{ "plane": { "divisions": [4, 4] }, "transform": { "rotate_deg": [-60, 0, 0] } }"#,
    ))
    .unwrap();
    let m = &l.scene.meshes[0];
    let on_near: Vec<usize> = (0..m.positions.len())
        .filter(|&i| (m.positions[i][2] - 1.0).abs() < 1e-12)
        .collect();
    // The cut crosses the 5 vertical grid lines and 4 diagonals of one row of quads: 9
    // crossings, each one vertex whatever the number of triangles using it.
    assert_eq!(on_near.len(), 9, "{:?}", l.counts);
}

#[test]
fn new_fields_are_checked_with_their_paths() {
    let e = load(&scene(
        r#"{ "fit": { "fov_y_deg": 200 } }"#,
        r#"{ "icosphere": {} }"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `camera.fit.fov_y_deg`: must be between 0 and 180"),
        "{e}"
    );
    let e = load(&scene(
        r#"{ "fit": { "margin": -1 } }"#,
        r#"{ "icosphere": {} }"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `camera.fit.margin`: must be 0 or more"),
        "{e}"
    );
    let e = load(&scene(
        r#"{ "fit": { "direction": [0, 0, 0] } }"#,
        r#"{ "icosphere": {} }"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `camera.fit.direction`: zero-length"),
        "{e}"
    );
    let e = load(
        &scene(r#"{ "fit": {} }"#, r#"{ "icosphere": {} }"#).replace(r#"{ "icosphere": {} }"#, ""),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `camera.fit`: there are no meshes to frame"),
        "{e}"
    );
    let e = load(&scene(
        r#"{ "fit": { "up": [0, 0, 1] } }"#,
        r#"{ "icosphere": {} }"#,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `camera.fit.up`: the up vector is parallel"),
        "{e}"
    );
    let e = load(&scene(CAMERA, r#"{ "icosphere": {}, "two_sided": 1 }"#))
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected a boolean"), "{e}");
}

#[test]
fn crease_angle_out_of_range_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("t.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let text = scene(
        CAMERA,
        r#"{ "obj": { "path": "t.obj", "crease_angle_deg": 190 } }"#,
    );
    let e = parse_full(&text, "scenes/x.json", d.path(), &Limits::builtin())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("field `meshes[0].obj.crease_angle_deg`: must be 0..=180 degrees, got 190"),
        "{e}"
    );
}

#[test]
fn a_near_plane_that_puts_vertices_beyond_whole_pixels_is_warned_of() {
    // A ground plane from eye height 1: its near-plane cuts, 2000 units aside, project to
    // about 2e5 / near pixels (F = 87 px). With near 1e-4 (2e9 px) every pixel is drawn; with
    // 1e-12 (2e17 px) a float no longer holds whole pixels there, and pixels are lost.
    let ground = |near: &str| {
        scene(
            &format!(
                r#"{{ "perspective": {{ "eye": [0, 1, 0], "target": [0, 1, -10],
                     "fov_y_deg": 60, "near": {near}, "far": 2000 }} }}"#
            ),
            r#"{ "plane": { "size": [4000, 4000] }, "transform": { "rotate_deg": [-90, 0, 0] } }"#,
        )
    };
    let warned = |near: &str| {
        load(&ground(near))
            .unwrap()
            .scene
            .warnings
            .iter()
            .any(|w| w.contains("beyond 2^53 pixels") && w.contains("raise it"))
    };
    assert!(!warned("0.0001"));
    assert!(warned("1e-12"));
}
