//! Unit tests of the scene build for what the crate's integration tests do not reach.

use crate::{parse_full, Limits, Loaded, TriangleCounts};

fn load(text: &str) -> Loaded {
    parse_full(
        text,
        "x.json",
        std::path::Path::new("."),
        &Limits::builtin(),
    )
    .unwrap()
}

/// Screen meshes are counted as they are gathered: every triangle read is drawn.
#[test]
fn screen_triangles_are_all_read_and_drawn() {
    let l = load(
        r#"{ "width": 64, "height": 48, "light": { "direction": [0.3, -0.4, 0.87] },
  "meshes": [ { "screen_triangles": {
    "positions": [[4, 3, 0.5], [60, 10, 0.5], [20, 44, 0.5], [50, 40, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]],
    "indices": [[0, 1, 2], [1, 3, 2]] } } ] }"#,
    );
    let expected = TriangleCounts {
        read: 2,
        drawn: 2,
        ..Default::default()
    };
    assert_eq!(l.counts, expected);
    assert_eq!(l.scene.triangle_count(), 2);
}

/// A file with no meshes loads, with one warning saying so.
#[test]
fn no_meshes_is_a_warning() {
    let l =
        load(r#"{ "width": 8, "height": 8, "light": { "direction": [0, 0, 1] }, "meshes": [] }"#);
    assert_eq!(l.scene.warnings, ["the scene has no meshes"]);
    assert_eq!(l.counts, TriangleCounts::default());
}
