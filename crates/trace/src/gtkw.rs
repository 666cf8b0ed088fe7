//! A GTKWave save file (`.gtkw`) for a waveform of the chip: the signals in one group per
//! block of the chip, each in a radix that suits it, and a time range in view. And
//! [`FirstSpan`], a probe in front of a sink that finds the first span's clocks for that view.

use crate::{ClockRange, VcdTimescale};
use shadelsi_hw::{Probe, Signal};
use std::fmt::Write as _;

/// The chip's blocks, as groups of the saved view: a signal belongs to the first whose name
/// prefix (a scope) it is under. Signals under none get a group named after their scope.
pub const GTKW_GROUPS: [(&str, &str); 9] = [
    ("bus", "bus and FIFO"),
    ("fifo", "bus and FIFO"),
    ("dec", "decoder"),
    ("array.d", "array channel d"),
    ("array.s", "array channel s"),
    ("array", "array control"),
    ("span", "span unit"),
    ("out", "output stage"),
    ("wr", "writer"),
];

/// GTKWave's trace flags (gtkwave's `TR_*`): the radix, right-justified values, groups.
const TR_HEX: u32 = 0x2;
const TR_DEC: u32 = 0x4;
const TR_BIN: u32 = 0x8;
const TR_RJUSTIFY: u32 = 0x20;
const TR_BLANK: u32 = 0x200;
const TR_SIGNED: u32 = 0x400;
const TR_GRP_BEGIN: u32 = 0x80_0000;
const TR_GRP_END: u32 = 0x100_0000;

/// Signals shown in hexadecimal: raw bit patterns (a bus word, error flags), not numbers.
const HEX_SIGNALS: [&str; 2] = ["bus.data", "dec.errors"];

/// The group title of a signal.
pub fn gtkw_group(name: &str) -> String {
    let under = |p: &str| {
        name.strip_prefix(p)
            .is_some_and(|rest| rest.starts_with('.'))
    };
    GTKW_GROUPS
        .iter()
        .find(|(p, _)| under(p))
        .map(|(_, g)| g.to_string())
        .unwrap_or_else(|| match name.rsplit_once('.') {
            Some((scope, _)) => scope.to_string(),
            None => "chip".to_string(),
        })
}

/// The trace flags of a signal: one bit in binary, a signed register in signed decimal, a bit
/// pattern in hexadecimal, any other number in decimal.
fn flags(s: &Signal) -> u32 {
    let radix = if s.width <= 1 {
        TR_BIN
    } else if s.signed {
        TR_DEC | TR_SIGNED
    } else if HEX_SIGNALS.contains(&s.name.as_str()) {
        TR_HEX
    } else {
        TR_DEC
    };
    radix | TR_RJUSTIFY
}

/// The name GTKWave gives a traced signal: `chip.` and the dotted name, with `[msb:0]` for a
/// vector.
pub fn gtkw_trace_name(s: &Signal) -> String {
    if s.width > 1 {
        format!("chip.{}[{}:0]", s.name, s.width - 1)
    } else {
        format!("chip.{}", s.name)
    }
}

/// What a saved view shows.
#[derive(Debug, Clone)]
pub struct GtkwView<'a> {
    /// The waveform file (written as `[dumpfile]`).
    pub dump: &'a str,
    /// The signals of the chip and the ones in the waveform (indices, in order).
    pub signals: &'a [Signal],
    pub selected: &'a [usize],
    pub timescale: VcdTimescale,
    /// The clocks in view.
    pub clocks: ClockRange,
}

/// The saved window's size, and the widths of its hierarchy and signal panes, in pixels.
const WINDOW: (u32, u32) = (1400, 900);
const SST_WIDTH: u32 = 220;
const SIGNALS_WIDTH: u32 = 260;
/// The wave pane of that window in GTKWave 3.3 (what is left of the width, less borders).
const WAVE_PIXELS: f64 = 840.0;
/// GTKWave shows `2^-zoom / PIXELS_PER_FRAME` time units a pixel (its `pixelsperframe`).
const PIXELS_PER_FRAME: f64 = 200.0;

