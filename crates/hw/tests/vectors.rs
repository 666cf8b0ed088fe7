//! Single-step vectors: a state reached by a prefix of commands, one command, the state after
//! it and the clocks it took. The JSON files in tests/vectors/ are the expected results; they
//! are meant to drive an RTL simulation of the same block too (see hw-spec/README.md).
//!
//! A missing or different vector fails. To (re)write them from the model, run with
//! `SHADELSI_BLESS=1` and review the diff.

mod common;
use common::{loadable, loadable_dz, loadable_z, Enc};
use serde_json::{json, Map, Value};
use shadelsi_hw::{BusIn, Chip, Probe};
use shadelsi_spec::Spec;
use std::path::PathBuf;

const IDLE: BusIn = BusIn {
    valid: false,
    data: 0,
    eos: false,
};

/// Feed words one per clock as accepted, then clock until quiescent. Returns clocks taken and
/// the frame-buffer writes seen (clock, x, y, pix).
struct Writes {
    idx: [usize; 5],
    out: Vec<Value>,
}
impl Probe for Writes {
    fn clock(&mut self, clock: u64, s: &[u64]) {
        let [v, x, y, p, pass] = self.idx;
        if s[v] == 1 && s[pass] == 1 {
            self.out.push(json!([clock, s[x], s[y], s[p]]));
        }
    }
}

fn feed(chip: &mut Chip, words: &[u64], writes: &mut Vec<Value>) -> u64 {
    let sig = |n: &str| chip.signals().iter().position(|s| s.name == n).unwrap();
    let mut probe = Writes {
        idx: [
            sig("wr.valid"),
            sig("wr.x"),
            sig("wr.y"),
            sig("wr.pix"),
            sig("wr.pass"),
        ],
        out: Vec::new(),
    };
    let start = chip.counters().clocks;
    let mut i = 0;
    loop {
        if i == words.len() && chip.quiescent() {
            break;
        }
        assert!(
            chip.counters().clocks - start < 100_000,
            "vector does not drain"
        );
        let bus = words.get(i).map_or(IDLE, |&data| BusIn {
            valid: true,
            data,
            eos: false,
        });
        if chip.step_probed(bus, &mut probe) {
            i += 1;
        }
    }
    writes.extend(probe.out);
    chip.counters().clocks - start
}

fn state(chip: &Chip) -> Value {
    let snap = chip.snapshot();
    let mut m = Map::new();
    for (s, v) in chip.signals().iter().zip(snap) {
        m.insert(s.name.clone(), json!(v));
    }
    Value::Object(m)
}

fn hex(words: &[u64]) -> Vec<String> {
    words.iter().map(|w| format!("{w:08x}")).collect()
}

struct Case {
    name: String,
    prefix: Vec<u64>,
    command: Vec<u64>,
    mem: (u32, u32),
}

