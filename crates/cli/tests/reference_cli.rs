//! The reference-side subcommands end to end through the built binary: exit codes (0 pass,
//! 1 failed comparison, 2 bad input) and the files they write.

use std::path::Path;
use std::process::{Command, Output};

fn shadelsi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(args)
        .output()
        .expect("run the shadelsi binary")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exit code")
}

fn text(o: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn is_png(p: &Path) -> bool {
    std::fs::read(p).is_ok_and(|b| b.starts_with(b"\x89PNG\r\n\x1a\n"))
}

#[test]
fn compare_on_a_builtin_scene_passes() {
    for method in ["kai-cubic", "gouraud"] {
        let o = shadelsi(&["compare", "--scene", "triangle", "--method", method]);
        assert_eq!(code(&o), 0, "{method}: {}", text(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("PASS"));
    }
}

#[test]
fn compare_json_is_one_object() {
    let o = shadelsi(&["compare", "--scene", "triangle", "--json"]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["pass"], true);
    assert_eq!(v["diff"]["coverage_mismatch"], 0);
    assert!(v["diff"]["max_abs"].as_u64().unwrap() <= 1);
}

#[test]
fn compare_against_phong_reports_only() {
    let o = shadelsi(&[
        "compare",
        "--scene",
        "triangle",
        "--method",
        "gouraud",
        "--against",
        "phong",
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o));
}

#[test]
fn compare_with_too_few_fraction_bits_fails() {
    let dir = tempfile::tempdir().unwrap();
    let spec_text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../hw-spec/shadelsi.json"
    ))
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&spec_text).unwrap();
    v["channels"]["d"]["width"] = 48.into();
    v["channels"]["d"]["frac"] = 6.into();
    // Loads must carry at least the integer bits and the sign: carry whole registers.
    if v.get("loads").is_some() {
        v["loads"]["d"] = serde_json::json!([48, 48, 48, 48]);
    }
    let spec = dir.path().join("d-frac-6.json");
    std::fs::write(&spec, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let spec = spec.to_str().unwrap();
    let o = shadelsi(&[
        "compare",
        "--scene",
        "triangle",
        "--method",
        "kai-cubic",
        "--spec",
        spec,
    ]);
    assert_eq!(code(&o), 1, "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("LSB"),
        "{}",
        text(&o)
    );
}

#[test]
fn compare_with_a_missing_scene_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-scene.json");
    let m = missing.to_str().unwrap();
    let o = shadelsi(&["compare", "--scene", m]);
    assert_eq!(code(&o), 2, "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no-such-scene.json"),
        "{}",
        text(&o)
    );
}

#[test]
fn heatmap_and_reference_images_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let hm = dir.path().join("heat.png");
    let o = shadelsi(&[
        "compare",
        "--scene",
        "triangle",
        "--method",
        "bishop",
        "--against",
        "phong",
        "--heatmap",
        hm.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    assert!(is_png(&hm));
    for (method, rgb) in [("phong", false), ("kai-smooth", true)] {
        let out = dir.path().join(format!("{method}.png"));
        let mut args = vec![
            "reference",
            "--scene",
            "triangle",
            "--method",
            method,
            "--out",
        ];
        args.push(out.to_str().unwrap());
        if rgb {
            args.push("--rgb");
        }
        let o = shadelsi(&args);
        assert_eq!(code(&o), 0, "{}", text(&o));
        assert!(is_png(&out), "{method}");
    }
    let o = shadelsi(&["reference", "--scene", "triangle", "--method", "blinn"]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

#[test]
fn machband_table_and_json() {
    let o = shadelsi(&[
        "machband",
        "--scene",
        "coarse",
        "--methods",
        "gouraud,kai-smooth,phong",
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[2]["method"], "phong");
    assert!(rows[0]["crossings"].as_u64().unwrap() > 0);
    let o = shadelsi(&["machband", "--scene", "coarse", "--methods", "nope"]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}

/// `--methods all` carries the --adaptive-* bound into its kai-adaptive row: a zero bound
/// draws kai-cubic, so the two rows agree, and the default bound's row differs.
#[test]
fn machband_all_carries_the_adaptive_bound() {
    let rows = |extra: &[&str]| {
        let mut args = vec!["machband", "--scene", "torus", "--json"];
        args.extend_from_slice(extra);
        let o = shadelsi(&args);
        assert_eq!(code(&o), 0, "{}", text(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
        let row = |name: &str| {
            v["rows"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["method"] == name)
                .unwrap_or_else(|| panic!("no {name} row"))
                .clone()
        };
        (row("kai-adaptive"), row("kai-cubic"))
    };
    let zero = [
        "--adaptive-bound",
        "0",
        "--adaptive-mean",
        "0",
        "--adaptive-edge",
        "0",
    ];
    let (adaptive, cubic) = rows(&zero);
    let strip = |mut r: serde_json::Value| {
        r.as_object_mut().unwrap().remove("method");
        r
    };
    assert_eq!(strip(adaptive), strip(cubic.clone()));
    let (adaptive, _) = rows(&[]);
    assert_ne!(strip(adaptive), strip(cubic));
}

#[test]
fn sweep_writes_a_plot() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("sweep.png");
    let o = shadelsi(&[
        "sweep",
        "--group",
        "d",
        "--bits",
        "20..21",
        "--scenes",
        "triangle",
        "--out",
        plot.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o));
    assert!(is_png(&plot));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["rows"].as_array().unwrap().len(), 2);
    let o = shadelsi(&["sweep", "--group", "d", "--bits", "9..3"]);
    assert_eq!(code(&o), 2, "{}", text(&o));
}
