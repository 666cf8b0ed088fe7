//! kai-adaptive (docs/method.md section 10): per triangle the cheapest mode of the spec whose
//! 8-bit pixels stay within a bound of the paper's cubic (kai-cubic) on that triangle.
//!
//! For each triangle the host sets up kai-cubic and every candidate mode into scratch words,
//! forms each one's pixels by the chip's own arithmetic (the loaded registers stepped by
//! wrapping forward differences, then the output stage's rule: [`chip_pixels`]), and keeps the
//! candidates whose pixels differ from the cubic's by at most the bound. Then one pass over the
//! draw order picks, per triangle, the candidate that minimises the frame's words plus clocks,
//! MODE switches included (a shortest path over the modes). The triangle order is never changed,
//! so z-buffer ties resolve as for kai-cubic.

use crate::methods::{Channels, Method};
use crate::poly::Poly2;
use crate::triangle::{ModePlan, RawSpan, TriContext};
use crate::{ambient_value, choose_mode, power_table, Encoder, SetupError};
use rayon::prelude::*;
use shadelsi_raster::{Coverage, Span};
use shadelsi_scene::{Material, ScreenScene};
use shadelsi_spec::{step_registers, Mode, OutputShifts, Spec};

/// How far a triangle may be from kai-cubic: its pixels at most `max` LSB at any pixel and at
/// most `mean_milli` thousandths of an LSB on average over the triangle's pixels; its float
/// intensity at most `edge_milli` thousandths of an LSB where its edges cross row centres (so
/// a value jump across a shared edge grows by at most twice that over kai-cubic's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Bound {
    pub max: u8,
    pub mean_milli: u16,
    pub edge_milli: u16,
}

impl Bound {
    /// The mean bound in LSB.
    pub fn mean(&self) -> f64 {
        f64::from(self.mean_milli) / 1000.0
    }
    /// The edge bound in LSB.
    pub fn edge(&self) -> f64 {
        f64::from(self.edge_milli) / 1000.0
    }
    /// `max` LSB, a mean of `mean` LSB and an edge bound of `edge` LSB (both rounded to
    /// thousandths; None outside 0..=65.535 or not finite).
    pub fn new(max: u8, mean: f64, edge: f64) -> Option<Bound> {
        let milli = |v: f64| {
            let m = (v * 1000.0).round();
            (m.is_finite() && (0.0..=f64::from(u16::MAX)).contains(&m)).then_some(m as u16)
        };
        Some(Bound {
            max,
            mean_milli: milli(mean)?,
            edge_milli: milli(edge)?,
        })
    }
}

impl std::fmt::Display for Bound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "max {} LSB, mean {} LSB, edge {} LSB",
            self.max,
            self.mean(),
            self.edge()
        )
    }
}

/// The default bound: at most 1 LSB from kai-cubic at any pixel (so the largest error against
/// exact Phong grows by at most 1 LSB), 0.1 LSB on average over each triangle (on the corpus the
/// mean error against Phong then grows by at most 0.013 LSB), and 0.5 LSB at the edges, so that
/// no value jump across a shared edge grows by more than 1 LSB (docs/method.md section 10).
pub const DEFAULT_BOUND: Bound = Bound {
    max: 1,
    mean_milli: 100,
    edge_milli: 500,
};
/// Words of a MODE command (one header word).
const MODE_WORDS: u64 = 1;
/// Weight of the regularising samples (the cubic's ten domain points) beside a pixel's 1:
/// they only decide a fit the triangle's few pixels leave open.
const DOMAIN_WEIGHT: f64 = 1e-3;

/// How a candidate's channels are formed from the cubic's d (diffuse, LSB) and s (N.H).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
    /// The cubic's own polynomials (s dropped in a mode without the power table).
    Cubic,
    /// One channel: least-squares fit of degree `mode.degree` to the cubic's lit term
    /// max(0, d) + FS ks clamp(s, 0, 1)^m over the triangle's pixel centres.
    FitLit,
    /// Two channels: least-squares fits of d and of s.
    FitPair,
}

/// The chosen mode and channels of one triangle.
#[derive(Debug, Clone)]
pub struct Choice {
    /// Index into `Spec::modes`.
    pub mode: usize,
    pub channels: Channels,
}

/// kai-adaptive's choice for every triangle of a scene, `[mesh][triangle]` (None where the
/// setup skips the triangle).
#[derive(Debug, Clone)]
pub struct Plan {
    pub bound: Bound,
    choices: Vec<Vec<Option<Choice>>>,
}

