//! Host-side setup for shadelsi: from a screen-space scene to exactly the command words the
//! chip consumes.
//!
//! For each triangle and method it computes the normal control points and the channel
//! polynomials (`methods`), and for each span the forward-difference start values quantised
//! to the hw-spec formats with round-to-nearest; it packs the command words (bit layout from
//! the hw-spec, packed with bitvec) and the power table of each material.
//!
//! It must not depend on the hw model, the reference renderer, the trace crate or the CLI.

pub mod methods;
pub mod poly;

pub use methods::{
    channels, vertex_gradients, Channels, ControlPoints, Gradient, Method, TriInput,
};
pub use poly::Poly2;

use rayon::prelude::*;
use serde::Serialize;
use shadelsi_raster::{Coverage, Span};
use shadelsi_scene::{Material, ScreenScene};
use shadelsi_spec::{Load, Mode, RegId, Spec};

/// How the host chooses the chip mode for a triangle: the mode whose `methods` lists the
/// method, preferring one without the power table when the material has no specular term.
pub fn choose_mode<'a>(modes: &'a [Mode], method: Method, material: &Material) -> Option<&'a Mode> {
    let cands: Vec<&Mode> = modes
        .iter()
        .filter(|m| m.methods.iter().any(|n| n == method.name()) && m.degree >= method.degree())
        .collect();
    let want_table = material.specular > 0.0 && method != Method::Gouraud;
    cands
        .iter()
        .find(|m| m.specular_table == want_table)
        .or(cands.first())
        .copied()
}

/// The power table of a material: entry i = 255 ks (i / 2^T)^m, quantised to the entry format.
pub fn power_table(spec: &Spec, m: &Material) -> Vec<u32> {
    let o = &spec.output;
    let f = o.table_fixed();
    let n = o.table_len();
    let full = (1u64 << o.table_addr_bits) as f64;
    (0..n)
        .map(|i| {
            let v = methods::LSB_PER_UNIT * m.specular * (i as f64 / full).powf(m.shininess);
            let q = (v * (2f64).powi(f.frac as i32)).round();
            q.clamp(0.0, f.mask() as f64) as u32
        })
        .collect()
}

/// The ambient register value of a material.
pub fn ambient_value(spec: &Spec, m: &Material) -> u32 {
    let f = spec.output.ambient_fixed();
    let q = (methods::LSB_PER_UNIT * m.ambient * (2f64).powi(f.frac as i32)).round();
    q.clamp(0.0, f.mask() as f64) as u32
}

/// The command-word bit layout, packed with bitvec: the reference definition of the layout.
/// [`Encoder`] packs with plain shifts and masks (the setup's hot path); the two agree for
/// every valid field (`tests/encoder.rs` checks it, against a third plain packer too).
pub mod bitpack {
    use bitvec::prelude::*;

    /// A header word of a `bus`-bit bus: `fields` (value, width) packed from bit 0 upward,
    /// each value cut to its width, and `op` in the top `op_bits` bits.
    pub fn header(bus: u32, op_bits: u32, op: u32, fields: &[(u64, u32)]) -> u64 {
        let mut w = BitArray::<[u64; 1], Lsb0>::ZERO;
        let mut pos = 0usize;
        for &(v, width) in fields {
            let width = width as usize;
            if width > 0 {
                w[pos..pos + width].store_le(v & shadelsi_spec::mask(width as u32));
            }
            pos += width;
        }
        let bus = bus as usize;
        w[bus - op_bits as usize..bus].store_le(op);
        w[..bus].load_le::<u64>()
    }

    /// The low `width` bits of `raw` as ceil(width / bus) words of a `bus`-bit bus, low word
    /// first.
    pub fn value(bus: u32, raw: i64, width: u32, out: &mut Vec<u64>) {
        let v = raw as u64;
        let bits = &v.view_bits::<Lsb0>()[..width as usize];
        for chunk in bits.chunks(bus as usize) {
            out.push(chunk.load_le::<u64>());
        }
    }
}

