//! The paper's Figures 2 and 3 and equation 9 (method.md section 8): three points P0, P1, P2
//! on a scanline, a and b pixels apart, with unit normals n0, n1, n2. Along each span the
//! normal is a cubic Bezier in normal space; at P1 its x-derivative jumps by
//! (3/b)(n1A - n1) - (3/a)(n1 - n1B), n1B being the left span's control point near n1 and
//! n1A the right span's. With the Phong-derived points (section 4) this is Phong's own jump;
//! the paper's free points put n1B and n1A in the tangent plane at n1 on one line through n1,
//! n1B = n1 - (a/3) tau and n1A = n1 + (b/3) tau, so the jump is zero.

use crate::curve::LSB;
use crate::plot::{colour, Canvas, Panel, PlotError};
use serde::Serialize;
use shadelsi_scene::math::{add, dot, length, normalize, scale, sub, V3};

/// How the normal is interpolated along the scanline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LineMethod {
    /// Exact Phong: linear interpolation renormalised, per span.
    Phong,
    /// The paper's cubic with the Phong-derived control points of each span (eq. 6).
    Cubic,
    /// The cubic with the free control points at P1 (Figure 3).
    Free,
}

impl LineMethod {
    pub const ALL: [LineMethod; 3] = [LineMethod::Phong, LineMethod::Cubic, LineMethod::Free];
    pub fn name(self) -> &'static str {
        match self {
            LineMethod::Phong => "phong",
            LineMethod::Cubic => "cubic",
            LineMethod::Free => "cubic, free n1A, n1B",
        }
    }
}

/// The scanline of Figures 2 and 3.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Scanline {
    pub n: [V3; 3],
    /// Span lengths in pixels: P0 at x = 0, P1 at x = a, P2 at x = a + b.
    pub a: f64,
    pub b: f64,
    /// Unit direction to the light; the intensity is 255 L.n (the diffuse channel).
    pub light: V3,
}

fn unit(v: V3) -> V3 {
    normalize(v).unwrap_or([0.0, 0.0, 1.0])
}

impl Scanline {
    /// The configuration of the docs: a surface bending one way then another (the normals are
    /// not coplanar), spans of 40 and 24 pixels, light from the upper left.
    pub fn example() -> Scanline {
        Scanline {
            n: [
                unit([-0.55, 0.10, 1.0]),
                unit([0.05, 0.35, 1.0]),
                unit([0.60, -0.05, 1.0]),
            ],
            a: 40.0,
            b: 24.0,
            light: unit([0.5, 0.3, 1.0]),
        }
    }

    fn len(&self, span: usize) -> f64 {
        if span == 0 {
            self.a
        } else {
            self.b
        }
    }

    /// The two one-sided Phong derivatives dn/dx at P1 (left, right); both are perpendicular
    /// to n1.
    pub fn phong_sides(&self) -> (V3, V3) {
        let [n0, n1, n2] = self.n;
        let left = scale(sub(scale(n1, dot(n0, n1)), n0), 1.0 / self.a);
        let right = scale(sub(n2, scale(n1, dot(n1, n2))), 1.0 / self.b);
        (left, right)
    }

    /// The common tangent at P1 of the free points: the length-weighted blend
    /// (b left + a right) / (a + b) of the one-sided Phong derivatives (the derivative at P1 of
    /// the parabola through three samples at these spacings).
    pub fn tau(&self) -> V3 {
        let (l, r) = self.phong_sides();
        scale(
            add(scale(l, self.b), scale(r, self.a)),
            1.0 / (self.a + self.b),
        )
    }

    /// The control points [p0, p1, p2, p3] of span 0 (P0 to P1) or 1 (P1 to P2).
    pub fn points(&self, m: LineMethod, span: usize) -> [V3; 4] {
        let (p, q) = (self.n[span], self.n[span + 1]);
        let c = dot(p, q);
        let mut pts = [
            p,
            add(p, scale(sub(q, scale(p, c)), 1.0 / 3.0)),
            add(q, scale(sub(p, scale(q, c)), 1.0 / 3.0)),
            q,
        ];
        if m == LineMethod::Free {
            let tau = self.tau();
            if span == 0 {
                pts[2] = sub(self.n[1], scale(tau, self.a / 3.0)); // n1B
            } else {
                pts[1] = add(self.n[1], scale(tau, self.b / 3.0)); // n1A
            }
        }
        pts
    }

