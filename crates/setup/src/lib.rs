//! Host-side setup for shadelsi: from a screen-space scene to exactly the command words the
//! chip consumes.
//!
//! For each triangle and method it computes the normal control points and the channel
//! polynomials (`methods`), and for each span the forward-difference start values quantised
//! to the hw-spec formats with round-to-nearest (`load`), held to the register-range contract
//! (`contract`: every value a channel's f register takes over a span is proven in range, or the
//! span is split); it packs the command words (`encode`, bit layout from the hw-spec) per
//! triangle (`triangle`) and assembles them with the state commands and the power table of each
//! material (`assemble`). `json` streams a setup as JSON while it is computed.
//!
//! It must not depend on the hw model, the reference renderer, the trace crate or the CLI.

pub mod adaptive;
mod assemble;
pub mod contract;
mod encode;
pub mod json;
mod load;
pub mod methods;
pub mod poly;
mod triangle;

pub use contract::RangeStats;
pub use encode::{bitpack, Encoder};
pub use methods::{
    channels, vertex_gradients, Channels, ControlPoints, Gradient, Method, TriInput,
};
pub use poly::Poly2;

use assemble::{Assembler, ChunkOut};
use contract::ChannelRange;
use load::RegLoad;
use rayon::prelude::*;
use serde::Serialize;
use shadelsi_scene::{Material, ScreenScene};
use shadelsi_spec::{Mode, RegId, Spec, MAX_MODES};
use triangle::{ModePlan, TriContext};

/// How the host chooses the chip mode for a triangle: the mode whose `methods` lists the
/// method, preferring one without the power table when the material has no specular term.
/// None when no mode lists the method, or when the material has a specular term and no mode
/// with the power table lists it (a diffuse-only mode would drop the highlight).
pub fn choose_mode<'a>(modes: &'a [Mode], method: Method, material: &Material) -> Option<&'a Mode> {
    let cands: Vec<&Mode> = modes
        .iter()
        .filter(|m| m.methods.iter().any(|n| n == method.name()) && m.degree >= method.degree())
        .collect();
    let want_table = material.specular > 0.0 && method != Method::Gouraud;
    let exact = cands.iter().find(|m| m.specular_table == want_table);
    if want_table {
        return exact.copied();
    }
    exact.or(cands.first()).copied()
}

/// Why [`choose_mode`] found no mode for material `i`.
/// `by` is the method whose modes were looked up (kai-adaptive loads as kai-cubic does);
/// `method` is the one the error names.
fn no_mode(modes: &[Mode], by: Method, method: Method, material: usize) -> SetupError {
    if modes
        .iter()
        .any(|m| m.methods.iter().any(|n| n == by.name()))
    {
        SetupError::NoPowerTable { method, material }
    } else {
        SetupError::NoMode(method)
    }
}

/// The power table of a material: entry i = FS ks (i / 2^T)^m, quantised to the entry format
/// (FS the output's full scale, 2^pixel_bits - 1).
pub fn power_table(spec: &Spec, m: &Material) -> Vec<u32> {
    let o = &spec.output;
    let f = o.table_fixed();
    let n = o.table_len();
    let full = (1u64 << o.table_addr_bits) as f64;
    (0..n)
        .map(|i| {
            let v = o.full_scale() * m.specular * (i as f64 / full).powf(m.shininess);
            let q = (v * (2f64).powi(f.frac as i32)).round();
            q.clamp(0.0, f.mask() as f64) as u32
        })
        .collect()
}

/// The ambient register value of a material.
pub fn ambient_value(spec: &Spec, m: &Material) -> u32 {
    let f = spec.output.ambient_fixed();
    let q = (spec.output.full_scale() * m.ambient * (2f64).powi(f.frac as i32)).round();
    q.clamp(0.0, f.mask() as f64) as u32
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
    /// What the register-range contract did (hw-spec/README.md).
    pub range: RangeStats,
    /// Triangles sent, by the code of the mode they were drawn in.
    pub mode_triangles: [usize; MAX_MODES],
}

