//! The pixel writer: depth test and frame-buffer write (stage 3 of the pixel pipeline), and
//! the frame and z memories' bookkeeping (which rows FRAME's block clear must clear).

use crate::chip::Chip;
use crate::state::{Counters, Pipe};

/// The frame-buffer memory as the writer sees it.
pub(crate) struct Mem<'a> {
    pub(crate) fb: &'a mut [u8],
    pub(crate) zbuf: &'a mut [u32],
    pub(crate) w: u32,
    pub(crate) h: u32,
}

/// Stage 3: pixel writer (depth test and frame-buffer write). Returns (written, address
/// error).
#[inline(always)]
pub(crate) fn stage3(p: &Pipe, m: &mut Mem, c: &mut Counters) -> (bool, bool) {
    if !p.s3.valid {
        return (false, false);
    }
    let s = p.s3;
    if s.x < m.w && s.y < m.h {
        return (write_pixel(m, s.x, s.y, s.zq, s.pix, c), false);
    }
    (false, true)
}

/// The writer's depth test and write at a checked address.
#[inline(always)]
pub(crate) fn write_pixel(m: &mut Mem, x: u32, y: u32, zq: u32, pix: u8, c: &mut Counters) -> bool {
    let a = y as usize * m.w as usize + x as usize;
    if zq >= m.zbuf[a] {
        m.zbuf[a] = zq;
        m.fb[a] = pix;
        c.pixels_written += 1;
        true
    } else {
        c.depth_fail += 1;
        false
    }
}

impl Chip {
    /// The active span's row may be written from now on (x wraps at the coordinate width, so
    /// a span can reach any pixel of its row; a row outside the frame is never written).
    #[inline(always)]
    pub(crate) fn mark_dirty(&mut self) {
        let st = &mut self.st;
        let y = st.p.act.y as usize;
        if y < st.frame_h as usize {
            let w = st.frame_w as usize;
            let row = y * w..(y + 1) * w;
            st.dirty = if st.dirty.is_empty() {
                row
            } else {
                st.dirty.start.min(row.start)..st.dirty.end.max(row.end)
            };
        }
    }

    /// FRAME: the frame registers take a new size, and the frame-buffer controller's block
    /// clear (not a chip clock cost) zeroes the memory written since the last one. Returns
    /// false (nothing changes) when the size exceeds the memory.
    #[inline(always)]
    pub(crate) fn set_frame(&mut self, w: u32, h: u32) -> bool {
        if w > self.mem_w || h > self.mem_h {
            return false;
        }
        let st = &mut self.st;
        st.frame_w = w;
        st.frame_h = h;
        let d = std::mem::replace(&mut st.dirty, 0..0);
        st.fb[d.clone()].fill(0);
        st.zbuf[d].fill(0);
        true
    }
}
