//! `shadelsi explore` from the command line: a grid run in two shards and merged gives the
//! files of one run byte for byte (points, table, plot); bad input exits 2 naming the place.

use std::path::Path;
use std::process::{Command, Output};

const GRID: &str = r#"{
  "specs": [{ "id": "paper" }],
  "variants": [{ "id": "base" }, { "id": "queue1", "set": { "timing.span_queue": 1 } }, { "id": "bad", "set": { "bus.width": 16 } }],
  "methods": ["gouraud", "kai-quad"],
  "scenes": ["triangle"],
  "area": false
}"#;

fn shadelsi(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run shadelsi")
}

fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[test]
fn shards_merged_give_the_files_of_one_run() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    std::fs::write(p.join("g.json"), GRID).unwrap();
    let out = ok(&shadelsi(
        p,
        &["explore", "g.json", "--out", "one.jsonl", "--jobs", "2"],
    ));
    assert!(out.contains("points: 4 ok, 2 invalid, 0 failed"), "{out}");
    for k in ["1/2", "2/2"] {
        let name = format!("part-{}.jsonl", &k[..1]);
        ok(&shadelsi(
            p,
            &[
                "explore", "g.json", "--out", &name, "--shard", k, "--jobs", "1",
            ],
        ));
    }
    let out = ok(&shadelsi(
        p,
        &[
            "explore",
            "--merge",
            "part-2.jsonl",
            "part-1.jsonl",
            "--out",
            "all.jsonl",
        ],
    ));
    assert!(out.contains("merged 6 points from 2 files"), "{out}");
    for (a, b) in [
        ("one.jsonl", "all.jsonl"),
        ("one.md", "all.md"),
        ("one.png", "all.png"),
    ] {
        let (a, b) = (
            std::fs::read(p.join(a)).unwrap(),
            std::fs::read(p.join(b)).unwrap(),
        );
        assert!(a == b, "{a:?} and {b:?} differ");
    }
    let md = std::fs::read_to_string(p.join("one.md")).unwrap();
    assert!(
        md.contains("invalid: paper/bad: field `frame.coord_bits`"),
        "{md}"
    );
    let parts = std::fs::read_to_string(p.join("part-1.jsonl")).unwrap();
    assert_eq!(
        parts.lines().count(),
        3,
        "shard 1 of 2 has points 0, 2 and 4"
    );
}

#[test]
fn bad_input_exits_2_and_names_the_place() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    std::fs::write(
        p.join("g.json"),
        GRID.replace("\"area\": false", "\"area\": no"),
    )
    .unwrap();
    let o = shadelsi(p, &["explore", "g.json", "--out", "x.jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("g.json:6:"), "{err}");
    assert!(!p.join("x.jsonl").exists(), "no output for a bad grid");
    std::fs::write(p.join("g.json"), GRID).unwrap();
    let o = shadelsi(
        p,
        &["explore", "g.json", "--out", "x.jsonl", "--shard", "3/2"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr)
        .contains("--shard: expected K/N with 1 <= K <= N, got `3/2`"));
    std::fs::write(p.join("x.jsonl"), "{\"index\":0}\n").unwrap();
    let o = shadelsi(p, &["explore", "--merge", "x.jsonl", "--out", "m.jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("x.jsonl:1:"), "{err}");
    assert!(!err.contains(" at line "), "the place once: {err}");
    std::fs::write(p.join("g.json"), GRID.replace("bus.width", "bus.widthh")).unwrap();
    let o = shadelsi(p, &["explore", "g.json", "--out", "x2.jsonl"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("g.json: field `variants[2].set.bus.widthh`: the spec has no `bus.widthh`"),
        "{err}"
    );
    assert!(!p.join("x2.jsonl").exists(), "no output for a bad grid");
    assert!(!p.join("m.jsonl").exists());
}

#[cfg(unix)]
#[test]
fn out_is_written_through_a_symlink_with_the_usual_mode_and_dash_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().unwrap();
    let p = d.path();
    std::fs::write(p.join("g.json"), GRID).unwrap();
    std::fs::create_dir(p.join("real")).unwrap();
    std::os::unix::fs::symlink("real/points.jsonl", p.join("link.jsonl")).unwrap();
    ok(&shadelsi(
        p,
        &["explore", "g.json", "--out", "link.jsonl", "--jobs", "1"],
    ));
    let link = std::fs::symlink_metadata(p.join("link.jsonl")).unwrap();
    assert!(link.file_type().is_symlink(), "--out stays a symlink");
    let real = std::fs::metadata(p.join("real/points.jsonl")).unwrap();
    assert_eq!(real.permissions().mode() & 0o777, 0o644, "the usual mode");
    assert_eq!(
        std::fs::read_to_string(p.join("real/points.jsonl"))
            .unwrap()
            .lines()
            .count(),
        6,
        "the points went to the link's target"
    );
    for args in [
        &["explore", "g.json", "--out", "-"][..],
        &["explore", "--merge", "real/points.jsonl", "--out", "-"][..],
    ] {
        let o = shadelsi(p, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--out -: the explorer needs a file"), "{err}");
        for f in ["-", "-.md", "-.png"] {
            assert!(!p.join(f).exists(), "{args:?} wrote {f}");
        }
    }
}

#[test]
fn an_unwritable_table_or_plot_is_refused_before_the_grid_runs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("grid.json"), GRID).unwrap();
    for flag in ["--table", "--plot"] {
        let o = shadelsi(
            d,
            &[
                "explore",
                "grid.json",
                "--out",
                "e.jsonl",
                flag,
                "no/such/dir/x",
            ],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("{flag}: no/such/dir/x")), "{err}");
        // Nothing was run or written.
        for f in ["e.jsonl", "e.md", "e.png"] {
            assert!(!d.join(f).exists(), "{flag}: {f} left behind");
        }
    }
}
