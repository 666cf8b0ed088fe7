//! Bad scene files: each error names the file and the place (line:column or field path),
//! and nothing panics.

use std::path::Path;

use shadelsi_scene::{builtin_json, builtin_list, load, parse, SceneError};

fn err(text: &str) -> SceneError {
    parse(text, "scenes/x.json", Path::new(".")).expect_err("the scene should not load")
}

/// A screen-space scene with the given mesh body.
fn screen_scene(mesh: &str) -> String {
    format!(
        r#"{{ "width": 64, "height": 48,
  "light": {{ "direction": [0.3, -0.4, 0.87] }},
  "material": {{ "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 }},
  "meshes": [ {{ "screen_triangles": {mesh} }} ] }}"#
    )
}

const POSITIONS: &str = r#""positions": [[4.0, 3.5, 0.5], [60.0, 10.0, 0.5], [20.0, 44.0, 0.5]]"#;
const NORMALS: &str = r#""normals": [[0.0, 0.0, 1.0], [0.5, 0.0, 0.866], [0.0, 0.6, 0.8]]"#;

#[test]
fn malformed_json_has_line_and_column() {
    let e = err("{ \"width\": 64,\n  \"height\": ,\n}");
    assert!(matches!(e, SceneError::Syntax { .. }), "{e:?}");
    assert_eq!(e.line_column(), Some((2, 13)));
    assert_eq!(e.to_string(), "scenes/x.json:2:13: expected value");
    let e = err("{ \"width\": 64,");
    assert!(matches!(e, SceneError::Syntax { .. }), "{e:?}");
    assert!(e.to_string().starts_with("scenes/x.json:1:"), "{e}");
    assert!(e.to_string().contains("EOF"), "{e}");
}

#[test]
fn wrong_type_has_line_and_column() {
    let text = "{ \"width\": 64,\n  \"height\": \"48\" }";
    let e = err(text);
    assert!(matches!(e, SceneError::Format { .. }), "{e:?}");
    assert_eq!(e.line_column(), Some((2, 16)));
    assert_eq!(
        e.to_string(),
        "scenes/x.json:2:16: field `height`: invalid type: string \"48\", expected a whole \
         number 0..=4294967295"
    );
    let e = err(&screen_scene(&format!(
        r#"{{ "positions": [[4.0, 3.5]], {NORMALS}, "indices": [] }}"#
    )));
    assert!(
        e.to_string()
            .contains("invalid length 2, expected an array of 3 numbers"),
        "{e}"
    );
}

#[test]
fn unknown_field_has_line_and_column_and_the_expected_fields() {
    let text = r#"{ "width": 64, "height": 48,
  "light": { "direction": [0.3, -0.4, 0.87] },
  "material": { "colour": 1, "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 },
  "meshes": [] }"#;
    let e = err(text);
    assert!(matches!(e, SceneError::Format { .. }), "{e:?}");
    assert_eq!(e.line_column(), Some((3, 24)));
    assert_eq!(
        e.to_string(),
        "scenes/x.json:3:24: field `material.colour`: unknown field `colour`, expected one of `ambient`, `diffuse`, \
         `specular`, `shininess`, `ramp`"
    );
    let e = err(&screen_scene(&format!(
        "{{ {POSITIONS}, {NORMALS}, \"indexes\": [] }}"
    )));
    assert!(
        e.to_string()
            .contains("unknown field `indexes`, expected one of `positions`, `normals`, `indices`"),
        "{e}"
    );
    // A misspelt mesh kind lists the kinds.
    let e = err(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
  "meshes": [ { "sphere": {} } ] }"#,
    );
    assert!(
        e.to_string()
            .starts_with("scenes/x.json:2:24: field `meshes[0].sphere`: unknown field `sphere`"),
        "{e}"
    );
    assert!(e.to_string().contains("`uv_sphere`, `icosphere`"), "{e}");
}

#[test]
fn missing_obj_names_the_field_and_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("x.json");
    std::fs::write(
        &scene,
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
  "meshes": [ { "obj": { "path": "teapot.obj" } } ] }"#,
    )
    .unwrap();
    let e = load(&scene).unwrap_err();
    assert_eq!(e.field(), Some("meshes[0].obj.path"));
    let s = e.to_string();
    let head = format!(
        "{}: field `meshes[0].obj.path`: cannot read `teapot.obj`: No such file or directory",
        scene.display()
    );
    assert!(s.starts_with(&head), "{s}");
    assert!(
        s.contains(&dir.path().join("teapot.obj").display().to_string()),
        "{s}"
    );
}