/// The text of the save file: `clk`, then a group per block (in chip order) holding its
/// signals, the view from the first clock in view over its clocks.
pub fn gtkw_save_file(v: &GtkwView<'_>) -> String {
    let tpc = v.timescale.ticks_per_clock;
    let start = v.clocks.start.saturating_mul(tpc);
    let end = v
        .clocks
        .end
        .unwrap_or(v.clocks.start + 64)
        .max(v.clocks.start + 1)
        .saturating_mul(tpc);
    let zoom = -((end - start) as f64 * PIXELS_PER_FRAME / WAVE_PIXELS).log2();
    let mut t = String::new();
    let _ = writeln!(t, "[*] GTKWave save file written by shadelsi");
    let _ = writeln!(t, "[dumpfile] \"{}\"", v.dump);
    let _ = writeln!(t, "[timestart] {start}");
    let _ = writeln!(t, "[size] {} {}", WINDOW.0, WINDOW.1);
    let _ = writeln!(t, "[pos] -1 -1");
    let _ = writeln!(t, "*{zoom:.6} {start} -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1 -1");
    let _ = writeln!(t, "[treeopen] chip.");
    let _ = writeln!(t, "[sst_width] {SST_WIDTH}");
    let _ = writeln!(t, "[signals_width] {SIGNALS_WIDTH}");
    let _ = writeln!(t, "[sst_expanded] 1");
    let _ = writeln!(t, "[sst_vpaned_height] 250");
    let _ = writeln!(t, "@{:x}", TR_BIN | TR_RJUSTIFY);
    let _ = writeln!(t, "chip.clk");
    // Groups in the order of their first signal.
    let mut groups: Vec<(String, Vec<&Signal>)> = Vec::new();
    for &i in v.selected {
        let s = &v.signals[i];
        let g = gtkw_group(&s.name);
        match groups.iter_mut().find(|(name, _)| *name == g) {
            Some((_, list)) => list.push(s),
            None => groups.push((g, vec![s])),
        }
    }
    for (g, list) in &groups {
        let _ = writeln!(t, "@{:x}", TR_GRP_BEGIN | TR_BLANK);
        let _ = writeln!(t, "-{g}");
        let mut last = None;
        for s in list {
            let f = flags(s);
            if last != Some(f) {
                let _ = writeln!(t, "@{f:x}");
                last = Some(f);
            }
            let _ = writeln!(t, "{}", gtkw_trace_name(s));
        }
        let _ = writeln!(t, "@{:x}", TR_GRP_END | TR_BLANK);
        let _ = writeln!(t, "-{g}");
    }
    let _ = writeln!(t, "[pattern_trace] 1");
    let _ = writeln!(t, "[pattern_trace] 0");
    t
}

/// A probe in front of another that notes the clocks of the first span the array shades at
/// or after `from`: from the clock `array.active` rises to the clock it falls (or the next
/// span starts, with no idle clock between).
pub struct FirstSpan<P: Probe> {
    pub inner: P,
    active: usize,
    count: usize,
    from: u64,
    start: Option<(u64, u64)>,
    span: Option<ClockRange>,
}

impl<P: Probe> FirstSpan<P> {
    /// Watch `signals` (the chip's list: `array.active` and `span.count` must be in it) from
    /// clock `from`; `None` when they are not.
    pub fn new(inner: P, signals: &[Signal], from: u64) -> Option<FirstSpan<P>> {
        let at = |n: &str| signals.iter().position(|s| s.name == n);
        Some(FirstSpan {
            inner,
            active: at("array.active")?,
            count: at("span.count")?,
            from,
            start: None,
            span: None,
        })
    }

    /// The first span's clocks, once it has ended.
    pub fn span(&self) -> Option<ClockRange> {
        self.span
    }
}

impl<P: Probe> Probe for FirstSpan<P> {
    /// The inner probe's signals and the two it watches.
    #[inline]
    fn wanted(&self) -> u64 {
        self.inner.wanted() | crate::window::wanted(&[self.active, self.count])
    }
    #[inline]
    fn clock(&mut self, clock: u64, values: &[u64]) {
        if self.span.is_none() && clock >= self.from {
            let active = values[self.active] != 0;
            match self.start {
                None if active => self.start = Some((clock, values[self.count])),
                // A new span starts (x, y and count are loaded anew) or the array drains.
                Some((s, count)) if !active || values[self.count] > count => {
                    self.span = Some(ClockRange {
                        start: s,
                        end: Some(clock),
                    });
                }
                Some((s, _)) => self.start = Some((s, values[self.count])),
                None => {}
            }
        }
        self.inner.clock(clock, values);
    }
}

/// The clocks a saved view shows: the first span that started in the traced clocks
/// `start..end`, from two clocks before it to the output stage's and writer's clocks after it
/// (at least 16 clocks, so a one-pixel span shows its neighbours); the first 64 traced clocks
/// when no span started.
pub fn gtkw_first_span_view(span: Option<ClockRange>, start: u64, end: u64) -> ClockRange {
    match span {
        Some(s) => {
            let from = s.start.saturating_sub(2).max(start);
            let to = s.end.map_or(end, |e| (e + 4).max(from + 16));
            ClockRange {
                start: from,
                end: Some(to.min(end)),
            }
        }
        None => ClockRange {
            start,
            end: Some(end.min(start + 64)),
        },
    }
}

/// How many groups a save file made by [`gtkw_save_file`] opens (each group is a begin and an
/// end marker line, both starting with `-`).
pub fn gtkw_group_count(save_file: &str) -> usize {
    save_file.matches("\n-").count() / 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_follow_the_blocks() {
        assert_eq!(gtkw_group("bus.data"), "bus and FIFO");
        assert_eq!(gtkw_group("fifo.level"), "bus and FIFO");
        assert_eq!(gtkw_group("array.d.f"), "array channel d");
        assert_eq!(gtkw_group("array.s.d3"), "array channel s");
        assert_eq!(gtkw_group("array.mode"), "array control");
        assert_eq!(gtkw_group("wr.pix"), "writer");
        assert_eq!(gtkw_group("other.x"), "other");
    }
}
