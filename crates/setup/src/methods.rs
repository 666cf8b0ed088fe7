//! The shading methods: for one triangle, the normal control points and the channel
//! polynomials d(x, y) (diffuse, in output LSB) and s(x, y) (the specular argument N.H).
//! Follows docs/method.md (sections 3 to 8).

use crate::poly::Poly2;
use serde::Serialize;
use shadelsi_scene::math::{add, dot, scale, sub, V3};
use shadelsi_scene::Material;

/// A host shading method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Linear interpolation of vertex intensities.
    Gouraud,
    /// Bishop & Weimer: second-order Taylor of N.L and N.H about the centroid.
    Bishop,
    /// The seed's quadratic Bezier triangle (method.md section 5).
    KaiQuad,
    /// The seed's cubic Bezier triangle (method.md section 6).
    KaiCubic,
    /// The cubic with shared vertex gradients: Mach-band-free (method.md section 8).
    KaiSmooth,
    /// Per triangle the cheapest chip mode whose 8-bit pixels stay within the bound
    /// of kai-cubic's on that triangle (`adaptive`, docs/method.md section 10). The bound
    /// travels with the method so that the setup and the float reference choose alike.
    KaiAdaptive(crate::adaptive::Bound),
}

impl Serialize for Method {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::Gouraud,
        Method::Bishop,
        Method::KaiQuad,
        Method::KaiCubic,
        Method::KaiSmooth,
        Method::KaiAdaptive(crate::adaptive::DEFAULT_BOUND),
    ];
    pub fn name(&self) -> &'static str {
        match self {
            Method::Gouraud => "gouraud",
            Method::Bishop => "bishop",
            Method::KaiQuad => "kai-quad",
            Method::KaiCubic => "kai-cubic",
            Method::KaiSmooth => "kai-smooth",
            Method::KaiAdaptive(_) => "kai-adaptive",
        }
    }
    pub fn parse(s: &str) -> Option<Method> {
        Method::ALL.iter().copied().find(|m| m.name() == s)
    }
    /// Degree of the channel polynomials along a scanline.
    pub fn degree(&self) -> u32 {
        match self {
            Method::Gouraud => 1,
            Method::Bishop | Method::KaiQuad => 2,
            Method::KaiCubic | Method::KaiSmooth | Method::KaiAdaptive(_) => 3,
        }
    }
    pub fn names() -> String {
        Method::ALL.map(|m| m.name()).join(", ")
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One triangle's input: screen positions, unit normals, its material, the light.
#[derive(Debug, Clone, Copy)]
pub struct TriInput<'a> {
    pub p: [V3; 3],
    pub n: [V3; 3],
    pub material: &'a Material,
    pub light: V3,
    pub halfway: V3,
    /// Output LSBs of intensity 1: the hw-spec's full scale, 2^pixel_bits - 1
    /// ([`shadelsi_spec::Output::full_scale`]); channel d is in these units.
    pub full_scale: f64,
}

/// Screen-space barycentrics as affine polynomials with origin at vertex 0.
pub fn barycentrics(p: &[V3; 3]) -> Option<[Poly2; 3]> {
    let o = [p[0][0], p[0][1]];
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1]];
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // l1 = (dx e2y - dy e2x) / det, l2 = (e1x dy - e1y dx) / det
    let l1 = Poly2::affine(o, 0.0, e2[1] / det, -e2[0] / det);
    let l2 = Poly2::affine(o, 0.0, -e1[1] / det, e1[0] / det);
    let l0 = Poly2::constant(o, 1.0)
        .add(&l1.scale(-1.0))
        .add(&l2.scale(-1.0));
    Some([l0, l1, l2])
}

