//! One triangle's command words: TRI with its constant registers, then a SPAN (or SPAN_NEXT)
//! per row, each span held to the register-range contract.

use crate::contract::{prove, ChannelRange, Proof, RangeStats, Z_CHANNEL};
use crate::encode::Encoder;
use crate::load::RegLoad;
use crate::methods::{Channels, Gradient, Method};
use crate::{hex, triangle_channels_with, RegValue, SpanSetup, TriangleSetup};
use shadelsi_raster::{Coverage, Span};
use shadelsi_scene::ScreenScene;
use shadelsi_spec::{Mode, Opcodes, RegId, Spec};

/// What the setup of one triangle needs from the spec for its mode.
pub(crate) struct ModePlan<'a> {
    pub mode: &'a Mode,
    pub table: bool,
    pub tri: Vec<RegLoad>,
    pub span: Vec<RegLoad>,
    /// Words of one SPAN command (header, count, z, span registers).
    pub span_words: usize,
    /// The contract's view of each channel of the mode: (channel, its range).
    pub ranges: Vec<(u8, ChannelRange)>,
}

impl<'a> ModePlan<'a> {
    pub fn new(spec: &Spec, modes: &[Mode], mode: &'a Mode) -> ModePlan<'a> {
        let words = |regs: &[RegId]| -> Vec<RegLoad> {
            regs.iter()
                .map(|r| RegLoad::new(*r, spec.load_of(*r)))
                .collect()
        };
        let span = words(&mode.span_regs);
        let span_words = 2
            + spec.words_for(spec.load_z().carried.width) as usize
            + span
                .iter()
                .map(|r| spec.words_for(r.width()) as usize)
                .sum::<usize>();
        let o = &spec.output;
        let ranges = mode
            .channels
            .iter()
            .map(|&chan| {
                let loads: Vec<_> = (0..=mode.degree as u8)
                    .map(|idx| spec.load_of(RegId { chan, idx }))
                    .collect();
                // What the output stage clamps each channel to (hw-spec/README.md, Output
                // stage): the diffuse tap is max(0, d) and any d at full scale or above
                // saturates the pixel; the table address is clamp(s, 0, 1).
                let (reg, clamp) = if chan == 0 {
                    (spec.channels.d, [0.0, o.full_scale()])
                } else {
                    (spec.channels.s, [0.0, 1.0])
                };
                (chan, ChannelRange::new(&loads, reg, clamp))
            })
            .collect();
        ModePlan {
            mode,
            table: modes
                .iter()
                .any(|m| m.code == mode.code && m.specular_table),
            tri: words(&mode.tri_regs),
            span,
            span_words,
            ranges,
        }
    }
}

/// One triangle's result: its words are `words[start..end]` of its chunk's buffer (TRI then
/// SPANs; empty when it was skipped or has no spans).
pub(crate) struct TriOut {
    pub rec: Option<Box<TriangleSetup>>,
    pub err: Option<String>,
    pub mode: u32,
    pub material: usize,
    pub table: bool,
    pub end: usize,
    pub spans: usize,
    pub pixels: u64,
    pub reseeded: usize,
    pub range: RangeStats,
    /// The spans' loaded registers, when asked for ([`TriContext::body`]).
    pub raw: Vec<RawSpan>,
}

/// One span as the chip's registers hold it after its SPAN: its pixel count and
/// per channel the registers f, D1, D2, D3 (the TRI's top difference included), as loaded.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawSpan {
    pub count: u32,
    pub regs: [[i64; 4]; 2],
}

impl TriOut {
    /// The result of a triangle with no words yet, its words starting at `start`.
    pub fn empty(plan: &ModePlan, material: usize, start: usize) -> TriOut {
        TriOut {
            rec: None,
            err: None,
            mode: plan.mode.code,
            material,
            table: plan.table,
            end: start,
            spans: 0,
            pixels: 0,
            reseeded: 0,
            range: RangeStats::default(),
            raw: Vec::new(),
        }
    }
}

