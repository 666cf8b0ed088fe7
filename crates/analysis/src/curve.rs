//! The paper's one-dimensional analysis (seed section 2, method.md sections 2 to 5): along a
//! span the normal goes from unit n0 (t = 0) to unit n1 (t = 1); each method's normal is
//! compared with the normalised linear interpolation n_hat(t) (exact Phong).

use serde::Serialize;
use shadelsi_scene::math::{add, dot, length, scale, sub, V3};

/// Output LSB per unit (8-bit intensity of a unit-intensity term).
pub const LSB: f64 = 255.0;

/// The four approximations of the paper's one-dimensional argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurveMethod {
    /// Linear interpolation, not normalised.
    Gouraud,
    /// Bishop & Weimer: the normalised normal's Taylor series to second order in t about 1/2.
    Taylor,
    /// The paper's quadratic Bezier (eq. 8, corrected: method.md section 5).
    Quadratic,
    /// The paper's cubic Bezier (eqs. 5 and 6, corrected: method.md section 4).
    Cubic,
}

impl CurveMethod {
    pub const ALL: [CurveMethod; 4] = [
        CurveMethod::Gouraud,
        CurveMethod::Taylor,
        CurveMethod::Quadratic,
        CurveMethod::Cubic,
    ];
    pub fn name(self) -> &'static str {
        match self {
            CurveMethod::Gouraud => "gouraud",
            CurveMethod::Taylor => "taylor",
            CurveMethod::Quadratic => "quadratic",
            CurveMethod::Cubic => "cubic",
        }
    }
}

/// A span's two unit normals and the quantities every method derives from them.
#[derive(Debug, Clone, Copy)]
pub struct Span {
    pub n0: V3,
    pub n1: V3,
    /// c = n0.n1
    pub c: f64,
}

