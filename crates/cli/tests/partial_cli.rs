//! Issue 18, outputs complete or absent: a `trace` or `vcd` stopped by SIGINT, SIGTERM or
//! SIGHUP leaves no temporary file; a write that fails (the file-size limit, `ulimit -f`)
//! leaves no truncated `rtl` file or `cosim --dump-words` file; a failed `rtl --lint` leaves no
//! directory. Each runs the real binary.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Files in `dir` whose names start with `.shadelsi-` (the temporary outputs).
fn temps(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".shadelsi-"))
        .collect()
}

/// A scene of one large triangle drawn 3000 times: a trace of tens of millions of clocks.
fn long_scene(dir: &Path) {
    let idx = vec!["[0, 1, 2]"; 3000].join(", ");
    let scene = format!(
        r#"{{ "name": "long", "width": 256, "height": 192,
  "light": {{ "direction": [0.3, -0.4, 0.87] }},
  "material": {{ "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 20 }},
  "meshes": [ {{ "screen_triangles": {{
      "positions": [[2.0, 2.0, 0.5], [250.0, 10.0, 0.5], [20.0, 188.0, 0.5]],
      "normals": [[0.0, 0.0, 1.0], [0.5, 0.0, 0.866], [0.0, 0.6, 0.8]],
      "indices": [{idx}] }} }} ] }}"#
    );
    std::fs::write(dir.join("long.json"), scene).unwrap();
}

/// Start `shadelsi <cmd> --scene long.json --out <out>`, send `signal` once its temporary file
/// exists, and check that nothing is left.
fn interrupted(cmd: &str, out: &str, signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    long_scene(d);
    let mut child = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(d)
        // --max-clocks bounds the file should the signal never come.
        .args([
            cmd,
            "--scene",
            "long.json",
            "--out",
            out,
            "--max-clocks",
            "3000000",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while temps(d).is_empty() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "{cmd} ended before its temporary file was seen"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let pid = child.id().to_string();
    let kill = Command::new("kill").args([signal, &pid]).status().unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "{cmd} {signal}: finished before the signal"
    );
    assert_eq!(
        temps(d),
        Vec::<String>::new(),
        "{cmd} {signal}: temporary file left"
    );
    assert!(!d.join(out).exists(), "{cmd} {signal}: a partial {out}");
}

#[test]
fn trace_stopped_by_a_signal_leaves_no_temporary_file() {
    for signal in ["-TERM", "-INT", "-HUP"] {
        interrupted("trace", "t.csv", signal);
    }
}

#[test]
fn vcd_stopped_by_a_signal_leaves_no_temporary_file() {
    interrupted("vcd", "t.vcd", "-TERM");
}

/// Run `shadelsi args` under a file-size limit of `kib` KiB, with SIGXFSZ ignored so that an
/// over-long write fails with EFBIG (as a full disk would) instead of killing the process.
fn limited(dir: &Path, kib: u32, args: &str) -> Output {
    let bin = env!("CARGO_BIN_EXE_shadelsi");
    Command::new("sh")
        .current_dir(dir)
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f {kib}; exec '{bin}' {args}"
        ))
        .output()
        .unwrap()
}

#[test]
fn rtl_write_error_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = limited(dir.path(), 4, "rtl --out rtl");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!dir.path().join("rtl").exists(), "a partial rtl/ directory");
    assert_eq!(temps(dir.path()), Vec::<String>::new());
    // An existing directory is left as it was.
    std::fs::create_dir(dir.path().join("rtl")).unwrap();
    std::fs::write(dir.path().join("rtl/shadelsi_chip.v"), "old").unwrap();
    let o = limited(dir.path(), 4, "rtl --out rtl");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let old = std::fs::read_to_string(dir.path().join("rtl/shadelsi_chip.v")).unwrap();
    assert_eq!(old, "old");
}

#[test]
fn failed_rtl_lint_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    // A verilator that finds a warning in anything.
    let fake = bin.join("verilator");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho '%Warning-FAKE: a warning' >&2\nexit 1\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(dir.path())
        .env("PATH", path)
        .args(["rtl", "--out", "rtl", "--lint"])
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        !dir.path().join("rtl").exists(),
        "a failed --lint left rtl/"
    );
    assert_eq!(temps(dir.path()), Vec::<String>::new());
}

#[test]
fn cosim_dump_words_write_error_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = limited(dir.path(), 1, "cosim --scene triangle --dump-words w.hex");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!dir.path().join("w.hex").exists(), "a truncated w.hex");
    assert_eq!(temps(dir.path()), Vec::<String>::new());
}

#[test]
fn a_save_file_that_cannot_be_written_leaves_no_dump() {
    // The newcomer's case: `x.gtkw` is a directory; the VCD was written, then the command
    // failed on the save file.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("x.gtkw")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(dir.path())
        .args(["vcd", "--scene", "triangle", "--out", "x.vcd", "--gtkw"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("x.gtkw: is a directory"), "{}", text(&o));
    assert!(!dir.path().join("x.vcd").exists(), "a dump is left behind");
    assert!(temps(dir.path()).is_empty());
}

#[test]
fn a_dump_named_like_its_save_file_is_refused() {
    // `--out t.gtkw --gtkw` wrote the dump, then the save file over it.
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .current_dir(dir.path())
        .args([
            "vcd", "--scene", "triangle", "--format", "vcd", "--out", "t.gtkw", "--gtkw",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("is the save file's own name"),
        "{}",
        text(&o)
    );
    assert!(!dir.path().join("t.gtkw").exists());
}
