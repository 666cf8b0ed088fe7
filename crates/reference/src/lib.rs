//! The float reference of shadelsi: what the chip should draw, computed in f64 with no fixed
//! point anywhere.
//!
//! * [`render`] draws a [`ScreenScene`] either with exact Phong shading ([`RefMethod::Phong`]:
//!   the screen-space barycentric interpolation of the vertex normals, renormalised at every
//!   pixel centre) or with "the same method" as the chip ([`RefMethod::Same`]: the channel
//!   polynomials of `shadelsi-setup` evaluated in f64 at each pixel centre and combined with the
//!   chip's output rule, see [`TriShader`]). Coverage comes from `shadelsi-raster`, the one fill
//!   rule shared with the host setup; triangles are drawn in the order the setup sends them,
//!   through the same z-buffer test as the model with the chip's fixed-point depth keys
//!   ([`depth`], its own implementation of the hw-spec's depth rule), so covered pixels and
//!   visible surfaces match exactly, also between surfaces closer than a z-buffer step.
//! * [`compare`] compares a model frame buffer with a reference image ([`compare::ImageDiff`])
//!   and draws error heat maps.
//! * [`machband`] measures Mach bands (method.md section 8): the jumps of intensity and of its
//!   x-derivative where a scanline crosses an edge shared by two triangles.
//!
//! Intensities are in output LSB (the hw-spec's full scale FS = 2^pixel_bits - 1 is intensity
//! 1) and unrounded; the pixel is the nearest integer, saturated to 0..=FS.
//!
//! This crate must not depend on the hardware model (`shadelsi-hw`), nor on the setup's
//! quantisation: it is the independent check of them. Exact Phong uses none of the setup's
//! code (its barycentrics and depth are [`affine`]'s); only "the same method" evaluates the
//! setup's channel polynomials, since they are what the chip is checked against. The depth
//! keys follow the hw-spec's fixed-point depth rule by [`depth`]'s own arithmetic.

pub mod affine;
pub mod compare;
pub mod depth;
pub mod machband;

pub use depth::DepthRule;

use affine::Affine;
use rayon::prelude::*;
use serde::Serialize;
use shadelsi_raster::Coverage;
use shadelsi_scene::math::{add, dot, scale, V3};
use shadelsi_scene::{Material, ScreenScene};
use shadelsi_setup::{prepare, triangle_channels, Gradient, Method, Poly2};
use shadelsi_spec::Spec;

/// Material index of a background pixel in [`RefImage::material`].
pub const NO_MATERIAL: u16 = u16::MAX;

/// What the reference computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RefMethod {
    /// Exact Phong: normalised interpolated normal per pixel, the full lighting model.
    Phong,
    /// The chip's method, evaluated in f64 (no quantisation, no forward differencing).
    Same(Method),
}

impl RefMethod {
    /// `phong`, or the method's name.
    pub fn name(&self) -> &'static str {
        match self {
            RefMethod::Phong => "phong",
            RefMethod::Same(m) => m.name(),
        }
    }
    /// Parse `phong` or a method name (`gouraud`, `bishop`, `kai-quad`, `kai-cubic`,
    /// `kai-smooth`).
    pub fn parse(s: &str) -> Option<RefMethod> {
        if s == "phong" {
            Some(RefMethod::Phong)
        } else {
            Method::parse(s).map(RefMethod::Same)
        }
    }
    /// The accepted names, comma separated.
    pub fn names() -> String {
        format!("phong, {}", Method::names())
    }
    /// Every method of the chip, then exact Phong.
    pub fn all() -> Vec<RefMethod> {
        Method::ALL
            .iter()
            .map(|&m| RefMethod::Same(m))
            .chain([RefMethod::Phong])
            .collect()
    }
}

impl std::fmt::Display for RefMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for RefMethod {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// A material's terms in output LSB: `FS ka`, `FS kd`, `FS ks`, and the shininess.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lighting {
    ambient: f64,
    kd: f64,
    ks: f64,
    m: f64,
}

impl Lighting {
    fn of(mat: &Material, full_scale: f64) -> Lighting {
        Lighting {
            ambient: full_scale * mat.ambient,
            kd: full_scale * mat.diffuse,
            ks: full_scale * mat.specular,
            m: mat.shininess,
        }
    }
}