    /// The normal and its x-derivative at parameter t of a span.
    pub fn normal(&self, m: LineMethod, span: usize, t: f64) -> (V3, V3) {
        let len = self.len(span);
        if m == LineMethod::Phong {
            let (p, q) = (self.n[span], self.n[span + 1]);
            let l = add(scale(p, 1.0 - t), scale(q, t));
            let ll = length(l);
            let n = scale(l, 1.0 / ll);
            let d = sub(q, p);
            let dn = scale(sub(d, scale(n, dot(n, d))), 1.0 / (ll * len));
            return (n, dn);
        }
        let [p0, p1, p2, p3] = self.points(m, span);
        let u = 1.0 - t;
        let n = add(
            add(scale(p0, u * u * u), scale(p1, 3.0 * u * u * t)),
            add(scale(p2, 3.0 * u * t * t), scale(p3, t * t * t)),
        );
        let d = add(
            add(
                scale(sub(p1, p0), 3.0 * u * u),
                scale(sub(p2, p1), 6.0 * u * t),
            ),
            scale(sub(p3, p2), 3.0 * t * t),
        );
        (n, scale(d, 1.0 / len))
    }

    /// Intensity (LSB) and dI/dx (LSB per pixel) at x; at x = a the left span is used.
    pub fn at(&self, m: LineMethod, x: f64) -> (f64, f64) {
        let (span, t) = if x <= self.a {
            (0, x / self.a)
        } else {
            (1, (x - self.a) / self.b)
        };
        let (n, dn) = self.normal(m, span, t);
        (LSB * dot(self.light, n), LSB * dot(self.light, dn))
    }

    /// Equation 9: dn/dx right minus left at P1 from the control points.
    pub fn eq9_jump(&self, m: LineMethod) -> V3 {
        let n1b = self.points(m, 0)[2];
        let n1a = self.points(m, 1)[1];
        let n1 = self.n[1];
        sub(
            scale(sub(n1a, n1), 3.0 / self.b),
            scale(sub(n1, n1b), 3.0 / self.a),
        )
    }
}

/// One row of the scanline table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineRow {
    pub method: LineMethod,
    /// Intensity at P1 from the left and the right span (LSB).
    pub i_left: f64,
    pub i_right: f64,
    /// dI/dx at P1, left and right (LSB per pixel), and the jump right minus left.
    pub di_left: f64,
    pub di_right: f64,
    pub di_jump: f64,
    /// |dn/dx right - dn/dx left| at P1, evaluated from the two spans (per pixel).
    pub dn_jump: f64,
    /// |equation 9| from the control points (Phong: its own one-sided derivatives).
    pub eq9: f64,
    /// Largest |I - I_phong| along the line (LSB), 0.01-pixel steps.
    pub max_err_vs_phong: f64,
}

/// The table of Figures 2 and 3 for a scanline.
pub fn line_table(s: &Scanline) -> Vec<LineRow> {
    LineMethod::ALL
        .into_iter()
        .map(|m| {
            let (nl, dl) = s.normal(m, 0, 1.0);
            let (nr, dr) = s.normal(m, 1, 0.0);
            let eq9 = if m == LineMethod::Phong {
                let (l, r) = s.phong_sides();
                length(sub(r, l))
            } else {
                length(s.eq9_jump(m))
            };
            let steps = ((s.a + s.b) * 100.0) as usize;
            let max_err = (0..=steps)
                .map(|k| {
                    let x = k as f64 / 100.0;
                    (s.at(m, x).0 - s.at(LineMethod::Phong, x).0).abs()
                })
                .fold(0.0, f64::max);
            LineRow {
                method: m,
                i_left: LSB * dot(s.light, nl),
                i_right: LSB * dot(s.light, nr),
                di_left: LSB * dot(s.light, dl),
                di_right: LSB * dot(s.light, dr),
                di_jump: LSB * dot(s.light, sub(dr, dl)),
                dn_jump: length(sub(dr, dl)),
                eq9,
                max_err_vs_phong: max_err,
            }
        })
        .collect()
}

