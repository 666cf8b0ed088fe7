//! Issue 18, the CLI's outputs: standard output that fails (a closed pipe ends quietly with
//! exit 0, a full one is exit 2, never a panic), JSON mode printing only JSON, and the `--out`
//! paths (`-` is standard output, a symlink is written through, a FIFO directly; `--runs 0`
//! and an oversized `cosim --mem` are usage errors naming the flag). Each runs the real binary.

use std::fs::File;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn shadelsi(cwd: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_shadelsi"));
    c.current_dir(cwd).args(args);
    c
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn no_panic(o: &Output) {
    let t = text(o);
    assert!(
        !t.contains("panicked") && o.status.code() != Some(101),
        "panicked:\n{t}"
    );
}

/// Commands that print on standard output, quickly.
const PRINTERS: [&[&str]; 5] = [
    &["scenes"],
    &["scenes", "--json"],
    &["setup", "--scene", "triangle", "--out", "-"],
    &["trace", "--scene", "triangle", "--out", "-"],
    &["render", "--scene", "triangle", "--out", "out.png"],
];

#[test]
fn closed_stdout_pipe_ends_quietly() {
    let dir = tempfile::tempdir().unwrap();
    for args in PRINTERS {
        // The read end is closed before the command starts: every write meets EPIPE.
        let (r, w) = std::io::pipe().unwrap();
        drop(r);
        let o = shadelsi(dir.path(), args)
            .stdout(w)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        no_panic(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}:\n{}", text(&o));
        assert!(o.stderr.is_empty(), "{args:?}: not quiet:\n{}", text(&o));
    }
}

#[test]
fn full_stdout_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in PRINTERS {
        let full = File::options().write(true).open("/dev/full").unwrap();
        let o = shadelsi(dir.path(), args)
            .stdout(full)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}:\n{}", text(&o));
        assert!(
            text(&o).contains("No space left on device"),
            "{args:?}: the error does not say why:\n{}",
            text(&o)
        );
    }
}

#[test]
fn cosim_json_prints_only_json() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(
        dir.path(),
        &[
            "cosim", "--scene", "triangle", "--sim", "iverilog", "--json", "--keep", "k",
        ],
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}):\n{}", text(&o)));
    assert_eq!(v["results"][0]["identical"], true, "{v}");
}

#[test]
fn cosim_keep_takes_a_relative_dir() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(
        dir.path(),
        &[
            "cosim", "--scene", "triangle", "--sim", "both", "--keep", "rel/k",
        ],
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("rel/k").is_dir());
}

#[test]
fn compare_takes_no_out() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(
        dir.path(),
        &["compare", "--scene", "triangle", "--out", "x.png"],
    )
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--out"), "{}", text(&o));
    let help = shadelsi(dir.path(), &["compare", "--help"])
        .output()
        .unwrap();
    assert!(!text(&help).contains("--out"), "{}", text(&help));
}

#[test]
fn out_dash_is_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &[u8]); 5] = [
        (&["trace", "--scene", "triangle", "--out", "-"], b"clock,"),
        (
            &[
                "trace", "--scene", "triangle", "--out", "-", "--format", "jsonl",
            ],
            b"{",
        ),
        (&["vcd", "--scene", "triangle", "--out", "-"], b"$date"),
        (&["setup", "--scene", "triangle", "--out", "-"], b"{"),
        (&["render", "--scene", "triangle", "--out", "-"], b"\x89PNG"),
    ];
    for (args, head) in cases {
        let o = shadelsi(dir.path(), args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", text(&o));
        assert!(
            o.stdout.starts_with(head),
            "{args:?}: stdout starts {:?}",
            String::from_utf8_lossy(&o.stdout[..o.stdout.len().min(40)])
        );
        assert!(!dir.path().join("-").exists(), "{args:?} wrote a file `-`");
    }
    // The setup JSON is the whole of standard output (the summary lines go to stderr).
    let o = shadelsi(dir.path(), &["setup", "--scene", "triangle", "--out", "-"])
        .output()
        .unwrap();
    serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("stdout is the setup JSON");
    // FST seeks: refused, naming why.
    let o = shadelsi(
        dir.path(),
        &[
            "vcd", "--scene", "triangle", "--format", "fst", "--out", "-",
        ],
    )
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("standard output"), "{}", text(&o));
}

#[test]
fn out_symlink_is_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("real")).unwrap();
    std::fs::write(d.join("real/setup.json"), "old").unwrap();
    std::os::unix::fs::symlink("real/setup.json", d.join("link.json")).unwrap();
    let o = shadelsi(d, &["setup", "--scene", "triangle", "--out", "link.json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let link = std::fs::symlink_metadata(d.join("link.json")).unwrap();
    assert!(link.file_type().is_symlink(), "the link was replaced");
    let body = std::fs::read_to_string(d.join("real/setup.json")).unwrap();
    assert!(body.starts_with('{'), "the target was not written: {body}");
    // The temporary file went beside the target, and is gone.
    for e in std::fs::read_dir(d.join("real"))
        .unwrap()
        .chain(std::fs::read_dir(d).unwrap())
    {
        let name = e.unwrap().file_name();
        assert!(
            !name.to_string_lossy().starts_with(".shadelsi-"),
            "{name:?} left"
        );
    }
}

#[test]
fn out_fifo_is_written_directly() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let mk = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo (coreutils)");
    assert!(mk.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let o = shadelsi(
        dir.path(),
        &[
            "trace", "--scene", "triangle", "--format", "csv", "--out", "fifo",
        ],
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    use std::os::unix::fs::FileTypeExt;
    let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "the FIFO was replaced by a file");
    let got = reader.join().unwrap();
    assert!(
        got.starts_with(b"clock,"),
        "the FIFO's reader got {} bytes",
        got.len()
    );
}

#[test]
fn zero_runs_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        &["bench", "--runs", "0"][..],
        &["cosim", "--bench", "--runs", "0"],
    ] {
        let o = shadelsi(dir.path(), args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains("--runs"), "{}", text(&o));
    }
}

#[test]
fn cosim_mem_is_bounded_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("w.hex"), "").unwrap();
    for mem in ["4294967295x4294967295", "65535x65535"] {
        let o = shadelsi(
            dir.path(),
            &[
                "cosim", "--words", "w.hex", "--mem", mem, "--sim", "iverilog",
            ],
        )
        .output()
        .unwrap();
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{mem}: {}", text(&o));
        assert!(text(&o).contains("--mem-limit"), "{mem}: {}", text(&o));
    }
}

#[test]
fn an_uncreatable_output_names_the_path_asked_for_not_a_temporary_one() {
    let d = tempfile::tempdir().unwrap();
    let o = shadelsi(
        d.path(),
        &[
            "render",
            "--scene",
            "triangle",
            "--out",
            "no/such/dir/x.png",
        ],
    )
    .output()
    .unwrap();
    no_panic(&o);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("no/such/dir/x.png: cannot create the output file"),
        "{t}"
    );
    assert!(
        !t.contains(".shadelsi-"),
        "the message leaks a temporary name: {t}"
    );
}

#[test]
fn machband_out_dash_prints_the_table_once() {
    let dir = tempfile::tempdir().unwrap();
    let o = shadelsi(
        dir.path(),
        &["machband", "--scene", "triangle", "--out", "-"],
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.matches("shared edges").count(), 1, "{out}");
}