/// The ten control points of a cubic Bezier triangle, in the order
/// b300, b030, b003, b210, b120, b021, b012, b102, b201, b111.
pub type Cubic = [V3; 10];
/// Names of the cubic control points, in [`Cubic`] order.
pub const CUBIC_NAMES: [&str; 10] = [
    "b300", "b030", "b003", "b210", "b120", "b021", "b012", "b102", "b201", "b111",
];
/// Exponents (i, j, k) of each cubic control point.
const CUBIC_IJK: [[u32; 3]; 10] = [
    [3, 0, 0],
    [0, 3, 0],
    [0, 0, 3],
    [2, 1, 0],
    [1, 2, 0],
    [0, 2, 1],
    [0, 1, 2],
    [1, 0, 2],
    [2, 0, 1],
    [1, 1, 1],
];
/// The six control points of a quadratic Bezier triangle: b200, b020, b002, b110, b011, b101.
pub type Quad = [V3; 6];
pub const QUAD_NAMES: [&str; 6] = ["b200", "b020", "b002", "b110", "b011", "b101"];
const QUAD_IJK: [[u32; 3]; 6] = [
    [2, 0, 0],
    [0, 2, 0],
    [0, 0, 2],
    [1, 1, 0],
    [0, 1, 1],
    [1, 0, 1],
];

/// The edge control point near `a` on the edge a-b (method.md section 4): a + (b - c a)/3.
fn phong_edge(a: V3, b: V3) -> V3 {
    let c = dot(a, b);
    add(a, scale(sub(b, scale(a, c)), 1.0 / 3.0))
}

/// The centre control point b111 of method.md section 6.
pub fn centre_point(n: &[V3; 3]) -> V3 {
    let a01 = 1.0 - dot(n[0], n[1]);
    let a12 = 1.0 - dot(n[1], n[2]);
    let a20 = 1.0 - dot(n[2], n[0]);
    scale(
        add(
            add(scale(n[0], 2.0 + a12), scale(n[1], 2.0 + a20)),
            scale(n[2], 2.0 + a01),
        ),
        1.0 / 6.0,
    )
}

/// The seed's cubic Bezier triangle (method.md section 6).
pub fn cubic_points(n: &[V3; 3]) -> Cubic {
    [
        n[0],
        n[1],
        n[2],
        phong_edge(n[0], n[1]),
        phong_edge(n[1], n[0]),
        phong_edge(n[1], n[2]),
        phong_edge(n[2], n[1]),
        phong_edge(n[2], n[0]),
        phong_edge(n[0], n[2]),
        centre_point(n),
    ]
}

/// A vertex's screen-space normal gradient: columns dn/dx and dn/dy.
pub type Gradient = [V3; 2];

fn apply(g: &Gradient, e: [f64; 2]) -> V3 {
    add(scale(g[0], e[0]), scale(g[1], e[1]))
}

/// kai-smooth: edge control points from shared vertex gradients (method.md section 8), where
/// present; a vertex without one keeps the section 6 points on its edges.
pub fn smooth_points(p: &[V3; 3], n: &[V3; 3], g: [Option<&Gradient>; 3]) -> Cubic {
    let mut b = cubic_points(n);
    let e = |a: usize, c: usize| [(p[c][0] - p[a][0]) / 3.0, (p[c][1] - p[a][1]) / 3.0];
    // (slot, vertex, toward)
    let slots = [
        (3, 0, 1),
        (4, 1, 0),
        (5, 1, 2),
        (6, 2, 1),
        (7, 2, 0),
        (8, 0, 2),
    ];
    for (slot, v, t) in slots {
        if let Some(gv) = g[v] {
            b[slot] = add(n[v], apply(gv, e(v, t)));
        }
    }
    b
}

/// The seed's quadratic Bezier triangle (method.md section 5).
pub fn quad_points(n: &[V3; 3]) -> Quad {
    let mid = |a: V3, b: V3| scale(add(a, b), (3.0 - dot(a, b)) / 4.0);
    [
        n[0],
        n[1],
        n[2],
        mid(n[0], n[1]),
        mid(n[1], n[2]),
        mid(n[2], n[0]),
    ]
}

fn factorial(k: u32) -> f64 {
    (1..=k).product::<u32>() as f64
}

