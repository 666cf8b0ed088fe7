//! The front end: the bus handshake and the command FIFO (`shadelsi_fifo`, one write and one
//! read per clock). The model's counterpart is `crates/hw/src/fifo.rs`.

use super::{header, lit, zext};
use crate::params::Params;
use std::fmt::Write;

/// The bus handshake and the FIFO's instance in the chip.
pub(super) fn front_end(w: &mut String) {
    writeln!(
        w,
        "
  // ---------------------------------------------------------------------------------------
  // Command FIFO. The bus is ready while the FIFO is not full (a pop in the same clock frees
  // no room for that clock's word, as in the model).
  wire [BUS_W-1:0] fifo_q;
  wire [LEVEL_W-1:0] fifo_level;
  wire fifo_ready;
  wire dec_pop;
  wire in_accept = in_valid & fifo_ready;
  assign in_ready = fifo_ready;
  shadelsi_fifo u_fifo (
    .clk(clk),
    .rst(rst),
    .push(in_accept),
    .wdata(in_data),
    .pop(dec_pop),
    .rdata(fifo_q),
    .level(fifo_level),
    .ready(fifo_ready)
  );
  wire _unused_fifo_q = &{{1'b0, fifo_q, 1'b0}}; // not every command uses every bit"
    )
    .unwrap();
}

/// The command FIFO.
pub fn fifo(p: &Params) -> String {
    let mut s = header(
        p,
        "shadelsi_fifo: the command FIFO (one write and one read per clock).",
    );
    let last = p.fifo_depth - 1;
    writeln!(
        s,
        "`default_nettype none
module shadelsi_fifo (
  clk,
  rst,
  push,
  wdata,
  pop,
  rdata,
  level,
  ready
);
  localparam integer W = {}; // bus.width
  localparam integer DEPTH = {}; // bus.fifo_depth
  localparam integer AW = {}; // bits of a slot index
  localparam integer LW = {}; // bits of the level (0 .. DEPTH)
  localparam integer TW = {}; // head + level before the wrap
  localparam [LW-1:0] DEPTH_L = {};
  localparam [TW-1:0] DEPTH_T = {};
  localparam [AW-1:0] LAST_A = {};
  localparam [AW-1:0] ONE_A = {};
  localparam [LW-1:0] ZERO_L = {};
  input wire clk;
  input wire rst;
  input wire push;
  input wire [W-1:0] wdata;
  input wire pop;
  output wire [W-1:0] rdata;
  output reg [LW-1:0] level;
  output wire ready;

  reg [W-1:0] mem [0:DEPTH-1];
  reg [AW-1:0] head;
  wire [TW-1:0] tail_sum = {} + {};
  wire [TW-1:0] tail_w = (tail_sum >= DEPTH_T) ? tail_sum - DEPTH_T : tail_sum;
  wire [AW-1:0] tail = tail_w[AW-1:0];
  wire _unused_tail = &{{1'b0, tail_w, 1'b0}};
  assign ready = level < DEPTH_L;
  assign rdata = mem[head];
  always @(posedge clk) begin
    if (push) mem[tail] <= wdata;
  end
  always @(posedge clk) begin
    if (rst) begin
      head <= {{AW{{1'b0}}}};
      level <= ZERO_L;
    end else begin
      if (pop) head <= (head == LAST_A) ? {{AW{{1'b0}}}} : head + ONE_A;
      level <= level + {{{{(LW-1){{1'b0}}}}, push}} - {{{{(LW-1){{1'b0}}}}, pop}};
    end
  end
`ifndef SYNTHESIS
  // Simulation only: storage starts at zero, as the model's.
  integer i;
  initial begin
    for (i = 0; i < DEPTH; i = i + 1) mem[i] = {{W{{1'b0}}}};
  end
`endif
endmodule
`default_nettype wire",
        p.bus_w,
        p.fifo_depth,
        p.fifo_aw,
        p.level_w,
        p.tail_w,
        lit(p.level_w, p.fifo_depth.into()),
        lit(p.tail_w, p.fifo_depth.into()),
        lit(p.fifo_aw, last.into()),
        lit(p.fifo_aw, 1),
        lit(p.level_w, 0),
        zext("head", p.fifo_aw, "AW", p.tail_w, "TW"),
        zext("level", p.level_w, "LW", p.tail_w, "TW"),
    )
    .unwrap();
    s
}