impl Plan {
    pub fn choice(&self, mi: usize, t: usize) -> Option<&Choice> {
        self.choices.get(mi)?.get(t)?.as_ref()
    }
}

/// A candidate that passed: its mode, cost (words + clocks) and channels.
struct Passed {
    mode: usize,
    cost: u64,
    channels: Channels,
}

/// What the chooser needs besides the triangle context.
struct Chooser<'c, 'a> {
    ctx: &'c TriContext<'a>,
    modes: &'c [Mode],
    /// Per material: kai-cubic's mode (index into `modes`), power table and ambient.
    cubic: Vec<usize>,
    tables: Vec<Vec<u32>>,
    ambient: Vec<u32>,
    out: OutputShifts,
    /// Register width shifts of channels d and s (64 - width).
    sh: [u32; 2],
    bound: Bound,
}

/// The candidates of a mode, in the order they are tried.
fn forms(mode: &Mode) -> &'static [Form] {
    match (mode.degree >= 3, mode.specular_table) {
        (true, true) => &[Form::Cubic],
        (true, false) => &[Form::Cubic, Form::FitLit],
        (false, true) => &[Form::FitPair],
        (false, false) => &[Form::FitLit],
    }
}

/// kai-adaptive's plan for `scene`: every triangle's candidates checked against kai-cubic in
/// parallel, then the cheapest sequence chosen in draw order.
pub fn plan(spec: &Spec, scene: &ScreenScene, bound: Bound) -> Result<Plan, SetupError> {
    let modes = spec.modes();
    let opts = crate::SetupOptions {
        detail: false,
        skip_triangles: true,
    };
    let ctx = crate::context(spec, scene, &[], Method::KaiCubic, &modes, opts)?;
    let cubic = scene
        .materials
        .iter()
        .map(|m| {
            choose_mode(&modes, Method::KaiCubic, m)
                .and_then(|c| modes.iter().position(|x| x.code == c.code))
                .ok_or(SetupError::NoMode(Method::KaiCubic))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let ch = Chooser {
        ctx: &ctx,
        modes: &modes,
        cubic,
        tables: scene
            .materials
            .iter()
            .map(|m| power_table(spec, m))
            .collect(),
        ambient: scene
            .materials
            .iter()
            .map(|m| ambient_value(spec, m))
            .collect(),
        out: spec.output_shifts(),
        sh: [0, 1].map(|c| 64 - spec.channel(c).width),
        bound,
    };
    let order = crate::draw_order(scene);
    let passed: Vec<Vec<Passed>> = order
        .par_iter()
        .map(|&(mi, t)| ch.candidates(mi, t))
        .collect();
    let picks = cheapest(&passed, modes.len());
    let mut choices: Vec<Vec<Option<Choice>>> = scene
        .meshes
        .iter()
        .map(|m| vec![None; m.triangles.len()])
        .collect();
    for ((&(mi, t), cands), pick) in order.iter().zip(passed).zip(picks) {
        if let Some(k) = pick {
            let p = cands.into_iter().nth(k).expect("a picked candidate");
            choices[mi][t] = Some(Choice {
                mode: p.mode,
                channels: Channels {
                    method: Method::KaiAdaptive(bound),
                    ..p.channels
                },
            });
        }
    }
    Ok(Plan { bound, choices })
}

/// Per triangle (draw order) the index of the candidate on the cheapest path: cost of each
/// triangle plus MODE_WORDS wherever the mode changes (Viterbi over the modes). A triangle with
/// one candidate of cost 0 (no spans) sends nothing and leaves the mode as it was.
fn cheapest(passed: &[Vec<Passed>], nmodes: usize) -> Vec<Option<usize>> {
    const INF: u64 = u64::MAX / 4;
    // best[m]: the cheapest cost so far ending in mode m; `none` before any MODE.
    let mut best = vec![INF; nmodes];
    let mut none = 0u64;
    // Per triangle and mode: (candidate index, previous mode or nmodes for "none").
    let mut back: Vec<Vec<(usize, usize)>> = Vec::with_capacity(passed.len());
    for cands in passed {
        let silent = cands.iter().all(|c| c.cost == 0);
        let mut row = vec![(usize::MAX, usize::MAX); nmodes];
        if silent {
            back.push(row);
            continue;
        }
        let (mut from_min, mut arg) = (none, nmodes);
        for (m, &b) in best.iter().enumerate() {
            if b < from_min {
                (from_min, arg) = (b, m);
            }
        }
        let mut next = vec![INF; nmodes];
        for (k, c) in cands.iter().enumerate() {
            let (stay, switch) = (best[c.mode], from_min + MODE_WORDS);
            let (base, prev) = if stay <= switch {
                (stay, c.mode)
            } else {
                (switch, arg)
            };
            if base + c.cost < next[c.mode] {
                next[c.mode] = base + c.cost;
                row[c.mode] = (k, prev);
            }
        }
        best = next;
        none = INF;
        back.push(row);
    }
    // Backtrack from the cheapest end state.
    let mut state = (0..nmodes).min_by_key(|&m| best[m]).unwrap_or(nmodes);
    let mut picks = vec![None; passed.len()];
    for (i, cands) in passed.iter().enumerate().rev() {
        if cands.is_empty() {
            continue;
        }
        if cands.iter().all(|c| c.cost == 0) {
            picks[i] = Some(0);
            continue;
        }
        let (k, prev) = back[i][state];
        picks[i] = Some(k);
        state = prev;
    }
    picks
}

impl Chooser<'_, '_> {
    /// The candidates of triangle `t` of mesh `mi` whose pixels stay within the bound of the
    /// cubic's, kai-cubic's own first (always within); empty where the setup skips it.
    fn candidates(&self, mi: usize, t: usize) -> Vec<Passed> {
        let ctx = self.ctx;
        let scene = ctx.scene;
        let material = scene.meshes[mi].material;
        let Ok(cov) = ctx.coverage(mi, t) else {
            return Vec::new();
        };
        let Some(cubic) = crate::triangle_channels_with(
            scene,
            ctx.grads,
            Method::KaiCubic,
            ctx.full_scale,
            mi,
            t,
            false,
        ) else {
            return Vec::new();
        };
        let mut enc = Encoder::new(ctx.spec);
        let mut reference = Vec::new();
        let first = self.try_mode(&mut enc, mi, t, &cov, self.cubic[material], cubic.clone());
        self.pixels(self.cubic[material], material, &first.1, &mut reference);
        let mut out = vec![Passed {
            mode: self.cubic[material],
            cost: first.0,
            channels: cubic.clone(),
        }];
        if first.0 == 0 {
            return out;
        }
        let mat = &scene.materials[material];
        let fs = ctx.full_scale;
        let mesh = &scene.meshes[mi];
        let tri = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
        let samples = samples(scene, &cov, tri.map(|v| [v[0], v[1]]));
        let mut px = Vec::with_capacity(reference.len());
        for (mode_ix, mode) in self.modes.iter().enumerate() {
            for &form in forms(mode) {
                if mode_ix == self.cubic[material] && form == Form::Cubic {
                    continue;
                }
                let Some(chans) = candidate(&cubic, form, mode, mat, ctx.full_scale, &samples)
                else {
                    continue;
                };
                let (cost, raw) = self.try_mode(&mut enc, mi, t, &cov, mode_ix, chans.clone());
                px.clear();
                self.pixels(mode_ix, material, &raw, &mut px);
                let (mut worst, mut sum) = (0u8, 0u64);
                for (a, b) in px.iter().zip(&reference) {
                    let d = a.abs_diff(*b);
                    worst = worst.max(d);
                    sum += u64::from(d);
                }
                // sum / n <= mean_milli / 1000, in integers.
                let mean_ok =
                    sum * 1000 <= u64::from(self.bound.mean_milli) * reference.len() as u64;
                let within = px.len() == reference.len()
                    && worst <= self.bound.max
                    && mean_ok
                    && samples.edges.iter().all(|p| {
                        let (a, b) = (lit(&chans, mat, fs, *p), lit(&cubic, mat, fs, *p));
                        (a - b).abs() <= self.bound.edge()
                    });
                if within {
                    out.push(Passed {
                        mode: mode_ix,
                        cost,
                        channels: chans,
                    });
                }
            }
        }
        out
    }

    /// The cost (words + clocks) and the loaded spans of the triangle in mode `mode_ix`.
    fn try_mode(
        &self,
        enc: &mut Encoder,
        mi: usize,
        t: usize,
        cov: &Coverage,
        mode_ix: usize,
        ch: Channels,
    ) -> (u64, Vec<RawSpan>) {
        enc.truncate(0);
        let plan: &ModePlan = &self.ctx.mode_plans[mode_ix];
        let r = self.ctx.body(enc, mi, t, cov, plan, ch, true);
        let clocks = r.pixels * u64::from(self.modes[mode_ix].clocks_per_pixel());
        ((r.end as u64) + clocks, r.raw)
    }

    /// The pixels of `spans` in mode `mode_ix` (material `mat`), in span order.
    fn pixels(&self, mode_ix: usize, mat: usize, spans: &[RawSpan], out: &mut Vec<u8>) {
        let mode = &self.modes[mode_ix];
        let stage = OutputRule {
            out: &self.out,
            table: &self.tables[mat],
            ambient: self.ambient[mat],
            specular: mode.specular_table,
        };
        chip_pixels(mode, self.sh, &stage, spans, out);
    }
}

/// The output stage's rule (the hw model's `output.rs`, hw-spec/README.md Output stage).
pub(crate) struct OutputRule<'a> {
    pub out: &'a OutputShifts,
    pub table: &'a [u32],
    pub ambient: u32,
    pub specular: bool,
}

impl OutputRule<'_> {
    /// The pixel of registers f_d and f_s: the output stage's arithmetic as the hw model
    /// computes it ([`OutputShifts::shade`]).
    fn pixel(&self, fd: i64, fs: i64) -> u8 {
        let (_, _, pix) = self
            .out
            .shade(self.table, self.ambient, fd, fs, self.specular);
        pix
    }
}