/// [`bitpack::header`] with shifts and masks.
#[inline]
fn pack_header(bus: u32, op_bits: u32, op: u32, fields: &[(u64, u32)]) -> u64 {
    assert!(bus <= 64 && op_bits <= bus, "bus layout out of range");
    let mut w = 0u64;
    let mut pos = 0u32;
    for &(v, width) in fields {
        if width > 0 {
            assert!(pos + width <= 64, "header fields exceed 64 bits");
            w |= (v & shadelsi_spec::mask(width)) << pos;
        }
        pos += width;
    }
    let sh = bus - op_bits;
    let om = shadelsi_spec::mask(op_bits);
    w = (w & !(om << sh)) | ((u64::from(op) & om) << sh);
    w & shadelsi_spec::mask(bus)
}

/// [`bitpack::value`] with shifts and masks.
#[inline]
fn pack_value(bus: u32, raw: i64, width: u32, out: &mut Vec<u64>) {
    assert!(width <= 64 && bus > 0, "value layout out of range");
    let v = raw as u64;
    let mut c = 0;
    while c < width {
        let n = bus.min(width - c);
        out.push((v >> c) & shadelsi_spec::mask(n));
        c += bus;
    }
}

/// Packs command words with the hw-spec's bit layout (defined by [`bitpack`]).
#[derive(Debug, Clone)]
pub struct Encoder {
    bus: u32,
    op_bits: u32,
    coord_bits: u32,
    /// TABLE and TABLE_PAIR: opcodes, entry width, address width.
    op_table: u32,
    op_table_pair: u32,
    entry_bits: u32,
    index_bits: u32,
    words: Vec<u64>,
}

impl Encoder {
    pub fn new(spec: &Spec) -> Encoder {
        Encoder {
            bus: spec.bus.width,
            op_bits: spec.bus.opcode_bits,
            coord_bits: spec.frame.coord_bits,
            op_table: spec.opcodes.table,
            op_table_pair: spec.opcodes.table_pair,
            entry_bits: spec.output.table_fixed().width,
            index_bits: spec.output.table_index_bits(),
            words: Vec::new(),
        }
    }
    /// A header word: `fields` (value, width) packed from bit 0 upward, opcode in the top bits.
    pub fn header(&mut self, op: u32, fields: &[(u64, u32)]) {
        let w = pack_header(self.bus, self.op_bits, op, fields);
        self.words.push(w);
    }
    /// A register value of `width` bits, as ceil(width / bus) words, low word first.
    pub fn value(&mut self, raw: i64, width: u32) {
        pack_value(self.bus, raw, width, &mut self.words);
    }
    /// A whole power table from address 0: TABLE for entry 0 (which sets the table pointer to
    /// 1), then TABLE_PAIR for two entries a word, and TABLE for an odd last entry. 4,097
    /// entries take 2,049 words.
    pub fn power_table(&mut self, table: &[u32]) {
        let Some((first, rest)) = table.split_first() else {
            return;
        };
        let (tw, ib) = (self.entry_bits, self.index_bits);
        self.header(self.op_table, &[(u64::from(*first), tw), (0, ib)]);
        let mut pairs = rest.chunks_exact(2);
        for p in &mut pairs {
            self.header(
                self.op_table_pair,
                &[(u64::from(p[0]), tw), (u64::from(p[1]), tw)],
            );
        }
        if let [e] = pairs.remainder() {
            let last = (table.len() - 1) as u64;
            self.header(self.op_table, &[(u64::from(*e), tw), (last, ib)]);
        }
    }
    /// Header of a two-coordinate command (SPAN: x, y; FRAME: width, height).
    pub fn header_xy(&mut self, op: u32, x: u32, y: u32) {
        let c = self.coord_bits;
        self.header(op, &[(u64::from(x), c), (u64::from(y), c)]);
    }
    pub fn words(&self) -> &[u64] {
        &self.words
    }
    pub fn len(&self) -> usize {
        self.words.len()
    }
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }
    pub fn into_words(self) -> Vec<u64> {
        self.words
    }
    fn reserve(&mut self, n: usize) {
        self.words.reserve(n);
    }
    fn truncate(&mut self, n: usize) {
        self.words.truncate(n);
    }
}

/// A register and the integer loaded into it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RegValue {
    pub reg: String,
    pub value: i64,
}

/// One span as sent to the chip.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpanSetup {
    pub y: u32,
    pub x_first: u32,
    pub x_last: u32,
    /// Depth start value (depth format).
    pub z: i64,
    /// The span registers of the mode, in load order.
    pub values: Vec<RegValue>,
    /// The span's command words, hex.
    pub words: Vec<String>,
}