/// A scalar Bezier triangle with control values `vals` and exponents `ijk`, as a polynomial in
/// screen space. This is the reference form of [`BezierBasis`]; setup uses the basis, which
/// gives bit-identical results (see its documentation) and falls back to this function when a
/// value is not finite.
fn bezier_scalar(bary: &[Poly2; 3], vals: &[f64], ijk: &[[u32; 3]]) -> Poly2 {
    let o = bary[0].origin;
    let deg = ijk[0].iter().sum::<u32>();
    let mut pw = [[Poly2::constant(o, 1.0); 4]; 3];
    for (t, b) in bary.iter().enumerate() {
        for e in 1..=deg as usize {
            pw[t][e] = pw[t][e - 1].mul(b);
        }
    }
    let mut out = Poly2::zero(o);
    for (v, e) in vals.iter().zip(ijk) {
        let m = factorial(deg) / (factorial(e[0]) * factorial(e[1]) * factorial(e[2]));
        let term = pw[0][e[0] as usize]
            .mul(&pw[1][e[1] as usize])
            .mul(&pw[2][e[2] as usize]);
        out = out.add(&term.scale(m * v));
    }
    out
}

type Coef = [[f64; 4]; 4];

/// `Poly2::mul` for factors of total degree at most `DA` and `DB` (the entries above are
/// zero). For finite inputs it gives the same result bit for bit: each entry sums the same
/// products in the same order (that of `Poly2::mul`'s outer loop over the first factor),
/// except that it leaves out the products with a factor above its degree and keeps those
/// with a zero first factor (which `Poly2::mul` skips). Both kinds of product are exact
/// (signed) zeros, and adding one changes nothing: an accumulator starts at +0 and a sum in
/// round-to-nearest is -0 only when both addends are, so no accumulator is ever -0. (By the
/// same argument the sign of a zero coefficient in a factor never shows in a result, so a
/// product with the constant 1 can be left out.)
#[inline(always)]
fn mul_deg<const DA: usize, const DB: usize>(a: &Coef, b: &Coef) -> Coef {
    let mut r = [[0.0; 4]; 4];
    for p in 0..4 {
        for q in 0..4 - p {
            let mut acc = 0.0;
            for i in 0..=p {
                for j in 0..=q {
                    if i + j <= DA && (p - i) + (q - j) <= DB {
                        acc += a[i][j] * b[p - i][q - j];
                    }
                }
            }
            r[p][q] = acc;
        }
    }
    r
}

/// The Bernstein basis polynomials of a Bezier triangle over screen-space barycentrics, in
/// the control-point order of [`Cubic`] (degree 3) or [`Quad`] (degree 2): the terms
/// `l0^i l1^j l2^k` that [`bezier_scalar`] forms, computed once per triangle and shared by
/// the channels. `combine` then reproduces `bezier_scalar` bit for bit (same products and
/// sums in the same order, see [`mul_deg`]); `None` when a basis coefficient is not finite
/// (the caller then uses `bezier_scalar` itself, so that even that case is unchanged).
struct BezierBasis {
    origin: [f64; 2],
    deg: u32,
    terms: [Coef; 10],
    len: usize,
}