/// Everything the per-triangle setup reads, shared by the worker threads.
pub(crate) struct TriContext<'a> {
    pub spec: &'a Spec,
    pub scene: &'a ScreenScene,
    pub grads: &'a [Vec<Option<Gradient>>],
    pub method: Method,
    pub full_scale: f64,
    pub plans: Vec<ModePlan<'a>>,
    pub lz: RegLoad,
    pub ldz: RegLoad,
    /// The depth register under the contract (z, dz): the key is clamp(z, 0, 1 - 2^-zbuf).
    pub zrange: ChannelRange,
    /// Keep per-triangle records; and per-span records.
    pub keep: bool,
    pub detail: bool,
    /// Every mode of the spec, in `Spec::modes` order (kai-adaptive's choices index it).
    pub mode_plans: Vec<ModePlan<'a>>,
    /// kai-adaptive's choice per triangle.
    pub adaptive: Option<&'a crate::adaptive::Plan>,
}

/// The running state of one triangle's spans.
struct SpanState {
    /// The scanline of the last SPAN: a span on the row below goes as SPAN_NEXT.
    last_y: Option<u32>,
    spans: usize,
    pixels: u64,
    reseeded: usize,
    range: RangeStats,
    out: Vec<SpanSetup>,
    /// Collect [`RawSpan`]s, starting from these TRI registers.
    raw: Option<[[i64; 4]; 2]>,
    raws: Vec<RawSpan>,
}

/// One span's start values: per channel [f, D1, D2, D3] (the top difference is the
/// triangle's), and the depth [z, dz].
struct Starts {
    chan: [[f64; 4]; 2],
    z: [f64; 4],
}

/// The per-triangle constant of register index `idx` (D1 of a linear, D2 of a quadratic, D3
/// of a cubic channel): `idx! * c[idx][0]`, the leading forward difference along x.
pub(crate) fn leading(p: &crate::Poly2, idx: u8) -> f64 {
    let k = idx as usize;
    let fact: f64 = (1..=k).map(|v| v as f64).product();
    fact * p.c[k][0]
}

impl<'a> TriContext<'a> {
    fn ops(&self) -> &Opcodes {
        &self.spec.opcodes
    }

    /// The setup of triangle `t` of mesh `mi`, appended to `enc`: in its material's mode with
    /// the method's channels, or (kai-adaptive) in the mode and with the channels its plan
    /// chose.
    pub fn triangle(&self, enc: &mut Encoder, mi: usize, t: usize) -> TriOut {
        let material = self.scene.meshes[mi].material;
        let cov = match self.coverage(mi, t) {
            Ok(c) => c,
            Err(e) => {
                let mut out = TriOut::empty(&self.plans[material], material, enc.len());
                out.err = Some(e);
                return out;
            }
        };
        let (plan, ch) = match self.adaptive {
            Some(a) => match a.choice(mi, t) {
                Some(c) => (&self.mode_plans[c.mode], Some(c.channels.clone())),
                None => (&self.plans[material], None),
            },
            None => (
                &self.plans[material],
                triangle_channels_with(
                    self.scene,
                    self.grads,
                    self.method,
                    self.full_scale,
                    mi,
                    t,
                    self.keep,
                ),
            ),
        };
        let Some(ch) = ch else {
            let mut out = TriOut::empty(plan, material, enc.len());
            out.err = Some(format!(
                "mesh {mi} triangle {t}: skipped, degenerate normals or position"
            ));
            return out;
        };
        self.body(enc, mi, t, &cov, plan, ch, false)
    }

    /// The coverage of triangle `t` of mesh `mi`, or why it is skipped.
    pub fn coverage(&self, mi: usize, t: usize) -> Result<Coverage, String> {
        let mesh = &self.scene.meshes[mi];
        let p = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
        Coverage::new(p.map(|v| [v[0], v[1]]))
            .map_err(|e| format!("mesh {mi} triangle {t}: skipped, {e}"))
    }