/// One triangle's setup.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TriangleSetup {
    pub mesh: usize,
    pub triangle: usize,
    pub vertices: [u32; 3],
    pub mode: String,
    pub material: usize,
    #[serde(flatten)]
    pub channels: Channels,
    /// dz per pixel (depth format).
    pub dz: i64,
    /// The triangle registers of the mode.
    pub tri_values: Vec<RegValue>,
    /// The TRI command words, hex.
    pub tri_words: Vec<String>,
    /// Present when detail was asked for.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spans: Vec<SpanSetup>,
}

/// Totals of a setup.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SetupStats {
    pub triangles: usize,
    pub spans: usize,
    pub pixels: u64,
    /// Spans split because they exceed `frame.max_span` (each extra segment re-seeds).
    pub reseeded: usize,
    pub degenerate: usize,
    pub words: usize,
    pub table_loads: usize,
    /// Command words of the power-table loads (TABLE and TABLE_PAIR), of `words`.
    pub table_words: usize,
}

/// The whole setup of a frame.
#[derive(Debug, Clone, Serialize)]
pub struct Setup {
    pub scene: String,
    pub method: Method,
    pub spec: String,
    pub width: u32,
    pub height: u32,
    pub stats: SetupStats,
    pub warnings: Vec<String>,
    pub power_tables: Vec<Vec<u32>>,
    pub ambient: Vec<u32>,
    pub triangles: Vec<TriangleSetup>,
    #[serde(skip)]
    pub words: Vec<u64>,
}

/// Options for [`setup`].
#[derive(Debug, Clone, Copy, Default)]
pub struct SetupOptions {
    /// Keep per-span start values and words in [`TriangleSetup::spans`] (for `shadelsi setup`).
    pub detail: bool,
    /// Keep per-triangle records at all (off for benchmarks).
    pub skip_triangles: bool,
}

/// Setup errors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SetupError {
    /// The spec's mode table has no mode for this method.
    NoMode(Method),
    /// The image is larger than the chip's coordinate registers.
    FrameTooLarge { width: u32, height: u32, max: u64 },
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupError::NoMode(m) => write!(f, "the hw-spec mode table has no mode for method {m}"),
            SetupError::FrameTooLarge { width, height, max } => write!(
                f,
                "the image is {width}x{height}, the chip's coordinate registers hold at most {max}"
            ),
        }
    }
}
impl std::error::Error for SetupError {}

/// Forward-difference start values of one span for one channel, as the register values the
/// loads of the spec produce (rounded to nearest at each load's precision).
pub fn quantized_differences(spec: &Spec, chan: u8, p: &Poly2, y: u32, x_first: u32) -> [i64; 4] {
    let d = p.span_differences(f64::from(y) + 0.5, f64::from(x_first) + 0.5);
    let mut out = [0; 4];
    for (k, o) in out.iter_mut().enumerate() {
        let ld = spec.load_of(RegId { chan, idx: k as u8 });
        *o = ld.to_register(ld.quantize(d[k]));
    }
    out
}

/// The triangle inputs of every triangle in scene order, with kai-smooth gradients.
pub fn prepare(scene: &ScreenScene, method: Method) -> Vec<Vec<Option<Gradient>>> {
    scene
        .meshes
        .iter()
        .map(|m| {
            if method == Method::KaiSmooth {
                vertex_gradients(&m.positions, &m.normals, &m.triangles)
            } else {
                Vec::new()
            }
        })
        .collect()
}

/// The channel polynomials of triangle `t` of mesh `mi`.
pub fn triangle_channels(
    scene: &ScreenScene,
    grads: &[Vec<Option<Gradient>>],
    method: Method,
    mi: usize,
    t: usize,
) -> Option<Channels> {
    triangle_channels_with(scene, grads, method, mi, t, true)
}

fn triangle_channels_with(
    scene: &ScreenScene,
    grads: &[Vec<Option<Gradient>>],
    method: Method,
    mi: usize,
    t: usize,
    points: bool,
) -> Option<Channels> {
    let mesh = &scene.meshes[mi];
    let idx = mesh.triangles[t];
    let p = idx.map(|i| mesh.positions[i as usize]);
    let n = idx.map(|i| mesh.normals[i as usize]);
    let input = TriInput {
        p,
        n,
        material: &scene.materials[mesh.material],
        light: scene.light,
        halfway: scene.halfway,
    };
    let g = idx.map(|i| {
        grads
            .get(mi)
            .and_then(|v| v.get(i as usize))
            .and_then(|o| o.as_ref())
    });
    methods::channels_with(&input, method, g, points)
}