impl BezierBasis {
    fn new(bary: &[Poly2; 3], deg: u32) -> Option<BezierBasis> {
        let o = bary[0].origin;
        // pw[t][e] = l_t^e (e = 1, 2, 3), formed as bezier_scalar forms them: l^2 = l * l,
        // l^3 = l^2 * l (the leading product with the constant 1 left out).
        let b = bary.map(|p| p.c);
        let sq = b.map(|l| mul_deg::<1, 1>(&l, &l));
        let cu = if deg == 3 {
            [0, 1, 2].map(|t| mul_deg::<2, 1>(&sq[t], &b[t]))
        } else {
            [[[0.0; 4]; 4]; 3]
        };
        let mut terms = [[[0.0; 4]; 4]; 10];
        // Each term is (pw0[i] * pw1[j]) * pw2[k]; the factors with exponent 0 (the constant
        // 1) drop out, the others multiply in that order.
        let len = match deg {
            // CUBIC_IJK order.
            3 => {
                terms = [
                    cu[0],                                                  // 300
                    cu[1],                                                  // 030
                    cu[2],                                                  // 003
                    mul_deg::<2, 1>(&sq[0], &b[1]),                         // 210
                    mul_deg::<1, 2>(&b[0], &sq[1]),                         // 120
                    mul_deg::<2, 1>(&sq[1], &b[2]),                         // 021
                    mul_deg::<1, 2>(&b[1], &sq[2]),                         // 012
                    mul_deg::<1, 2>(&b[0], &sq[2]),                         // 102
                    mul_deg::<2, 1>(&sq[0], &b[2]),                         // 201
                    mul_deg::<2, 1>(&mul_deg::<1, 1>(&b[0], &b[1]), &b[2]), // 111
                ];
                10
            }
            // QUAD_IJK order.
            2 => {
                terms[0] = sq[0]; // 200
                terms[1] = sq[1]; // 020
                terms[2] = sq[2]; // 002
                terms[3] = mul_deg::<1, 1>(&b[0], &b[1]); // 110
                terms[4] = mul_deg::<1, 1>(&b[1], &b[2]); // 011
                terms[5] = mul_deg::<1, 1>(&b[0], &b[2]); // 101
                6
            }
            _ => return None,
        };
        let finite = terms[..len]
            .iter()
            .all(|t| t.iter().flatten().all(|v| v.is_finite()));
        finite.then_some(BezierBasis {
            origin: o,
            deg,
            terms,
            len,
        })
    }

    /// The scalar Bezier triangles with control values `dv` and `sv` (exponents `ijk`, which
    /// must be the basis's own order): `bezier_scalar(bary, dv, ijk)` and the same of `sv`.
    /// Like `bezier_scalar`, each entry adds term * (m v) over the terms in order.
    fn combine(&self, dv: &[f64], sv: &[f64], ijk: &[[u32; 3]]) -> (Poly2, Poly2) {
        debug_assert!(dv.len() == self.len && sv.len() == self.len);
        let mut d = Poly2::zero(self.origin);
        let mut s = Poly2::zero(self.origin);
        for (t, e) in ijk[..self.len].iter().enumerate() {
            let m = factorial(self.deg) / (factorial(e[0]) * factorial(e[1]) * factorial(e[2]));
            let (kd, ks) = (m * dv[t], m * sv[t]);
            let rows = d.c.iter_mut().zip(s.c.iter_mut()).zip(&self.terms[t]);
            for (i, ((dr, sr), tr)) in rows.enumerate() {
                for ((dv, sv), tv) in dr.iter_mut().zip(sr.iter_mut()).zip(tr).take(4 - i) {
                    *dv += tv * kd;
                    *sv += tv * ks;
                }
            }
        }
        (d, s)
    }
}

/// The d and s channels of a Bezier triangle with control values `dv` (diffuse: N.L) and `sv`
/// (N.H), before the diffuse scale: exactly `bezier_scalar` of each.
fn bezier_pair(bary: &[Poly2; 3], dv: &[f64], sv: &[f64], ijk: &[[u32; 3]]) -> (Poly2, Poly2) {
    let deg = ijk[0].iter().sum::<u32>();
    if let Some(basis) = BezierBasis::new(bary, deg) {
        let (d, s) = basis.combine(dv, sv, ijk);
        let finite = |p: &Poly2| p.c.iter().flatten().all(|v| v.is_finite());
        if finite(&d) && finite(&s) {
            return (d, s);
        }
    }
    (bezier_scalar(bary, dv, ijk), bezier_scalar(bary, sv, ijk))
}

/// Evaluate a cubic Bezier triangle of normals at barycentrics (u, v, w).
pub fn eval_cubic(b: &Cubic, u: f64, v: f64, w: f64) -> V3 {
    let mut out = [0.0; 3];
    for (pt, e) in b.iter().zip(CUBIC_IJK) {
        let m = 6.0 / (factorial(e[0]) * factorial(e[1]) * factorial(e[2]));
        let k = m * u.powi(e[0] as i32) * v.powi(e[1] as i32) * w.powi(e[2] as i32);
        out = add(out, scale(*pt, k));
    }
    out
}

