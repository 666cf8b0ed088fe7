//! Every spec that validates generates RTL that passes `verilator --lint-only -Wall` (issue
//! 18): the built-in spec and each of its one-mode chips, the edge cases the fuzz campaign
//! found (a `frame.max_span` of 2^count_bits - 1; `frame.coord_bits` 5 and 6), and a bounded
//! sample of generated valid specs. Needs verilator (`scripts/install-hdl-tools.sh`); without
//! it every test here fails with the tool's name.

use proptest::prelude::*;
use shadelsi_spec::{mask, Spec};

/// Generate, write and lint the RTL of `spec`; panics with the warnings or the refusal.
fn lint(spec: &Spec, what: &str) {
    spec.validate(what)
        .unwrap_or_else(|e| panic!("{what}: not a valid spec: {e}"));
    let dir = tempfile::tempdir().unwrap();
    if let Err(e) = shadelsi_rtl::write_and_check(spec, None, dir.path(), true, false) {
        panic!(
            "{what}: {e}\nspec: {}",
            serde_json::to_string(spec).unwrap()
        );
    }
}

#[test]
fn the_built_in_spec_and_each_one_mode_chip_lint_clean() {
    let spec = Spec::builtin();
    lint(&spec, "built-in");
    for m in &spec.modes {
        let one = shadelsi_rtl::spec_for_mode(&spec, &m.name).unwrap();
        lint(&one, &format!("built-in, mode {} only", m.name));
    }
}

#[test]
fn a_max_span_of_the_whole_count_field_lints_clean() {
    // Was: %Warning-CMPCONST (pend_count <= MAX_SPAN is always true).
    let mut spec = Spec::builtin();
    spec.frame.max_span = mask(spec.frame.count_bits) as u32;
    lint(&spec, "max_span 2^count_bits - 1");
}

#[test]
fn small_frames_lint_clean() {
    // Was: %Warning-SELRANGE in shadelsi_fbmem.v (a 16-bit memory index taken from the
    // 11- or 13-bit frame-buffer address).
    for coord_bits in [1, 5, 6, 7, 8] {
        let mut spec = Spec::builtin();
        spec.frame.coord_bits = coord_bits;
        lint(&spec, &format!("coord_bits {coord_bits}"));
    }
}

/// A generated spec: the built-in one with its widths, depths, output stage and schedules
/// drawn at random within what the RTL supports (a FIFO and a span queue of 2 or more, a
/// power table of 2 address bits or more); the draws that do not validate are skipped.
#[derive(Debug, Clone)]
struct Draw {
    coord_bits: u32,
    count_bits: u32,
    max_span: u64,
    bus_width: u32,
    fifo_depth: u32,
    span_queue: u32,
    adders: u32,
    /// Per mode: in two clocks (split by the bits), the top difference per span.
    schedules: Vec<(bool, u32, bool)>,
    pixel_bits: u32,
    out_frac: u32,
    table_addr_bits: u32,
    table_interp_bits: u32,
    d_frac: u32,
    s_extra: u32,
    zbuf_bits: u32,
    /// Bits each load drops below its register's width (cut to the fraction).
    load_drop: [u32; 4],
}

