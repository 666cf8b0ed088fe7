//! Lock-step co-simulation of the generated RTL against the model: every built-in scene and
//! method, the model's single-step vectors, edge cases and random command streams, under
//! Verilator and Icarus Verilog, each RTL trace compared clock by clock with the model's through
//! `shadelsi_trace::diff_trace_files` (the comparator of `shadelsi diff-trace`), and the final
//! frame buffers compared too. Also `verilator --lint-only -Wall` (warning-free) and yosys
//! synthesis of the chip and of one chip per mode.
//!
//! Needs verilator, iverilog and yosys (`scripts/install-hdl-tools.sh`). A missing tool fails
//! the tests with a message naming it; nothing is skipped.

use serde_json::Value;
use shadelsi_rtl::cosim::{Builds, Simulator};
use shadelsi_rtl::tools::require;
use shadelsi_rtl::{generate, lint, spec_for_mode, synth, Stimulus};
use shadelsi_setup::{setup, Method, SetupOptions};
use shadelsi_spec::Spec;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Words of the simulation frame-buffer memory of the builds: the largest built-in scene.
const FB_DEPTH: u64 = 256 * 192;
/// Clocks of a window of a long run under Icarus (about 7k clocks/s): past the power-table
/// load and well into the spans.
const ICARUS_WINDOW: u64 = 12_000;

/// Both simulators, as the tests name them.
type Sim = Simulator;

fn root() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("cosim")
}

fn build() -> Result<Builds, String> {
    build_for(Spec::builtin(), "rtl")
}

/// Generate, write and build the RTL of `spec` under `root()/name` for both simulators (the
/// orchestration `shadelsi cosim` runs: [`Builds::new`]).
fn build_for(spec: Spec, name: &str) -> Result<Builds, String> {
    require(&["yosys"], "the RTL synthesis tests").map_err(|e| e.to_string())?;
    let dir = root().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    Builds::new(&spec, &dir, &[Sim::Verilator, Sim::Icarus], FB_DEPTH).map_err(|e| e.to_string())
}

fn fixture() -> &'static Builds {
    static F: OnceLock<Result<Builds, String>> = OnceLock::new();
    match F.get_or_init(build) {
        Ok(f) => f,
        Err(e) => panic!("cannot build the RTL co-simulation: {e}"),
    }
}

/// Run `stim` on the model and on the RTL of the built-in spec under `sim`; Err describes the
/// first difference.
fn cosim(
    name: &str,
    stim: &Stimulus,
    mem: (u32, u32),
    max_clocks: Option<u64>,
    sim: Sim,
) -> Result<u64, String> {
    cosim_with(fixture(), name, stim, mem, max_clocks, sim)
}

