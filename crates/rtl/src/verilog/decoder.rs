//! The decoder: header decode (opcode, stalls), the mode's command lengths, the command
//! schedules (which data word loads which register), the assembly register (`acc*`: the
//! earlier words of a multi-word value) and the pending bank it writes. The model's
//! counterpart is `crates/hw/src/decoder.rs`.

use super::{chan_w, key_w, kind_w, lit, reg_chan, targets};
use crate::params::{reg_ident, Field, Params, Target};
use shadelsi_hw::NREGS;
use std::fmt::Write;

/// One word per clock from the FIFO: the opcode's decode and its stalls.
pub(super) fn header_decode(w: &mut String, p: &Params) {
    writeln!(
        w,
        "
  // ---------------------------------------------------------------------------------------
  // Decoder: one word per clock from the FIFO. The last word of a SPAN stalls while the span
  // queue is full; a TABLE, TABLE_PAIR or FRAME header stalls until the pipeline drains.
  wire fifo_ne = fifo_level != {{LEVEL_W{{1'b0}}}};
  wire dec_idle = dec_left == {{LEFT_W{{1'b0}}}};
  wire q_empty = q_len == {{SQ_W{{1'b0}}}};
  wire q_full = q_len == {};
  wire drained = ~act_active & q_empty & ~s2_valid & ~s3_valid;
  wire [OP_W-1:0] op = fifo_q[BUS_W-1:BUS_W-OP_W];
  reg hdr_stall;
  reg hdr_bad_op;
  always @* begin
    hdr_stall = 1'b0;
    hdr_bad_op = 1'b0;
    case (op)
      OPC_SPAN, OPC_SPAN_NEXT, OPC_TRI, OPC_MODE, OPC_AMBIENT: hdr_stall = 1'b0;
      OPC_TABLE, OPC_TABLE_PAIR, OPC_FRAME: hdr_stall = ~drained;
      OPC_NOP: hdr_stall = 1'b0;
      default: hdr_bad_op = 1'b1;
    endcase
  end
  wire do_hdr = fifo_ne & dec_idle & ~hdr_stall;
  wire do_data; // a data word is taken (after the command schedules, below)
  assign dec_pop = do_hdr | do_data;
  wire hdr_span = do_hdr & (op == OPC_SPAN);
  // SPAN_NEXT: x and count in the header, y one below the last SPAN's; its schedule is the
  // SPAN schedule without the count word.
  wire hdr_span_next = do_hdr & (op == OPC_SPAN_NEXT);
  wire hdr_tri = do_hdr & (op == OPC_TRI);
  wire hdr_mode = do_hdr & (op == OPC_MODE);
  wire hdr_ambient = do_hdr & (op == OPC_AMBIENT);
  wire hdr_table = do_hdr & (op == OPC_TABLE);
  wire hdr_table_pair = do_hdr & (op == OPC_TABLE_PAIR);
  wire hdr_frame = do_hdr & (op == OPC_FRAME);
  // End of stream inside a command: the partial command is dropped.
  wire trunc = ~fifo_ne & in_eos & eos_seen & ~dec_idle;",
        lit(p.sq_w, u64::from(p.sq))
    )
    .unwrap();
}

/// Which mode codes are defined, and each mode's SPAN and TRI lengths.
pub(super) fn mode_lengths(w: &mut String, p: &Params) {
    writeln!(
        w,
        "
  // Mode table (generated from the spec's modes): defined codes and command lengths.
  wire [MODE_W-1:0] hdr_code = fifo_q[MODE_W-1:0];
  reg hdr_code_ok;
  always @* begin
    case (hdr_code)"
    )
    .unwrap();
    let codes: Vec<String> = p
        .modes
        .iter()
        .map(|m| lit(p.mode_w, m.code.into()))
        .collect();
    writeln!(
        w,
        "      {}: hdr_code_ok = 1'b1;\n      default: hdr_code_ok = 1'b0;\n    endcase\n  end",
        codes.join(", ")
    )
    .unwrap();
    if !p.dense.is_empty() {
        return dense_lengths(w, p);
    }
    writeln!(
        w,
        "  reg [LEFT_W-1:0] span_len;
  reg [LEFT_W-1:0] tri_len;
  always @* begin
    span_len = {{LEFT_W{{1'b0}}}};
    tri_len = {{LEFT_W{{1'b0}}}};
    case (pend_mode)"
    )
    .unwrap();
    for m in &p.modes {
        let sl = p.span_sched.iter().find(|x| x.0 == m.code).unwrap().1.len();
        let tl = p.tri_sched.iter().find(|x| x.0 == m.code).unwrap().1.len();
        writeln!(
            w,
            "      {}: begin span_len = {}; tri_len = {}; end // {}",
            lit(p.mode_w, m.code.into()),
            lit(p.left_w, sl as u64),
            lit(p.left_w, tl as u64),
            m.name
        )
        .unwrap();
    }
    writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
}

/// Dense packing: each mode's SPAN, SPAN_NEXT and TRI lengths in data words.
fn dense_lengths(w: &mut String, p: &Params) {
    writeln!(
        w,
        "  reg [LEFT_W-1:0] span_len;
  reg [LEFT_W-1:0] span_next_len;
  reg [LEFT_W-1:0] tri_len;
  always @* begin
    span_len = {{LEFT_W{{1'b0}}}};
    span_next_len = {{LEFT_W{{1'b0}}}};
    tri_len = {{LEFT_W{{1'b0}}}};
    case (pend_mode)"
    )
    .unwrap();
    let len = |code: u32, kind: u32| {
        let c = p.dense.iter().find(|c| c.code == code && c.kind == kind);
        lit(p.left_w, u64::from(c.unwrap().words))
    };
    for m in &p.modes {
        writeln!(
            w,
            "      {}: begin span_len = {}; span_next_len = {}; tri_len = {}; end // {}",
            lit(p.mode_w, m.code.into()),
            len(m.code, 0),
            len(m.code, 2),
            len(m.code, 1),
            m.name
        )
        .unwrap();
    }
    writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
}

/// The schedule key of data word `i` of `n` of a command of `kind` in mode `code`.
fn sched_key(p: &Params, kind: u32, code: u32, i: usize, n: usize) -> u64 {
    (u64::from(kind) << (p.mode_w + p.left_w)) | (u64::from(code) << p.left_w) | (n - i) as u64
}

/// Dense packing: per data word, the command-buffer word it is kept in, or (the last) the
/// values it loads with the buffer.
fn dense_schedules(w: &mut String, p: &Params) {
    let targets = targets();
    let key_w = key_w(p);
    writeln!(
        w,
        "
  // Command schedules (dense packing, generated from each mode's dense layouts): for each
  // data word, keyed by {{kind, mode, words left}}, the command-buffer word that keeps it, or
  // for the last word every value the command loads.
  wire [KEY_W-1:0] dec_key = {{dec_kind, pend_mode, dec_left}};"
    )
    .unwrap();
    for k in 1..p.cbuf_slots {
        writeln!(w, "  reg f_cb{k};").unwrap();
    }
    let used: Vec<Target> = targets.into_iter().filter(|t| p.loaded(*t)).collect();
    for t in &used {
        writeln!(w, "  reg f_{};", t.ident()).unwrap();
    }
    writeln!(w, "  reg f_span_end;\n  always @* begin").unwrap();
    for k in 1..p.cbuf_slots {
        writeln!(w, "    f_cb{k} = 1'b0;").unwrap();
    }
    for t in &used {
        writeln!(w, "    f_{} = 1'b0;", t.ident()).unwrap();
    }
    writeln!(w, "    f_span_end = 1'b0;\n    case (dec_key)").unwrap();
    for c in &p.dense {
        let n = c.words as usize;
        let mname = &p.modes.iter().find(|m| m.code == c.code).unwrap().name;
        let cname = ["SPAN", "TRI", "SPAN_NEXT"][c.kind as usize];
        for i in 0..n {
            let key = lit(key_w, sched_key(p, c.kind, c.code, i, n));
            let act = if i + 1 < n {
                format!("f_cb{} = 1'b1;", i + 1)
            } else {
                let mut a: Vec<String> = c
                    .values
                    .iter()
                    .map(|(t, _)| format!("f_{} = 1'b1;", t.ident()))
                    .collect();
                if c.kind != 1 {
                    a.push("f_span_end = 1'b1;".into());
                }
                a.join(" ")
            };
            writeln!(
                w,
                "      {key}: begin {act} end // {cname} {mname}: data word {} of {n}",
                i + 1
            )
            .unwrap();
        }
    }
    writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
    writeln!(
        w,
        "  // A data word is taken unless it is a SPAN's last and the span queue is full.
  assign do_data = fifo_ne & ~dec_idle & ~(f_span_end & q_full);"
    )
    .unwrap();
}

/// Dense packing: the value each target loads, by {kind, mode}: slices of the command buffer
/// and of the last word (`fifo_q`), high piece first, over the zero bits below the carried ones.
fn dense_values(w: &mut String, p: &Params) {
    let kw = kind_w(p);
    writeln!(
        w,
        "
  // A value's carried bits are the top bits of its register; the bits below load as zero.
  wire [{}:0] dense_key = {{dec_kind, pend_mode}};",
        kw + p.mode_w - 1
    )
    .unwrap();
    for t in targets().into_iter().filter(|t| p.loaded(*t)) {
        let id = t.ident();
        let wn = match t {
            Target::Count => "COUNT_W".to_string(),
            Target::Z | Target::Dz => "ZW".to_string(),
            Target::Reg(i) => chan_w(reg_chan(i)).to_string(),
        };
        writeln!(
            w,
            "  reg [{wn}-1:0] ld_{id};\n  always @* begin\n    ld_{id} = {{{wn}{{1'b0}}}};\n    case (dense_key)"
        )
        .unwrap();
        let shift = if t == Target::Count {
            0
        } else {
            p.load(t).shift
        };
        for c in &p.dense {
            let Some((_, pieces)) = c.values.iter().find(|(x, _)| *x == t) else {
                continue;
            };
            let mut parts: Vec<String> = pieces
                .iter()
                .rev()
                .map(|&(word, lo, n)| {
                    let src = if word == c.words {
                        "fifo_q".to_string()
                    } else {
                        format!("cb{word}")
                    };
                    format!("{src}[{}:{lo}]", lo + n - 1)
                })
                .collect();
            if shift > 0 {
                parts.push(format!("{{LS_{}{{1'b0}}}}", id.to_uppercase()));
            }
            let key = (u64::from(c.kind) << p.mode_w) | u64::from(c.code);
            writeln!(
                w,
                "      {}: ld_{id} = {{{}}};",
                lit(kw + p.mode_w, key),
                parts.join(", ")
            )
            .unwrap();
        }
        writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
    }
}

/// The command schedules: per data word, the accumulator slot or the register it loads.
pub(super) fn schedules(w: &mut String, p: &Params) {
    if !p.dense.is_empty() {
        return dense_schedules(w, p);
    }
    let targets = targets();
    let used = |t: Target| p.loaded(t);
    let key_w = key_w(p);
    writeln!(
        w,
        "
  // Command schedules (generated from each mode's span_regs and tri_regs): for each data
  // word, keyed by {{kind, mode, words left}}, the accumulator slot or the register it loads.
  wire [KEY_W-1:0] dec_key = {{dec_kind, pend_mode, dec_left}};"
    )
    .unwrap();
    for k in 0..p.acc_slots {
        writeln!(w, "  reg f_acc{k};").unwrap();
    }
    for t in &targets {
        if used(*t) {
            writeln!(w, "  reg f_{};", t.ident()).unwrap();
        }
    }
    writeln!(w, "  reg f_span_end;\n  always @* begin").unwrap();
    for k in 0..p.acc_slots {
        writeln!(w, "    f_acc{k} = 1'b0;").unwrap();
    }
    for t in &targets {
        if used(*t) {
            writeln!(w, "    f_{} = 1'b0;", t.ident()).unwrap();
        }
    }
    writeln!(w, "    f_span_end = 1'b0;\n    case (dec_key)").unwrap();
    let sched_cases = |w: &mut String, kind: u64, name: &str, sched: &[(u32, Vec<Field>)]| {
        for (code, fields) in sched {
            let mname = &p.modes.iter().find(|m| m.code == *code).unwrap().name;
            let n = fields.len();
            for (i, f) in fields.iter().enumerate() {
                let left = (n - i) as u64;
                let key = (kind << (p.mode_w + p.left_w)) | (u64::from(*code) << p.left_w) | left;
                let mut act = if f.last {
                    format!("f_{} = 1'b1;", f.target.ident())
                } else {
                    format!("f_acc{} = 1'b1;", f.word)
                };
                if kind == 0 && i + 1 == n {
                    act += " f_span_end = 1'b1;";
                }
                writeln!(
                    w,
                    "      {}: begin {act} end // {name} {mname}: word {} of {}",
                    lit(key_w, key),
                    f.word + 1,
                    f.target.label()
                )
                .unwrap();
            }
        }
    };
    sched_cases(w, 0, "SPAN", &p.span_sched);
    sched_cases(w, 1, "TRI", &p.tri_sched);
    writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
    writeln!(
        w,
        "  // A data word is taken unless it is a SPAN's last and the span queue is full.
  assign do_data = fifo_ne & ~dec_idle & ~(f_span_end & q_full);"
    )
    .unwrap();
}

/// The value each loaded register takes: the last word's bits over the accumulator's.
pub(super) fn load_values(w: &mut String, p: &Params) {
    if !p.dense.is_empty() {
        return dense_values(w, p);
    }
    let targets = targets();
    let used = |t: Target| p.loaded(t);
    writeln!(
        w,
        "
  // A value's carried bits are the top bits of its register; the bits below load as zero.
  // The last word holds the top bits, earlier words wait in the accumulator."
    )
    .unwrap();
    for t in &targets {
        if !used(*t) {
            continue;
        }
        let l = p.load(*t);
        let up = t.ident().to_uppercase();
        let mut parts = vec![format!("fifo_q[LH_{up}-1:0]")];
        for k in (0..l.words - 1).rev() {
            parts.push(format!("acc{k}"));
        }
        if l.shift > 0 {
            parts.push(format!("{{LS_{up}{{1'b0}}}}"));
        }
        let wn = match t {
            Target::Count => "COUNT_W".to_string(),
            Target::Z | Target::Dz => "ZW".to_string(),
            Target::Reg(i) => chan_w(reg_chan(*i)).to_string(),
        };
        let e = if parts.len() == 1 {
            parts.remove(0)
        } else {
            format!("{{{}}}", parts.join(", "))
        };
        writeln!(w, "  wire [{wn}-1:0] ld_{} = {e};", t.ident()).unwrap();
    }
}

/// The words-left counter, the command kind and the assembly register.
pub(super) fn registers(w: &mut String, p: &Params) {
    writeln!(
        w,
        "
  always @(posedge clk) begin
    if (rst) begin
      dec_left <= {{LEFT_W{{1'b0}}}};
      dec_kind <= {}0;",
        if p.dense.is_empty() { "1'b" } else { "2'd" }
    )
    .unwrap();
    for k in 0..p.acc_slots {
        writeln!(w, "      acc{k} <= {{BUS_W{{1'b0}}}};").unwrap();
    }
    if p.cbuf_slots > 0 {
        writeln!(w, "      cb0 <= {{(BUS_W-OP_W){{1'b0}}}};").unwrap();
    }
    for k in 1..p.cbuf_slots {
        writeln!(w, "      cb{k} <= {{BUS_W{{1'b0}}}};").unwrap();
    }
    // SPAN_NEXT: word packing, the SPAN schedule without its count word; dense, its own.
    let (kw, next) = if p.dense.is_empty() {
        ("1'b", ("1'b0", "span_len - ONE_L"))
    } else {
        ("2'd", ("2'd2", "span_next_len"))
    };
    writeln!(
        w,
        "    end else begin
      if (hdr_span) begin
        dec_kind <= {kw}0;
        dec_left <= span_len;
      end else if (hdr_span_next) begin
        dec_kind <= {};
        dec_left <= {};
      end else if (hdr_tri) begin
        dec_kind <= {kw}1;
        dec_left <= tri_len;
      end else if (do_data) begin
        dec_left <= dec_left - ONE_L;
      end else if (trunc) begin
        dec_left <= {{LEFT_W{{1'b0}}}};
      end",
        next.0, next.1
    )
    .unwrap();
    for k in 0..p.acc_slots {
        writeln!(w, "      if (do_data & f_acc{k}) acc{k} <= fifo_q;").unwrap();
    }
    if p.cbuf_slots > 0 {
        writeln!(
            w,
            "      if (hdr_span | hdr_span_next | hdr_tri) cb0 <= fifo_q[BUS_W-OP_W-1:0];"
        )
        .unwrap();
    }
    for k in 1..p.cbuf_slots {
        writeln!(w, "      if (do_data & f_cb{k}) cb{k} <= fifo_q;").unwrap();
    }
    writeln!(w, "    end\n  end").unwrap();
}

/// The pending bank: the registers the decoder writes for the next span.
pub(super) fn pending_bank(w: &mut String, p: &Params) {
    let targets = targets();
    let used = |t: Target| p.loaded(t);
    writeln!(
        w,
        "
  // Pending bank: written by the decoder.
  always @(posedge clk) begin
    if (rst) begin
      pend_mode <= {{MODE_W{{1'b0}}}};
      pend_ambient <= {{AMB_W{{1'b0}}}};
      pend_x <= {{COORD_W{{1'b0}}}};
      pend_y <= {{COORD_W{{1'b0}}}};
      pend_count <= {{COUNT_W{{1'b0}}}};
      pend_z <= {{ZW{{1'b0}}}};
      pend_dz <= {{ZW{{1'b0}}}};"
    )
    .unwrap();
    for i in 0..NREGS {
        writeln!(
            w,
            "      pend_{} <= {{{}{{1'b0}}}};",
            reg_ident(i),
            chan_w(reg_chan(i))
        )
        .unwrap();
    }
    writeln!(
        w,
        "    end else begin
      if (hdr_span) begin
        pend_x <= fifo_q[COORD_W-1:0];
        pend_y <= fifo_q[2*COORD_W-1:COORD_W];
      end
      if (hdr_span_next) begin
        pend_x <= fifo_q[COORD_W-1:0];
        pend_count <= fifo_q[COORD_W+COUNT_W-1:COORD_W];
        pend_y <= pend_y + ONE_C;
      end
      if (hdr_mode & hdr_code_ok) pend_mode <= hdr_code;
      if (hdr_ambient) pend_ambient <= fifo_q[AMB_W-1:0];"
    )
    .unwrap();
    for t in &targets {
        if used(*t) {
            let id = t.ident();
            writeln!(w, "      if (do_data & f_{id}) pend_{id} <= ld_{id};").unwrap();
        }
    }
    writeln!(w, "    end\n  end").unwrap();
}