impl Draw {
    fn spec(&self) -> Option<Spec> {
        let mut s = Spec::builtin();
        s.frame.coord_bits = self.coord_bits;
        s.frame.count_bits = self.count_bits;
        s.frame.max_span = (self.max_span % mask(self.count_bits)) as u32 + 1;
        s.bus.width = self.bus_width;
        s.bus.fifo_depth = self.fifo_depth;
        s.timing.span_queue = self.span_queue;
        let mut widest = 0;
        for (m, &(two, split, top_per_span)) in s.modes.iter_mut().zip(&self.schedules) {
            let all = m.phases.concat();
            m.phases = if two {
                // Each adder in phase 0 or 1, never before the one below it in its chain.
                let mut out = vec![vec![], vec![]];
                let mut last = [0usize; 2];
                for (i, a) in all.into_iter().enumerate() {
                    let c = usize::from(a[0].starts_with("s."));
                    last[c] = last[c].max((split >> i) as usize & 1);
                    out[last[c]].push(a);
                }
                out
            } else {
                vec![all]
            };
            widest = m.phases.iter().map(Vec::len).fold(widest, usize::max);
            if top_per_span {
                m.span_regs.append(&mut m.tri_regs);
            }
        }
        s.timing.adders = self.adders.max(widest as u32);
        let o = &mut s.output;
        o.pixel_bits = self.pixel_bits;
        o.frac = self.out_frac;
        o.table_frac = o.table_frac.min(self.out_frac);
        o.table_addr_bits = self.table_addr_bits;
        o.table_interp_bits = self.table_interp_bits;
        // Channel d with the integer bits it needs (twice the full scale) and a sign.
        s.channels.d.frac = self.d_frac.max(self.out_frac);
        s.channels.d.width = (self.pixel_bits + 2 + s.channels.d.frac).min(64);
        let s_frac = self.table_addr_bits + self.table_interp_bits + 1 + self.s_extra;
        s.channels.s.frac = s_frac;
        s.channels.s.width = (s_frac + 2).min(64);
        s.depth.zbuf_bits = self.zbuf_bits;
        for (k, drop) in self.load_drop.iter().enumerate() {
            let (d, sc) = (s.channels.d, s.channels.s);
            s.loads.d[k] = d.width - drop.min(&d.frac);
            s.loads.s[k] = sc.width - drop.min(&sc.frac);
        }
        s.validate("generated").ok().map(|_| s)
    }
}

fn draw() -> impl Strategy<Value = Draw> {
    let modes = Spec::builtin().modes.len();
    (
        (
            1u32..=12,
            1u32..=12,
            any::<u64>(),
            prop_oneof![Just(28u32), Just(32), Just(40), Just(64)],
        ),
        (2u32..=20, 2u32..=6, 1u32..=8),
        proptest::collection::vec((any::<bool>(), any::<u32>(), any::<bool>()), modes),
        (4u32..=8, 0u32..=6, 2u32..=12, 0u32..=6),
        (
            4u32..=44,
            0u32..=8,
            1u32..=24,
            [0u32..=24, 0u32..=24, 0u32..=8, 0u32..=8],
        ),
    )
        .prop_map(|(frame, queues, schedules, out, regs)| Draw {
            coord_bits: frame.0,
            count_bits: frame.1,
            // A third of the draws take the whole count field (the CMPCONST case).
            max_span: if frame.2 % 3 == 0 {
                u64::MAX - 1
            } else {
                frame.2
            },
            bus_width: frame.3,
            fifo_depth: queues.0,
            span_queue: queues.1,
            adders: queues.2,
            schedules,
            pixel_bits: out.0,
            out_frac: out.1,
            table_addr_bits: out.2,
            table_interp_bits: out.3,
            d_frac: regs.0,
            s_extra: regs.1,
            zbuf_bits: regs.2,
            load_drop: regs.3,
        })
}

proptest! {
    // Bounded: 24 generated specs, two verilator runs each (about a minute on two busy cores).
    #![proptest_config(ProptestConfig { cases: 24, max_global_rejects: 10_000, ..ProptestConfig::default() })]
    #[test]
    fn every_generated_valid_spec_lints_clean(d in draw()) {
        let spec = d.spec();
        prop_assume!(spec.is_some());
        lint(&spec.unwrap(), &format!("{d:?}"));
    }
}

/// The generator reaches valid specs, and some with max_span 2^count_bits - 1.
#[test]
fn the_generator_reaches_valid_specs_and_the_edge_cases() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut valid, mut whole_count, mut small) = (0, 0, 0);
    for _ in 0..200 {
        let Some(s) = draw().new_tree(&mut runner).unwrap().current().spec() else {
            continue;
        };
        valid += 1;
        whole_count += usize::from(u64::from(s.frame.max_span) == mask(s.frame.count_bits));
        small += usize::from(s.frame.coord_bits <= 6);
    }
    assert!(valid > 60, "only {valid} of 200 draws are valid");
    assert!(
        whole_count > 10 && small > 10,
        "max_span = mask {whole_count}, coord <= 6 {small}"
    );
}