/// The pixels the chip draws from `spans` in `mode`: each span's registers give a pixel, then
/// over the pixel's clocks every register the mode's phase steps takes its next difference
/// (wrapping at the channel's width, `sh` = 64 - width), as the array's adders do
/// ([`step_registers`] on [`Mode::step_masks`], shared with the hw model).
pub(crate) fn chip_pixels(
    mode: &Mode,
    sh: [u32; 2],
    rule: &OutputRule,
    spans: &[RawSpan],
    out: &mut Vec<u8>,
) {
    let masks = mode.step_masks();
    let phases = &masks[..mode.phases.len()];
    for s in spans {
        let mut r = s.regs;
        for _ in 0..s.count {
            out.push(rule.pixel(r[0][0], r[1][0]));
            for m in phases {
                for c in 0..2 {
                    step_registers(&mut r[c], m[c], sh[c]);
                }
            }
        }
    }
}

/// The fitting samples of a triangle: (x, y, weight) at its pixel centres (weight 1), where its
/// edges cross row centres ([`EDGE_WEIGHT`]) and at the cubic's ten domain points
/// ([`DOMAIN_WEIGHT`]).
struct Samples {
    pts: Vec<[f64; 3]>,
    /// The edge samples' points.
    edges: Vec<[f64; 2]>,
}