impl SetupStats {
    /// Triangles sent per mode of `spec`, by name, in `Spec::modes` order (modes with none
    /// left out).
    pub fn per_mode(&self, spec: &Spec) -> Vec<(String, usize)> {
        spec.modes()
            .iter()
            .filter_map(|m| {
                let n = *self.mode_triangles.get(m.code as usize)?;
                (n > 0).then(|| (m.name.clone(), n))
            })
            .collect()
    }
    /// [`SetupStats::per_mode`] as `name n, name n`.
    pub fn per_mode_line(&self, spec: &Spec) -> String {
        self.per_mode(spec)
            .iter()
            .map(|(m, n)| format!("{m} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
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
    /// Material `material` (an index into the scene's materials) has a specular term, and no
    /// mode with the power table lists the method.
    NoPowerTable { method: Method, material: usize },
    /// The image is larger than the chip's coordinate registers.
    FrameTooLarge { width: u32, height: u32, max: u64 },
    /// The consumer of the records (a streamed JSON file) failed.
    Output(String),
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SetupError::NoMode(m) => {
                write!(f, "field `modes`: no mode lists method {m} in its `methods`")?;
                if *m == Method::KaiCubic {
                    write!(f, " (kai-adaptive needs one too: it measures against kai-cubic)")?;
                }
                Ok(())
            }
            SetupError::NoPowerTable { method, material } => write!(
                f,
                "material {material} has a specular term, and no mode of the hw-spec with the power table (specular_table) lists method {method}: its highlights cannot be drawn"
            ),
            SetupError::FrameTooLarge { width, height, max } => write!(
                f,
                "the image is {width}x{height}, the chip's coordinate registers hold at most {max}"
            ),
            SetupError::Output(e) => write!(f, "{e}"),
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

/// The channel polynomials of triangle `t` of mesh `mi`; `full_scale` is the output LSBs of
/// intensity 1 ([`shadelsi_spec::Output::full_scale`]).
pub fn triangle_channels(
    scene: &ScreenScene,
    grads: &[Vec<Option<Gradient>>],
    method: Method,
    full_scale: f64,
    mi: usize,
    t: usize,
) -> Option<Channels> {
    triangle_channels_with(scene, grads, method, full_scale, mi, t, true)
}

pub(crate) fn triangle_channels_with(
    scene: &ScreenScene,
    grads: &[Vec<Option<Gradient>>],
    method: Method,
    full_scale: f64,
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
        full_scale,
    };
    let g = idx.map(|i| {
        grads
            .get(mi)
            .and_then(|v| v.get(i as usize))
            .and_then(|o| o.as_ref())
    });
    methods::channels_with(&input, method, g, points)
}

pub(crate) fn hex(words: &[u64], bus: u32) -> Vec<String> {
    let digits = bus.div_ceil(4) as usize;
    words.iter().map(|w| format!("{w:0digits$x}")).collect()
}

/// Triangles per parallel work item.
const CHUNK: usize = 256;
/// Work items set up together before their records are handed on, when records are kept
/// (bounds the memory of a streamed setup; without records everything is one batch).
const BATCH: usize = 16;

/// The order in which the setup sends triangles: meshes sorted stably by material (so each
/// power table loads once), triangles in mesh order. Pairs (mesh, triangle).
pub fn draw_order(scene: &ScreenScene) -> Vec<(usize, usize)> {
    let mut order: Vec<(usize, usize)> = Vec::with_capacity(scene.triangle_count());
    let mut mesh_order: Vec<usize> = (0..scene.meshes.len()).collect();
    mesh_order.sort_by_key(|&m| scene.meshes[m].material);
    for mi in mesh_order {
        for t in 0..scene.meshes[mi].triangles.len() {
            order.push((mi, t));
        }
    }
    order
}

/// The per-triangle context of a setup of `scene` with `method` (kai-adaptive: the cubic's
/// modes per material; its plan is set by the caller).
pub(crate) fn context<'a>(
    spec: &'a Spec,
    scene: &'a ScreenScene,
    grads: &'a [Vec<Option<Gradient>>],
    method: Method,
    modes: &'a [Mode],
    opts: SetupOptions,
) -> Result<TriContext<'a>, SetupError> {
    // kai-adaptive loads each material's table as kai-cubic does.
    let by = match method {
        Method::KaiAdaptive(_) => Method::KaiCubic,
        m => m,
    };
    let mat_modes: Vec<&Mode> = scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| choose_mode(modes, by, m).ok_or_else(|| no_mode(modes, by, method, i)))
        .collect::<Result<_, _>>()?;
    if scene.materials.is_empty() && scene.triangle_count() > 0 {
        return Err(SetupError::NoMode(method));
    }
    let zmax = shadelsi_spec::mask(spec.depth.zbuf_bits) as f64
        * (2f64).powi(-(spec.depth.zbuf_bits as i32));
    Ok(TriContext {
        spec,
        scene,
        grads,
        method,
        full_scale: spec.output.full_scale(),
        plans: mat_modes
            .iter()
            .map(|&mode| ModePlan::new(spec, modes, mode))
            .collect(),
        mode_plans: modes
            .iter()
            .map(|m| ModePlan::new(spec, modes, m))
            .collect(),
        adaptive: None,
        lz: RegLoad::new(RegId { chan: 0, idx: 0 }, spec.load_z()),
        ldz: RegLoad::new(RegId { chan: 0, idx: 0 }, spec.load_dz()),
        zrange: ChannelRange::new(
            &[spec.load_z(), spec.load_dz()],
            spec.depth.fixed(),
            [0.0, zmax],
        ),
        keep: !opts.skip_triangles,
        detail: opts.detail && !opts.skip_triangles,
    })
}

