//! The frame size is checked against the spec the scene is used with, not the built-in one:
//! a frame wider than the built-in chip's 2^12 - 1 loads for a spec with wider screen
//! coordinates, and a frame within the built-in limit is refused, naming the field, by a spec
//! with narrower ones.

use std::path::Path;

use shadelsi_scene::{parse, parse_for, resolve_for, Limits, SceneError};
use shadelsi_spec::Spec;

fn scene(width: u32) -> String {
    format!(
        r#"{{ "width": {width}, "height": 8,
  "light": {{ "direction": [0.3, -0.4, 0.87] }},
  "material": {{ "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 }},
  "meshes": [ {{ "screen_triangles": {{
    "positions": [[4.0, 1.5, 0.5], [60.0, 2.0, 0.5], [20.0, 7.0, 0.5]],
    "normals": [[0.0, 0.0, 1.0], [0.5, 0.0, 0.866], [0.0, 0.6, 0.8]],
    "indices": [[0, 1, 2]] }} }} ] }}"#
    )
}

fn spec_with_coord_bits(bits: u32) -> Spec {
    let mut s = Spec::builtin();
    s.frame.coord_bits = bits;
    s.validate("test spec").unwrap_or_else(|e| panic!("{e}"));
    s
}

#[test]
fn a_wider_spec_accepts_a_frame_the_builtin_refuses() {
    let text = scene(6000);
    let e = parse(&text, "wide.json", Path::new(".")).expect_err("6000 > 4095");
    assert!(e.to_string().contains("width"), "{e}");
    let wide = Limits::from_spec(&spec_with_coord_bits(13));
    assert_eq!(wide.max_side(), 8191);
    let s = parse_for(&text, "wide.json", Path::new("."), &wide).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.width, s.height), (6000, 8));
}

#[test]
fn a_narrower_spec_refuses_a_frame_the_builtin_accepts_naming_the_field() {
    let text = scene(3000);
    parse(&text, "x.json", Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    let narrow = Limits::from_spec(&spec_with_coord_bits(11));
    let e = parse_for(&text, "x.json", Path::new("."), &narrow).expect_err("3000 > 2047");
    let SceneError::Field {
        file,
        field,
        message,
    } = &e
    else {
        panic!("expected a field error, got {e:?}");
    };
    assert_eq!((file.as_str(), field.as_str()), ("x.json", "width"));
    assert!(
        message.contains("1..=2047") && message.contains("11 bits"),
        "{message}"
    );
}

#[test]
fn a_builtin_scene_too_large_for_a_spec_is_refused_not_unknown() {
    // The default scene is 256 x 192: too wide for 7-bit coordinates (at most 127).
    let e = resolve_for("default", &Limits::from_spec(&spec_with_coord_bits(7)))
        .expect_err("256 > 127");
    assert!(matches!(e, SceneError::Field { .. }), "{e:?}");
    assert!(e.to_string().contains("width"), "{e}");
}