/// The float intensity of channels `ch` at `p` above ambient, by the reference's rule:
/// max(0, d) + FS ks clamp(s, 0, 1)^m (no s: no table term).
fn lit(ch: &Channels, mat: &Material, full_scale: f64, p: [f64; 2]) -> f64 {
    let spec = ch.s.as_ref().map_or(0.0, |s| {
        full_scale * mat.specular * s.eval(p[0], p[1]).clamp(0.0, 1.0).powf(mat.shininess)
    });
    ch.d.eval(p[0], p[1]).max(0.0) + spec
}

fn samples(scene: &ScreenScene, cov: &Coverage, v: [[f64; 2]; 3]) -> Samples {
    let mut pts = Vec::new();
    let mut edges = Vec::new();
    cov.for_each_span(scene.width, scene.height, |s: Span| {
        let yc = f64::from(s.y) + 0.5;
        for x in s.x0..=s.x1 {
            pts.push([f64::from(x) + 0.5, yc, 1.0]);
        }
    });
    // Where each edge crosses a row centre inside the image: there the neighbour's channels
    // meet this triangle's, and holding the fit to the cubic there keeps the value jump
    // across a shared edge small (what `machband` measures).
    let (w, h) = (f64::from(scene.width), f64::from(scene.height));
    for e in 0..3 {
        let (a, b) = (v[e], v[(e + 1) % 3]);
        let dy = b[1] - a[1];
        if dy == 0.0 {
            continue;
        }
        let (lo, hi) = (a[1].min(b[1]).max(0.0), a[1].max(b[1]).min(h));
        let mut y = (lo - 0.5).ceil() + 0.5;
        while y <= hi {
            let x = a[0] + (y - a[1]) * (b[0] - a[0]) / dy;
            if (0.0..w).contains(&x) {
                pts.push([x, y, EDGE_WEIGHT]);
                edges.push([x, y]);
            }
            y += 1.0;
        }
    }
    for (i, j, k) in DOMAIN {
        let b = [i, j, k].map(|e| f64::from(e) / 3.0);
        let x = b[0] * v[0][0] + b[1] * v[1][0] + b[2] * v[2][0];
        let y = b[0] * v[0][1] + b[1] * v[1][1] + b[2] * v[2][1];
        pts.push([x, y, DOMAIN_WEIGHT]);
    }
    Samples { pts, edges }
}

