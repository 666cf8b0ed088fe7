//! The co-simulation harnesses: a C++ main for Verilator and a Verilog testbench for Icarus
//! Verilog. Both drive `shadelsi_sim` exactly as `shadelsi_hw::Driver` drives the model: one
//! command word per clock while the bus is ready, then end-of-stream until the chip is done
//! (`Chip::done()`), and write a CSV trace with the header and value conventions of the Rust
//! `CsvSink` (`clock,<names...>`, unsigned decimal, signed signals sign-extended).
//!
//! The stimulus file holds one hex word per line (as `shadelsi setup` and
//! `shadelsi cosim --dump-words` print them). A line `wait` idles the bus (not valid, no
//! end-of-stream) until the chip is quiescent, as the model's single-step vectors do between
//! their prefix and their command.
//!
//! The fixed text of each harness is a template in `crates/rtl/templates/`; the generator
//! fills its `@@key@@` placeholders (spec name, widths, the trace columns).

use crate::params::Params;
use crate::verilog::port_of;
use std::fmt::Write;

/// `template` with each `@@key@@` replaced by its value.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut s = template.to_string();
    for (k, v) in values {
        s = s.replace(&format!("@@{k}@@"), v);
    }
    debug_assert!(!s.contains("@@"), "a template placeholder was not filled");
    s
}

/// The Verilator C++ main (`sim_main.cpp`).
pub fn verilator_main(p: &Params) -> String {
    let mut rows = String::new();
    let mut header = String::from("clock");
    for s in &p.signals {
        header.push(',');
        header.push_str(&s.name);
        writeln!(
            rows,
            "      *q++ = ',';\n      q = put_val(q, static_cast<uint64_t>(top->{}), {}, {});",
            port_of(&s.name),
            s.width,
            s.signed
        )
        .unwrap();
    }
    fill(
        include_str!("../templates/sim_main.cpp"),
        &[
            ("name", &p.spec_name),
            ("version", &p.spec_version.to_string()),
            ("frame_w", &p.frame_w.to_string()),
            // Verilator holds a port of 33 to 64 bits in 64 bits.
            ("bus_t", if p.bus_w > 32 { "uint64_t" } else { "uint32_t" }),
            ("header", &header),
            ("rows", &rows),
        ],
    )
}

/// The Icarus Verilog testbench (`tb_shadelsi.v`).
pub fn iverilog_tb(p: &Params) -> String {
    let mut header = String::from("clock");
    let mut fmt = String::from("%0d");
    let mut args = vec!["clocks".to_string()];
    for s in &p.signals {
        header.push(',');
        header.push_str(&s.name);
        fmt.push_str(",%0d");
        let port = port_of(&s.name);
        args.push(if s.signed {
            format!("$signed({port})")
        } else {
            port
        });
    }
    let mut decl = String::new();
    for s in &p.signals {
        let r = if s.width == 1 {
            String::new()
        } else {
            format!("[{}:0] ", s.width - 1)
        };
        writeln!(decl, "  wire {r}{};", port_of(&s.name)).unwrap();
    }
    let conns: Vec<String> = p
        .signals
        .iter()
        .map(|s| format!("    .{0}({0})", port_of(&s.name)))
        .collect();
    fill(
        include_str!("../templates/tb_shadelsi.v"),
        &[
            ("name", &p.spec_name),
            ("version", &p.spec_version.to_string()),
            ("bw1", &(p.bus_w - 1).to_string()),
            ("fw1", &(p.frame_w - 1).to_string()),
            ("aw1", &(p.fb_aw - 1).to_string()),
            ("ew1", &(p.err_w - 1).to_string()),
            ("pw1", &(p.pix_w - 1).to_string()),
            ("decl", &decl),
            ("conns", &conns.join(",\n")),
            ("header", &header),
            ("fmt", &fmt),
            ("args", &args.join(", ")),
        ],
    )
}