/// The normal control points of a triangle, by method.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ControlPoints {
    None,
    Quad(Vec<(String, V3)>),
    Cubic(Vec<(String, V3)>),
}

/// The channel polynomials of one triangle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channels {
    pub method: Method,
    pub control_points: ControlPoints,
    /// Diffuse channel in output LSB: FS kd N.L (Gouraud: FS (kd max(0,N.L) +
    /// ks max(0,N.H)^m) interpolated, the whole lit term), FS the full scale.
    pub d: Poly2,
    /// Specular argument N.H (None for Gouraud, whose d carries the specular term).
    pub s: Option<Poly2>,
    /// Depth, affine.
    pub z: Poly2,
}

/// Bishop & Weimer's second-order Taylor expansion of `a.N'/|N'|` about the centroid, where N'
/// is the screen-space linear interpolation of the vertex normals.
fn bishop_channel(bary: &[Poly2; 3], n: &[V3; 3], a: V3, centroid: [f64; 2]) -> Poly2 {
    // N'(p) = n0 l0 + n1 l1 + n2 l2: value and constant gradient G = [dN'/dx, dN'/dy].
    let val = |pt: [f64; 2]| {
        let l = bary.map(|b| b.eval(pt[0], pt[1]));
        add(add(scale(n[0], l[0]), scale(n[1], l[1])), scale(n[2], l[2]))
    };
    let nc = val(centroid);
    let g: [V3; 2] = [0, 1].map(|axis| {
        let mut acc = [0.0; 3];
        for (b, nv) in bary.iter().zip(n) {
            let c = if axis == 0 { b.c[1][0] } else { b.c[0][1] };
            acc = add(acc, scale(*nv, c));
        }
        acc
    });
    let r2 = dot(nc, nc);
    let r = r2.sqrt();
    let r3 = r2 * r;
    let r5 = r3 * r2;
    let an = dot(a, nc);
    let ag = [dot(a, g[0]), dot(a, g[1])];
    let ng = [dot(nc, g[0]), dot(nc, g[1])];
    let f0 = an / r;
    let grad = [0, 1].map(|i| ag[i] / r - an * ng[i] / r3);
    let mut h = [[0.0; 2]; 2];
    for (i, hi) in h.iter_mut().enumerate() {
        for (j, hij) in hi.iter_mut().enumerate() {
            *hij = -ag[i] * ng[j] / r3 - ag[j] * ng[i] / r3 - an * dot(g[i], g[j]) / r3
                + 3.0 * an * ng[i] * ng[j] / r5;
        }
    }
    let mut p = Poly2::zero(centroid);
    p.c[0][0] = f0;
    p.c[1][0] = grad[0];
    p.c[0][1] = grad[1];
    p.c[2][0] = h[0][0] / 2.0;
    p.c[1][1] = h[0][1];
    p.c[0][2] = h[1][1] / 2.0;
    p
}

fn named(names: &[&str], pts: &[V3]) -> Vec<(String, V3)> {
    names
        .iter()
        .zip(pts)
        .map(|(n, p)| (n.to_string(), *p))
        .collect()
}

/// The channel polynomials of a triangle for a method. `grads` are the kai-smooth vertex
/// gradients (ignored by the other methods). None for a zero-area or non-finite triangle.
pub fn channels(t: &TriInput, method: Method, grads: [Option<&Gradient>; 3]) -> Option<Channels> {
    channels_with(t, method, grads, true)
}