/// Weight of a sample where an edge crosses a row centre, beside a pixel's 1.
const EDGE_WEIGHT: f64 = 1.0;

/// Barycentric numerators (over 3) of the cubic's domain points.
const DOMAIN: [(u8, u8, u8); 10] = [
    (3, 0, 0),
    (0, 3, 0),
    (0, 0, 3),
    (2, 1, 0),
    (1, 2, 0),
    (0, 2, 1),
    (0, 1, 2),
    (1, 0, 2),
    (2, 0, 1),
    (1, 1, 1),
];

/// The channels of candidate `form` in `mode`, from the cubic's.
fn candidate(
    cubic: &Channels,
    form: Form,
    mode: &Mode,
    mat: &Material,
    full_scale: f64,
    smp: &Samples,
) -> Option<Channels> {
    let deg = mode.degree as usize;
    let s3 = cubic.s.as_ref();
    let (d, s) = match form {
        Form::Cubic => (cubic.d, if mode.specular_table { cubic.s } else { None }),
        Form::FitLit => (
            fit(deg, smp, |x, y| lit(cubic, mat, full_scale, [x, y]))?,
            None,
        ),
        Form::FitPair => {
            let s = fit(deg, smp, |x, y| s3.map_or(0.0, |s| s.eval(x, y)))?;
            (fit(deg, smp, |x, y| cubic.d.eval(x, y))?, Some(s))
        }
    };
    Some(Channels {
        method: cubic.method,
        control_points: crate::ControlPoints::None,
        d,
        s,
        z: cubic.z,
    })
}

/// Weighted least-squares fit of a bivariate polynomial of total degree `deg` to `f` at the
/// samples, in coordinates centred on the samples' mean and scaled by their extent (so the
/// normal equations stay well conditioned); None if they are singular.
fn fit(deg: usize, smp: &Samples, f: impl Fn(f64, f64) -> f64) -> Option<Poly2> {
    let n = (deg + 1) * (deg + 2) / 2;
    let pts = &smp.pts;
    let w: f64 = pts.iter().map(|p| p[2]).sum();
    let cx = pts.iter().map(|p| p[0] * p[2]).sum::<f64>() / w;
    let cy = pts.iter().map(|p| p[1] * p[2]).sum::<f64>() / w;
    let ext = pts
        .iter()
        .map(|p| (p[0] - cx).abs().max((p[1] - cy).abs()))
        .fold(0.0, f64::max)
        .max(0.5);
    let exps: Vec<(usize, usize)> = (0..=deg)
        .flat_map(|i| (0..=deg - i).map(move |j| (i, j)))
        .collect();
    let mut a = vec![vec![0.0; n + 1]; n];
    let mut m = vec![0.0; n];
    for p in pts {
        let (u, v) = ((p[0] - cx) / ext, (p[1] - cy) / ext);
        for (k, &(i, j)) in exps.iter().enumerate() {
            m[k] = u.powi(i as i32) * v.powi(j as i32);
        }
        let y = f(p[0], p[1]);
        for r in 0..n {
            let wr = p[2] * m[r];
            for c in 0..n {
                a[r][c] += wr * m[c];
            }
            a[r][n] += wr * y;
        }
    }
    let sol = solve(a)?;
    let mut poly = Poly2::zero([cx, cy]);
    for (k, &(i, j)) in exps.iter().enumerate() {
        poly.c[i][j] = sol[k] / ext.powi((i + j) as i32);
    }
    poly.c
        .iter()
        .flatten()
        .all(|v| v.is_finite())
        .then_some(poly)
}

/// Gaussian elimination with partial pivoting of an augmented n x (n + 1) system.
fn solve(mut a: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let n = a.len();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, piv);
        let (top, rest) = a.split_at_mut(col + 1);
        let prow = &top[col];
        for row in rest.iter_mut() {
            let k = row[col] / prow[col];
            for (v, p) in row[col..].iter_mut().zip(&prow[col..]) {
                *v -= k * p;
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (a[r][n] - s) / a[r][r];
    }
    Some(x)
}
