//! Exact tests of each mode: every pixel of a span against integer arithmetic done here, and
//! the clock count of a whole run.

mod common;
use common::{loadable, loadable_dz, loadable_z, Enc};
use shadelsi_hw::{err, run, Chip, NoProbe, Probe};
use shadelsi_spec::{sext, Spec};

/// Records frame-buffer writes (x, pix) from the snapshot.
struct Writes {
    idx: [usize; 4],
    got: Vec<(u64, u64, u64)>,
}
impl Writes {
    fn new(chip: &Chip) -> Self {
        let find = |n: &str| chip.signals().iter().position(|s| s.name == n).unwrap();
        Writes {
            idx: [
                find("wr.valid"),
                find("wr.x"),
                find("wr.pix"),
                find("wr.pass"),
            ],
            got: vec![],
        }
    }
}
impl Probe for Writes {
    fn clock(&mut self, clock: u64, v: &[u64]) {
        if v[self.idx[0]] == 1 && v[self.idx[3]] == 1 {
            self.got.push((clock, v[self.idx[1]], v[self.idx[2]]));
        }
    }
}

/// The output rule of the spec, in integers, written out independently.
fn out_pixel(spec: &Spec, fd: i64, fs: Option<i64>, ambient: i64, table: &[u32]) -> u64 {
    let o = &spec.output;
    let tap = if fd < 0 {
        0
    } else {
        fd >> (spec.channels.d.frac - o.frac)
    };
    let tap = tap.min((1 << (o.pixel_bits + 1 + o.frac)) - 1);
    let spec_term = match fs {
        Some(fs) => {
            // Address at table_addr_bits + table_interp_bits fraction bits, rounded; linear
            // interpolation between the two entries around it.
            let f = o.table_interp_bits;
            let t = fs >> (spec.channels.s.frac - o.table_addr_bits - f - 1);
            let t = ((t + 1) >> 1).clamp(0, (1 << o.table_addr_bits) << f);
            let (i, w) = ((t >> f) as usize, t & ((1 << f) - 1));
            let e0 = table[i] as i64;
            let e = if w == 0 {
                e0
            } else {
                e0 + (((table[i + 1] as i64 - e0) * w + (1 << (f - 1))) >> f)
            };
            e << (o.frac - o.table_frac)
        }
        None => 0,
    };
    let sum = ambient + tap + spec_term;
    (((sum + (1 << (o.frac - 1))) >> o.frac) as u64).min((1 << o.pixel_bits) - 1)
}

fn check_mode(name: &str) {
    check_mode_in(&Spec::builtin(), name);
}

/// [`check_mode`] with the mode as `spec` defines it.
fn check_mode_in(spec: &Spec, name: &str) {
    let spec = spec.clone();
    let mode = spec.mode_by_name(name).unwrap();
    let d = spec.channels.d;
    let s = spec.channels.s;
    let n = 40u32;
    // Start values: d rises from 10 LSB with curvature; s sweeps 0.7 .. 1.0.
    let regs = loadable(
        &spec,
        [10.0, 3.1, 0.05, -0.002, 0.7, 0.01, 0.0004, -0.00001],
    );
    let ambient = 0x123u32; // 18.1875 LSB in u8.4
    let mut e = Enc::new(&spec);
    e.frame(64, 4).ambient(ambient).mode(mode.code);
    let table: Vec<u32> = (0..spec.output.table_len() as u32)
        .map(|i| (i * 7) % 2000)
        .collect();
    if mode.specular_table {
        for (i, v) in table.iter().enumerate() {
            e.table(i as u32, *v);
        }
    }
    let dz = loadable_dz(&spec, 0.001);
    let z0 = loadable_z(&spec, 0.25);
    e.tri(&mode, dz, &regs).span(&mode, 7, 2, n, z0, &regs);
    let words = e.words.clone();
    let mut chip = Chip::new(&spec, 64, 4);
    let mut probe = Writes::new(&chip);
    let r = run(&mut chip, &words, &mut probe, Some(1_000_000));
    assert!(!r.truncated);
    assert_eq!(r.status.errors, 0, "{}", r.status.describe());
    assert_eq!(r.counters.pixels, u64::from(n));
    assert_eq!(probe.got.len(), n as usize);

    // Reference stepping in plain integers: f += D1; D1 += D2; D2 += D3 (old values).
    let deg = mode.degree as usize;
    let wrap = |v: i64, w: u32| sext(v as u64, w);
    let mut dv = [regs[0], regs[1], regs[2], regs[3]];
    let mut sv = [regs[4], regs[5], regs[6], regs[7]];
    let cpp = mode.phases.len() as u64;
    let first_clock = probe.got[0].0;
    for (i, &(clock, x, pix)) in probe.got.iter().enumerate() {
        assert_eq!(x, 7 + i as u64, "{name}: pixel address");
        assert_eq!(
            clock,
            first_clock + i as u64 * cpp,
            "{name}: one pixel per {cpp} clocks"
        );
        let fs = mode.specular_table.then_some(sv[0]);
        let want = out_pixel(&spec, dv[0], fs, ambient as i64, &table);
        assert_eq!(pix, want, "{name}: pixel {i}");
        for (c, w) in [(&mut dv, d.width), (&mut sv, s.width)] {
            for k in 0..deg {
                c[k] = wrap(c[k].wrapping_add(c[k + 1]), w);
            }
        }
    }
    // The frame buffer holds the same pixels.
    for &(_, x, pix) in &probe.got {
        assert_eq!(u64::from(chip.frame_buffer()[2 * 64 + x as usize]), pix);
    }
}