    /// The words of triangle `t` of mesh `mi` in mode `plan` with channels `ch`, appended to
    /// `enc`; with `raw`, each span's loaded registers are kept in [`TriOut::raw`].
    #[allow(clippy::too_many_arguments)]
    pub fn body(
        &self,
        enc: &mut Encoder,
        mi: usize,
        t: usize,
        cov: &Coverage,
        plan: &ModePlan,
        ch: Channels,
        raw: bool,
    ) -> TriOut {
        let scene = self.scene;
        let mesh = &scene.meshes[mi];
        let idx = mesh.triangles[t];
        let start = enc.len();
        let mut out = TriOut::empty(plan, mesh.material, start);
        // TRI: dz then the mode's triangle registers (constant over the triangle).
        let dz = ch.z.c[1][0];
        let dzq = self.ldz.quantize(dz);
        enc.command(self.ops().tri, &[]);
        enc.value(dzq, self.ldz.width());
        let mut tri_values = Vec::new();
        let mut tri_regs = [[0i64; 4]; 2];
        for r in &plan.tri {
            let v = chan_poly(&ch, r.reg.chan).map_or(0.0, |p| leading(p, r.reg.idx));
            let q = r.quantize(v);
            enc.value(q, r.width());
            tri_regs[r.reg.chan as usize][r.reg.idx as usize] = r.ld.to_register(q);
            if self.keep {
                tri_values.push(RegValue {
                    reg: r.reg.name(),
                    value: r.ld.to_register(q),
                });
            }
        }
        enc.end_command();
        let tri_end = enc.len();
        let mut st = SpanState {
            last_y: None,
            spans: 0,
            pixels: 0,
            reseeded: 0,
            range: RangeStats::default(),
            out: Vec::new(),
            raw: raw.then_some(tri_regs),
            raws: Vec::new(),
        };
        let max_span = self.spec.frame.max_span;
        cov.for_each_span(scene.width, scene.height, |s: Span| {
            let mut x = s.x0;
            while x <= s.x1 {
                let last = (x + max_span - 1).min(s.x1);
                if x > s.x0 {
                    st.reseeded += 1;
                }
                self.segment(enc, &mut st, plan, &ch, dz, s.y, x, last);
                x = last + 1;
            }
        });
        out.rec = self.keep.then(|| {
            Box::new(TriangleSetup {
                mesh: mi,
                triangle: t,
                vertices: idx,
                mode: plan.mode.name.clone(),
                material: mesh.material,
                tri_values,
                tri_words: hex(&enc.words()[start..tri_end], self.spec.bus.width),
                dz: self.ldz.ld.to_register(dzq),
                channels: ch,
                spans: std::mem::take(&mut st.out),
            })
        });
        if st.spans == 0 {
            // Entirely outside the image: nothing to send.
            enc.truncate(start);
        }
        out.end = enc.len();
        out.spans = st.spans;
        out.pixels = st.pixels;
        out.reseeded = st.reseeded;
        out.range = st.range;
        out.raw = st.raws;
        out
    }

    /// The start values of a span on row `y` from pixel `x`.
    fn starts(&self, plan: &ModePlan, ch: &Channels, dz: f64, y: u32, x: u32) -> Starts {
        let (yc, xc) = (f64::from(y) + 0.5, f64::from(x) + 0.5);
        let mut chan = [[0.0; 4]; 2];
        for &(c, _) in &plan.ranges {
            if let Some(p) = chan_poly(ch, c) {
                let mut d = p.span_differences(yc, xc);
                // The top difference is the triangle's register (the same f64, see
                // `leading`; taken from there so the contract sees what is loaded).
                let deg = plan.mode.degree as u8;
                d[deg as usize] = leading(p, deg);
                chan[c as usize] = d;
            }
        }
        Starts {
            chan,
            z: [ch.z.eval(xc, yc), dz, 0.0, 0.0],
        }
    }