/// A signed figure for the scanline table: 4 decimals, scientific below 1e-4 (rounding noise
/// shows as such).
pub fn fmt_signed(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-4 {
        format!("{v:.1e}")
    } else {
        format!("{v:.4}")
    }
}

/// The table as Markdown.
pub fn line_markdown(rows: &[LineRow]) -> String {
    let mut s = String::from(
        "| method | I at P1 (left / right) | dI/dx left | dI/dx right | dI/dx jump | \\|dn/dx jump\\| | \\|eq. 9\\| | max \\|I - I_phong\\| |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {:.3} / {:.3} | {} | {} | {} | {} | {} | {} |\n",
            r.method.name(),
            r.i_left,
            r.i_right,
            fmt_signed(r.di_left),
            fmt_signed(r.di_right),
            fmt_signed(r.di_jump),
            fmt_signed(r.dn_jump),
            fmt_signed(r.eq9),
            fmt_signed(r.max_err_vs_phong)
        );
    }
    s
}

/// Figures 2 and 3 as one PNG: top, the intensity along the line (LSB); bottom, dI/dx (LSB per
/// pixel); exact Phong black, the Phong-derived cubic red, the free control points orange;
/// P1 marked by a vertical grey line.
pub fn line_plot(s: &Scanline) -> Result<Vec<u8>, PlotError> {
    let mut cv = Canvas::new(900, 720);
    let xmax = s.a + s.b;
    let xs: Vec<f64> = (0..=((xmax * 4.0) as i32))
        .map(|k| f64::from(k) / 4.0)
        .collect();
    let curves: Vec<(LineMethod, Vec<(f64, f64)>)> = LineMethod::ALL
        .into_iter()
        .map(|m| (m, xs.iter().map(|&x| s.at(m, x)).collect()))
        .collect();
    for (panel, top, bottom) in [(0usize, 20, 340), (1, 390, 700)] {
        let vals = curves
            .iter()
            .flat_map(|(_, v)| v.iter().map(move |p| if panel == 0 { p.0 } else { p.1 }));
        let (lo, hi) = vals.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let (step, lo, hi) = grid(lo, hi);
        let p = Panel {
            px: (80, top, 870, bottom),
            x: (0.0, xmax),
            y: (lo, hi),
        };
        let mut ys = Vec::new();
        let mut y = lo;
        while y <= hi + 1e-9 {
            ys.push((y, format!("{}", (y * 1e6).round() / 1e6)));
            y += step;
        }
        let ticks: Vec<(f64, String)> = (0..=(xmax as i32))
            .step_by(8)
            .map(|x| (f64::from(x), x.to_string()))
            .collect();
        cv.axes(&p, &ys, if panel == 1 { Some(0.0) } else { None }, &ticks)?;
        cv.line(
            &p,
            &[(s.a, lo), (s.a, hi)],
            plotters::style::RGBColor(170, 170, 170),
            1,
        )?;
        for (m, v) in &curves {
            let c = match m {
                LineMethod::Phong => colour::PHONG,
                LineMethod::Cubic => colour::CUBIC,
                LineMethod::Free => colour::FREE,
            };
            // Each span drawn separately, so a jump at P1 shows as a break.
            for span in 0..2 {
                let pts: Vec<(f64, f64)> = xs
                    .iter()
                    .zip(v)
                    .filter(|(&x, _)| if span == 0 { x <= s.a } else { x > s.a })
                    .map(|(&x, p)| (x, if panel == 0 { p.0 } else { p.1 }))
                    .collect();
                cv.line(&p, &pts, c, if *m == LineMethod::Phong { 3 } else { 2 })?;
            }
        }
    }
    cv.png()
}

/// A grid step of 1, 2 or 5 times a power of ten giving 4 to 10 lines, and the range rounded
/// out to it.
fn grid(lo: f64, hi: f64) -> (f64, f64, f64) {
    let span = (hi - lo).max(1e-9);
    let mut step = 10f64.powf((span / 5.0).log10().floor());
    for k in [1.0, 2.0, 5.0, 10.0] {
        if span / (step * k) <= 8.0 {
            step *= k;
            break;
        }
    }
    (
        (step),
        (lo / step).floor() * step,
        (hi / step).ceil() * step,
    )
}