#[test]
fn linear_mode_exact() {
    check_mode("linear");
}
#[test]
fn quad2_mode_exact() {
    check_mode("quad2");
}
#[test]
fn cubic1_mode_exact() {
    check_mode("cubic1");
}
#[test]
fn cubic2_mode_exact() {
    check_mode("cubic2");
}

#[test]
fn every_schedule_that_reads_the_old_values_gives_the_same_pixels() {
    // A mode's adders regrouped into one or two clock phases (the model allows two). An adder
    // r += next(r) must read next(r) before that register's own adder writes it: in the same
    // phase (all read the old values) or a later one. Every such schedule steps the same
    // forward differences as the reference of `check_mode`, one pixel per phase count.
    let builtin = Spec::builtin();
    let mut schedules = 0;
    for (mi, m) in builtin.modes.iter().enumerate() {
        let all: Vec<[String; 2]> = m.phases.concat();
        for split in 0..1u32 << all.len() {
            let phase = |k: usize| (split >> k) & 1;
            let reads_old =
                all.iter()
                    .enumerate()
                    .all(|(k, a)| match all.iter().position(|b| b[0] == a[1]) {
                        Some(j) => phase(j) >= phase(k),
                        None => true,
                    });
            if !reads_old {
                continue;
            }
            let mut spec = builtin.clone();
            spec.timing.adders = 8;
            spec.modes[mi].phases = if split == 0 {
                vec![all.clone()]
            } else {
                let mut two = vec![vec![], vec![]];
                for (k, a) in all.iter().enumerate() {
                    two[phase(k) as usize].push(a.clone());
                }
                two
            };
            spec.validate("test").unwrap();
            check_mode_in(&spec, &m.name);
            schedules += 1;
        }
    }
    // Each chain of n adders has n + 2 such schedules (one phase; the split after each of
    // its adders, or before all), over the five modes' chains.
    assert!(schedules > 20, "{schedules} schedules");
}

