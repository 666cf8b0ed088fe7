//! Stage 2, the output stage: the diffuse tap, the table address, the power table (written by
//! TABLE and TABLE_PAIR, with its pointer), the rounded and saturated pixel and the z key; and
//! `shadelsi_table`, the power-table RAM. The model's counterpart is
//! `crates/hw/src/output.rs`.

use super::{header, lit, zext};
use crate::params::Params;
use std::fmt::Write;

/// The output stage, the table's write port and the stage-3 input register.
pub(super) fn stage(w: &mut String, p: &Params) {
    let tsh_entry = if p.table_shift > 0 {
        "{spec_v, {TAB_SHIFT{1'b0}}}".to_string()
    } else {
        "spec_v".to_string()
    };
    let entry_w = p.tab_e_w + p.table_shift;
    let (tab_addr, tab_entry) = table_address(p);
    writeln!(
        w,
        "
  // ---------------------------------------------------------------------------------------
  // Stage 2: output stage. Diffuse tap max(0, d) at output.frac fraction bits, saturated;
  // table address round(clamp(s, 0, 1) * 2^table_addr_bits); ambient + tap + entry, rounded
  // half up and saturated to the pixel; z to the z-buffer key.
  wire signed [D_W-1:0] fd_shr = $signed(s2_fd) >>> FD_SHIFT;
  wire [TAP_W-1:0] tap = fd_shr[D_W-1] ? {{TAP_W{{1'b0}}}} :
                         (fd_shr > TAP_MAX_D) ? TAP_MAX : fd_shr[TAP_W-1:0];
  wire signed [S_W-1:0] fs_shr = $signed(s2_fs) >>> FS_SHIFT;
  wire signed [S_W:0] fs_x = {{fs_shr[S_W-1], fs_shr}};
  wire signed [S_W:0] fs_r = (fs_x + ONE_SX) >>> 1;
{tab_addr}
  wire [TAB_E_W-1:0] tab_q;
  wire [TAB_E_W-1:0] tab_q1;
  // TABLE writes one entry at its address and points tptr past it; TABLE_PAIR writes its two
  // entries at tptr and tptr + 1 (one in each bank of the table) and advances tptr by 2.
  wire [TAB_IDX_W-1:0] tab_waddr = fifo_q[TAB_E_W+TAB_IDX_W-1:TAB_E_W];
  wire tab_ok = tab_waddr < TAB_LEN;
  wire pair_ok = tptr < TAB_MAX;
  wire [TAB_IDX_W-1:0] tab_a = hdr_table ? tab_waddr : tptr;
  wire tab_we0 = (hdr_table & tab_ok) | (hdr_table_pair & pair_ok);
  wire tab_we1 = hdr_table_pair & pair_ok;
  always @(posedge clk) begin
    if (rst) tptr <= {{TAB_IDX_W{{1'b0}}}};
    else if (hdr_table) tptr <= tab_waddr + {one_t};
    else if (hdr_table_pair) tptr <= tptr + {two_t};
  end
  shadelsi_table u_table (
    .clk(clk),
    .we0(tab_we0),
    .we1(tab_we1),
    .waddr(tab_a),
    .wdata0(fifo_q[TAB_E_W-1:0]),
    .wdata1(fifo_q[2*TAB_E_W-1:TAB_E_W]),
    .raddr(tab_idx),
    .rdata(tab_q),
    .rdata1(tab_q1)
  );
{tab_entry}
  wire use_spec = s2_valid & s2_spec;
  wire [TAB_E_W-1:0] spec_v = s2_spec ? tab_e : {{TAB_E_W{{1'b0}}}};
  wire [SUM_W-1:0] o_sum = {} + {} + {};
  wire [SUM_W-1:0] o_rnd = (o_sum + HALF) >> OFRAC;
  wire [PIX_W-1:0] pix = (o_rnd > PIX_MAX_S) ? PIX_MAX : o_rnd[PIX_W-1:0];
  wire signed [ZW-1:0] z_shr = $signed(s2_z) >>> Z_SHIFT;
  wire [ZBUF_W-1:0] zq = z_shr[ZW-1] ? {{ZBUF_W{{1'b0}}}} :
                         (z_shr > ZQ_MAX_Z) ? ZQ_MAX : z_shr[ZBUF_W-1:0];
  wire [TAB_IDX_W-1:0] o_idx = use_spec ? tab_idx : {{TAB_IDX_W{{1'b0}}}};
  wire [TAB_E_W-1:0] o_spec = use_spec ? tab_e : {{TAB_E_W{{1'b0}}}};
  wire [PIX_W-1:0] o_pix = s2_valid ? pix : {{PIX_W{{1'b0}}}};

  always @(posedge clk) begin
    if (rst) begin
      s3_valid <= 1'b0;
      s3_x <= {{COORD_W{{1'b0}}}};
      s3_y <= {{COORD_W{{1'b0}}}};
      s3_zq <= {{ZBUF_W{{1'b0}}}};
      s3_pix <= {{PIX_W{{1'b0}}}};
    end else if (s2_valid) begin
      s3_valid <= 1'b1;
      s3_x <= s2_x;
      s3_y <= s2_y;
      s3_zq <= zq;
      s3_pix <= pix;
    end else begin
      s3_valid <= 1'b0;
    end
  end",
        zext("s2_amb", p.amb_w, "AMB_W", p.sum_w, "SUM_W"),
        zext("tap", p.tap_w, "TAP_W", p.sum_w, "SUM_W"),
        if p.sum_w > entry_w {
            if p.table_shift > 0 {
                format!("{{{{(SUM_W-TAB_E_W-TAB_SHIFT){{1'b0}}}}, {tsh_entry}}}")
            } else {
                zext(&tsh_entry, entry_w, "TAB_E_W", p.sum_w, "SUM_W")
            }
        } else {
            tsh_entry.clone()
        },
        one_t = lit(p.tab_idx_w, 1),
        two_t = lit(p.tab_idx_w, 2),
        tab_addr = tab_addr,
        tab_entry = tab_entry,
    )
    .unwrap();
}

/// The table address at INTERP fraction bits below the index, clamped; with INTERP > 0 the
/// entry is interpolated linearly toward the next one (`table_lookup` in the model).
/// Returns (the address wires, the entry wire `tab_e`).
fn table_address(p: &Params) -> (&'static str, &'static str) {
    if p.interp == 0 {
        (
            "  wire [TAB_IDX_W-1:0] tab_idx = fs_r[S_W] ? {TAB_IDX_W{1'b0}} :
                                 (fs_r > TAB_MAX_SX) ? TAB_MAX : fs_r[TAB_IDX_W-1:0];",
            "  wire [TAB_E_W-1:0] tab_e = tab_q;
  wire _unused_tab_q1 = &{1'b0, tab_q1, 1'b0}; // the next entry: no interpolation",
        )
    } else {
        (
            "  wire [TAB_IDX_W+INTERP-1:0] tab_addr = fs_r[S_W] ? {(TAB_IDX_W+INTERP){1'b0}} :
                                 (fs_r > TAB_MAX_SX) ? TAB_AMAX : fs_r[TAB_IDX_W+INTERP-1:0];
  wire [TAB_IDX_W-1:0] tab_idx = tab_addr[TAB_IDX_W+INTERP-1:INTERP];
  wire [INTERP-1:0] tab_w = tab_addr[INTERP-1:0];",
            "  // e_i + round_half_up((e_(i+1) - e_i) w / 2^INTERP); the sum is back in 0..2^TAB_E_W.
  wire signed [TAB_E_W+1:0] tab_dif = $signed({2'b00, tab_q1}) - $signed({2'b00, tab_q});
  wire signed [TAB_E_W+INTERP+2:0] tab_prod = tab_dif * $signed({1'b0, tab_w});
  wire signed [TAB_E_W+INTERP+2:0] tab_rnd = (tab_prod + TAB_HALF) >>> INTERP;
  wire [TAB_E_W-1:0] tab_e = (tab_w == {INTERP{1'b0}}) ? tab_q : tab_q + tab_rnd[TAB_E_W-1:0];
  wire _unused_tab_rnd = &{1'b0, tab_rnd, 1'b0}; // its top bits are the sign of the step",
        )
    }
}

/// The power-table RAM.
pub fn table(p: &Params) -> String {
    let mut s = header(
        p,
        "shadelsi_table: the power-table RAM (2^table_addr_bits + 1 entries in even and odd banks),\n// written by TABLE (one entry, we0) and TABLE_PAIR (two, we0 and we1), read asynchronously by\n// the output stage.",
    );
    writeln!(
        s,
        "`default_nettype none
module shadelsi_table (
  clk,
  we0,
  we1,
  waddr,
  wdata0,
  wdata1,
  raddr,
  rdata,
  rdata1
);
  localparam integer AW = {}; // output.table_addr_bits + 1
  localparam integer EW = {}; // entry: pixel_bits + table_frac
  localparam integer LEN = {}; // entries
  input wire clk;
  input wire we0;
  input wire we1;
  input wire [AW-1:0] waddr;
  input wire [EW-1:0] wdata0;
  input wire [EW-1:0] wdata1;
  input wire [AW-1:0] raddr;
  output wire [EW-1:0] rdata;
  output wire [EW-1:0] rdata1;

  // Two banks, even and odd addresses (2^(AW-2) + 1 and 2^(AW-2) entries), each with one
  // write port: entry 0 goes to waddr and entry 1 to waddr + 1, so the two are in different
  // banks. Even bank: entry 0 at waddr / 2 when waddr is even, else entry 1 at (waddr + 1) / 2;
  // odd bank: the other entry, at waddr / 2 either way.
  localparam integer LEN_E = (LEN + 1) / 2;
  localparam integer LEN_O = LEN / 2;
  reg [EW-1:0] mem_e [0:LEN_E-1];
  reg [EW-1:0] mem_o [0:LEN_O-1];
  wire odd = waddr[0];
  wire we_e = odd ? we1 : we0;
  wire we_o = odd ? we0 : we1;
  wire [AW-2:0] wa_e = waddr[AW-1:1] + {{{{(AW-2){{1'b0}}}}, odd}};
  wire [AW-3:0] wa_o = waddr[AW-2:1];
  wire [EW-1:0] wd_e = odd ? wdata1 : wdata0;
  wire [EW-1:0] wd_o = odd ? wdata0 : wdata1;
  always @(posedge clk) begin
    if (we_e) mem_e[wa_e] <= wd_e;
    if (we_o) mem_o[wa_o] <= wd_o;
  end
  // Reads: the entry at raddr (rdata) and the next one (rdata1, for the interpolation), one
  // from each bank: the even entry at or after raddr and the odd entry at raddr / 2. At the
  // last address the odd read wraps to 0 and is unused (its weight is 0).
  wire [AW-2:0] ra_e = raddr[AW-1:1] + {{{{(AW-2){{1'b0}}}}, raddr[0]}};
  wire [AW-3:0] ra_o = raddr[AW-2:1];
  wire [EW-1:0] q_e = mem_e[ra_e];
  wire [EW-1:0] q_o = mem_o[ra_o];
  assign rdata = raddr[0] ? q_o : q_e;
  assign rdata1 = raddr[0] ? q_e : q_o;
`ifndef SYNTHESIS
  // Simulation only: the table starts at zero, as the model's.
  integer i;
  initial begin
    for (i = 0; i < LEN_E; i = i + 1) mem_e[i] = {{EW{{1'b0}}}};
    for (i = 0; i < LEN_O; i = i + 1) mem_o[i] = {{EW{{1'b0}}}};
  end
`endif
endmodule
`default_nettype wire",
        p.tab_idx_w, p.tab_e_w, p.tab_len
    )
    .unwrap();
    s
}