/// A register load with its scale factor precomputed: [`Load::quantize`] without the
/// per-call `powi` and the 128-bit conversion where 64 bits hold the value (same result).
#[derive(Debug, Clone, Copy)]
struct RegLoad {
    reg: RegId,
    ld: Load,
    scale: f64,
}

impl RegLoad {
    fn new(reg: RegId, ld: Load) -> RegLoad {
        RegLoad {
            reg,
            ld,
            scale: (2f64).powi(ld.carried.frac as i32),
        }
    }
    /// Exactly `self.ld.quantize(v)`.
    #[inline]
    fn quantize(&self, v: f64) -> i64 {
        let x = v * self.scale;
        // |x| < 2^63: round half away from zero in integers (x - trunc(x) is exact, and x is
        // already an integer from 2^52 up), and wrapping the low bits of the i64 is what
        // `Fixed::wrap` does with the i128. Otherwise (huge, or not finite) the general path.
        if x.abs() < 9_223_372_036_854_775_808.0 {
            let t = x as i64;
            let frac = x - t as f64;
            let k = t + i64::from(frac >= 0.5) - i64::from(frac <= -0.5);
            let f = self.ld.carried;
            let u = (k as u64) & f.mask();
            if f.signed {
                shadelsi_spec::sext(u, f.width)
            } else {
                u as i64
            }
        } else {
            self.ld.quantize(v)
        }
    }
    fn width(&self) -> u32 {
        self.ld.carried.width
    }
}

/// What the setup of one triangle needs from the spec for its mode.
struct ModePlan<'a> {
    mode: &'a Mode,
    table: bool,
    tri: Vec<RegLoad>,
    span: Vec<RegLoad>,
    /// Words of one SPAN command (header, count, z, span registers).
    span_words: usize,
}

/// One triangle's result: its words are `words[start..end]` of its chunk's buffer (TRI then
/// SPANs; empty when it was skipped or has no spans).
struct TriOut {
    rec: Option<Box<TriangleSetup>>,
    err: Option<String>,
    mode: u32,
    material: usize,
    table: bool,
    end: usize,
    spans: usize,
    pixels: u64,
    reseeded: usize,
}

/// The results of a run of consecutive triangles (in `order`), with one word buffer.
struct ChunkOut {
    words: Vec<u64>,
    tris: Vec<TriOut>,
}

fn hex(words: &[u64], bus: u32) -> Vec<String> {
    let digits = bus.div_ceil(4) as usize;
    words.iter().map(|w| format!("{w:0digits$x}")).collect()
}

/// Triangles per parallel work item.
const CHUNK: usize = 256;