fn cases(spec: &Spec) -> Vec<Case> {
    let mut out = Vec::new();
    for mname in ["linear", "quad1", "quad2", "cubic1", "cubic2"] {
        let mode = spec.mode_by_name(mname).unwrap();
        let regs = loadable(
            spec,
            [40.0, 2.5, -0.125, 0.003, 0.9, 0.004, -0.0002, 0.00001],
        );
        let mut p = Enc::new(spec);
        p.frame(16, 2).ambient(0x40).mode(mode.code);
        // A few table entries around the addresses the span's s values reach (N.H ~ 0.9).
        let t = 1u32 << spec.output.table_addr_bits;
        for i in (t * 9 / 10 - 8)..(t * 9 / 10 + 40) {
            p.table(i, i % 4000);
        }
        p.tri(&mode, loadable_dz(spec, 0.01), &regs);
        let mut c = Enc::new(spec);
        c.span(&mode, 3, 1, 6, loadable_z(spec, 0.5), &regs);
        out.push(Case {
            name: format!("span_{mname}"),
            prefix: p.words.clone(),
            command: c.words,
            mem: (16, 2),
        });
        // A SPAN_NEXT after the SPAN: the row below, x and count from its header.
        let mut c = Enc::new(spec);
        c.span_next(&mode, 5, 4, loadable_z(spec, 0.25), &regs);
        let mut pre = p.words.clone();
        Enc::new(spec)
            .span(&mode, 3, 0, 6, loadable_z(spec, 0.5), &regs)
            .words
            .iter()
            .for_each(|w| pre.push(*w));
        out.push(Case {
            name: format!("span_next_{mname}"),
            prefix: pre,
            command: c.words,
            mem: (16, 2),
        });
        let mut c = Enc::new(spec);
        c.tri(&mode, loadable_dz(spec, -0.01), &regs);
        out.push(Case {
            name: format!("tri_{mname}"),
            prefix: p.words,
            command: c.words,
            mem: (16, 2),
        });
    }
    let mut c = Enc::new(spec);
    c.raw(0xE << (spec.bus.width - spec.bus.opcode_bits));
    out.push(Case {
        name: "unknown_opcode".into(),
        prefix: vec![],
        command: c.words,
        mem: (4, 1),
    });
    let mut c = Enc::new(spec);
    c.mode(7);
    out.push(Case {
        name: "unknown_mode".into(),
        prefix: vec![],
        command: c.words,
        mem: (4, 1),
    });
    let mut c = Enc::new(spec);
    c.ambient(0xABC);
    out.push(Case {
        name: "ambient".into(),
        prefix: vec![],
        command: c.words,
        mem: (4, 1),
    });
    // TABLE sets the table pointer; TABLE_PAIR writes at it and moves it by 2, or, past the
    // table's end, flags `addr`.
    let len = spec.output.table_len() as u32;
    for (name, at) in [("table_pair", 9), ("table_pair_past_end", len - 2)] {
        let mut p = Enc::new(spec);
        p.table(at, 0x123);
        let mut c = Enc::new(spec);
        c.table_pair(0x456, 0x789);
        out.push(Case {
            name: name.into(),
            prefix: p.words,
            command: c.words,
            mem: (4, 1),
        });
    }
    let mut c = Enc::new(spec);
    c.table(len, 0x321);
    out.push(Case {
        name: "table_past_end".into(),
        prefix: vec![],
        command: c.words,
        mem: (4, 1),
    });
    let mut c = Enc::new(spec);
    c.frame(3, 1);
    out.push(Case {
        name: "frame".into(),
        prefix: vec![],
        command: c.words,
        mem: (4, 1),
    });
    out
}

#[test]
fn single_step_vectors() {
    let spec = Spec::builtin();
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/vectors");
    let bless = std::env::var_os("SHADELSI_BLESS").is_some_and(|v| v == "1");
    let mut failures = Vec::new();
    for case in cases(&spec) {
        let mut chip = Chip::new(&spec, case.mem.0, case.mem.1);
        let mut ignore = Vec::new();
        feed(&mut chip, &case.prefix, &mut ignore);
        let before = state(&chip);
        let mut writes = Vec::new();
        let clocks = feed(&mut chip, &case.command, &mut writes);
        let after = state(&chip);
        let got = json!({
            "name": case.name,
            "spec": spec.name,
            "memory": [case.mem.0, case.mem.1],
            "prefix": hex(&case.prefix),
            "before": before,
            "command": hex(&case.command),
            "clocks": clocks,
            "after": after,
            "writes": writes,
        });
        let path = dir.join(format!("{}.json", case.name));
        if bless {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
            continue;
        }
        let want: Value = match std::fs::read_to_string(&path) {
            Ok(t) => serde_json::from_str(&t).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
            Err(e) => {
                failures.push(format!(
                    "{}: missing ({e}); bless with SHADELSI_BLESS=1",
                    path.display()
                ));
                continue;
            }
        };
        if want != got {
            let mut what = String::new();
            for key in ["clocks", "writes", "before", "after"] {
                if want[key] != got[key] {
                    if let (Some(a), Some(b)) = (want[key].as_object(), got[key].as_object()) {
                        for (k, v) in a {
                            if b.get(k) != Some(v) {
                                what += &format!(
                                    " {key}.{k}: expected {v}, got {}",
                                    b.get(k).unwrap_or(&Value::Null)
                                );
                            }
                        }
                    } else {
                        what += &format!(" {key}: expected {}, got {}", want[key], got[key]);
                    }
                }
            }
            failures.push(format!("{}:{what}", case.name));
        }
    }
    assert!(
        failures.is_empty(),
        "vectors differ:\n{}",
        failures.join("\n")
    );
}