/// `t^m` for `t` in [0, 1] and its derivative with respect to `t` (taken as 0 at t = 0).
#[inline]
fn power(t: f64, m: f64) -> (f64, f64) {
    let v = t.powf(m);
    let dv = if t > 0.0 && m != 0.0 {
        m * t.powf(m - 1.0)
    } else {
        0.0
    };
    (v, dv)
}

#[derive(Debug, Clone)]
enum Kind {
    Phong {
        /// Barycentric x-gradients (constant), for the analytic derivative.
        bary: Box<[Affine; 3]>,
        n: [V3; 3],
        light: V3,
        halfway: V3,
    },
    Poly {
        d: Poly2,
        s: Option<Poly2>,
    },
}

/// The shading of one triangle as a function of the screen point, in output LSB.
///
/// * Exact Phong: `FS (ka + kd max(0, N.L) + ks max(0, N.H)^m)` with
///   `N = normalise(l0 n0 + l1 n1 + l2 n2)`, (l0, l1, l2) the screen-space barycentrics.
/// * A chip method: `FS ka + max(0, d) + FS ks clamp(s, 0, 1)^m`, with d and s the setup's
///   channel polynomials; for Gouraud (no s) just `FS ka + max(0, d)`, d carrying the
///   interpolated lit term. This is the chip's output rule: with ks = 0 the power-table term is
///   0 whether or not the mode has the table.
///
/// (FS the full scale.) Neither is clamped to 0..=FS here; [`pixel_of`] saturates.
#[derive(Debug, Clone)]
pub struct TriShader {
    kind: Kind,
    light: Lighting,
    /// Depth, affine in screen space (larger is nearer).
    pub z: Depth,
    /// The material index.
    pub material: usize,
}

impl TriShader {
    /// The shader of triangle `t` of mesh `mi`, or None where the setup would skip the
    /// triangle (zero area, non-finite channels). `grads` from [`shadelsi_setup::prepare`]
    /// (only kai-smooth uses them); `full_scale` from [`shadelsi_spec::Output::full_scale`].
    pub fn new(
        scene: &ScreenScene,
        grads: &[Vec<Option<Gradient>>],
        method: RefMethod,
        full_scale: f64,
        mi: usize,
        t: usize,
    ) -> Option<TriShader> {
        let mesh = &scene.meshes[mi];
        let mat = scene.materials.get(mesh.material)?;
        let light = Lighting::of(mat, full_scale);
        match method {
            RefMethod::Same(m) => {
                let ch = triangle_channels(scene, grads, m, full_scale, mi, t)?;
                Some(TriShader {
                    kind: Kind::Poly { d: ch.d, s: ch.s },
                    light,
                    z: Depth::Poly(ch.z),
                    material: mesh.material,
                })
            }
            RefMethod::Phong => {
                let idx = mesh.triangles[t];
                let p = idx.map(|i| mesh.positions[i as usize]);
                let n = idx.map(|i| mesh.normals[i as usize]);
                let bary = affine::barycentrics(&p)?;
                // Equal to the setup's depth to the last bit, so depth tests agree.
                let z = Depth::Affine(affine::depth(&bary, &p)?);
                Some(TriShader {
                    kind: Kind::Phong {
                        bary: Box::new(bary),
                        n,
                        light: scene.light,
                        halfway: scene.halfway,
                    },
                    light,
                    z,
                    material: mesh.material,
                })
            }
        }
    }

    /// Intensity (output LSB, unrounded, unsaturated) at screen point (x, y).
    pub fn intensity(&self, x: f64, y: f64) -> f64 {
        self.eval(x, y, false).0
    }

    /// Intensity and its analytic x-derivative (LSB per pixel) at (x, y). Where a `max` or a
    /// clamp is at its corner the derivative of the side the value is on is taken (0 when the
    /// argument is not above the lower bound).
    pub fn intensity_dx(&self, x: f64, y: f64) -> (f64, f64) {
        self.eval(x, y, true)
    }