impl Span {
    /// Two unit normals `theta_deg` degrees apart, in the x-y plane.
    pub fn at_angle(theta_deg: f64) -> Span {
        let th = theta_deg.to_radians();
        Span::new([1.0, 0.0, 0.0], [th.cos(), th.sin(), 0.0])
    }
    /// The span between two unit normals.
    pub fn new(n0: V3, n1: V3) -> Span {
        Span {
            n0,
            n1,
            c: dot(n0, n1),
        }
    }
    /// The linear interpolation n'(t) (Gouraud's normal; Phong's before normalising).
    pub fn linear(&self, t: f64) -> V3 {
        add(scale(self.n0, 1.0 - t), scale(self.n1, t))
    }
    /// Exact Phong: n'(t) / |n'(t)|.
    pub fn phong(&self, t: f64) -> V3 {
        let l = self.linear(t);
        scale(l, 1.0 / length(l))
    }
    /// Exact dn/dt of the normalised normal: (n'' - (n.n'') n) / |n'|, with n'' = n1 - n0.
    pub fn phong_dt(&self, t: f64) -> V3 {
        let l = self.linear(t);
        let len = length(l);
        let n = scale(l, 1.0 / len);
        let d = sub(self.n1, self.n0);
        scale(sub(d, scale(n, dot(n, d))), 1.0 / len)
    }
    /// The cubic's inner control points (nA near n0, nB near n1).
    pub fn cubic_points(&self) -> [V3; 4] {
        let c = self.c;
        let na = add(self.n0, scale(sub(self.n1, scale(self.n0, c)), 1.0 / 3.0));
        let nb = add(self.n1, scale(sub(self.n0, scale(self.n1, c)), 1.0 / 3.0));
        [self.n0, na, nb, self.n1]
    }
    /// The quadratic's control points: n0, nC = (3 - c)(n0 + n1)/4, n1.
    pub fn quadratic_points(&self) -> [V3; 3] {
        let nc = scale(add(self.n0, self.n1), (3.0 - self.c) / 4.0);
        [self.n0, nc, self.n1]
    }
    /// The Taylor expansion's coefficients about t = 1/2, in s = t - 1/2:
    /// n ~= k m + k s d - k (2A/(1+c)) s^2 m, with m = (n0+n1)/2, d = n1-n0, k = sqrt(2/(1+c)).
    fn taylor_terms(&self) -> [V3; 3] {
        let c = self.c;
        let k = (2.0 / (1.0 + c)).sqrt();
        let m = scale(add(self.n0, self.n1), 0.5);
        let d = sub(self.n1, self.n0);
        let a = 1.0 - c;
        [scale(m, k), scale(d, k), scale(m, -k * 2.0 * a / (1.0 + c))]
    }
    /// The method's normal at t.
    pub fn eval(&self, m: CurveMethod, t: f64) -> V3 {
        let u = 1.0 - t;
        match m {
            CurveMethod::Gouraud => self.linear(t),
            CurveMethod::Taylor => {
                let [c0, c1, c2] = self.taylor_terms();
                let s = t - 0.5;
                add(add(c0, scale(c1, s)), scale(c2, s * s))
            }
            CurveMethod::Quadratic => {
                let [p0, p1, p2] = self.quadratic_points();
                add(
                    add(scale(p0, u * u), scale(p1, 2.0 * u * t)),
                    scale(p2, t * t),
                )
            }
            CurveMethod::Cubic => {
                let [p0, p1, p2, p3] = self.cubic_points();
                let b = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
                add(
                    add(scale(p0, b[0]), scale(p1, b[1])),
                    add(scale(p2, b[2]), scale(p3, b[3])),
                )
            }
        }
    }
    /// The method's dn/dt at t = 0 and t = 1, analytically.
    pub fn end_derivatives(&self, m: CurveMethod) -> [V3; 2] {
        match m {
            CurveMethod::Gouraud => {
                let d = sub(self.n1, self.n0);
                [d, d]
            }
            CurveMethod::Taylor => {
                let [_, c1, c2] = self.taylor_terms();
                // d/ds (c0 + c1 s + c2 s^2) = c1 + 2 c2 s at s = -1/2 and +1/2.
                [sub(c1, c2), add(c1, c2)]
            }
            CurveMethod::Quadratic => {
                let [p0, p1, p2] = self.quadratic_points();
                [scale(sub(p1, p0), 2.0), scale(sub(p2, p1), 2.0)]
            }
            CurveMethod::Cubic => {
                let [p0, p1, p2, p3] = self.cubic_points();
                [scale(sub(p1, p0), 3.0), scale(sub(p3, p2), 3.0)]
            }
        }
    }
    /// |n_method(t) - n_hat(t)|.
    pub fn error_at(&self, m: CurveMethod, t: f64) -> f64 {
        length(sub(self.eval(m, t), self.phong(t)))
    }
    /// The largest |n_method(t) - n_hat(t)| over t in [0, 1] and where it is: the best of
    /// [`SAMPLES`] + 1 evenly spaced samples, refined by golden-section search in the two
    /// intervals beside it (the error is smooth; its local maxima are far apart).
    pub fn max_error(&self, m: CurveMethod) -> (f64, f64) {
        let f = |t: f64| self.error_at(m, t);
        let n = SAMPLES;
        let (mut best_t, mut best) = (0.0, f(0.0));
        for i in 1..=n {
            let t = i as f64 / n as f64;
            let e = f(t);
            if e > best {
                (best_t, best) = (t, e);
            }
        }
        let h = 1.0 / n as f64;
        let (t, e) = golden_max(&f, (best_t - h).max(0.0), (best_t + h).min(1.0));
        if e > best {
            (e, t)
        } else {
            (best, best_t)
        }
    }
    /// The larger of |dn/dt| errors at the two ends against exact Phong.
    pub fn max_end_derivative_error(&self, m: CurveMethod) -> f64 {
        let [d0, d1] = self.end_derivatives(m);
        let e0 = length(sub(d0, self.phong_dt(0.0)));
        let e1 = length(sub(d1, self.phong_dt(1.0)));
        e0.max(e1)
    }
}

/// Samples of the coarse search in [`Span::max_error`].
pub const SAMPLES: usize = 256;

