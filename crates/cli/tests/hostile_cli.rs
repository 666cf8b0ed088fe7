//! Hostile input on the command line (issue 18): scenes that would need more triangles,
//! spans or file bytes than the limits are refused before anything large is allocated (exit
//! 2, the figure and the flag named, no output file) and load once the flag raises the
//! limit; objects written as arrays are refused with the field; a device is not read as a
//! mesh; the flag named in an unknown-method error is the one given; `curve --out` writes
//! the format its extension names; `bench --triangles` past the limit is refused.

use std::path::Path;
use std::process::{Command, Output};

fn shadelsi(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run shadelsi")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Exit 2 with `parts` in the message, and no `out.png` left.
fn refused(dir: &Path, o: &Output, parts: &[&str]) {
    let t = text(o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    for p in parts {
        assert!(t.contains(p), "`{p}` not in: {t}");
    }
    assert!(!t.contains("panicked"), "{t}");
    assert!(!dir.join("out.png").exists(), "an output file was written");
}

const LIGHT: &str = r#""light": { "direction": [0, 0, 1] }"#;

/// `count` copies of a triangle covering the whole 64x48 frame (48 spans each).
fn repeated_triangle(count: usize) -> String {
    let indices = vec!["[0, 2, 1]"; count].join(",");
    format!(
        r#"{{ "width": 64, "height": 48, {LIGHT}, "meshes": [ {{ "screen_triangles": {{
    "positions": [[0, 0, 0.5], [64, 0, 0.5], [0, 48, 0.5]],
    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]], "indices": [{indices}] }} }} ] }}"#
    )
}