    fn eval(&self, x: f64, y: f64, want_dx: bool) -> (f64, f64) {
        let l = &self.light;
        match &self.kind {
            Kind::Poly { d, s } => {
                let dv = d.eval(x, y);
                let (mut v, mut dx) = if dv > 0.0 {
                    (
                        l.ambient + dv,
                        if want_dx { d.gradient(x, y)[0] } else { 0.0 },
                    )
                } else {
                    (l.ambient, 0.0)
                };
                if let Some(s) = s {
                    let sv = s.eval(x, y);
                    let t = sv.clamp(0.0, 1.0);
                    let (p, dp) = power(t, l.m);
                    v += l.ks * p;
                    if want_dx && sv > 0.0 && sv < 1.0 {
                        dx += l.ks * dp * s.gradient(x, y)[0];
                    }
                }
                (v, dx)
            }
            Kind::Phong {
                bary,
                n,
                light,
                halfway,
            } => {
                let b = bary.map(|b| b.eval(x, y));
                let np = add(add(scale(n[0], b[0]), scale(n[1], b[1])), scale(n[2], b[2]));
                let g = add(
                    add(scale(n[0], bary[0].bx), scale(n[1], bary[1].bx)),
                    scale(n[2], bary[2].bx),
                );
                let r = dot(np, np).sqrt();
                if r.is_nan() || r <= 0.0 {
                    return (l.ambient, 0.0);
                }
                let nn = scale(np, 1.0 / r);
                // d(N'/|N'|)/dx = (g - N (N.g)) / |N'|
                let dn = scale(add(g, scale(nn, -dot(nn, g))), 1.0 / r);
                let (nl, dnl) = (dot(nn, *light), dot(dn, *light));
                let (nh, dnh) = (dot(nn, *halfway), dot(dn, *halfway));
                let mut v = l.ambient;
                let mut dx = 0.0;
                if nl > 0.0 {
                    v += l.kd * nl;
                    dx += l.kd * dnl;
                }
                let t = nh.max(0.0);
                let (p, dp) = power(t, l.m);
                v += l.ks * p;
                if nh > 0.0 {
                    dx += l.ks * dp * dnh;
                }
                (v, dx)
            }
        }
    }
}

/// The depth of a triangle's shader: exact Phong's own, or the method's polynomial.
#[derive(Debug, Clone)]
pub enum Depth {
    Affine(Affine),
    Poly(Poly2),
}

impl Depth {
    /// The depth at screen point (x, y).
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        match self {
            Depth::Affine(a) => a.eval(x, y),
            Depth::Poly(p) => p.eval(x, y),
        }
    }
    /// The depth's step per pixel in x (what the chip's dz register is loaded from).
    #[inline]
    pub fn dzdx(&self) -> f64 {
        match self {
            Depth::Affine(a) => a.bx,
            Depth::Poly(p) => p.c[1][0],
        }
    }
}

/// The pixel of an intensity in LSB: nearest integer (half away from zero), saturated to
/// 0..=full_scale.
#[inline]
pub fn pixel_of(v: f64, full_scale: f64) -> u8 {
    if v.is_nan() {
        0
    } else {
        v.clamp(0.0, full_scale).round() as u8
    }
}

/// The stored z-buffer value of an exact depth: `clamp(floor(z 2^bits), 0, 2^bits - 1)`.
#[inline]
pub fn quantize_depth(z: f64, zbuf_bits: u32) -> u32 {
    depth::exact_key(z, zbuf_bits)
}

/// The order in which the host setup sends triangles: meshes sorted stably by material index,
/// triangles in mesh order. Pairs (mesh, triangle).
pub fn draw_order(scene: &ScreenScene) -> Vec<(usize, usize)> {
    let mut meshes: Vec<usize> = (0..scene.meshes.len()).collect();
    meshes.sort_by_key(|&m| scene.meshes[m].material);
    meshes
        .into_iter()
        .flat_map(|mi| (0..scene.meshes[mi].triangles.len()).map(move |t| (mi, t)))
        .collect()
}

/// The shader of every triangle (None where the setup would skip it), indexed
/// `[mesh][triangle]`.
pub fn shaders(
    scene: &ScreenScene,
    method: RefMethod,
    full_scale: f64,
) -> Vec<Vec<Option<TriShader>>> {
    if let RefMethod::Same(Method::KaiAdaptive(bound)) = method {
        return adaptive_shaders(scene, bound, full_scale);
    }
    let grads = match method {
        RefMethod::Same(m) => prepare(scene, m),
        RefMethod::Phong => Vec::new(),
    };
    scene
        .meshes
        .iter()
        .enumerate()
        .map(|(mi, mesh)| {
            (0..mesh.triangles.len())
                .into_par_iter()
                .map(|t| TriShader::new(scene, &grads, method, full_scale, mi, t))
                .collect()
        })
        .collect()
}

