//! `--spec` reaches the scene's checks: a frame wider than the built-in chip's 4095 pixels is
//! accepted with a spec of 13-bit screen coordinates, and a 3000-pixel frame is refused by a
//! spec of 11-bit ones, naming the file and the field (exit 2, no output file).

use std::path::Path;
use std::process::{Command, Output};

fn shadelsi(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run shadelsi")
}

fn write_scene(dir: &Path, name: &str, width: u32) {
    let text = format!(
        r#"{{ "width": {width}, "height": 8,
  "light": {{ "direction": [0.3, -0.4, 0.87] }},
  "material": {{ "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 }},
  "meshes": [ {{ "screen_triangles": {{
    "positions": [[4.0, 1.5, 0.5], [60.0, 2.0, 0.5], [20.0, 7.0, 0.5]],
    "normals": [[0.0, 0.0, 1.0], [0.5, 0.0, 0.866], [0.0, 0.6, 0.8]],
    "indices": [[0, 1, 2]] }} }} ] }}"#
    );
    std::fs::write(dir.join(name), text).unwrap();
}

fn write_spec(dir: &Path, name: &str, coord_bits: u32) {
    let mut v: serde_json::Value = serde_json::from_str(shadelsi_spec::BUILTIN_JSON).unwrap();
    v["frame"]["coord_bits"] = coord_bits.into();
    std::fs::write(dir.join(name), v.to_string()).unwrap();
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn a_wide_frame_renders_with_a_spec_of_wider_coordinates() {
    let t = tempfile::tempdir().unwrap();
    write_scene(t.path(), "wide.json", 6000);
    write_spec(t.path(), "wide-spec.json", 13);
    let o = shadelsi(
        t.path(),
        &["render", "--scene", "wide.json", "--out", "a.png"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("wide.json") && text(&o).contains("width"),
        "{}",
        text(&o)
    );
    let o = shadelsi(
        t.path(),
        &[
            "render",
            "--scene",
            "wide.json",
            "--spec",
            "wide-spec.json",
            "--out",
            "b.png",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(t.path().join("b.png").is_file());
}

#[test]
fn a_narrow_spec_refuses_the_frame_naming_the_field() {
    let t = tempfile::tempdir().unwrap();
    write_scene(t.path(), "x.json", 3000);
    write_spec(t.path(), "narrow.json", 11);
    let o = shadelsi(t.path(), &["setup", "--scene", "x.json", "--out", "a.json"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = shadelsi(
        t.path(),
        &[
            "setup",
            "--scene",
            "x.json",
            "--spec",
            "narrow.json",
            "--out",
            "b.json",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let msg = text(&o);
    assert!(
        msg.contains("x.json") && msg.contains("width") && msg.contains("1..=2047"),
        "{msg}"
    );
    assert!(!t.path().join("b.json").exists());
}
