//! Stage 3, the pixel writer: the depth test and the frame-buffer port, the FRAME registers
//! and block clear; and, for simulation only, `shadelsi_fbmem` (the frame and z memory) and
//! `shadelsi_sim` (chip plus memory, the top the harnesses drive). The model's counterpart is
//! `crates/hw/src/writer.rs`.

use super::{header, port_of, range, trace_source, zext};
use crate::params::Params;
use std::fmt::Write;

/// The pixel writer and the frame registers.
pub(super) fn stage(w: &mut String, p: &Params) {
    let fbx = |e: &str| zext(e, p.frame_w, "FRAME_W", p.fb_aw, "FB_AW");
    writeln!(
        w,
        "
  // ---------------------------------------------------------------------------------------
  // Stage 3: pixel writer. Depth test (key >= stored key) and write in the same clock; a pixel
  // outside the frame raises `addr` and is dropped.
  wire [FRAME_W-1:0] s3_xw = {{1'b0, s3_x}};
  wire [FRAME_W-1:0] s3_yw = {{1'b0, s3_y}};
  wire s3_inb = (s3_xw < frame_w) & (s3_yw < frame_h);
  assign fb_addr = {} * {} + {};
  wire wr_pass = s3_valid & s3_inb & (s3_zq >= fb_zrd);
  assign fb_we = wr_pass;
  assign fb_pix = s3_pix;
  assign fb_z = s3_zq;

  // FRAME: the frame size, checked against the memory; the memory's block clear.
  wire [FRAME_W-1:0] hdr_fw = {{1'b0, fifo_q[COORD_W-1:0]}};
  wire [FRAME_W-1:0] hdr_fh = {{1'b0, fifo_q[2*COORD_W-1:COORD_W]}};
  wire frame_ok = (hdr_fw <= cfg_mem_w) & (hdr_fh <= cfg_mem_h);
  assign fb_clear = hdr_frame & frame_ok;
  always @(posedge clk) begin
    if (rst) begin
      frame_w <= cfg_mem_w;
      frame_h <= cfg_mem_h;
    end else if (fb_clear) begin
      frame_w <= hdr_fw;
      frame_h <= hdr_fh;
    end
  end",
        fbx("s3_yw"),
        fbx("frame_w"),
        fbx("s3_xw")
    )
    .unwrap();
}

/// The behavioural frame-buffer and z-buffer memory (simulation only).
pub fn fbmem(p: &Params) -> String {
    let mut s = header(
        p,
        "shadelsi_fbmem: behavioural frame-buffer and z-buffer memory for simulation (not part of\n// the chip). Asynchronous z read, write on the clock edge; the FRAME block clear is\n// instantaneous: each word carries the epoch it was written in, and a clear starts a new\n// epoch (a word of an older epoch reads as zero).",
    );
    writeln!(
        s,
        "`default_nettype none
module shadelsi_fbmem (
  clk,
  rst,
  clear,
  addr,
  we,
  pix,
  z,
  zrd,
  dump_addr,
  dump_pix
);
  parameter integer DEPTH = 65536; // words (pixels); at least the frame-buffer size used
  localparam integer IW = (DEPTH > 1) ? $clog2(DEPTH) : 1;
  localparam integer AW = {}; // frame-buffer address
  localparam integer PW = {}; // output.pixel_bits
  localparam integer ZW = {}; // depth.zbuf_bits
  localparam integer EW = 32; // epoch counter (one epoch per FRAME)
  input wire clk;
  input wire rst;
  input wire clear;
  input wire [AW-1:0] addr;
  input wire we;
  input wire [PW-1:0] pix;
  input wire [ZW-1:0] z;
  output wire [ZW-1:0] zrd;
  input wire [AW-1:0] dump_addr;
  output wire [PW-1:0] dump_pix;

  reg [PW-1:0] fb [0:DEPTH-1];
  reg [ZW-1:0] zb [0:DEPTH-1];
  reg [EW-1:0] tag [0:DEPTH-1];
  reg [EW-1:0] epoch;
  // The addresses zero-extended first: a memory with more words than the frame-buffer
  // address can name (coord_bits 5: 11 address bits) still takes its index from them.
  wire [IW+AW-1:0] addr_x = {{{{IW{{1'b0}}}}, addr}};
  wire [IW+AW-1:0] dump_x = {{{{IW{{1'b0}}}}, dump_addr}};
  wire [IW-1:0] a = addr_x[IW-1:0];
  wire [IW-1:0] da = dump_x[IW-1:0];
  wire _unused_addr = &{{1'b0, addr_x, dump_x, 1'b0}};
  assign zrd = (tag[a] == epoch) ? zb[a] : {{ZW{{1'b0}}}};
  assign dump_pix = (tag[da] == epoch) ? fb[da] : {{PW{{1'b0}}}};
  always @(posedge clk) begin
    if (rst) begin
      epoch <= {{{{(EW-1){{1'b0}}}}, 1'b1}};
    end else if (clear) begin
      epoch <= epoch + {{{{(EW-1){{1'b0}}}}, 1'b1}};
    end
  end
  always @(posedge clk) begin
    if (we & ~clear) begin
      fb[a] <= pix;
      zb[a] <= z;
      tag[a] <= epoch;
    end
  end
  integer i;
  initial begin
    for (i = 0; i < DEPTH; i = i + 1) begin
      fb[i] = {{PW{{1'b0}}}};
      zb[i] = {{ZW{{1'b0}}}};
      tag[i] = {{EW{{1'b0}}}};
    end
  end
endmodule
`default_nettype wire",
        p.fb_aw, p.pix_w, p.zbuf_w
    )
    .unwrap();
    s
}

/// The simulation top: the chip and its memory; the harnesses drive this.
pub fn sim(p: &Params) -> String {
    let mut s = header(
        p,
        "shadelsi_sim: the chip with its frame-buffer memory, for the co-simulation harnesses.",
    );
    let traces: Vec<(String, String)> = p
        .signals
        .iter()
        .map(|sg| (port_of(&sg.name), trace_source(p, &sg.name).0))
        .collect();
    let mut ports: Vec<String> = [
        "clk",
        "rst",
        "in_valid",
        "in_data",
        "in_eos",
        "in_ready",
        "cfg_mem_w",
        "cfg_mem_h",
        "status",
        "quiescent",
        "done",
        "dump_addr",
        "dump_pix",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    ports.extend(traces.iter().map(|t| t.0.clone()));
    writeln!(
        s,
        "`default_nettype none\nmodule shadelsi_sim (\n  {}\n);",
        ports.join(",\n  ")
    )
    .unwrap();
    writeln!(
        s,
        "  parameter integer FB_DEPTH = 65536; // frame-buffer words in the simulation memory
  localparam integer BUS_W = {};
  localparam integer FRAME_W = {};
  localparam integer FB_AW = {};
  localparam integer PIX_W = {};
  localparam integer ZBUF_W = {};
  localparam integer ERR_W = {};
  localparam integer LEVEL_W = {};
  localparam integer SQ_W = {};
  localparam integer LEFT_W = {};
  localparam integer MODE_W = {};
  localparam integer PHASE_W = {};
  localparam integer D_W = {};
  localparam integer S_W = {};
  localparam integer COORD_W = {};
  localparam integer COUNT_W = {};
  localparam integer ZW = {};
  localparam integer TAB_IDX_W = {};
  localparam integer TAB_E_W = {};
  input wire clk;
  input wire rst;
  input wire in_valid;
  input wire [BUS_W-1:0] in_data;
  input wire in_eos;
  output wire in_ready;
  input wire [FRAME_W-1:0] cfg_mem_w;
  input wire [FRAME_W-1:0] cfg_mem_h;
  output wire [ERR_W-1:0] status;
  output wire quiescent;
  output wire done;
  input wire [FB_AW-1:0] dump_addr;
  output wire [PIX_W-1:0] dump_pix;",
        p.bus_w,
        p.frame_w,
        p.fb_aw,
        p.pix_w,
        p.zbuf_w,
        p.err_w,
        p.level_w,
        p.sq_w,
        p.left_w,
        p.mode_w,
        p.phase_w,
        p.reg_w[0],
        p.reg_w[Params::f_reg(1)],
        p.coord_w,
        p.count_w,
        p.zw,
        p.tab_idx_w,
        p.tab_e_w
    )
    .unwrap();
    for (port, wn) in &traces {
        writeln!(s, "  output wire {}{port};", range(wn)).unwrap();
    }
    writeln!(
        s,
        "
  wire [FB_AW-1:0] fb_addr;
  wire fb_we;
  wire [PIX_W-1:0] fb_pix;
  wire [ZBUF_W-1:0] fb_z;
  wire [ZBUF_W-1:0] fb_zrd;
  wire fb_clear;
  shadelsi_chip u_chip (
    .clk(clk),
    .rst(rst),
    .in_valid(in_valid),
    .in_data(in_data),
    .in_eos(in_eos),
    .in_ready(in_ready),
    .cfg_mem_w(cfg_mem_w),
    .cfg_mem_h(cfg_mem_h),
    .fb_addr(fb_addr),
    .fb_we(fb_we),
    .fb_pix(fb_pix),
    .fb_z(fb_z),
    .fb_zrd(fb_zrd),
    .fb_clear(fb_clear),
    .status(status),
    .quiescent(quiescent),
    .done(done),"
    )
    .unwrap();
    let conns: Vec<String> = traces
        .iter()
        .map(|(port, _)| format!("    .{port}({port})"))
        .collect();
    writeln!(
        s,
        "{}
  );
  shadelsi_fbmem #(.DEPTH(FB_DEPTH)) u_mem (
    .clk(clk),
    .rst(rst),
    .clear(fb_clear),
    .addr(fb_addr),
    .we(fb_we),
    .pix(fb_pix),
    .z(fb_z),
    .zrd(fb_zrd),
    .dump_addr(dump_addr),
    .dump_pix(dump_pix)
  );
endmodule
`default_nettype wire",
        conns.join(",\n")
    )
    .unwrap();
    s
}