    /// The channels the contract checks: the mode's, then depth.
    fn checked<'s>(
        &'s self,
        plan: &'s ModePlan,
        v: &'s Starts,
    ) -> impl Iterator<Item = (usize, &'s ChannelRange, [f64; 4])> + 's {
        plan.ranges
            .iter()
            .map(|(chan, r)| (*chan as usize, r, v.chan[*chan as usize]))
            .chain(std::iter::once((Z_CHANNEL, &self.zrange, v.z)))
    }

    /// One span of at most `frame.max_span` pixels, held to the contract.
    #[allow(clippy::too_many_arguments)]
    fn segment(
        &self,
        enc: &mut Encoder,
        st: &mut SpanState,
        plan: &ModePlan,
        ch: &Channels,
        dz: f64,
        y: u32,
        x0: u32,
        x1: u32,
    ) {
        let v = self.starts(plan, ch, dz, y, x0);
        match prove(self.checked(plan, &v), x1 - x0 + 1) {
            Proof::Bound => st.range.proven_bound += 1,
            Proof::Exact => st.range.proven_exact += 1,
            Proof::Exit { chan, .. } => {
                st.range.split += 1;
                st.range.left_range[chan] += 1;
                self.split(enc, st, plan, ch, dz, y, x0, x1);
                return;
            }
        }
        self.emit(enc, st, plan, &v, y, x0, x1);
    }

    /// A span some channel would leave its range on: its in-range runs as spans of their own
    /// (each proven exactly from its own start values), and a pixel whose start value itself is
    /// out of range alone, with that value clamped ([`ChannelRange::clamped`]).
    #[allow(clippy::too_many_arguments)]
    fn split(
        &self,
        enc: &mut Encoder,
        st: &mut SpanState,
        plan: &ModePlan,
        ch: &Channels,
        dz: f64,
        y: u32,
        x0: u32,
        x1: u32,
    ) {
        let mut x = x0;
        while x <= x1 {
            let mut v = self.starts(plan, ch, dz, y, x);
            let n = x1 - x + 1;
            let run = self
                .checked(plan, &v)
                .filter_map(|(_, r, s)| r.first_exit(&s, n))
                .min()
                .unwrap_or(n);
            let last = if run > 0 {
                x + run - 1
            } else {
                for (c, r) in &plan.ranges {
                    let f = &mut v.chan[*c as usize][0];
                    *f = r.clamped(*f);
                }
                v.z[0] = self.zrange.clamped(v.z[0]);
                st.range.clamped_pixels += 1;
                x
            };
            st.range.split_pieces += 1;
            self.emit(enc, st, plan, &v, y, x, last);
            x = last + 1;
        }
    }

    /// The SPAN (or SPAN_NEXT) command of pixels x0..=x1 on row y with start values `v`.
    #[allow(clippy::too_many_arguments)]
    fn emit(
        &self,
        enc: &mut Encoder,
        st: &mut SpanState,
        plan: &ModePlan,
        v: &Starts,
        y: u32,
        x0: u32,
        x1: u32,
    ) {
        let f = &self.spec.frame;
        let ops = self.ops();
        let span_start = enc.len();
        let count = u64::from(x1 - x0 + 1);
        if st.last_y.is_some_and(|ly| ly + 1 == y) {
            enc.command(
                ops.span_next,
                &[(u64::from(x0), f.coord_bits), (count, f.count_bits)],
            );
        } else {
            let c = f.coord_bits;
            enc.command(ops.span, &[(u64::from(x0), c), (u64::from(y), c)]);
            enc.count(count, f.count_bits);
        }
        st.last_y = Some(y);
        let zq = self.lz.quantize(v.z[0]);
        enc.value(zq, self.lz.width());
        let mut vals = Vec::new();
        let mut regs = st.raw.unwrap_or_default();
        for r in &plan.span {
            let q = r.quantize(v.chan[r.reg.chan as usize][r.reg.idx as usize]);
            enc.value(q, r.width());
            regs[r.reg.chan as usize][r.reg.idx as usize] = r.ld.to_register(q);
            if self.detail {
                vals.push(RegValue {
                    reg: r.reg.name(),
                    value: r.ld.to_register(q),
                });
            }
        }
        enc.end_command();
        if self.detail {
            st.out.push(SpanSetup {
                y,
                x_first: x0,
                x_last: x1,
                z: self.lz.ld.to_register(zq),
                values: vals,
                words: hex(&enc.words()[span_start..], self.spec.bus.width),
            });
        }
        if st.raw.is_some() {
            st.raws.push(RawSpan {
                count: count as u32,
                regs,
            });
        }
        st.spans += 1;
        st.pixels += count;
    }
}

fn chan_poly(ch: &Channels, c: u8) -> Option<&crate::Poly2> {
    if c == 0 {
        Some(&ch.d)
    } else {
        ch.s.as_ref()
    }
}