#[test]
fn missing_scene_file() {
    let e = load(Path::new("no/such/scene.json")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "no/such/scene.json: cannot read the scene file: No such file or directory"
    );
}

#[test]
fn index_out_of_range_names_the_field() {
    let e = err(&screen_scene(&format!(
        r#"{{ {POSITIONS}, {NORMALS}, "indices": [[0, 1, 2], [2, 1, 0], [0, 2, 1], [0, 7, 1]] }}"#
    )));
    assert_eq!(
        e.to_string(),
        "scenes/x.json: field `meshes[0].screen_triangles.indices[3][1]`: vertex index 7 out \
         of range (3 vertices)"
    );
}

#[test]
fn huge_number_names_the_field() {
    let positions = r#""positions": [[4.0, 3.5, 0.5], [60.0, 10.0, 0.5], [20.0, 1e999, 0.5]]"#;
    let e = err(&screen_scene(&format!(
        "{{ {positions}, {NORMALS}, \"indices\": [[0, 1, 2]] }}"
    )));
    assert_eq!(
        e.field(),
        Some("meshes[0].screen_triangles.positions[2][1]")
    );
    let s = e.to_string();
    assert!(
        s.starts_with(
            "scenes/x.json: field `meshes[0].screen_triangles.positions[2][1]`: number `1e999` \
             is out of range"
        ),
        "{s}"
    );
    // Also elsewhere, and negative.
    let e = err(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, -1e400, 1] }, "meshes": [] }"#,
    );
    assert_eq!(e.field(), Some("light.direction[1]"));
}

#[test]
fn zero_normal_names_the_field() {
    let normals = r#""normals": [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.6, 0.8]]"#;
    let e = err(&screen_scene(&format!(
        "{{ {POSITIONS}, {normals}, \"indices\": [[0, 1, 2]] }}"
    )));
    assert_eq!(
        e.to_string(),
        "scenes/x.json: field `meshes[0].screen_triangles.normals[1]`: zero-length normal"
    );
    let e =
        err(r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 0] }, "meshes": [] }"#);
    assert_eq!(
        e.to_string(),
        "scenes/x.json: field `light.direction`: zero-length light direction"
    );
}

#[test]
fn semantic_errors_name_their_fields() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{ "width": 5000, "height": 48, "light": { "direction": [0, 0, 1] }, "meshes": [] }"#,
            "width",
            "5000 is out of range: must be 1..=4095 (the chip's screen coordinates are 12 bits)",
        ),
        (
            r#"{ "width": 64, "height": 0, "light": { "direction": [0, 0, 1] }, "meshes": [] }"#,
            "height",
            "0 is out of range",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "material": { "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": -2 },
               "meshes": [] }"#,
            "material.shininess",
            "must be 0 or more, got -2",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "materials": { "m": { "ambient": -0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 2 } },
               "meshes": [] }"#,
            "materials.m.ambient",
            "must be 0 or more",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "icosphere": {}, "material": "gold" } ] }"#,
            "meshes[0].material",
            "unknown material `gold` (named materials: none)",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "icosphere": {}, "torus": {} } ] }"#,
            "meshes[0]",
            "found both `icosphere` and `torus`",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "material": "x" } ] }"#,
            "meshes[0]",
            "found none",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "uv_sphere": { "radius": -1 } } ] }"#,
            "meshes[0].uv_sphere.radius",
            "must be greater than 0, got -1",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "icosphere": { "subdivisions": 12 } } ] }"#,
            "meshes[0].icosphere.subdivisions",
            "must be 0..=8, got 12",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "plane": { "divisions": [4096, 4096] } } ] }"#,
            "meshes[0]",
            "more than the limit",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "torus": {}, "transform": { "scale": [1, 0, 1] } } ] }"#,
            "meshes[0].transform.scale[1]",
            "a scale of 0",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "camera": { "perspective": { "eye": [0, 5, 0] } }, "meshes": [] }"#,
            "camera.perspective.up",
            "parallel to the view direction",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "camera": { "perspective": { "fov_y_deg": 180 } }, "meshes": [] }"#,
            "camera.perspective.fov_y_deg",
            "between 0 and 180",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "camera": { "orthographic": { "near": 5, "far": 2 } }, "meshes": [] }"#,
            "camera.orthographic.far",
            "must be greater than near (5), got 2",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "camera": { "perspective": { "near": 0 } }, "meshes": [] }"#,
            "camera.perspective.near",
            "must be greater than 0",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "screen_triangles": { "positions": [[1, 1, 2]], "normals": [[0, 0, 1]], "indices": [] } } ] }"#,
            "meshes[0].screen_triangles.positions[0][2]",
            "depth 2 is outside [0, 1]",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "screen_triangles": { "positions": [[1, 1, 0]], "normals": [], "indices": [] } } ] }"#,
            "meshes[0].screen_triangles.normals",
            "0 normals for 1 positions",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "screen_triangles": { "positions": [], "normals": [], "indices": [] },
                             "transform": { "scale": 2 } } ] }"#,
            "meshes[0].transform",
            "take no transform",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "material": { "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 2, "ramp": [[0, 0, 0]] },
               "meshes": [] }"#,
            "material.ramp",
            "at least 2 colours",
        ),
        (
            r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
               "meshes": [ { "plane": {}, "transform": { "translate": [1e308, 0, 0], "scale": 1e308 } } ] }"#,
            "meshes[0].transform",
            "too large",
        ),
    ];
    for (text, field, part) in cases {
        let e = err(text);
        assert_eq!(e.field(), Some(*field), "{e}");
        let head = format!("scenes/x.json: field `{field}`: ");
        assert!(e.to_string().starts_with(&head), "{e}");
        assert!(e.to_string().contains(part), "{e}");
    }
}

