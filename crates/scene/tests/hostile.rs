//! Hostile and unusual scenes (issue 18): objects written as positional arrays, messages that
//! must name the field and say what was expected, extreme but finite numbers, and scenes
//! whose size must be refused before anything large is allocated.

use std::path::Path;

use shadelsi_scene::{parse, SceneError};

fn err(text: &str) -> SceneError {
    parse(text, "x.json", Path::new(".")).expect_err("the scene should not load")
}

const LIGHT: &str = r#""light": { "direction": [0, 0, 1] }"#;
const TRIANGLE: &str = r#"{ "positions": [[4, 3, 0.5], [60, 10, 0.5], [20, 44, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "indices": [[0, 1, 2]] }"#;

/// A 64x48 scene with these top-level members (after the frame).
fn scene(members: &str) -> String {
    format!("{{ \"width\": 64, \"height\": 48, {members} }}")
}

fn screen(mesh: &str) -> String {
    scene(&format!(
        "{LIGHT}, \"meshes\": [ {{ \"screen_triangles\": {mesh} }} ]"
    ))
}

/// The error is a format error at a line and column, naming `field`, saying `expected`.
fn assert_format(e: &SceneError, field: &str, expected: &str) {
    assert!(matches!(e, SceneError::Format { .. }), "{e:?}");
    assert!(e.line_column().is_some(), "{e}");
    assert_eq!(e.field(), Some(field), "{e}");
    assert!(e.to_string().contains(expected), "{e}");
}