/// Golden-section search for the maximum of `f` on [lo, hi].
fn golden_max(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, f64) {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..80 {
        if f1 > f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    let t = (lo + hi) / 2.0;
    (t, f(t))
}

/// The one-dimensional table: per angle, each method's largest value error and largest end
/// derivative error, in LSB (times 255).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveTable {
    pub angles_deg: Vec<f64>,
    /// `value[k][i]`: method `CurveMethod::ALL[k]` at angle i.
    pub value: [Vec<f64>; 4],
    /// Where along the span (t) the value error is largest.
    pub value_at: [Vec<f64>; 4],
    /// Largest |dn/dt| error at the span's ends.
    pub end_derivative: [Vec<f64>; 4],
}

/// The table at `angles_deg`.
pub fn curve_table(angles_deg: &[f64]) -> CurveTable {
    let mut value: [Vec<f64>; 4] = Default::default();
    let mut value_at: [Vec<f64>; 4] = Default::default();
    let mut end_derivative: [Vec<f64>; 4] = Default::default();
    for &a in angles_deg {
        let s = Span::at_angle(a);
        for (k, m) in CurveMethod::ALL.into_iter().enumerate() {
            let (e, t) = s.max_error(m);
            value[k].push(e * LSB);
            value_at[k].push(t);
            end_derivative[k].push(s.max_end_derivative_error(m) * LSB);
        }
    }
    CurveTable {
        angles_deg: angles_deg.to_vec(),
        value,
        value_at,
        end_derivative,
    }
}

impl CurveTable {
    /// The `--json` object: angles and each method's largest value error (LSB).
    pub fn json(&self) -> String {
        #[derive(Serialize)]
        struct Json<'a> {
            angles_deg: &'a [f64],
            gouraud: &'a [f64],
            taylor: &'a [f64],
            quadratic: &'a [f64],
            cubic: &'a [f64],
        }
        let [gouraud, taylor, quadratic, cubic] = &self.value;
        let j = Json {
            angles_deg: &self.angles_deg,
            gouraud,
            taylor,
            quadratic,
            cubic,
        };
        serde_json::to_string(&j).unwrap_or_default()
    }
    /// A Markdown table: per angle, the value errors of the four methods, then their end
    /// derivative errors.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| angle (deg) | gouraud | taylor | quadratic | cubic | d/dt at ends: gouraud | taylor | quadratic | cubic |\n\
             |---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for (i, a) in self.angles_deg.iter().enumerate() {
            s += &format!("| {} |", fmt_angle(*a));
            for k in 0..4 {
                s += &format!(" {} |", fmt_lsb(self.value[k][i]));
            }
            for k in 0..4 {
                s += &format!(" {} |", fmt_lsb(self.end_derivative[k][i]));
            }
            s.push('\n');
        }
        s
    }
}

/// An angle as typed: `30`, `22.5`.
pub fn fmt_angle(a: f64) -> String {
    if a.fract() == 0.0 {
        format!("{a:.0}")
    } else {
        format!("{a}")
    }
}

/// An error in LSB for a table: 3 significant digits, scientific below 1e-3, 0 for (near) zero.
pub fn fmt_lsb(v: f64) -> String {
    if v.abs() < 1e-12 {
        "0".into()
    } else if v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else if v.abs() < 1.0 {
        format!("{v:.3}")
    } else if v.abs() < 10.0 {
        format!("{v:.2}")
    } else if v.abs() < 100.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.0}")
    }
}

/// Parse `--angles`: comma-separated degrees in (0, 180).
pub fn parse_angles(s: &str) -> Result<Vec<f64>, String> {
    let mut v = Vec::new();
    for (i, part) in s.split(',').enumerate() {
        let p = part.trim();
        let a: f64 = p.parse().map_err(|_| {
            format!(
                "--angles: item {} `{p}` is not a number (expected degrees, e.g. 10,20,30)",
                i + 1
            )
        })?;
        if !(a > 0.0 && a < 180.0) {
            return Err(format!(
                "--angles: item {} is {a}; expected an angle strictly between 0 and 180 degrees",
                i + 1
            ));
        }
        v.push(a);
    }
    Ok(v)
}
