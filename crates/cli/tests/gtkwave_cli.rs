//! `shadelsi vcd --gtkw`: the saved view loads in GTKWave (run on a virtual X display with
//! xvfb-run), with the chip's blocks as groups, every signal in its group with its radix, and
//! the first span's clocks in view. Needs gtkwave and xvfb-run (scripts/install-hdl-tools.sh);
//! fails when they are missing.

use std::path::Path;
use std::process::Command;

fn shadelsi(dir: &Path, args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_shadelsi"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the shadelsi binary runs");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "shadelsi {args:?}: {out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// Lists what GTKWave shows, then quits (also after an error, so the test cannot hang).
const CHECK_TCL: &str = r#"
if {[catch {
  puts "shadelsi-check window [gtkwave::getWindowStartTime] [gtkwave::getWindowEndTime]"
  set n [gtkwave::getTotalNumTraces]
  for {set i 0} {$i < $n} {incr i} {
    puts "shadelsi-check trace [gtkwave::getTraceFlagsFromIndex $i] [gtkwave::getTraceNameFromIndex $i]"
  }
} msg]} { puts "shadelsi-check error $msg" }
gtkwave::/File/Quit
"#;

fn require(tool: &str) {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        found,
        "{tool} is not installed: run scripts/install-hdl-tools.sh (as root) first"
    );
}

/// GTKWave's view of `dump` with the save file `gtkw`: the window start, and each trace's
/// flags and name.
fn gtkwave_view(dir: &Path, dump: &str, gtkw: &str) -> ((u64, u64), Vec<(u32, String)>) {
    require("gtkwave");
    require("xvfb-run");
    std::fs::write(dir.join("check.tcl"), CHECK_TCL).unwrap();
    let o = Command::new("timeout")
        .args([
            "120",
            "xvfb-run",
            "-a",
            "gtkwave",
            "--script=check.tcl",
            dump,
            gtkw,
        ])
        .current_dir(dir)
        .output()
        .expect("xvfb-run runs");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let all = format!("{out}{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "gtkwave failed: {all}");
    assert!(!out.contains("shadelsi-check error"), "{all}");
    let mut window = None;
    let mut traces = Vec::new();
    for line in out.lines() {
        if let Some(rest) = line.strip_prefix("shadelsi-check window ") {
            let t: Vec<u64> = rest.split(' ').filter_map(|t| t.parse().ok()).collect();
            window = (t.len() == 2).then(|| (t[0], t[1]));
        } else if let Some(rest) = line.strip_prefix("shadelsi-check trace ") {
            let (flags, name) = rest.split_once(' ').unwrap();
            traces.push((flags.parse().unwrap(), name.to_string()));
        }
    }
    (
        window.unwrap_or_else(|| panic!("no window in {all}")),
        traces,
    )
}

const TR_HEX: u32 = 0x2;
const TR_DEC: u32 = 0x4;
const TR_BIN: u32 = 0x8;
const TR_SIGNED: u32 = 0x400;
const TR_GRP_BEGIN: u32 = 0x80_0000;
const TR_GRP_END: u32 = 0x100_0000;

#[test]
fn the_saved_view_loads_in_gtkwave_with_the_blocks_as_groups() {
    check_view("triangle", "t.fst");
}

#[test]
fn the_saved_view_loads_in_gtkwave_with_a_vcd_too() {
    check_view("triangle", "t.vcd");
}

/// A whole corpus frame: an FST of many value change blocks.
#[test]
fn the_saved_view_loads_in_gtkwave_with_a_corpus_frame_fst() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/corpus/spot-640x480.json"
    );
    check_view(scene, "t.fst");
}

fn check_view(scene: &str, dump: &str) {
    let d = tempfile::tempdir().unwrap();
    let out = shadelsi(
        d.path(),
        &["vcd", "--scene", scene, "--out", dump, "--gtkw"],
    );
    assert!(out.contains("wrote t.gtkw"), "{out}");
    // The view's clocks, as the command reports them.
    let view: Vec<u64> = out
        .split("clocks ")
        .last()
        .and_then(|s| s.split(' ').next())
        .map(|s| s.split("..").filter_map(|c| c.parse().ok()).collect())
        .unwrap_or_default();
    assert_eq!(view.len(), 2, "{out}");
    assert!(
        view[0] > 0 && view[1] > view[0] + 8,
        "the first span's clocks: {view:?}"
    );
    let ((start, end), traces) = gtkwave_view(d.path(), dump, "t.gtkw");
    assert_eq!(start, view[0] * 100, "the view starts at the first span");
    // The zoom shows those clocks (to a few percent: the pane's width is GTKWave's).
    let want = (view[1] - view[0]) * 100;
    assert!(
        (end - start).abs_diff(want) * 10 < want,
        "{start}..{end} in view, want {want} ns"
    );

    // Groups: begin and end markers around their signals, in the chip's block order.
    let mut groups: Vec<(String, Vec<(u32, String)>)> = Vec::new();
    let mut open: Option<(String, Vec<(u32, String)>)> = None;
    for (flags, name) in &traces {
        if flags & TR_GRP_BEGIN != 0 {
            assert!(open.is_none(), "nested group {name}");
            open = Some((name.clone(), Vec::new()));
        } else if flags & TR_GRP_END != 0 {
            let g = open.take().expect("a group to end");
            assert_eq!(&g.0, name);
            groups.push(g);
        } else if let Some(g) = open.as_mut() {
            g.1.push((*flags, name.clone()));
        } else {
            assert_eq!(name, "clk", "only clk is outside a group");
        }
    }
    let names: Vec<&str> = groups.iter().map(|g| g.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "bus and FIFO",
            "decoder",
            "array control",
            "array channel d",
            "array channel s",
            "span unit",
            "output stage",
            "writer"
        ]
    );
    let group = |g: &str| &groups.iter().find(|x| x.0 == g).unwrap().1;
    let has = |g: &str, leaf: &str, radix: u32| {
        let t = group(g)
            .iter()
            .find(|(_, n)| n == leaf)
            .unwrap_or_else(|| panic!("{leaf} in {g}: {:?}", group(g)));
        assert_eq!(
            t.0 & (TR_HEX | TR_DEC | TR_BIN | TR_SIGNED),
            radix,
            "{g}: {leaf}"
        );
    };
    has("bus and FIFO", "data[31:0]", TR_HEX);
    has("bus and FIFO", "valid", TR_BIN);
    has("bus and FIFO", "level[4:0]", TR_DEC);
    has("decoder", "errors[4:0]", TR_HEX);
    // Register widths from the hw-spec the binary is built with.
    let spec = shadelsi_spec::Spec::builtin();
    for (ch, width) in [("d", spec.channels.d.width), ("s", spec.channels.s.width)] {
        let g = format!("array channel {ch}");
        for r in ["f", "d1", "d2", "d3"] {
            has(&g, &format!("{r}[{}:0]", width - 1), TR_DEC | TR_SIGNED);
        }
    }
    has("span unit", "count[11:0]", TR_DEC);
    has("output stage", "pix[7:0]", TR_DEC);
    has("writer", "pass", TR_BIN);
    let shown: usize = groups.iter().map(|g| g.1.len()).sum();
    assert_eq!(shown, 39, "every signal once");
}