/// kai-adaptive's shaders: each triangle's chosen channels (`shadelsi_setup::adaptive::plan`,
/// which needs the spec of the chip; the built-in one, whose full scale must be
/// `full_scale`). A scene the setup refuses has no triangles.
fn adaptive_shaders(
    scene: &ScreenScene,
    bound: shadelsi_setup::adaptive::Bound,
    full_scale: f64,
) -> Vec<Vec<Option<TriShader>>> {
    let spec = Spec::builtin();
    debug_assert_eq!(spec.output.full_scale(), full_scale);
    adaptive_shaders_for(scene, bound, &spec)
}

/// kai-adaptive's shaders for the chip `spec`.
pub fn adaptive_shaders_for(
    scene: &ScreenScene,
    bound: shadelsi_setup::adaptive::Bound,
    spec: &Spec,
) -> Vec<Vec<Option<TriShader>>> {
    let full_scale = spec.output.full_scale();
    let plan = shadelsi_setup::adaptive::plan(spec, scene, bound).ok();
    scene
        .meshes
        .iter()
        .enumerate()
        .map(|(mi, mesh)| {
            let Some(mat) = scene.materials.get(mesh.material) else {
                return vec![None; mesh.triangles.len()];
            };
            let light = Lighting::of(mat, full_scale);
            (0..mesh.triangles.len())
                .map(|t| {
                    let c = plan.as_ref()?.choice(mi, t)?;
                    Some(TriShader {
                        kind: Kind::Poly {
                            d: c.channels.d,
                            s: c.channels.s,
                        },
                        light,
                        z: Depth::Poly(c.channels.z),
                        material: mesh.material,
                    })
                })
                .collect()
        })
        .collect()
}

/// A reference image.
#[derive(Debug, Clone, PartialEq)]
pub struct RefImage {
    pub width: u32,
    pub height: u32,
    pub method: RefMethod,
    /// Intensity of the visible surface in output LSB, unrounded and unsaturated; 0 for the
    /// background. Row-major, `width * height`.
    pub intensity: Vec<f64>,
    /// The pixels: [`pixel_of`] of `intensity`.
    pub pixels: Vec<u8>,
    /// The full scale the pixels have (2^pixel_bits - 1).
    pub full_scale: f64,
    /// Whether any triangle covers the pixel.
    pub covered: Vec<bool>,
    /// Material index of the visible surface, [`NO_MATERIAL`] for the background.
    pub material: Vec<u16>,
    /// The z-buffer value of the visible surface (0 for the background).
    pub depth: Vec<u32>,
    /// The colour ramp of each material (for [`RefImage::rgb`]).
    pub ramps: Vec<Option<Vec<[u8; 3]>>>,
}

/// The colour of pixel value `p` (of full scale `full_scale`) under a ramp: colours at evenly
/// spaced intensities 0..=1, linearly interpolated and rounded; grey (p, p, p) without a ramp
/// (or with fewer than two colours).
pub fn ramp_colour(ramp: Option<&[[u8; 3]]>, p: u8, full_scale: f64) -> [u8; 3] {
    match ramp {
        Some(r) if r.len() >= 2 => {
            let t = f64::from(p) / full_scale * (r.len() - 1) as f64;
            let k = (t.floor() as usize).min(r.len() - 2);
            let f = t - k as f64;
            let mut out = [0u8; 3];
            for (c, o) in out.iter_mut().enumerate() {
                let a = f64::from(r[k][c]);
                let b = f64::from(r[k + 1][c]);
                *o = (a + (b - a) * f).round().clamp(0.0, 255.0) as u8;
            }
            out
        }
        _ => [p, p, p],
    }
}

/// RGB of an image given the material of each pixel: each material's ramp applied to the
/// pixel value; background (material [`NO_MATERIAL`]) black.
pub fn colourise(
    pixels: &[u8],
    material: &[u16],
    ramps: &[Option<Vec<[u8; 3]>>],
    full_scale: f64,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(pixels.len() * 3);
    for (&p, &m) in pixels.iter().zip(material) {
        let c = if m == NO_MATERIAL {
            [0, 0, 0]
        } else {
            ramp_colour(
                ramps.get(m as usize).and_then(|r| r.as_deref()),
                p,
                full_scale,
            )
        };
        out.extend_from_slice(&c);
    }
    out
}