#[test]
fn clock_count_of_a_single_linear_span() {
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = loadable(&spec, [100.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut e = Enc::new(&spec);
    e.frame(64, 1)
        .ambient(0)
        .mode(mode.code)
        .tri(&mode, 0, &regs)
        .span(&mode, 0, 0, 20, 0, &regs);
    let words = e.words.len() as u64;
    let mut chip = Chip::new(&spec, 64, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    // Word i is accepted in clock i and decoded in clock i + 1; the span is ready after the
    // clock that decodes its last word, moves to the array one clock later, and its N pixels
    // leave the array one per clock; each is written two clocks later (output stage, writer).
    // So the last write is in clock (words + 1) + 1 + N + 2 - 1 and the run takes one more.
    assert_eq!(r.counters.clocks, words + 1 + 1 + 20 + 2);
    assert_eq!(r.counters.busy_clocks, 20);
    assert_eq!(r.counters.pixels_written, 20);
    assert_eq!(r.counters.words, words);
}

#[test]
fn quad1_mode_exact() {
    check_mode("quad1");
}

/// Records the span-queue level, and the clocks where the decoder holds a word back.
struct QueueProbe {
    idx: [usize; 4],
    max_queued: u64,
    held: Vec<(u64, u64)>,
    active: Vec<u64>,
}
impl Probe for QueueProbe {
    fn clock(&mut self, clock: u64, v: &[u64]) {
        let [queued, level, pop, active] = self.idx.map(|i| v[i]);
        self.max_queued = self.max_queued.max(queued);
        if level > 0 && pop == 0 {
            self.held.push((clock, queued));
        }
        if active == 1 {
            self.active.push(clock);
        }
    }
}

/// One long span, then `n` one-pixel spans: run under `spec`, return the probe and counters.
fn long_then_short(spec: &Spec, n: u32) -> (QueueProbe, shadelsi_hw::Counters) {
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = [0i64; 8];
    let mut e = Enc::new(spec);
    e.frame(256, 2).mode(mode.code).tri(&mode, 0, &regs);
    e.span(&mode, 0, 0, 200, 0, &regs);
    for i in 0..n {
        e.span(&mode, 2 * i, 1, 1, 0, &regs);
    }
    let mut chip = Chip::new(spec, 256, 2);
    let find = |n: &str| chip.signals().iter().position(|s| s.name == n).unwrap();
    let mut probe = QueueProbe {
        idx: [
            find("dec.queued"),
            find("fifo.level"),
            find("dec.pop"),
            find("array.active"),
        ],
        max_queued: 0,
        held: vec![],
        active: vec![],
    };
    let r = run(&mut chip, &e.words, &mut probe, None);
    assert_eq!(r.status.errors, 0, "{}", r.status.describe());
    (probe, r.counters)
}

#[test]
fn the_span_queue_absorbs_short_spans_behind_a_long_one() {
    // While a 200-pixel span renders, the decoder queues the one-pixel spans behind it (4
    // words each in linear mode). The queue holds `span_queue` of them; the next one's last
    // word waits (the FIFO holds it, dec.pop is 0) until the array takes the queue's head.
    // One span more than the queue holds still runs back to back: the array never idles
    // from the long span's first pixel to the last short span's.
    let spec = Spec::builtin();
    let k = spec.timing.span_queue;
    let n = k + 1;
    let (probe, c) = long_then_short(&spec, n);
    assert_eq!(probe.max_queued, u64::from(k));
    assert!(
        probe.held.iter().any(|&(_, q)| q == u64::from(k)),
        "the decoder holds a word while the queue is full"
    );
    assert_eq!(c.spans, u64::from(n) + 1);
    assert_eq!(c.busy_clocks, 200 + u64::from(n));
    let (first, last) = (probe.active[0], *probe.active.last().unwrap());
    assert_eq!(last - first + 1, 200 + u64::from(n), "no bubble");
    // FRAME, MODE, TRI (1 + 1 + 2 words of dz + 1 of D1), then the long span's 4 words: it
    // is ready after the clock that decodes its last word (word 9, decoded in clock 10) and
    // enters the array at the end of clock 11.
    assert_eq!(first, 12);
    assert_eq!(
        c.clocks,
        first + 200 + u64::from(n) + 2,
        "two clocks drain the pipeline"
    );

    // With a queue of one span the decoder gets only one span ahead: after the long span
    // the short ones wait for their words, and the array idles between them.
    let mut one = spec.clone();
    one.timing.span_queue = 1;
    let (probe1, c1) = long_then_short(&one, n);
    assert_eq!(probe1.max_queued, 1);
    assert_eq!(c1.busy_clocks, c.busy_clocks);
    let (first1, last1) = (probe1.active[0], *probe1.active.last().unwrap());
    assert_eq!(first1, first);
    assert!(
        last1 - first1 + 1 > 200 + u64::from(n),
        "bubbles with one entry"
    );
    assert!(c1.clocks > c.clocks, "{c1:?} vs {c:?}");
}

#[test]
fn span_next_is_a_span_on_the_row_below() {
    // SPAN then SPAN_NEXT draws exactly what SPAN then SPAN on the next row draws, in every
    // mode, with one word fewer; the row counter wraps at the top of the coordinate range.
    let spec = Spec::builtin();
    let regs = loadable(
        &spec,
        [10.0, 3.1, 0.05, -0.002, 0.7, 0.01, 0.0004, -0.00001],
    );
    for mode in spec.modes() {
        let build = |next: bool| {
            let mut e = Enc::new(&spec);
            e.frame(64, 4).ambient(0x40).mode(mode.code);
            e.tri(&mode, loadable_dz(&spec, 0.001), &regs);
            e.span(&mode, 7, 1, 20, loadable_z(&spec, 0.25), &regs);
            if next {
                e.span_next(&mode, 3, 30, loadable_z(&spec, 0.5), &regs);
            } else {
                e.span(&mode, 3, 2, 30, loadable_z(&spec, 0.5), &regs);
            }
            e.words.clone()
        };
        let (a, b) = (build(true), build(false));
        assert_eq!(a.len() + 1, b.len(), "{}: one word fewer", mode.name);
        let mut ca = Chip::new(&spec, 64, 4);
        let ra = run(&mut ca, &a, &mut NoProbe, None);
        let mut cb = Chip::new(&spec, 64, 4);
        let rb = run(&mut cb, &b, &mut NoProbe, None);
        assert_eq!(ra.status.errors, 0, "{}", ra.status.describe());
        assert_eq!(rb.status.errors, 0, "{}", rb.status.describe());
        assert_eq!(ra.counters.words + 1, rb.counters.words);
        assert_eq!(ra.counters.pixels, 50);
        assert!(ca.frame_buffer() == cb.frame_buffer(), "{}", mode.name);
        assert!(ca.z_buffer() == cb.z_buffer(), "{}", mode.name);
        assert!(ca.frame_buffer()[2 * 64 + 3] > 0, "row 2 written");
    }
    // Wrap: a SPAN on the last row the counter holds, then SPAN_NEXT: row 0.
    let mode = spec.mode_by_name("linear").unwrap();
    let top = shadelsi_spec::mask(spec.frame.coord_bits) as u32;
    let mut e = Enc::new(&spec);
    e.frame(8, 2).mode(mode.code).tri(&mode, 0, &regs);
    e.span(&mode, 0, top, 2, 0, &regs); // off the frame: the addr flag, nothing written
    e.span_next(&mode, 1, 3, 0, &regs);
    let mut chip = Chip::new(&spec, 8, 2);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, err::ADDR);
    assert_eq!(r.counters.pixels_written, 3);
    assert!(chip.frame_buffer()[1..4].iter().all(|&p| p > 0));
}

#[test]
fn back_to_back_spans_switch_without_a_bubble() {
    // Two long spans: the second's words arrive while the first renders, so the array never
    // idles between them.
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("quad2").unwrap();
    let regs = [0i64; 8];
    let mut e = Enc::new(&spec);
    e.frame(256, 2).mode(mode.code).tri(&mode, 0, &regs);
    e.span(&mode, 0, 0, 100, 0, &regs);
    let first = e.words.len() as u64;
    e.span(&mode, 0, 1, 100, 0, &regs);
    let mut chip = Chip::new(&spec, 256, 2);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.counters.busy_clocks, 200);
    assert_eq!(r.counters.spans, 2);
    // Stall clocks are only those before the first span: its last word (word first - 1) is
    // decoded in clock `first` and the span moves to the array at the end of clock first + 1.
    // Then 200 busy clocks, then two clocks to drain the output stage and the writer.
    assert_eq!(first, 16, "FRAME, MODE, TRI 1+2+2+2, SPAN 2+1+4x1 words");
    assert_eq!(r.counters.stall_clocks, first + 2, "{:?}", r.counters);
    assert_eq!(r.counters.idle_clocks, 2);
    assert_eq!(r.counters.clocks, first + 2 + 200 + 2);
}

#[test]
fn unknown_opcode_sets_the_flag_and_is_skipped() {
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = loadable(&spec, [50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut e = Enc::new(&spec);
    e.frame(8, 1);
    e.raw(0xF << (spec.bus.width - spec.bus.opcode_bits));
    e.mode(mode.code)
        .tri(&mode, 0, &regs)
        .span(&mode, 0, 0, 4, 0, &regs);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, err::OPCODE);
    let (flag, word, _) = r.status.first_error.unwrap();
    assert_eq!(flag, err::OPCODE);
    assert_eq!(
        word, 2,
        "the flag names the word index (the FIFO had taken two words)"
    );
    assert_eq!(r.counters.pixels, 4, "decoding resumes at the next word");
    assert!(r.status.describe().contains("opcode"));
}

#[test]
fn truncated_command_sets_the_flag() {
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = [0i64; 8];
    let mut e = Enc::new(&spec);
    e.frame(8, 1)
        .mode(mode.code)
        .tri(&mode, 0, &regs)
        .span(&mode, 0, 0, 4, 0, &regs);
    e.words.pop();
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, Some(10_000));
    assert!(!r.truncated, "the chip must drain, not hang");
    assert_eq!(r.status.errors, err::TRUNCATED);
    assert_eq!(r.counters.pixels, 0);
}

#[test]
fn bad_mode_and_bad_span_set_their_flags() {
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = [0i64; 8];
    let mut e = Enc::new(&spec);
    e.frame(8, 1)
        .mode(7)
        .mode(mode.code)
        .tri(&mode, 0, &regs)
        .span(&mode, 0, 0, 0, 0, &regs);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, Some(10_000));
    assert_eq!(r.status.errors, err::MODE | err::SPAN);
    assert_eq!(r.counters.pixels, 0);
    // A span running past the frame is clipped by the writer and flagged.
    let mut e = Enc::new(&spec);
    e.frame(8, 1)
        .mode(mode.code)
        .tri(&mode, 0, &regs)
        .span(&mode, 6, 0, 4, 0, &regs);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, Some(10_000));
    assert_eq!(r.status.errors, err::ADDR);
    assert_eq!(r.counters.pixels_written, 2);
}

