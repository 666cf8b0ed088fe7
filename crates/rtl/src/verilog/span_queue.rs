//! The span queue: SQ banks between the decoder's pending bank and the array's active bank; a
//! complete span enters at the tail, the array takes the head. The model's counterpart is
//! `crates/hw/src/span_queue.rs`.

use super::{lit, targets};
use crate::params::{Params, Target};
use std::fmt::Write;

/// Whether `frame.max_span` is below the largest count the count field holds: a max_span of
/// 2^count_bits - 1 bounds nothing (the comparison would be constant, verilator's CMPCONST),
/// and neither the comparison nor `MAX_SPAN` is emitted.
pub(super) fn max_span_bounds(p: &Params) -> bool {
    u64::from(p.max_span) < shadelsi_spec::mask(p.count_w)
}

/// The queue's storage and pointers.
pub(super) fn queue(w: &mut String, p: &Params) {
    let targets = targets();
    let used = |t: Target| p.loaded(t);
    let below_max = |cnt: &str| {
        if max_span_bounds(p) {
            format!(" & ({cnt} <= MAX_SPAN)")
        } else {
            String::new()
        }
    };
    // Dense packing: a SPAN's last word loads its count too.
    let (pre, cnt) = if p.dense.is_empty() {
        ("", "pend_count")
    } else {
        (
            "\n  wire [COUNT_W-1:0] span_count = (do_data & f_count) ? ld_count : pend_count;",
            "span_count",
        )
    };
    let below = below_max(cnt);
    writeln!(
        w,
        "
  // Span queue: a SPAN whose last word is taken (count 1 .. max_span) enters at the tail,
  // with the value that word loads; the array takes the head on the edge where it frees up.{pre}
  wire span_ok = ({cnt} != {{COUNT_W{{1'b0}}}}){below};
  wire q_push = do_data & f_span_end & span_ok;
  wire q_pop;"
    )
    .unwrap();
    let bank_fields: Vec<(String, String)> = {
        let mut v: Vec<(String, String)> = ["mode", "ambient", "x", "y"]
            .iter()
            .map(|f| (f.to_string(), format!("pend_{f}")))
            .collect();
        for &t in &targets {
            let id = t.ident();
            let e = if used(t) {
                format!("(do_data & f_{id}) ? ld_{id} : pend_{id}")
            } else {
                format!("pend_{id}")
            };
            v.push((id, e));
        }
        v
    };
    writeln!(w, "  always @(posedge clk) begin\n    if (q_push) begin").unwrap();
    for (id, e) in &bank_fields {
        writeln!(w, "      q_{id}[q_tail] <= {e};").unwrap();
    }
    writeln!(w, "    end\n  end").unwrap();
    writeln!(
        w,
        "  always @(posedge clk) begin
    if (rst) begin
      q_len <= {{SQ_W{{1'b0}}}};
      q_head <= {{SQ_AW{{1'b0}}}};
      q_tail <= {{SQ_AW{{1'b0}}}};
    end else begin
      if (q_push) q_tail <= (q_tail == {last}) ? {{SQ_AW{{1'b0}}}} : q_tail + {one};
      if (q_pop) q_head <= (q_head == {last}) ? {{SQ_AW{{1'b0}}}} : q_head + {one};
      if (q_push & ~q_pop) q_len <= q_len + {one_l};
      if (q_pop & ~q_push) q_len <= q_len - {one_l};
    end
  end",
        last = lit(p.sq_aw, u64::from(p.sq - 1)),
        one = lit(p.sq_aw, 1),
        one_l = lit(p.sq_w, 1),
    )
    .unwrap();
}