/// Set up a whole frame.
pub fn setup(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    opts: SetupOptions,
) -> Result<Setup, SetupError> {
    let max = shadelsi_spec::mask(spec.frame.coord_bits);
    if u64::from(scene.width) > max || u64::from(scene.height) > max {
        return Err(SetupError::FrameTooLarge {
            width: scene.width,
            height: scene.height,
            max,
        });
    }
    let modes = spec.modes();
    let mat_modes: Vec<&Mode> = scene
        .materials
        .iter()
        .map(|m| choose_mode(&modes, method, m).ok_or(SetupError::NoMode(method)))
        .collect::<Result<_, _>>()?;
    if scene.materials.is_empty() && scene.triangle_count() > 0 {
        return Err(SetupError::NoMode(method));
    }
    let bus = spec.bus.width;
    let plans: Vec<ModePlan> = mat_modes
        .iter()
        .map(|&mode| {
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
            ModePlan {
                mode,
                table: modes
                    .iter()
                    .any(|m| m.code == mode.code && m.specular_table),
                tri: words(&mode.tri_regs),
                span,
                span_words,
            }
        })
        .collect();
    let grads = prepare(scene, method);
    let ops = &spec.opcodes;
    // Triangles in material order (stable), so each power table loads once.
    let mut order: Vec<(usize, usize)> = Vec::with_capacity(scene.triangle_count());
    let mut mesh_order: Vec<usize> = (0..scene.meshes.len()).collect();
    mesh_order.sort_by_key(|&m| scene.meshes[m].material);
    for mi in mesh_order {
        for t in 0..scene.meshes[mi].triangles.len() {
            order.push((mi, t));
        }
    }
    let lz = RegLoad::new(RegId { chan: 0, idx: 0 }, spec.load_z());
    let ldz = RegLoad::new(RegId { chan: 0, idx: 0 }, spec.load_dz());
    let max_span = spec.frame.max_span;
    let count_bits = spec.frame.count_bits;
    let coord_bits = spec.frame.coord_bits;
    let keep = !opts.skip_triangles;
    // About how many words a triangle takes (one span per row it spans; longer spans than
    // max_span take more): the chunk buffers' first size.
    let words_hint = |mi: usize, t: usize| -> usize {
        let mesh = &scene.meshes[mi];
        let ys = mesh.triangles[t].map(|i| mesh.positions[i as usize][1]);
        let rows = (ys[0].max(ys[1]).max(ys[2]) - ys[0].min(ys[1]).min(ys[2]))
            .clamp(0.0, f64::from(scene.height)) as usize
            + 2;
        8 + rows * plans[mesh.material].span_words
    };
    let per_tri = |enc: &mut Encoder, mi: usize, t: usize| -> TriOut {
        let mesh = &scene.meshes[mi];
        let plan = &plans[mesh.material];
        let mode = plan.mode;
        let idx = mesh.triangles[t];
        let start = enc.len();
        let skipped = |err: String| TriOut {
            rec: None,
            err: Some(err),
            mode: mode.code,
            material: mesh.material,
            table: plan.table,
            end: start,
            spans: 0,
            pixels: 0,
            reseeded: 0,
        };
        let p = idx.map(|i| mesh.positions[i as usize]);
        let cov = match Coverage::new(p.map(|v| [v[0], v[1]])) {
            Ok(c) => c,
            Err(e) => return skipped(format!("mesh {mi} triangle {t}: skipped, {e}")),
        };
        let Some(ch) = triangle_channels_with(scene, &grads, method, mi, t, keep) else {
            return skipped(format!(
                "mesh {mi} triangle {t}: skipped, degenerate normals or position"
            ));
        };
        let chan_poly = |c: u8| if c == 0 { Some(&ch.d) } else { ch.s.as_ref() };
        // TRI: dz then the mode's triangle registers (constant over the triangle).
        let dzq = ldz.quantize(ch.z.c[1][0]);
        enc.header(ops.tri, &[]);
        enc.value(dzq, ldz.width());
        let mut tri_values = Vec::new();
        for r in &plan.tri {
            let v = chan_poly(r.reg.chan).map_or(0.0, |p| methods_leading(p, r.reg.idx));
            let q = r.quantize(v);
            enc.value(q, r.width());
            if keep {
                tri_values.push(RegValue {
                    reg: r.reg.name(),
                    value: r.ld.to_register(q),
                });
            }
        }
        let tri_end = enc.len();
        let mut spans_out = Vec::new();
        let mut nspans = 0;
        let mut pixels = 0u64;
        let mut reseeded = 0;
        // The scanline of this triangle's last SPAN: a span on the row below it is sent as
        // SPAN_NEXT (x and count in the header, one word fewer).
        let mut last_y: Option<u32> = None;
        cov.for_each_span(scene.width, scene.height, |s: Span| {
            let mut x = s.x0;
            let mut first = true;
            let yc = f64::from(s.y) + 0.5;
            while x <= s.x1 {
                let last = (x + max_span - 1).min(s.x1);
                if !first {
                    reseeded += 1;
                }
                first = false;
                let span_start = enc.len();
                let xc = f64::from(x) + 0.5;
                let count = u64::from(last - x + 1);
                if last_y.is_some_and(|y| y + 1 == s.y) {
                    enc.header(
                        ops.span_next,
                        &[(u64::from(x), coord_bits), (count, count_bits)],
                    );
                } else {
                    enc.header_xy(ops.span, x, s.y);
                    enc.header(0, &[(count, count_bits)]);
                }
                last_y = Some(s.y);
                let zq = lz.quantize(ch.z.eval(xc, yc));
                enc.value(zq, lz.width());
                let mut vals = Vec::new();
                let mut cache: [Option<[f64; 4]>; 2] = [None, None];
                for r in &plan.span {
                    let d = *cache[r.reg.chan as usize].get_or_insert_with(|| {
                        chan_poly(r.reg.chan).map_or([0.0; 4], |p| p.span_differences(yc, xc))
                    });
                    let q = r.quantize(d[r.reg.idx as usize]);
                    enc.value(q, r.width());
                    if opts.detail {
                        vals.push(RegValue {
                            reg: r.reg.name(),
                            value: r.ld.to_register(q),
                        });
                    }
                }
                if opts.detail {
                    spans_out.push(SpanSetup {
                        y: s.y,
                        x_first: x,
                        x_last: last,
                        z: lz.ld.to_register(zq),
                        values: vals,
                        words: hex(&enc.words()[span_start..], bus),
                    });
                }
                nspans += 1;
                pixels += u64::from(last - x + 1);
                x = last + 1;
            }
        });
        let rec = keep.then(|| {
            Box::new(TriangleSetup {
                mesh: mi,
                triangle: t,
                vertices: idx,
                mode: mode.name.clone(),
                material: mesh.material,
                tri_values,
                tri_words: hex(&enc.words()[start..tri_end], bus),
                dz: ldz.ld.to_register(dzq),
                channels: ch,
                spans: spans_out,
            })
        });
        if nspans == 0 {
            // Entirely outside the image: nothing to send.
            enc.truncate(start);
        }
        TriOut {
            rec,
            err: None,
            mode: mode.code,
            material: mesh.material,
            table: plan.table,
            end: enc.len(),
            spans: nspans,
            pixels,
            reseeded,
        }
    };
    let results: Vec<ChunkOut> = order
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut enc = Encoder::new(spec);
            enc.reserve(chunk.iter().map(|&(mi, t)| words_hint(mi, t)).sum());
            let tris = chunk
                .iter()
                .map(|&(mi, t)| per_tri(&mut enc, mi, t))
                .collect();
            ChunkOut {
                words: enc.into_words(),
                tris,
            }
        })
        .collect();

    // Assembly: walk the triangles in order, deciding the state commands (AMBIENT, TABLE,
    // MODE) that go between them, then copy every chunk's words with those inserted into the
    // one command stream (in parallel: the stream is large).
    let tables: Vec<Vec<u32>> = scene
        .materials
        .iter()
        .map(|m| power_table(spec, m))
        .collect();
    let mut stats = SetupStats::default();
    let mut warnings = scene.warnings.clone();
    let mut triangles = Vec::new();
    let ambient: Vec<u32> = scene
        .materials
        .iter()
        .map(|m| ambient_value(spec, m))
        .collect();
    let mut cur_mat: Option<usize> = None;
    // The material whose table is loaded (tables are compared by content, as two materials
    // may share one).
    let mut cur_table: Option<usize> = None;
    let mut cur_mode: Option<u32> = None;
    // State commands, all in one buffer; per chunk, (position in the chunk's words, end of
    // its run in `hdr`).
    let mut hdr = Encoder::new(spec);
    hdr.header_xy(ops.frame, scene.width, scene.height);
    let frame_words = hdr.len();
    let mut chunk_words = Vec::with_capacity(results.len());
    let mut inserts: Vec<Vec<(usize, usize)>> = Vec::with_capacity(results.len());
    for chunk in results {
        let mut ins = Vec::new();
        let mut start = 0;
        for r in chunk.tris {
            let pos = start;
            start = r.end;
            if let Some(w) = r.err {
                stats.degenerate += 1;
                warnings.push(w);
                continue;
            }
            if r.spans == 0 {
                // Entirely outside the image: nothing to send.
                if let Some(rec) = r.rec {
                    triangles.push(*rec);
                }
                stats.triangles += 1;
                continue;
            }
            let before = hdr.len();
            if cur_mat != Some(r.material) {
                hdr.header(
                    ops.ambient,
                    &[(
                        u64::from(ambient[r.material]),
                        spec.output.ambient_fixed().width,
                    )],
                );
                cur_mat = Some(r.material);
            }
            let loaded =
                cur_table.is_some_and(|c| c == r.material || tables[c] == tables[r.material]);
            if r.table && !loaded {
                let at = hdr.len();
                hdr.power_table(&tables[r.material]);
                stats.table_words += hdr.len() - at;
                cur_table = Some(r.material);
                stats.table_loads += 1;
            }
            if cur_mode != Some(r.mode) {
                hdr.header(ops.mode, &[(u64::from(r.mode), spec.bus.mode_bits)]);
                cur_mode = Some(r.mode);
            }
            if hdr.len() > before {
                ins.push((pos, hdr.len()));
            }
            stats.triangles += 1;
            stats.spans += r.spans;
            stats.pixels += r.pixels;
            stats.reseeded += r.reseeded;
            if let Some(rec) = r.rec {
                triangles.push(*rec);
            }
        }
        chunk_words.push(chunk.words);
        inserts.push(ins);
    }
    let hdr = hdr.into_words();
    let total = hdr.len() + chunk_words.iter().map(|w| w.len()).sum::<usize>();
    let mut words = vec![0u64; total];
    let (head, mut rest) = words.split_at_mut(frame_words);
    head.copy_from_slice(&hdr[..frame_words]);
    let mut jobs = Vec::with_capacity(chunk_words.len());
    let mut hpos = frame_words;
    for (cw, ins) in chunk_words.iter().zip(&inserts) {
        let hend = ins.last().map_or(hpos, |&(_, e)| e);
        let (dest, r) = rest.split_at_mut(cw.len() + (hend - hpos));
        rest = r;
        jobs.push((dest, cw, ins, hpos));
        hpos = hend;
    }
    debug_assert!(rest.is_empty() && hpos == hdr.len());
    jobs.into_par_iter().for_each(|(dest, cw, ins, mut hpos)| {
        let (mut src, mut out) = (0, 0);
        for &(pos, hend) in ins {
            let n = pos - src;
            dest[out..out + n].copy_from_slice(&cw[src..pos]);
            out += n;
            let m = hend - hpos;
            dest[out..out + m].copy_from_slice(&hdr[hpos..hend]);
            out += m;
            src = pos;
            hpos = hend;
        }
        dest[out..].copy_from_slice(&cw[src..]);
    });
    drop(chunk_words);
    stats.words = words.len();
    Ok(Setup {
        scene: scene.name.clone(),
        method,
        spec: spec.name.clone(),
        width: scene.width,
        height: scene.height,
        stats,
        warnings,
        power_tables: tables,
        ambient,
        triangles,
        words,
    })
}

