//! The generated blocks of docs/results.md and docs/paper.md are what the current code
//! produces: `shadelsi report --check` re-runs every block but the commit line and the timing
//! figures (bench) and compares them byte for byte with the committed text, so a table edited
//! by hand or left stale by a code change fails here. Regenerate with `shadelsi report`.

use std::path::Path;
use std::process::Command;

#[test]
fn committed_tables_match_a_fresh_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(["report", "--check", "--root"])
        .arg(&root)
        .output()
        .expect("run shadelsi report --check");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success(),
        "stale docs (regenerate with `cargo run --release -p shadelsi -- report`):\n{stdout}{stderr}"
    );
    // Every checked block was found and compared (a block whose markers went missing is stale).
    let checked = shadelsi_analysis::report::SECTIONS
        .iter()
        .filter(|s| s.checked)
        .count();
    assert!(checked >= 13, "the check covers {checked} sections");
    assert!(
        stdout.contains(&format!("checked {checked} sections")),
        "{stdout}"
    );
}

#[test]
fn curve_json_is_the_documented_object() {
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(["curve", "--angles", "30,60", "--json"])
        .output()
        .expect("run shadelsi curve");
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(keys.len(), 5, "{keys:?}");
    assert_eq!(v["angles_deg"], serde_json::json!([30.0, 60.0]));
    // method.md's sanity values (cubic, quadratic, Taylor), to their quoted digits.
    let near = |k: &str, i: usize, want: f64, tol: f64| {
        let got = v[k][i].as_f64().unwrap();
        assert!((got - want).abs() <= tol, "{k}[{i}] = {got}, want {want}");
    };
    near("cubic", 0, 0.44, 0.005);
    near("quadratic", 0, 0.90, 0.005);
    near("taylor", 0, 2.37, 0.005);
    near("cubic", 1, 6.6, 0.05);
    near("quadratic", 1, 7.8, 0.05);
    near("taylor", 1, 21.4, 0.05);
    let bad = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(["curve", "--angles", "30,abc"])
        .output()
        .expect("run shadelsi curve");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("item 2 `abc`"));
}