/// Set up a whole frame.
pub fn setup(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    opts: SetupOptions,
) -> Result<Setup, SetupError> {
    let mut triangles = Vec::new();
    let mut s = setup_streaming(spec, scene, method, opts, &mut |t| {
        triangles.push(t);
        Ok(())
    })?;
    s.triangles = triangles;
    Ok(s)
}

/// [`setup`], handing each triangle record to `rec` in draw order as soon as its batch is
/// done instead of keeping it ([`Setup::triangles`] is left empty). With
/// `opts.skip_triangles`, `rec` is never called.
pub fn setup_streaming(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    opts: SetupOptions,
    rec: &mut dyn FnMut(TriangleSetup) -> Result<(), String>,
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
    let grads = prepare(scene, method);
    let plan = match method {
        Method::KaiAdaptive(bound) => Some(adaptive::plan(spec, scene, bound)?),
        _ => None,
    };
    let mut ctx = context(spec, scene, &grads, method, &modes, opts)?;
    ctx.adaptive = plan.as_ref();
    let order = draw_order(scene);
    // About how many words a triangle takes (one span per row it spans; longer spans than
    // max_span take more): the chunk buffers' first size.
    let words_hint = |mi: usize, t: usize| -> usize {
        let mesh = &scene.meshes[mi];
        let ys = mesh.triangles[t].map(|i| mesh.positions[i as usize][1]);
        let rows = (ys[0].max(ys[1]).max(ys[2]) - ys[0].min(ys[1]).min(ys[2]))
            .clamp(0.0, f64::from(scene.height)) as usize
            + 2;
        8 + rows * ctx.plans[mesh.material].span_words
    };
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
    let mut asm = Assembler::new(
        spec,
        (scene.width, scene.height),
        &tables,
        &ambient,
        scene.warnings.clone(),
    );
    let batch = if ctx.keep {
        BATCH * CHUNK
    } else {
        order.len().max(1)
    };
    for part in order.chunks(batch) {
        let results: Vec<ChunkOut> = part
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut enc = Encoder::new(spec);
                enc.reserve(chunk.iter().map(|&(mi, t)| words_hint(mi, t)).sum());
                let tris = chunk
                    .iter()
                    .map(|&(mi, t)| ctx.triangle(&mut enc, mi, t))
                    .collect();
                ChunkOut {
                    words: enc.into_words(),
                    tris,
                }
            })
            .collect();
        for c in results {
            asm.add(c, rec).map_err(SetupError::Output)?;
        }
    }
    let (words, stats, warnings) = asm.finish();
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
        triangles: Vec::new(),
        words,
    })
}

/// Register name helper for callers.
pub fn reg_name(r: RegId) -> String {
    r.name()
}