/// The per-triangle constant of register index `idx` (D1 of a linear, D2 of a quadratic, D3
/// of a cubic channel): `idx! * c[idx][0]`, the leading forward difference along x.
fn methods_leading(p: &Poly2, idx: u8) -> f64 {
    let k = idx as usize;
    let fact: f64 = (1..=k).map(|v| v as f64).product();
    fact * p.c[k][0]
}

/// Register name helper for callers.
pub fn reg_name(r: RegId) -> String {
    r.name()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn all_loads(spec: &Spec) -> Vec<Load> {
        let mut v = vec![spec.load_z(), spec.load_dz()];
        for chan in 0..2 {
            for idx in 0..4 {
                v.push(spec.load_of(RegId { chan, idx }));
            }
        }
        v
    }

    /// A value to quantise, in units of the load LSB: halves and near-halves, huge values
    /// (past 2^52 and 2^63), and plain reals.
    fn units() -> impl Strategy<Value = f64> {
        prop_oneof![
            (-1000i64..1000).prop_map(|k| k as f64 + 0.5),
            (-1000i64..1000).prop_map(|k| k as f64 + 0.49999999999999994),
            (-1000i64..1000).prop_map(|k| k as f64 - 0.5000000000000001),
            -1e6f64..1e6,
            -1e20f64..1e20,
            prop::num::f64::ANY,
            Just(9_223_372_036_854_775_808.0),
            Just(-9_223_372_036_854_775_808.0),
            Just(9_223_372_036_854_774_784.0),
            Just(4_503_599_627_370_497.0),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 5000, ..ProptestConfig::default() })]

        #[test]
        fn fast_quantiser_equals_load_quantize(u in units(), which in 0usize..10) {
            static LOADS: std::sync::OnceLock<Vec<Load>> = std::sync::OnceLock::new();
            let ld = LOADS.get_or_init(|| all_loads(&Spec::builtin()))[which];
            let r = RegLoad::new(RegId { chan: 0, idx: 0 }, ld);
            let v = u * ld.carried.lsb();
            prop_assert_eq!(r.quantize(v), ld.quantize(v), "value {} ({} LSB)", v, u);
        }
    }
}