/// [`channels`], with the control points left out (`ControlPoints::None`) unless `points`:
/// the polynomials are the same either way.
pub(crate) fn channels_with(
    t: &TriInput,
    method: Method,
    grads: [Option<&Gradient>; 3],
    points: bool,
) -> Option<Channels> {
    let bary = barycentrics(&t.p)?;
    let m = t.material;
    let kd = t.full_scale * m.diffuse;
    let z = bary[0]
        .scale(t.p[0][2])
        .add(&bary[1].scale(t.p[1][2]))
        .add(&bary[2].scale(t.p[2][2]));
    let lin = |v: [f64; 3]| {
        bary[0]
            .scale(v[0])
            .add(&bary[1].scale(v[1]))
            .add(&bary[2].scale(v[2]))
    };
    let (control_points, d, s) = match method {
        // The choice needs the spec (`adaptive::Plan`); its reference is the cubic.
        Method::KaiAdaptive(_) => return channels_with(t, Method::KaiCubic, grads, points),
        Method::Gouraud => {
            let iv = t.n.map(|n| {
                t.full_scale
                    * (m.diffuse * dot(n, t.light).max(0.0)
                        + m.specular * dot(n, t.halfway).max(0.0).powf(m.shininess))
            });
            (ControlPoints::None, lin(iv), None)
        }
        Method::Bishop => {
            let c = [
                (t.p[0][0] + t.p[1][0] + t.p[2][0]) / 3.0,
                (t.p[0][1] + t.p[1][1] + t.p[2][1]) / 3.0,
            ];
            let d = bishop_channel(&bary, &t.n, t.light, c).scale(kd);
            let s = bishop_channel(&bary, &t.n, t.halfway, c);
            (ControlPoints::None, d, Some(s))
        }
        Method::KaiQuad => {
            let b = quad_points(&t.n);
            let dv = b.map(|p| dot(p, t.light));
            let sv = b.map(|p| dot(p, t.halfway));
            let (d, s) = bezier_pair(&bary, &dv, &sv, &QUAD_IJK);
            let cp = if points {
                ControlPoints::Quad(named(&QUAD_NAMES, &b))
            } else {
                ControlPoints::None
            };
            (cp, d.scale(kd), Some(s))
        }
        Method::KaiCubic | Method::KaiSmooth => {
            let b = if method == Method::KaiCubic {
                cubic_points(&t.n)
            } else {
                smooth_points(&t.p, &t.n, grads)
            };
            let dv = b.map(|p| dot(p, t.light));
            let sv = b.map(|p| dot(p, t.halfway));
            let (d, s) = bezier_pair(&bary, &dv, &sv, &CUBIC_IJK);
            let cp = if points {
                ControlPoints::Cubic(named(&CUBIC_NAMES, &b))
            } else {
                ControlPoints::None
            };
            (cp, d.scale(kd), Some(s))
        }
    };
    if !d.c.iter().flatten().all(|v| v.is_finite()) {
        return None;
    }
    Some(Channels {
        method,
        control_points,
        d,
        s,
        z,
    })
}