/// One co-simulation through [`Builds::run`], the code `shadelsi cosim` runs; its files are
/// kept only when it fails.
fn cosim_with(
    f: &Builds,
    name: &str,
    stim: &Stimulus,
    mem: (u32, u32),
    max_clocks: Option<u64>,
    sim: Sim,
) -> Result<u64, String> {
    let tag = format!("{name}-{sim:?}").replace(['/', ' '], "_");
    let dir = root().join("runs").join(&tag);
    let _ = std::fs::remove_dir_all(&dir);
    let o = f
        .run(sim, stim, mem, max_clocks, &dir)
        .map_err(|e| format!("{tag}: {e}"))?;
    if let Some(d) = o.difference() {
        return Err(format!("{tag}: {d}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(o.report.clocks_compared)
}

fn scene_case(scene: &str, method: Method) -> (Stimulus, (u32, u32)) {
    scene_case_for(&fixture().spec, scene, method)
}

fn scene_case_for(spec: &Spec, scene: &str, method: Method) -> (Stimulus, (u32, u32)) {
    let sc = shadelsi_scene::builtin(scene).expect("built-in scene");
    let s = setup(spec, &sc, method, SetupOptions::default()).expect("setup");
    (Stimulus::from_words(&s.words), (sc.width, sc.height))
}

fn scenes() -> Vec<&'static str> {
    shadelsi_scene::builtin_list()
        .into_iter()
        .map(|(n, _)| n)
        .collect()
}

fn check_all(results: Vec<Result<String, String>>) {
    let mut failures = Vec::new();
    for r in results {
        match r {
            Ok(line) => println!("{line}"),
            Err(e) => failures.push(e),
        }
    }
    assert!(
        failures.is_empty(),
        "{} co-simulation(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn lint_is_warning_free() {
    let f = fixture();
    let dir = root().join("lint");
    let _ = std::fs::remove_dir_all(&dir);
    f.rtl.write(&dir).unwrap();
    match lint(&f.rtl, &dir) {
        Ok(cmds) => {
            for c in cmds {
                println!("clean: {c}");
            }
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn yosys_synthesizes_the_chip_and_each_mode() {
    let f = fixture();
    let full_dir = root().join("synth-full");
    let _ = std::fs::remove_dir_all(&full_dir);
    f.rtl.write(&full_dir).unwrap();
    let full = synth(&full_dir, true).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "full chip: {} cells ({} flip-flops), power table as a RAM macro",
        full.cells,
        full.flops()
    );
    assert!(full.cells > 1000, "implausibly few cells:\n{}", full.stat);
    for m in f.spec.modes() {
        let spec = spec_for_mode(&f.spec, &m.name).unwrap();
        let rtl = generate(&spec).unwrap();
        let dir = root().join(format!("synth-{}", m.name));
        let _ = std::fs::remove_dir_all(&dir);
        rtl.write(&dir).unwrap();
        lint(&rtl, &dir).unwrap_or_else(|e| panic!("mode {}: {e}", m.name));
        let r = synth(&dir, true).unwrap_or_else(|e| panic!("mode {}: {e}", m.name));
        println!(
            "mode {} only: {} cells ({} flip-flops)",
            m.name,
            r.cells,
            r.flops()
        );
        assert!(
            r.cells > 0 && r.cells < full.cells,
            "mode {}: {} cells, full chip {}",
            m.name,
            r.cells,
            full.cells
        );
    }
}

#[test]
fn verilator_matches_the_model_on_every_scene_and_method() {
    let mut results = Vec::new();
    for scene in scenes() {
        for method in Method::ALL {
            let (stim, mem) = scene_case(scene, method);
            let name = format!("{scene}-{method}");
            results.push(
                cosim(&name, &stim, mem, None, Sim::Verilator)
                    .map(|n| format!("verilator {name}: identical, {n} clocks")),
            );
        }
    }
    check_all(results);
}

#[test]
fn icarus_matches_the_model_on_every_scene_and_mode() {
    let mut results = Vec::new();
    // The small scene in full, with every method (every mode but cubic1).
    for method in Method::ALL {
        let (stim, mem) = scene_case("triangle", method);
        let name = format!("triangle-{method}");
        results.push(
            cosim(&name, &stim, mem, None, Sim::Icarus)
                .map(|n| format!("icarus {name}: identical, {n} clocks")),
        );
    }
    // cubic1 (no specular term) in full.
    let (stim, mem) = scene_case("matte", Method::KaiCubic);
    results.push(
        cosim("matte-kai-cubic", &stim, mem, None, Sim::Icarus)
            .map(|n| format!("icarus matte-kai-cubic: identical, {n} clocks")),
    );
    // The larger scenes in a window.
    for scene in scenes() {
        if scene == "triangle" {
            continue;
        }
        for method in [Method::Gouraud, Method::KaiQuad, Method::KaiCubic] {
            if scene == "matte" && method == Method::KaiCubic {
                continue;
            }
            let (stim, mem) = scene_case(scene, method);
            let name = format!("{scene}-{method}");
            results.push(
                cosim(&name, &stim, mem, Some(ICARUS_WINDOW), Sim::Icarus)
                    .map(|n| format!("icarus {name}: identical, first {n} clocks")),
            );
        }
    }
    check_all(results);
}

fn hex_words(v: &Value) -> Vec<u64> {
    v.as_array()
        .expect("a list of hex words")
        .iter()
        .map(|w| u64::from_str_radix(w.as_str().expect("hex word"), 16).expect("hex word"))
        .collect()
}

#[test]
fn single_step_vectors_match_under_both_simulators() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/hw/tests/vectors");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "too few vectors in {}", dir.display());
    let mut results = Vec::new();
    for path in files {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let name = v["name"].as_str().unwrap().to_string();
        let mem = (
            v["memory"][0].as_u64().unwrap() as u32,
            v["memory"][1].as_u64().unwrap() as u32,
        );
        let stim = Stimulus::vector(&hex_words(&v["prefix"]), &hex_words(&v["command"]));
        for sim in [Sim::Verilator, Sim::Icarus] {
            results.push(
                cosim(&format!("vector-{name}"), &stim, mem, None, sim)
                    .map(|n| format!("{sim:?} vector {name}: identical, {n} clocks")),
            );
        }
    }
    check_all(results);
}

/// Command words written from the hw-spec layout (independent of the setup crate).
struct Enc<'a> {
    spec: &'a Spec,
    words: Vec<u64>,
}

impl Enc<'_> {
    fn op(&mut self, op: u32, payload: u64) -> &mut Self {
        let sh = self.spec.bus.width - self.spec.bus.opcode_bits;
        self.words
            .push((u64::from(op) << sh) | (payload & shadelsi_spec::mask(sh)));
        self
    }
    fn xy(&self, x: u64, y: u64) -> u64 {
        (y << self.spec.frame.coord_bits) | x
    }
    fn data(&mut self, w: u64) -> &mut Self {
        self.words
            .push(w & shadelsi_spec::mask(self.spec.bus.width));
        self
    }
    /// Data words for the values of `regs` (raw carried bits from `val`).
    fn values(&mut self, n: u32, val: &mut dyn FnMut() -> u64) -> &mut Self {
        for _ in 0..n {
            let w = val();
            self.data(w);
        }
        self
    }
}

/// Words a mode's SPAN carries after its header (count, z, span registers), and its TRI.
fn lengths(spec: &Spec, code: u32) -> Option<(u32, u32)> {
    let m = spec.modes().into_iter().find(|m| m.code == code)?;
    if spec.bus.packing == shadelsi_spec::Packing::Dense {
        use shadelsi_spec::Command;
        let n = |c| spec.dense_layout(&m, c).words;
        return Some((n(Command::Span), n(Command::Tri)));
    }
    let words = |regs: &[shadelsi_spec::RegId]| -> u32 {
        regs.iter()
            .map(|r| spec.words_for(spec.load_of(*r).carried.width))
            .sum()
    };
    Some((
        1 + spec.words_for(spec.load_z().carried.width) + words(&m.span_regs),
        spec.words_for(spec.load_dz().carried.width) + words(&m.tri_regs),
    ))
}

/// Hand-made edge cases: saturations and clamps in the output stage, every error flag,
/// back-pressure, a stream that ends inside a command.
fn edge_stimulus(spec: &Spec) -> Stimulus {
    let o = &spec.opcodes;
    let mut e = Enc {
        spec,
        words: Vec::new(),
    };
    let quad = spec.mode_by_name("quad2").unwrap().code;
    let linear = spec.mode_by_name("linear").unwrap().code;
    let (span_q, tri_q) = lengths(spec, quad).unwrap();
    let (span_l, tri_l) = lengths(spec, linear).unwrap();
    let te = spec.output.table_fixed().width;
    let fr = e.xy(12, 4);
    e.op(o.frame, fr);
    // Table entries at the ends of the range, and one past it (addr error).
    for (addr, v) in [
        (0u64, 0x7ffu64),
        (1, 0x123),
        (4095, 0x800),
        (4096, 0xfff),
        (4097, 1),
        (8191, 2),
    ] {
        e.op(o.table, (addr << te) | v);
    }
    // TABLE_PAIR: the pointer wraps after the last TABLE (8191 + 1), then pairs at the end of
    // the table: 4094/4095 in, 4096/4097 and 4098/4099 out (addr error, pointer still moves).
    e.op(o.table_pair, (0x0aa << te) | 0x055);
    e.op(o.table, (4093 << te) | 0x321);
    for k in 0..3u64 {
        e.op(o.table_pair, ((0x100 + k) << te) | (0x200 + k));
    }
    e.op(o.ambient, 0x0f0);
    e.op(o.mode, u64::from(quad));
    // TRI quad2: dz, d.d2, s.d2 (small positive steps).
    let mut k = 0u64;
    e.op(o.tri, 0).values(tri_q, &mut || {
        k += 1;
        k * 0x1000
    });
    // Spans: the first words are the count, z, d.f, d.d1, s.f, s.d1 (carried top bits).
    let spans: [[u64; 6]; 6] = [
        // huge d (tap saturates), s above 1 (table clamps to 2^t), z at the top (key clamps)
        [3, 0x7fff_ffff, 0x7fff_ffff, 0, 0x7fff_ffff, 0],
        // negative d (tap 0), negative s (index 0), negative z (key 0)
        [3, 0x8000_0000, 0x8000_0000, 0, 0xc000_0000, 0],
        // s exactly 1.0 and just below, d mid-range, ascending z
        [
            4,
            0x0100_0000,
            0x0010_0000,
            0x1000,
            0x4000_0000,
            0xffff_f000,
        ],
        // nearer z over the same pixels (depth test passes), then farther (fails)
        [4, 0x0200_0000, 0x0020_0000, 0, 0x2000_0000, 0x100],
        [4, 0x0080_0000, 0x0020_0000, 0, 0x2000_0000, 0x100],
        // 1-pixel span
        [1, 0x0300_0000, 0x0030_0000, 0, 0x3000_0000, 0],
    ];
    for (i, s) in spans.iter().enumerate() {
        let h = e.xy(2 + i as u64, 1);
        e.op(o.span, h);
        e.data(s[0]);
        for w in &s[1..] {
            e.data(*w);
        }
        assert_eq!(span_q, 6, "quad2 SPAN layout");
    }
    // A span running off the right edge of the frame (addr error for its last pixels), one
    // below the frame, count 0 and count above max_span (span errors).
    for (x, y, count) in [(10u64, 2u64, 5u64), (0, 7, 2), (0, 0, 0), (0, 0, 3000)] {
        let h = e.xy(x, y);
        e.op(o.span, h)
            .data(count)
            .values(span_q - 1, &mut || 0x0100_0000);
    }
    // Linear mode, back-pressure: a long span followed by many short ones.
    e.op(o.mode, u64::from(linear));
    e.op(o.tri, 0).values(tri_l, &mut || 0x10);
    let h = e.xy(0, 3);
    e.op(o.span, h)
        .data(12)
        .values(span_l - 1, &mut || 0x0040_0000);
    for i in 0..8u64 {
        let h = e.xy(i, 0);
        e.op(o.span, h)
            .data(1)
            .values(span_l - 1, &mut || 0x0050_0000);
    }
    // Undefined mode, unknown opcode, a FRAME larger than the memory, a NOP.
    e.op(o.mode, 7);
    e.op(0xf, 0x1234);
    let big = e.xy(4000, 2);
    e.op(o.frame, big);
    e.op(o.nop, 0);
    // A smaller frame: pixels beyond it are address errors now.
    let small = e.xy(4, 2);
    e.op(o.frame, small);
    let h = e.xy(2, 1);
    e.op(o.span, h)
        .data(4)
        .values(span_l - 1, &mut || 0x0040_0000);
    // The stream ends inside a SPAN (truncated).
    let h = e.xy(0, 0);
    e.op(o.span, h).data(2);
    Stimulus::from_words(&e.words)
}

/// A deterministic pseudo-random command stream: mostly well-formed commands with random
/// fields (coordinates in and out of the frame, counts including 0 and above max_span, mode
/// codes including undefined ones, table addresses around the end), some garbage words; an
/// even seed ends inside a command.
fn random_stimulus(spec: &Spec, seed: u64, commands: usize) -> Stimulus {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let o = spec.opcodes.clone();
    let te = spec.output.table_fixed().width;
    let mut e = Enc {
        spec,
        words: Vec::new(),
    };
    let fr = e.xy(20, 10);
    e.op(o.frame, fr);
    let mut mode = 0u32;
    for _ in 0..commands {
        let r = rnd() % 100;
        if r < 40 {
            let (span, _) = lengths(spec, mode).unwrap();
            let x = rnd() % 24;
            let y = rnd() % 12;
            let count = match rnd() % 20 {
                0 => 0,
                1 => 2049 + rnd() % 2000,
                _ => 1 + rnd() % 10,
            };
            let h = e.xy(x, y);
            // Dense packing: the count follows y in the header; else it is the first data word.
            let mut r2 = rnd();
            let values = if spec.bus.packing == shadelsi_spec::Packing::Dense {
                e.op(o.span, h | (count << (2 * spec.frame.coord_bits)));
                span
            } else {
                e.op(o.span, h).data(count);
                span - 1
            };
            e.values(values, &mut || {
                r2 = r2
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                r2 >> 16
            });
        } else if r < 55 {
            let (_, tri) = lengths(spec, mode).unwrap();
            e.op(o.tri, rnd());
            let mut r2 = rnd();
            e.values(tri, &mut || {
                r2 = r2
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                // Small steps mostly, so spans stay in range for a while.
                (r2 >> 40) & 0xffff
            });
        } else if r < 65 {
            let code = (rnd() % 8) as u32;
            e.op(o.mode, u64::from(code));
            if lengths(spec, code).is_some() {
                mode = code;
            }
        } else if r < 70 {
            e.op(o.ambient, rnd());
        } else if r < 82 {
            let addr = match rnd() % 4 {
                0 => 4090 + rnd() % 12,
                1 => rnd() % 8192,
                _ => 3000 + rnd() % 1100,
            };
            if rnd() % 2 == 0 {
                e.op(o.table, (addr << te) | (rnd() & 0xfff));
            } else {
                e.op(o.table_pair, rnd() & 0xff_ffff);
            }
        } else if r < 85 {
            let (w, h) = (1 + rnd() % 30, 1 + rnd() % 14);
            let fr = e.xy(w, h);
            e.op(o.frame, fr);
        } else if r < 90 {
            e.op(o.nop, rnd());
        } else if r < 95 {
            e.op(7 + (rnd() % 9) as u32, rnd());
        } else {
            let w = rnd();
            e.data(w);
        }
    }
    if seed & 1 == 0 {
        // End inside a SPAN: the partial command is dropped (truncated).
        let h = e.xy(1, 1);
        e.op(o.span, h).data(2);
    }
    Stimulus::from_words(&e.words)
}

#[test]
fn edge_cases_and_random_streams_match_under_both_simulators() {
    let spec = &fixture().spec;
    let mut results = Vec::new();
    let edge = edge_stimulus(spec);
    for sim in [Sim::Verilator, Sim::Icarus] {
        results.push(
            cosim("edge", &edge, (12, 4), None, sim)
                .map(|n| format!("{sim:?} edge cases: identical, {n} clocks")),
        );
    }
    // The edge stream must raise every error flag in the model (else it tests less than it
    // says).
    let mut chip = shadelsi_hw::Chip::new(spec, 12, 4);
    shadelsi_rtl::run_model(&mut chip, &edge, &mut shadelsi_hw::NoProbe, None);
    assert_eq!(
        chip.status().errors,
        (1 << shadelsi_hw::err::BITS) - 1,
        "edge stream: {}",
        chip.status().describe()
    );
    let (mut written, mut failed, mut flags) = (0, 0, 0);
    for seed in 1..=6u64 {
        let stim = random_stimulus(spec, seed, 400);
        let mut chip = shadelsi_hw::Chip::new(spec, 24, 12);
        shadelsi_rtl::run_model(&mut chip, &stim, &mut shadelsi_hw::NoProbe, None);
        written += chip.counters().pixels_written;
        failed += chip.counters().depth_fail;
        flags |= chip.status().errors;
        for sim in [Sim::Verilator, Sim::Icarus] {
            results.push(
                cosim(&format!("random-{seed}"), &stim, (24, 12), None, sim)
                    .map(|n| format!("{sim:?} random stream {seed}: identical, {n} clocks")),
            );
        }
    }
    // The random streams must shade, pass and fail the depth test, and raise every flag.
    assert!(
        written > 100 && failed > 10 && flags == (1 << shadelsi_hw::err::BITS) - 1,
        "random streams: {written} pixels written, {failed} depth fails, flags {flags:#x}"
    );
    check_all(results);
}

/// Another spec: a FIFO depth that is not a power of two, narrower and unequal channels (so
/// the time-multiplexed cubic2 adders sign-extend the narrower channel), a narrower depth
/// register and z key, a smaller power table without interpolation, more output guard bits.
/// Its RTL must lint clean and match its own model.
#[test]
fn another_spec_generates_rtl_that_matches_its_model() {
    let mut v: Value = serde_json::from_str(shadelsi_spec::BUILTIN_JSON).unwrap();
    v["name"] = "shadelsi-variant".into();
    v["bus"]["fifo_depth"] = 5.into();
    v["channels"]["d"] = serde_json::json!({"width": 44, "frac": 32, "signed": true});
    v["channels"]["s"] = serde_json::json!({"width": 46, "frac": 44, "signed": true});
    v["depth"] = serde_json::json!({"width": 44, "frac": 36, "signed": true, "zbuf_bits": 20});
    v["loads"] =
        serde_json::json!({"d": [32, 32, 44, 44], "s": [32, 32, 46, 46], "z": 32, "dz": 44});
    v["output"]["table_addr_bits"] = 10.into();
    v["output"]["frac"] = 5.into();
    // The nearest table entry, without the built-in spec's interpolation.
    v["output"]["table_interp_bits"] = 0.into();
    let spec = Spec::parse(&v.to_string(), "variant.json").unwrap_or_else(|e| panic!("{e}"));
    let f = build_for(spec.clone(), "variant").unwrap_or_else(|e| panic!("{e}"));
    let text = &f.rtl.files[0].text;
    for lp in [
        "D_W = 44;",
        "S_W = 46;",
        "ZW = 44;",
        "ZBUF_W = 20;",
        "TAB_IDX_W = 11;",
    ] {
        assert!(text.contains(lp), "the variant's RTL lacks `{lp}`");
    }
    let dir = root().join("variant-lint");
    let _ = std::fs::remove_dir_all(&dir);
    f.rtl.write(&dir).unwrap();
    lint(&f.rtl, &dir).unwrap_or_else(|e| panic!("{e}"));
    let mut results = Vec::new();
    for method in [Method::Gouraud, Method::KaiQuad, Method::KaiCubic] {
        let (stim, mem) = scene_case_for(&spec, "triangle", method);
        for sim in [Sim::Verilator, Sim::Icarus] {
            let name = format!("variant-triangle-{method}");
            results.push(
                cosim_with(&f, &name, &stim, mem, None, sim)
                    .map(|n| format!("{sim:?} {name}: identical, {n} clocks")),
            );
        }
    }
    let (stim, mem) = scene_case_for(&spec, "matte", Method::KaiCubic);
    results.push(
        cosim_with(
            &f,
            "variant-matte-kai-cubic",
            &stim,
            mem,
            None,
            Sim::Verilator,
        )
        .map(|n| format!("Verilator variant-matte-kai-cubic: identical, {n} clocks")),
    );
    let stim = random_stimulus(&spec, 7, 300);
    for sim in [Sim::Verilator, Sim::Icarus] {
        results.push(
            cosim_with(&f, "variant-random", &stim, (24, 12), None, sim)
                .map(|n| format!("{sim:?} variant random stream: identical, {n} clocks")),
        );
    }
    check_all(results);
}

/// The second spec (hw-spec/shadelsi-2.json: a 64-bit bus with dense packing, a deeper span
/// queue): its RTL lints clean and matches its own model under both simulators, on built-in
/// scenes for three modes' methods and on random streams (garbage, truncation, errors).
#[test]
fn the_second_spec_generates_rtl_that_matches_its_model() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("hw-spec/shadelsi-2.json");
    let spec = Spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(spec.bus.packing, shadelsi_spec::Packing::Dense);
    let f = build_for(spec.clone(), "second").unwrap_or_else(|e| panic!("{e}"));
    let dir = root().join("second-lint");
    let _ = std::fs::remove_dir_all(&dir);
    f.rtl.write(&dir).unwrap();
    lint(&f.rtl, &dir).unwrap_or_else(|e| panic!("{e}"));
    let mut results = Vec::new();
    for method in Method::ALL {
        for scene in ["triangle", "two-materials"] {
            let (stim, mem) = scene_case_for(&spec, scene, method);
            for sim in [Sim::Verilator, Sim::Icarus] {
                let name = format!("second-{scene}-{method}");
                results.push(
                    cosim_with(&f, &name, &stim, mem, None, sim)
                        .map(|n| format!("{sim:?} {name}: identical, {n} clocks")),
                );
            }
        }
    }
    for seed in [3, 8] {
        let stim = random_stimulus(&spec, seed, 300);
        for sim in [Sim::Verilator, Sim::Icarus] {
            results.push(
                cosim_with(
                    &f,
                    &format!("second-random-{seed}"),
                    &stim,
                    (24, 12),
                    None,
                    sim,
                )
                .map(|n| format!("{sim:?} second random stream {seed}: identical, {n} clocks")),
            );
        }
    }
    check_all(results);
}
