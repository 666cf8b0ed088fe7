//! Stage 1: the adder array and the span unit. The mode table (which adder adds which
//! register in which phase) is generated from the spec's phases; the active bank steps
//! through a span and takes the next from the span queue. The model's counterpart is
//! `crates/hw/src/array.rs`.

use super::{chan_w, lit, mp_key, reg_chan};
use crate::params::{reg_ident, Params};
use shadelsi_hw::NREGS;
use std::fmt::Write;

/// Each mode's last phase and whether it adds a power-table entry; the span switch.
pub(super) fn mode_table(w: &mut String, p: &Params) {
    writeln!(
        w,
        "
  // ---------------------------------------------------------------------------------------
  // Stage 1: the four-adder array and the span unit. Mode table (generated from the spec's
  // phases): the last phase of each mode, and whether it adds a power-table entry.
  reg [PHASE_W-1:0] act_ph_last;
  reg act_spec;
  always @* begin
    act_ph_last = {{PHASE_W{{1'b0}}}};
    act_spec = 1'b0;
    case (act_mode)"
    )
    .unwrap();
    for m in &p.modes {
        writeln!(
            w,
            "      {}: begin act_ph_last = {}; act_spec = 1'b{}; end // {}",
            lit(p.mode_w, m.code.into()),
            lit(p.phase_w, (m.phases.len() - 1) as u64),
            u8::from(m.specular_table),
            m.name
        )
        .unwrap();
    }
    writeln!(
        w,
        "      default: ;
    endcase
  end
  wire act_last = act_phase == act_ph_last;
  // The span's last pixel leaves the array this clock.
  wire span_end = act_active & act_last & (act_count == ONE_N);
  // Span switch: the head of the span queue moves to the array on the edge where the array
  // frees up.
  wire do_switch = ~q_empty & (~act_active | span_end);
  assign q_pop = do_switch;
  wire [MP_W-1:0] mp_key = {{act_mode, act_phase}};"
    )
    .unwrap();
}

/// The adders: each adds the register pair its mode and phase select.
pub(super) fn adders(w: &mut String, p: &Params) {
    let mp_key = |code: u32, ph: usize| mp_key(p, code, ph);
    let sx = |reg: usize, aw: u32, aname: &str| {
        let rw = p.reg_w[reg];
        let id = format!("act_{}", reg_ident(reg));
        if aw > rw {
            let cw = chan_w(reg_chan(reg));
            format!("{{{{({aname}-{cw}){{{id}[{cw}-1]}}}}, {id}}}")
        } else {
            id
        }
    };
    for (a, aw) in p.adder_w.iter().enumerate() {
        if *aw == 0 {
            continue;
        }
        let an = format!("A{a}_W");
        writeln!(
            w,
            "  // Adder A{a}.
  reg [{an}-1:0] add{a}_a;
  reg [{an}-1:0] add{a}_b;
  always @* begin
    add{a}_a = {{{an}{{1'b0}}}};
    add{a}_b = {{{an}{{1'b0}}}};
    case (mp_key)"
        )
        .unwrap();
        for m in &p.modes {
            for (ph, ops) in m.phases.iter().enumerate() {
                if let Some((d, s)) = ops.get(a) {
                    writeln!(
                        w,
                        "      {}: begin add{a}_a = {}; add{a}_b = {}; end // {} phase {ph}: {} += {}",
                        mp_key(m.code, ph),
                        sx(d.flat(), *aw, &an),
                        sx(s.flat(), *aw, &an),
                        m.name,
                        d.name(),
                        s.name()
                    )
                    .unwrap();
                }
            }
        }
        writeln!(
            w,
            "      default: ;
    endcase
  end
  wire [{an}-1:0] add{a}_s = add{a}_a + add{a}_b; // modulo 2^width, as the model"
        )
        .unwrap();
    }
}

/// The next value of each stepped register; returns the registers some adder writes.
pub(super) fn next_values(w: &mut String, p: &Params) -> Vec<usize> {
    let mp_key = |code: u32, ph: usize| mp_key(p, code, ph);
    let mut stepped = Vec::new();
    for i in 0..NREGS {
        // (adder, keys) that write register i.
        let mut by_adder: Vec<(usize, Vec<String>)> = Vec::new();
        for m in &p.modes {
            for (ph, ops) in m.phases.iter().enumerate() {
                for (a, (d, _)) in ops.iter().enumerate() {
                    if d.flat() == i {
                        match by_adder.iter_mut().find(|x| x.0 == a) {
                            Some(x) => x.1.push(mp_key(m.code, ph)),
                            None => by_adder.push((a, vec![mp_key(m.code, ph)])),
                        }
                    }
                }
            }
        }
        if by_adder.is_empty() {
            continue;
        }
        stepped.push(i);
        let id = reg_ident(i);
        let cw = chan_w(reg_chan(i));
        writeln!(
            w,
            "  reg [{cw}-1:0] nxt_{id};
  always @* begin
    nxt_{id} = act_{id};
    case (mp_key)"
        )
        .unwrap();
        for (a, keys) in by_adder {
            writeln!(
                w,
                "      {}: nxt_{id} = add{a}_s[{cw}-1:0];",
                keys.join(", ")
            )
            .unwrap();
        }
        writeln!(w, "      default: ;\n    endcase\n  end").unwrap();
    }
    stepped
}

/// The active bank: the span unit's stepping and the span switch.
pub(super) fn active_bank(w: &mut String, stepped: &[usize]) {
    writeln!(
        w,
        "
  always @(posedge clk) begin
    if (rst) begin
      act_active <= 1'b0;
      act_phase <= {{PHASE_W{{1'b0}}}};
      act_mode <= {{MODE_W{{1'b0}}}};
      act_ambient <= {{AMB_W{{1'b0}}}};
      act_x <= {{COORD_W{{1'b0}}}};
      act_y <= {{COORD_W{{1'b0}}}};
      act_count <= {{COUNT_W{{1'b0}}}};
      act_z <= {{ZW{{1'b0}}}};
      act_dz <= {{ZW{{1'b0}}}};"
    )
    .unwrap();
    for i in 0..NREGS {
        writeln!(
            w,
            "      act_{} <= {{{}{{1'b0}}}};",
            reg_ident(i),
            chan_w(reg_chan(i))
        )
        .unwrap();
    }
    writeln!(w, "    end else begin\n      if (act_active) begin").unwrap();
    for i in stepped {
        let id = reg_ident(*i);
        writeln!(w, "        act_{id} <= nxt_{id};").unwrap();
    }
    writeln!(
        w,
        "        if (act_last) begin
          act_phase <= {{PHASE_W{{1'b0}}}};
          act_x <= act_x + ONE_C;
          act_z <= act_z + act_dz;
          act_count <= act_count - ONE_N;
          if (act_count == ONE_N) act_active <= 1'b0;
        end else begin
          act_phase <= act_phase + ONE_PH;
        end
      end
      if (do_switch) begin
        act_active <= 1'b1;
        act_phase <= {{PHASE_W{{1'b0}}}};
        act_mode <= q_mode[q_head];
        act_ambient <= q_ambient[q_head];
        act_x <= q_x[q_head];
        act_y <= q_y[q_head];
        act_count <= q_count[q_head];
        act_z <= q_z[q_head];
        act_dz <= q_dz[q_head];"
    )
    .unwrap();
    for i in 0..NREGS {
        let id = reg_ident(i);
        writeln!(w, "        act_{id} <= q_{id}[q_head];").unwrap();
    }
    writeln!(w, "      end\n    end\n  end").unwrap();
}

/// The stage-2 input register: the pixel leaves the array in the first phase.
pub(super) fn stage2_input(w: &mut String) {
    writeln!(
        w,
        "
  // Stage 2 input: the pixel leaves the array in the first phase.
  always @(posedge clk) begin
    if (rst) begin
      s2_valid <= 1'b0;
      s2_x <= {{COORD_W{{1'b0}}}};
      s2_y <= {{COORD_W{{1'b0}}}};
      s2_z <= {{ZW{{1'b0}}}};
      s2_fd <= {{D_W{{1'b0}}}};
      s2_fs <= {{S_W{{1'b0}}}};
      s2_spec <= 1'b0;
      s2_amb <= {{AMB_W{{1'b0}}}};
    end else if (act_active & (act_phase == {{PHASE_W{{1'b0}}}})) begin
      s2_valid <= 1'b1;
      s2_x <= act_x;
      s2_y <= act_y;
      s2_z <= act_z;
      s2_fd <= act_{};
      s2_fs <= act_{};
      s2_spec <= act_spec;
      s2_amb <= act_ambient;
    end else begin
      s2_valid <= 1'b0;
    end
  end",
        reg_ident(Params::f_reg(0)),
        reg_ident(Params::f_reg(1))
    )
    .unwrap();
}