/// kai-smooth vertex gradients for a mesh (method.md section 8): for each vertex, the 3x2
/// matrix G minimising sum |G e_j - (n_j - c_vj n_v)|^2 over its incident edges e_j (screen
/// x, y). None where the incident edges do not span the plane (too few, or collinear).
pub fn vertex_gradients(
    positions: &[V3],
    normals: &[V3],
    triangles: &[[u32; 3]],
) -> Vec<Option<Gradient>> {
    let nv = positions.len();
    // Accumulate E = sum e e^T (2x2) and T = sum t e^T (3x2) over distinct edges.
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(triangles.len() * 3);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut ee = vec![[0.0f64; 3]; nv]; // xx, xy, yy
    let mut te = vec![[[0.0f64; 2]; 3]; nv];
    for &(a, b) in &edges {
        for (v, o) in [(a as usize, b as usize), (b as usize, a as usize)] {
            if v >= nv || o >= nv {
                continue;
            }
            let e = [
                positions[o][0] - positions[v][0],
                positions[o][1] - positions[v][1],
            ];
            let c = dot(normals[v], normals[o]);
            let t = sub(normals[o], scale(normals[v], c));
            ee[v][0] += e[0] * e[0];
            ee[v][1] += e[0] * e[1];
            ee[v][2] += e[1] * e[1];
            for r in 0..3 {
                te[v][r][0] += t[r] * e[0];
                te[v][r][1] += t[r] * e[1];
            }
        }
    }
    (0..nv)
        .map(|v| {
            let [xx, xy, yy] = ee[v];
            let det = xx * yy - xy * xy;
            let scale2 = (xx + yy) * (xx + yy);
            if !det.is_finite() || det <= 1e-9 * scale2 {
                return None;
            }
            // inverse of [[xx, xy], [xy, yy]]
            let inv = [[yy / det, -xy / det], [-xy / det, xx / det]];
            let mut g = [[0.0; 3]; 2];
            for r in 0..3 {
                for (col, gc) in g.iter_mut().enumerate() {
                    gc[r] = te[v][r][0] * inv[0][col] + te[v][r][1] * inv[1][col];
                }
            }
            Some(g)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn bits(p: &Poly2) -> Vec<u64> {
        p.c.iter().flatten().map(|v| v.to_bits()).collect()
    }

    /// A coordinate: often a whole or half pixel (axis-aligned edges give zero coefficients),
    /// otherwise anywhere.
    fn coord() -> impl Strategy<Value = f64> {
        prop_oneof![
            (0i32..64).prop_map(|v| f64::from(v) * 0.5),
            -100.0f64..2100.0,
        ]
    }

    fn poly_of_degree(deg: usize) -> impl Strategy<Value = Poly2> {
        prop::collection::vec(prop_oneof![Just(0.0), -2.0f64..2.0], 10).prop_map(move |v| {
            let mut p = Poly2::zero([1.5, -2.0]);
            let mut k = 0;
            for i in 0..4 {
                for j in 0..4 - i {
                    if i + j <= deg {
                        p.c[i][j] = v[k];
                    }
                    k += 1;
                }
            }
            p
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

        #[test]
        fn bounded_products_equal_poly2_mul_bit_for_bit(a in poly_of_degree(2),
                                                         b in poly_of_degree(1),
                                                         c in poly_of_degree(1)) {
            prop_assert_eq!(bits(&Poly2 { origin: a.origin, c: mul_deg::<2, 1>(&a.c, &b.c) }),
                            bits(&a.mul(&b)));
            prop_assert_eq!(bits(&Poly2 { origin: a.origin, c: mul_deg::<1, 1>(&c.c, &b.c) }),
                            bits(&c.mul(&b)));
            prop_assert_eq!(bits(&Poly2 { origin: a.origin, c: mul_deg::<1, 2>(&b.c, &a.c) }),
                            bits(&b.mul(&a)));
        }

        #[test]
        fn shared_basis_equals_bezier_scalar_bit_for_bit(
            xy in prop::array::uniform6(coord()),
            dv in prop::array::uniform10(prop_oneof![Just(0.0), -1.5f64..1.5]),
            sv in prop::array::uniform10(-1.5f64..1.5),
        ) {
            let p = [[xy[0], xy[1], 0.0], [xy[2], xy[3], 0.0], [xy[4], xy[5], 0.0]];
            let Some(bary) = barycentrics(&p) else { return Ok(()) };
            let (d, s) = bezier_pair(&bary, &dv, &sv, &CUBIC_IJK);
            prop_assert_eq!(bits(&d), bits(&bezier_scalar(&bary, &dv, &CUBIC_IJK)));
            prop_assert_eq!(bits(&s), bits(&bezier_scalar(&bary, &sv, &CUBIC_IJK)));
            let (d, s) = bezier_pair(&bary, &dv[..6], &sv[..6], &QUAD_IJK);
            prop_assert_eq!(bits(&d), bits(&bezier_scalar(&bary, &dv[..6], &QUAD_IJK)));
            prop_assert_eq!(bits(&s), bits(&bezier_scalar(&bary, &sv[..6], &QUAD_IJK)));
        }
    }

    #[test]
    fn non_finite_values_take_the_reference_path() {
        let p = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]];
        let bary = barycentrics(&p).expect("triangle");
        let mut dv = [0.5; 10];
        dv[3] = f64::INFINITY;
        let sv = [0.25; 10];
        let (d, s) = bezier_pair(&bary, &dv, &sv, &CUBIC_IJK);
        assert_eq!(bits(&d), bits(&bezier_scalar(&bary, &dv, &CUBIC_IJK)));
        assert_eq!(bits(&s), bits(&bezier_scalar(&bary, &sv, &CUBIC_IJK)));
    }
}