#[test]
fn nested_objects_written_as_positional_arrays_are_refused_with_the_field() {
    let ico = r#""meshes": [ { "icosphere": {} } ]"#;
    let cases = [
        (
            scene(&format!(
                r#"{LIGHT}, "camera": {{ "perspective": [[0, 0, 4], [0, 0, 0], [0, 1, 0], 40, 1, 20] }}, {ico}"#
            )),
            "camera.perspective",
            "a perspective camera object",
        ),
        (
            scene(&format!(r#"{LIGHT}, "camera": [[0, 0, 4]], {ico}"#)),
            "camera",
            "a camera object",
        ),
        (
            scene(&format!(r#""light": [[0, 0, 1]], {ico}"#)),
            "light",
            "a light object",
        ),
        (
            scene(&format!(
                r#"{LIGHT}, "material": [0.1, 0.7, 0.4, 20], {ico}"#
            )),
            "material",
            "a material object",
        ),
        (
            scene(&format!(
                r#"{LIGHT}, "materials": {{ "m": [0.1, 0.7, 0.4, 20] }}, {ico}"#
            )),
            "materials.m",
            "a material object",
        ),
        (
            scene(&format!(
                r#"{LIGHT}, "meshes": [ {{ "icosphere": {{}}, "transform": [[0, 0, 0], 1, [0, 0, 0]] }} ]"#
            )),
            "meshes[0].transform",
            "a transform object",
        ),
        (
            scene(&format!(
                r#"{LIGHT}, "meshes": [ {{ "icosphere": [1, 2] }} ]"#
            )),
            "meshes[0].icosphere",
            "an icosphere object",
        ),
        (
            screen(
                "[[[4, 3, 0.5], [60, 10, 0.5], [20, 44, 0.5]], [[0, 0, 1], [0, 0, 1], \
                 [0, 0, 1]], [[0, 1, 2]]]",
            ),
            "meshes[0].screen_triangles",
            "a screen_triangles object",
        ),
        (
            scene(&format!(r#"{LIGHT}, "meshes": [ [null] ]"#)),
            "meshes[0]",
            "a mesh object",
        ),
    ];
    for (text, field, expected) in &cases {
        let e = err(text);
        assert_format(&e, field, expected);
        assert!(e.to_string().contains("invalid type: sequence"), "{e}");
    }
    // The same objects written as objects load.
    parse(&screen(TRIANGLE), "x.json", Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_camera_with_no_kind_or_two_kinds_names_the_field_and_the_kinds() {
    let ico = r#""meshes": [ { "icosphere": {} } ]"#;
    for (camera, found) in [
        ("{}", "found none"),
        (
            r#"{ "perspective": {}, "orthographic": {} }"#,
            "found both `orthographic` and `perspective`",
        ),
    ] {
        let e = err(&scene(&format!("{LIGHT}, \"camera\": {camera}, {ico}")));
        assert_eq!(e.field(), Some("camera"), "{e}");
        let s = e.to_string();
        assert!(
            s.contains("exactly one of `orthographic`, `perspective` or `fit`")
                && s.contains(found),
            "{s}"
        );
    }
}

#[test]
fn a_vector_of_four_numbers_names_the_field_and_the_length() {
    let e = err(&scene(
        r#""light": { "direction": [0, 0, 1, 1] }, "meshes": []"#,
    ));
    assert_format(
        &e,
        "light.direction",
        "invalid length 4, expected an array of 3 numbers",
    );
    let e = err(&screen(
        r#"{ "positions": [[4, 3, 0.5, 1], [60, 10, 0.5], [20, 44, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "indices": [[0, 1, 2]] }"#,
    ));
    assert_format(
        &e,
        "meshes[0].screen_triangles.positions[0]",
        "invalid length 4, expected an array of 3 numbers",
    );
}

#[test]
fn minus_zero_is_the_number_zero_and_a_fraction_is_not_a_whole_number() {
    let e = err(&format!(
        "{{ \"width\": -0, \"height\": 48, {LIGHT}, \"meshes\": [] }}"
    ));
    assert_eq!(e.field(), Some("width"), "{e}");
    assert!(
        e.to_string()
            .contains("0 is out of range: must be 1..=4095"),
        "{e}"
    );
    let e = err(&format!(
        "{{ \"width\": 6.5, \"height\": 48, {LIGHT}, \"meshes\": [] }}"
    ));
    assert_format(&e, "width", "expected a whole number");
    let e = err(&scene(&format!(
        r#"{LIGHT}, "meshes": [ {{ "torus": {{ "segments": -0 }} }} ]"#
    )));
    assert_eq!(e.field(), Some("meshes[0].torus.segments"), "{e}");
    assert!(e.to_string().contains("must be 3..=4096, got 0"), "{e}");
}

#[test]
fn huge_but_finite_vectors_keep_their_direction() {
    // A light along (1e200, 1e200, 1e200) is the light along (1, 1, 1): its squared length
    // overflows, but the direction does not.
    let big = parse(
        &scene(r#""light": { "direction": [1e200, 1e200, 1e200] }, "meshes": []"#),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let one = parse(
        &scene(r#""light": { "direction": [1, 1, 1] }, "meshes": []"#),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(big.light, one.light);
    let tiny = parse(
        &scene(r#""light": { "direction": [1e-310, 1e-310, 1e-310] }, "meshes": []"#),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(tiny.light, one.light);
    // A normal that long is a unit normal too.
    let s = parse(
        &screen(
            r#"{ "positions": [[4, 3, 0.5], [60, 10, 0.5], [20, 44, 0.5]],
    "normals": [[1e200, 1e200, 1e200], [0, 0, 1], [0, 0, 1]], "indices": [[0, 1, 2]] }"#,
        ),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let n = s.meshes[0].normals[0];
    assert!((n[0] - 1.0 / 3f64.sqrt()).abs() < 1e-15, "{n:?}");
}

#[test]
fn an_eye_far_away_is_not_at_the_target() {
    // The eye at 1e200 looks at the origin: the meshes are beyond the far plane (a warning),
    // not "the target is at the eye".
    let s = parse(
        &scene(&format!(
            r#"{LIGHT}, "camera": {{ "perspective": {{ "eye": [1e200, 0, 0] }} }}, "meshes": [ {{ "icosphere": {{}} }} ]"#
        )),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("beyond the far plane")),
        "{:?}",
        s.warnings
    );
    // An eye and target whose difference overflows say so.
    let e = err(&scene(&format!(
        r#"{LIGHT}, "camera": {{ "perspective": {{ "eye": [1e308, 0, 0], "target": [-1e308, 0, 0] }} }}, "meshes": [ {{ "icosphere": {{}} }} ]"#
    )));
    assert_eq!(e.field(), Some("camera.perspective.target"), "{e}");
    assert!(e.to_string().contains("too far from the eye"), "{e}");
}

#[test]
fn a_screen_triangle_beyond_the_guard_band_is_refused_with_the_reason() {
    // Vertices at +-1e154 cover the frame, but the doubled area overflows f64 and the
    // rasteriser would lose the triangle: refused, naming the coordinate.
    let e = err(&screen(
        r#"{ "positions": [[-1e154, -1e154, 0.5], [1e154, -1e154, 0.5], [0, 1e154, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "indices": [[0, 2, 1]] }"#,
    ));
    assert_eq!(
        e.field(),
        Some("meshes[0].screen_triangles.positions[0][0]"),
        "{e}"
    );
    let s = e.to_string();
    assert!(
        s.contains("-1e154 is too far outside the 64x48 frame"),
        "{s}"
    );
    assert!(s.contains("16777216 pixels"), "{s}");
    // Within the band, a triangle as large covers every pixel.
    let s = parse(
        &screen(
            r#"{ "positions": [[-1e7, -1e7, 0.5], [1e7, -1e7, 0.5], [0, 1e7, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "indices": [[0, 2, 1]] }"#,
        ),
        "x.json",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.triangle_count(), 1);
}

#[test]
fn procedural_meshes_past_the_triangle_limit_are_refused_before_any_mesh_is_made() {
    // meshes[0] would fail when made (no such OBJ); the icospheres' counts alone pass the
    // limit at meshes[2], which is reported first: nothing was built.
    let ico = r#"{ "icosphere": { "subdivisions": 8 } }"#;
    let text = scene(&format!(
        r#"{LIGHT}, "meshes": [ {{ "obj": {{ "path": "missing.obj" }} }}, {ico}, {ico}, {ico} ]"#
    ));
    let mut limits = shadelsi_scene::Limits::builtin();
    limits.max_triangles = 2_000_000;
    let e = shadelsi_scene::parse_for(&text, "x.json", Path::new("."), &limits)
        .expect_err("2 x 1310720 > 2000000");
    assert_eq!(e.field(), Some("meshes[2]"), "{e}");
    assert!(
        e.to_string().contains(
            "would bring the scene to 2621440 triangles (about 320 MiB), more than the limit of \
             2000000 (raise it with --max-triangles)"
        ),
        "{e}"
    );
}