#[test]
fn depth_test_keeps_the_nearer_pixel() {
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let near = loadable(&spec, [200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let far = loadable(&spec, [50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut e = Enc::new(&spec);
    e.frame(8, 1).mode(mode.code).tri(&mode, 0, &near);
    e.span(&mode, 0, 0, 4, loadable_z(&spec, 0.75), &near);
    e.tri(&mode, 0, &far)
        .span(&mode, 2, 0, 4, loadable_z(&spec, 0.25), &far);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.counters.depth_fail, 2);
    assert_eq!(
        &chip.frame_buffer()[..8],
        &[200, 200, 200, 200, 50, 50, 0, 0]
    );
}

#[test]
fn a_span_before_any_mode_in_a_spec_without_mode_0_is_flagged_not_a_panic() {
    let mut spec = Spec::builtin();
    spec.modes.retain(|m| m.code != 0);
    let mode = spec.mode_by_name("quad2").unwrap();
    let regs = [0i64; 8];
    let mut e = Enc::new(&spec);
    e.frame(8, 1)
        .tri(&mode, 0, &regs)
        .span(&mode, 0, 0, 4, 0, &regs);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, Some(10_000));
    assert!(!r.truncated);
    assert_ne!(r.status.errors & err::MODE, 0, "{}", r.status.describe());
    assert_eq!(r.counters.pixels, 0);
}

/// Records every clock's values of the named signals.
struct Rows {
    idx: Vec<usize>,
    rows: Vec<Vec<u64>>,
}
impl Rows {
    fn new(chip: &Chip, names: &[&str]) -> Self {
        let find = |n: &str| chip.signals().iter().position(|s| s.name == *n).unwrap();
        Rows {
            idx: names.iter().map(|n| find(n)).collect(),
            rows: vec![],
        }
    }
}
impl Probe for Rows {
    fn clock(&mut self, _: u64, v: &[u64]) {
        self.rows.push(self.idx.iter().map(|&i| v[i]).collect());
    }
}

#[test]
fn table_pair_writes_two_entries_at_the_pointer() {
    let spec = Spec::builtin();
    let len = spec.output.table_len() as u32;
    let mut e = Enc::new(&spec);
    // TABLE points the pointer past its address; each pair writes two entries and moves it 2.
    e.table(10, 7).table_pair(100, 200).table_pair(300, 400);
    let mut chip = Chip::new(&spec, 8, 1);
    let mut rows = Rows::new(&chip, &["dec.tptr", "dec.pop"]);
    let r = run(&mut chip, &e.words, &mut rows, None);
    assert_eq!(r.status.errors, 0, "{}", r.status.describe());
    let t = chip.power_table();
    assert_eq!(&t[9..16], &[0, 7, 100, 200, 300, 400, 0]);
    // The pointer after each decoded word, as the next clock's registered state (the run ends
    // in the clock that decodes the last pair, so its 15 is in no snapshot).
    let mut ptrs: Vec<u64> = rows.rows.iter().map(|r| r[0]).collect();
    ptrs.dedup();
    assert_eq!(ptrs, [0, 11, 13]);

    // A pair whose second address is past the table is flagged and writes nothing; the pointer
    // still moves. TABLE past the table flags too, and its pointer wraps at the field width.
    let mut e = Enc::new(&spec);
    e.table(len - 2, 1).table_pair(2, 3); // len - 1 and len - 1 + 1 = len: out
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, err::ADDR);
    assert_eq!(chip.power_table()[len as usize - 1], 0);
    assert_eq!(chip.power_table()[len as usize - 2], 1);
    let mut e = Enc::new(&spec);
    e.table(len - 3, 1).table_pair(2, 3); // the last two entries: in
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, 0);
    assert_eq!(&chip.power_table()[len as usize - 3..], &[1, 2, 3]);
    let top = (1u32 << spec.output.table_index_bits()) - 1;
    let mut e = Enc::new(&spec);
    e.table(top, 9).table_pair(5, 6);
    let mut chip = Chip::new(&spec, 8, 1);
    let r = run(&mut chip, &e.words, &mut NoProbe, None);
    assert_eq!(r.status.errors, err::ADDR);
    assert_eq!(&chip.power_table()[..3], &[5, 6, 0]);
}

