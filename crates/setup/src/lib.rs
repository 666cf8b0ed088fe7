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

use bitvec::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use shadelsi_raster::{Coverage, Span};
use shadelsi_scene::{Material, ScreenScene};
use shadelsi_spec::{Mode, RegId, Spec};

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

/// Packs command words with the hw-spec's bit layout.
#[derive(Debug, Clone)]
pub struct Encoder {
    bus: u32,
    op_bits: u32,
    coord_bits: u32,
    words: Vec<u64>,
}

impl Encoder {
    pub fn new(spec: &Spec) -> Encoder {
        Encoder {
            bus: spec.bus.width,
            op_bits: spec.bus.opcode_bits,
            coord_bits: spec.frame.coord_bits,
            words: Vec::new(),
        }
    }
    /// A header word: `fields` (value, width) packed from bit 0 upward, opcode in the top bits.
    pub fn header(&mut self, op: u32, fields: &[(u64, u32)]) {
        let mut w = BitArray::<[u64; 1], Lsb0>::ZERO;
        let mut pos = 0usize;
        for &(v, width) in fields {
            let width = width as usize;
            if width > 0 {
                w[pos..pos + width].store_le(v & shadelsi_spec::mask(width as u32));
            }
            pos += width;
        }
        let bus = self.bus as usize;
        w[bus - self.op_bits as usize..bus].store_le(op);
        self.words.push(w[..bus].load_le::<u64>());
    }
    /// A register value of `width` bits, as ceil(width / bus) words, low word first.
    pub fn value(&mut self, raw: i64, width: u32) {
        let v = raw as u64;
        let bits = &v.view_bits::<Lsb0>()[..width as usize];
        for chunk in bits.chunks(self.bus as usize) {
            self.words.push(chunk.load_le::<u64>());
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
    fn extend(&mut self, other: &[u64]) {
        self.words.extend_from_slice(other);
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
    channels(&input, method, g)
}

struct TriOut {
    rec: Option<TriangleSetup>,
    mode: u32,
    material: usize,
    tri_words: Vec<u64>,
    span_words: Vec<u64>,
    spans: usize,
    pixels: u64,
    reseeded: usize,
}

fn hex(words: &[u64], bus: u32) -> Vec<String> {
    let digits = bus.div_ceil(4) as usize;
    words.iter().map(|w| format!("{w:0digits$x}")).collect()
}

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
    let per_tri = |&(mi, t): &(usize, usize)| -> Result<TriOut, String> {
        let mesh = &scene.meshes[mi];
        let mode = mat_modes[mesh.material];
        let idx = mesh.triangles[t];
        let p = idx.map(|i| mesh.positions[i as usize]);
        let cov = Coverage::new(p.map(|v| [v[0], v[1]]))
            .map_err(|e| format!("mesh {mi} triangle {t}: skipped, {e}"))?;
        let ch = triangle_channels(scene, &grads, method, mi, t).ok_or_else(|| {
            format!("mesh {mi} triangle {t}: skipped, degenerate normals or position")
        })?;
        let chan_poly = |c: u8| if c == 0 { Some(&ch.d) } else { ch.s.as_ref() };
        let mut enc = Encoder::new(spec);
        // TRI: dz then the mode's triangle registers (constant over the triangle).
        let ldz = spec.load_dz();
        let dzq = ldz.quantize(ch.z.c[1][0]);
        let dz = ldz.to_register(dzq);
        enc.header(ops.tri, &[]);
        enc.value(dzq, ldz.carried.width);
        let mut tri_values = Vec::new();
        for r in &mode.tri_regs {
            let ld = spec.load_of(*r);
            let v = chan_poly(r.chan).map_or(0.0, |p| methods_leading(p, r.idx));
            let q = ld.quantize(v);
            enc.value(q, ld.carried.width);
            tri_values.push(RegValue {
                reg: r.name(),
                value: ld.to_register(q),
            });
        }
        let tri_words = enc.into_words();
        let mut enc = Encoder::new(spec);
        let mut spans_out = Vec::new();
        let mut nspans = 0;
        let mut pixels = 0u64;
        let mut reseeded = 0;
        cov.for_each_span(scene.width, scene.height, |s: Span| {
            let mut x = s.x0;
            let mut first = true;
            while x <= s.x1 {
                let last = (x + spec.frame.max_span - 1).min(s.x1);
                if !first {
                    reseeded += 1;
                }
                first = false;
                let start = enc.len();
                enc.header_xy(ops.span, x, s.y);
                enc.header(0, &[(u64::from(last - x + 1), spec.frame.count_bits)]);
                let lz = spec.load_z();
                let zq = lz.quantize(ch.z.eval(f64::from(x) + 0.5, f64::from(s.y) + 0.5));
                enc.value(zq, lz.carried.width);
                let mut vals = Vec::new();
                let mut cache: [Option<[f64; 4]>; 2] = [None, None];
                for r in &mode.span_regs {
                    let ld = spec.load_of(*r);
                    let d = *cache[r.chan as usize].get_or_insert_with(|| {
                        chan_poly(r.chan).map_or([0.0; 4], |p| {
                            p.span_differences(f64::from(s.y) + 0.5, f64::from(x) + 0.5)
                        })
                    });
                    let q = ld.quantize(d[r.idx as usize]);
                    enc.value(q, ld.carried.width);
                    if opts.detail {
                        vals.push(RegValue {
                            reg: r.name(),
                            value: ld.to_register(q),
                        });
                    }
                }
                if opts.detail {
                    spans_out.push(SpanSetup {
                        y: s.y,
                        x_first: x,
                        x_last: last,
                        z: lz.to_register(zq),
                        values: vals,
                        words: hex(&enc.words()[start..], spec.bus.width),
                    });
                }
                nspans += 1;
                pixels += u64::from(last - x + 1);
                x = last + 1;
            }
        });
        let rec = (!opts.skip_triangles).then(|| TriangleSetup {
            mesh: mi,
            triangle: t,
            vertices: idx,
            mode: mode.name.clone(),
            material: mesh.material,
            tri_values,
            tri_words: hex(&tri_words, spec.bus.width),
            dz,
            channels: ch,
            spans: spans_out,
        });
        Ok(TriOut {
            rec,
            mode: mode.code,
            material: mesh.material,
            tri_words,
            span_words: enc.into_words(),
            spans: nspans,
            pixels,
            reseeded,
        })
    };
    let results: Vec<Result<TriOut, String>> = order.par_iter().map(per_tri).collect();

    let mut enc = Encoder::new(spec);
    enc.header_xy(ops.frame, scene.width, scene.height);
    let mut stats = SetupStats::default();
    let mut warnings = scene.warnings.clone();
    let mut triangles = Vec::new();
    let tables: Vec<Vec<u32>> = scene
        .materials
        .iter()
        .map(|m| power_table(spec, m))
        .collect();
    let ambient: Vec<u32> = scene
        .materials
        .iter()
        .map(|m| ambient_value(spec, m))
        .collect();
    let mut cur_mat: Option<usize> = None;
    let mut cur_table: Option<&Vec<u32>> = None;
    let mut cur_mode: Option<u32> = None;
    let tw = spec.output.table_fixed().width;
    let ib = spec.output.table_index_bits();
    for r in results {
        let r = match r {
            Ok(r) => r,
            Err(w) => {
                stats.degenerate += 1;
                warnings.push(w);
                continue;
            }
        };
        if r.spans == 0 {
            // Entirely outside the image: nothing to send.
            if let Some(rec) = r.rec {
                triangles.push(rec);
            }
            stats.triangles += 1;
            continue;
        }
        if cur_mat != Some(r.material) {
            enc.header(
                ops.ambient,
                &[(
                    u64::from(ambient[r.material]),
                    spec.output.ambient_fixed().width,
                )],
            );
            cur_mat = Some(r.material);
        }
        let needs_table = modes.iter().any(|m| m.code == r.mode && m.specular_table);
        if needs_table && cur_table != Some(&tables[r.material]) {
            for (i, e) in tables[r.material].iter().enumerate() {
                enc.header(ops.table, &[(u64::from(*e), tw), (i as u64, ib)]);
            }
            cur_table = Some(&tables[r.material]);
            stats.table_loads += 1;
        }
        if cur_mode != Some(r.mode) {
            enc.header(ops.mode, &[(u64::from(r.mode), spec.bus.mode_bits)]);
            cur_mode = Some(r.mode);
        }
        enc.extend(&r.tri_words);
        enc.extend(&r.span_words);
        stats.triangles += 1;
        stats.spans += r.spans;
        stats.pixels += r.pixels;
        stats.reseeded += r.reseeded;
        if let Some(rec) = r.rec {
            triangles.push(rec);
        }
    }
    let words = enc.into_words();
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