#[test]
fn format_errors_have_readable_expectations() {
    let e = err(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
  "meshes": [ { "torus": {}, "transform": { "scale": "big" } } ] }"#,
    );
    assert!(
        e.to_string()
            .contains("a number or an array of three numbers"),
        "{e}"
    );
    let e = err(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
  "camera": { "fisheye": {} }, "meshes": [] }"#,
    );
    assert!(
        e.to_string().contains(
            "field `camera.fisheye`: unknown field `fisheye`, expected one of `orthographic`, \
             `perspective`, `fit`"
        ),
        "{e}"
    );
    let e = err("\n  [1, 2]");
    assert_eq!(
        e.to_string(),
        "scenes/x.json:2:3: expected a scene object `{ ... }`"
    );
    let e = err(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0, 0, 1] },
  "meshes": [ { "icosphere": { "subdivisions": -1 } } ] }"#,
    );
    assert!(
        e.to_string()
            .contains("field `meshes[0].icosphere.subdivisions`: invalid value: integer `-1`, expected a whole number"),
        "{e}"
    );
    let e = err(r#"{ "width": 64, "light": { "direction": [0, 0, 1] }, "meshes": [] }"#);
    assert!(e.to_string().contains("missing field `height`"), "{e}");
}

/// Cheap deterministic pseudo-random numbers for the mutation test.
fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

#[test]
fn no_panic_on_truncated_or_mutated_files() {
    let noise = [
        "",
        "0",
        "-",
        "1e999",
        "\"",
        "{",
        "}",
        "[",
        "]",
        ",",
        ":",
        "null",
        "-1",
        "4294967296",
        "0.5",
        "[]",
        "{}",
        "true",
        "\\u0000",
        "1e-999",
    ];
    let mut seed = 12345u64;
    for (name, _) in builtin_list() {
        let text = builtin_json(name).unwrap();
        let cut = text.char_indices().map(|(i, _)| i).step_by(7);
        for i in cut {
            let _ = parse(&text[..i], "t.json", Path::new("."));
        }
        let tokens: Vec<usize> = text
            .char_indices()
            .filter(|(_, c)| !c.is_whitespace())
            .map(|(i, _)| i)
            .collect();
        for _ in 0..400 {
            let at = tokens[lcg(&mut seed) as usize % tokens.len()];
            let len = (lcg(&mut seed) % 6) as usize;
            let end = (at + len).min(text.len());
            if !text.is_char_boundary(end) {
                continue;
            }
            let with = noise[lcg(&mut seed) as usize % noise.len()];
            let mutated = format!("{}{}{}", &text[..at], with, &text[end..]);
            if let Err(e) = parse(&mutated, "t.json", Path::new(".")) {
                assert!(e.to_string().starts_with("t.json"), "{e}");
            }
        }
    }
}