#[test]
fn a_table_loaded_in_pairs_costs_half_the_clocks_and_waits_for_the_drain() {
    let spec = Spec::builtin();
    let len = spec.output.table_len() as u32;
    let table: Vec<u32> = (0..len).map(|i| (i * 7 + 3) % 4096).collect();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = loadable(&spec, [50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let stream = |pairs: bool| {
        let mut e = Enc::new(&spec);
        e.frame(64, 1).mode(mode.code).tri(&mode, 0, &regs);
        e.span(&mode, 0, 0, 40, 0, &regs);
        e.table(0, table[0]);
        if pairs {
            for p in table[1..].chunks(2) {
                e.table_pair(p[0], p[1]);
            }
        } else {
            for (i, v) in table.iter().enumerate().skip(1) {
                e.table(i as u32, *v);
            }
        }
        e.words
    };
    let mut by_one = Chip::new(&spec, 64, 1);
    let one = run(&mut by_one, &stream(false), &mut NoProbe, None);
    let mut chip = Chip::new(&spec, 64, 1);
    let mut rows = Rows::new(
        &chip,
        &["dec.tptr", "array.active", "out.valid", "wr.valid"],
    );
    let two = run(&mut chip, &stream(true), &mut rows, None);
    assert_eq!(one.status.errors | two.status.errors, 0);
    assert_eq!(chip.power_table(), &table[..]);
    assert_eq!(by_one.power_table(), &table[..]);
    // One word a clock either way: the pairs save (len - 1) / 2 clocks exactly.
    assert_eq!(
        one.counters.clocks - two.counters.clocks,
        u64::from(len - 1) / 2
    );
    // The first table word waits for the span to leave the pipeline: wherever the pointer
    // changes, the clock before had nothing in the array or the pipeline.
    for w in rows.rows.windows(2) {
        if w[1][0] != w[0][0] {
            assert_eq!(&w[0][1..], &[0, 0, 0], "{w:?}");
        }
    }
    assert_eq!(two.counters.pixels, 40);
}

#[test]
fn frame_clears_every_pixel_written_since_the_last_frame() {
    // Spans on several rows (one wrapping x past the coordinate range back to the row's
    // start), then a smaller FRAME and one span: the memory must be as a new chip leaves it
    // after the second frame alone, stepped clock by clock or run untraced.
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = loadable(&spec, [90.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let top = (1u32 << spec.frame.coord_bits) - 2;
    let second = |e: &mut Enc| {
        e.frame(32, 4).mode(mode.code).tri(&mode, 0, &regs);
        e.span(&mode, 3, 1, 5, loadable_z(&spec, 0.5), &regs);
    };
    let mut e = Enc::new(&spec);
    e.frame(64, 8).mode(mode.code).tri(&mode, 0, &regs);
    // (The wrapping span on the lowest row: a clear of only the columns x .. x + count would
    // miss its pixels at the row's start.)
    for (x, y, n) in [(top, 2, 5), (10, 5, 20), (60, 6, 4)] {
        e.span(&mode, x, y, n, loadable_z(&spec, 0.25), &regs);
    }
    second(&mut e);
    let mut alone = Enc::new(&spec);
    second(&mut alone);
    let mut want = Chip::new(&spec, 64, 8);
    run(&mut want, &alone.words, &mut NoProbe, None);
    assert!(want.frame_buffer().iter().any(|&p| p != 0));
    for traced in [false, true] {
        let mut chip = Chip::new(&spec, 64, 8);
        let r = if traced {
            let mut probe = Rows::new(&chip, &[]);
            run(&mut chip, &e.words, &mut probe, None)
        } else {
            run(&mut chip, &e.words, &mut NoProbe, None)
        };
        // The wrapping span's first two pixels are outside the frame.
        assert_eq!(r.status.errors, err::ADDR);
        assert_eq!(chip.frame_buffer(), want.frame_buffer(), "traced {traced}");
        assert_eq!(chip.z_buffer(), want.z_buffer(), "traced {traced}");
    }
}

#[test]
fn a_clock_without_a_span_is_idle_only_once_the_stream_has_ended_and_the_front_end_is_empty() {
    // A span, then TABLE words that wait in the FIFO for the pipeline to drain: after the
    // last word is on the bus (end of stream from the next clock), the array has no span for
    // the pipeline's drain clocks while the FIFO still holds words. Those clocks are stalls;
    // a clock is idle only with the stream ended, the FIFO empty and the decoder idle (as the
    // clock starts: the snapshot's registered state).
    let spec = Spec::builtin();
    let mode = spec.mode_by_name("linear").unwrap();
    let regs = loadable(&spec, [50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut e = Enc::new(&spec);
    e.frame(64, 1).mode(mode.code).tri(&mode, 0, &regs);
    e.span(&mode, 0, 0, 20, 0, &regs);
    for i in 0..5 {
        e.table(i, i);
    }
    let mut chip = Chip::new(&spec, 64, 1);
    let names = ["array.active", "fifo.level", "dec.busy", "bus.eos"];
    let mut rows = Rows::new(&chip, &names);
    let r = run(&mut chip, &e.words, &mut rows, None);
    assert_eq!(r.status.errors, 0, "{}", r.status.describe());
    let (mut eos_seen, mut idle, mut stall, mut waiting_words_after_eos) = (false, 0, 0, 0);
    for row in &rows.rows {
        let (active, level, busy, eos) = (row[0] == 1, row[1], row[2] == 1, row[3] == 1);
        if !active {
            if eos_seen && level == 0 && !busy {
                idle += 1;
            } else {
                stall += 1;
                waiting_words_after_eos += u64::from(eos_seen && level > 0);
            }
        }
        eos_seen |= eos;
    }
    assert!(
        waiting_words_after_eos > 0,
        "the stream never ends with words waiting"
    );
    assert_eq!(
        (r.counters.idle_clocks, r.counters.stall_clocks),
        (idle, stall)
    );
}