#[test]
fn a_scene_over_the_triangle_limit_is_refused_before_it_is_built_and_the_flag_raises_it() {
    let dir = tempfile::tempdir().unwrap();
    // Three icospheres of 20 * 4^4 = 5120 triangles each.
    let meshes = [r#"{ "icosphere": { "subdivisions": 4 } }"#; 3].join(",");
    let scene = format!(
        r#"{{ "width": 64, "height": 48, {LIGHT}, "camera": {{ "perspective": {{ "eye": [0, 0, 6] }} }}, "meshes": [{meshes}] }}"#
    );
    std::fs::write(dir.path().join("ico.json"), scene).unwrap();
    let o = shadelsi(
        dir.path(),
        &[
            "render",
            "--scene",
            "ico.json",
            "--out",
            "out.png",
            "--max-triangles",
            "10000",
        ],
    );
    refused(
        dir.path(),
        &o,
        &[
            "ico.json: field `meshes[1]`",
            "would bring the scene to 10240 triangles",
            "more than the limit of 10000 (raise it with --max-triangles)",
        ],
    );
    let o = shadelsi(
        dir.path(),
        &[
            "render",
            "--scene",
            "ico.json",
            "--out",
            "out.png",
            "--max-triangles",
            "15360",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("out.png").exists());
}

#[test]
fn a_scene_over_the_span_limit_is_refused_and_the_flag_raises_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rep.json"), repeated_triangle(100)).unwrap();
    // 100 triangles of 48 rows: 4800 spans.
    let o = shadelsi(
        dir.path(),
        &["compare", "--scene", "rep.json", "--max-spans", "4799"],
    );
    refused(
        dir.path(),
        &o,
        &[
            "rep.json: field `meshes`",
            "the 100 triangles would make about 4800 spans",
            "more than the limit of 4799 (raise it with --max-spans)",
        ],
    );
    let o = shadelsi(
        dir.path(),
        &[
            "render",
            "--scene",
            "rep.json",
            "--out",
            "out.png",
            "--max-spans",
            "4800",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    // The default limit refuses a million copies (48M spans, the 6.5 GB scene of the issue).
    std::fs::write(dir.path().join("rep.json"), repeated_triangle(1_000_000)).unwrap();
    std::fs::remove_file(dir.path().join("out.png")).unwrap();
    let o = shadelsi(
        dir.path(),
        &["render", "--scene", "rep.json", "--out", "out.png"],
    );
    refused(
        dir.path(),
        &o,
        &["about 48000000 spans", "limit of 8388608"],
    );
}

#[test]
fn files_over_the_size_limit_and_devices_are_not_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("dev.json"),
        format!(r#"{{ "width": 64, "height": 48, {LIGHT}, "meshes": [ {{ "obj": {{ "path": "/dev/zero" }} }} ] }}"#),
    )
    .unwrap();
    let o = shadelsi(d, &["render", "--scene", "dev.json", "--out", "out.png"]);
    refused(
        d,
        &o,
        &[
            "field `meshes[0].obj.path`",
            "/dev/zero",
            "not a regular file",
        ],
    );
    // An OBJ over the file-size limit (1 MiB here).
    let line = "v 0 0 0\n".repeat((1 << 20) / 8 + 1);
    std::fs::write(d.join("big.obj"), line).unwrap();
    std::fs::write(
        d.join("big.json"),
        format!(r#"{{ "width": 64, "height": 48, {LIGHT}, "meshes": [ {{ "obj": {{ "path": "big.obj" }} }} ] }}"#),
    )
    .unwrap();
    let o = shadelsi(
        d,
        &[
            "render",
            "--scene",
            "big.json",
            "--out",
            "out.png",
            "--max-file-mib",
            "1",
        ],
    );
    refused(
        d,
        &o,
        &[
            "field `meshes[0].obj.path`",
            "more than the limit of 1048576 bytes",
            "--max-file-mib",
        ],
    );
    // The scene file itself, likewise.
    std::fs::write(d.join("rep.json"), repeated_triangle(120_000)).unwrap();
    let o = shadelsi(
        d,
        &[
            "render",
            "--scene",
            "rep.json",
            "--out",
            "out.png",
            "--max-file-mib",
            "1",
        ],
    );
    refused(
        d,
        &o,
        &["rep.json: cannot read the scene file", "--max-file-mib"],
    );
}

#[test]
fn a_camera_written_as_an_array_is_refused_with_the_field() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("arr.json"),
        format!(
            r#"{{ "width": 64, "height": 48, {LIGHT}, "camera": {{ "perspective": [[0, 0, 4], [0, 0, 0], [0, 1, 0], 40, 1, 20] }}, "meshes": [ {{ "icosphere": {{}} }} ] }}"#
        ),
    )
    .unwrap();
    let o = shadelsi(
        dir.path(),
        &["render", "--scene", "arr.json", "--out", "out.png"],
    );
    refused(
        dir.path(),
        &o,
        &[
            "arr.json:1:",
            "field `camera.perspective`: invalid type: sequence, expected a perspective camera object",
        ],
    );
}

#[test]
fn an_unknown_method_names_the_flag_it_was_given_to() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(
        dir.path(),
        &[
            "machband",
            "--scene",
            "triangle",
            "--methods",
            "gouraud,foo",
        ],
    );
    refused(dir.path(), &o, &["--methods: unknown method `foo`"]);
    let o = shadelsi(
        dir.path(),
        &[
            "sweep",
            "--group",
            "d",
            "--bits",
            "10",
            "--mode-method",
            "foo",
        ],
    );
    refused(dir.path(), &o, &["--mode-method: unknown method `foo`"]);
    let o = shadelsi(dir.path(), &["render", "--method", "foo"]);
    refused(dir.path(), &o, &["--method: unknown method `foo`"]);
}

#[test]
fn curve_writes_the_format_its_extension_names() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = shadelsi(d, &["curve", "--angles", "10,45", "--out", "c.json"]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("c.json")).unwrap()).expect("JSON");
    assert_eq!(v["angles_deg"], serde_json::json!([10.0, 45.0]));
    let o = shadelsi(d, &["curve", "--angles", "10,45", "--out", "c.png"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read(d.join("c.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    let o = shadelsi(d, &["curve", "--angles", "10,45", "--out", "c.md"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(std::fs::read_to_string(d.join("c.md"))
        .unwrap()
        .contains('|'));
    let o = shadelsi(d, &["curve", "--out", "c.gif"]);
    refused(
        d,
        &o,
        &[
            "--out c.gif: cannot write a `.gif` file",
            ".png",
            ".json",
            ".md",
        ],
    );
    assert!(!d.join("c.gif").exists());
}

#[test]
fn bench_triangles_past_the_limit_is_refused_with_the_figure() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(dir.path(), &["bench", "--triangles", "1000000000"]);
    refused(
        dir.path(),
        &o,
        &[
            "--triangles: 1000000000 triangles would need about",
            "more than the limit of 4194304 triangles (raise it with --max-triangles)",
        ],
    );
}