impl RefImage {
    /// RGB bytes (row-major, 3 per pixel): the material's ramp, grey where it has none.
    pub fn rgb(&self) -> Vec<u8> {
        colourise(&self.pixels, &self.material, &self.ramps, self.full_scale)
    }
    /// Covered pixels.
    pub fn covered_count(&self) -> usize {
        self.covered.iter().filter(|&&c| c).count()
    }
}

/// Render `scene` in f64 for the chip `spec`: depth keys with the chip's fixed-point depth
/// ([`depth`]: per span, start rounded to the z load, stepped by the rounded dz), so the visible
/// surface is the chip's even between surfaces within a z-buffer step; a pixel is written when
/// its key is at least the stored one (stored keys start at 0), in the setup's triangle order,
/// exactly as the model does; pixels have its full scale (`output.pixel_bits`).
pub fn render(scene: &ScreenScene, method: RefMethod, spec: &Spec) -> RefImage {
    render_with(scene, method, spec, DepthRule::from(spec))
}

/// [`render`] with depth keys formed by `rule` ([`DepthRule::Exact`]: `floor(z 2^bits)` of the
/// exact depth).
pub fn render_with(
    scene: &ScreenScene,
    method: RefMethod,
    spec: &Spec,
    rule: DepthRule,
) -> RefImage {
    let (w, h) = (scene.width as usize, scene.height as usize);
    let full_scale = spec.output.full_scale();
    let sh = match method {
        RefMethod::Same(Method::KaiAdaptive(bound)) => adaptive_shaders_for(scene, bound, spec),
        m => shaders(scene, m, full_scale),
    };
    let order = draw_order(scene);
    // Per triangle in draw order: its coverage and shader; bucketed by row.
    struct Item<'a> {
        cov: Coverage,
        sh: &'a TriShader,
    }
    let mut items: Vec<Item> = Vec::new();
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); h];
    for &(mi, t) in &order {
        let Some(s) = sh[mi][t].as_ref() else {
            continue;
        };
        let mesh = &scene.meshes[mi];
        let p = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
        let Ok(cov) = Coverage::new(p.map(|v| [v[0], v[1]])) else {
            continue;
        };
        let ymin = p.iter().map(|v| v[1]).fold(f64::INFINITY, f64::min);
        let ymax = p.iter().map(|v| v[1]).fold(f64::NEG_INFINITY, f64::max);
        let j0 = ((ymin - 0.5).ceil().max(0.0)) as usize;
        let j1 = (ymax - 0.5).floor();
        if j1 < 0.0 {
            continue;
        }
        let j1 = (j1 as usize).min(h.saturating_sub(1));
        let id = items.len() as u32;
        items.push(Item { cov, sh: s });
        for row in rows.iter_mut().take(j1 + 1).skip(j0) {
            row.push(id);
        }
    }
    let mut intensity = vec![0.0f64; w * h];
    let mut covered = vec![false; w * h];
    let mut material = vec![NO_MATERIAL; w * h];
    let mut depth = vec![0u32; w * h];
    intensity
        .par_chunks_mut(w.max(1))
        .zip(covered.par_chunks_mut(w.max(1)))
        .zip(material.par_chunks_mut(w.max(1)))
        .zip(depth.par_chunks_mut(w.max(1)))
        .enumerate()
        .for_each(|(j, (((inten, cov), mat), dep))| {
            if j >= h {
                return;
            }
            let y = j as f64 + 0.5;
            let mut keys = Vec::new();
            for &id in &rows[j] {
                let it = &items[id as usize];
                let Some((x0, x1)) = it.cov.row(j as i64, scene.width) else {
                    continue;
                };
                let z = &it.sh.z;
                depth::row_keys(rule, x0, x1, |x| z.eval(x, y), z.dzdx(), &mut keys);
                for i in x0 as usize..=x1 as usize {
                    let x = i as f64 + 0.5;
                    let zq = keys[i - x0 as usize];
                    if zq >= dep[i] {
                        dep[i] = zq;
                        inten[i] = it.sh.intensity(x, y);
                        cov[i] = true;
                        mat[i] = it.sh.material.min(NO_MATERIAL as usize - 1) as u16;
                    }
                }
            }
        });
    let pixels = intensity.iter().map(|&v| pixel_of(v, full_scale)).collect();
    RefImage {
        width: scene.width,
        height: scene.height,
        method,
        intensity,
        pixels,
        full_scale,
        covered,
        material,
        depth,
        ramps: scene.materials.iter().map(|m| m.ramp.clone()).collect(),
    }
}
