//! The one-dimensional analysis against an independent computation of the same definition:
//! the normals written as angles in their plane, exact Phong as atan2 of the interpolation,
//! the Bezier curves by de Casteljau, the Taylor series from finite differences of the exact
//! normal about t = 1/2, the maximum by brute-force sampling at 200,001 points, and Gouraud's
//! closed form 1 - cos(theta/2). Tolerance 1e-6 LSB for the maxima (sampling at step 5e-6 and
//! finite differences), 1e-9 LSB for end derivatives.

use shadelsi_analysis::curve::{curve_table, CurveMethod, Span};

type P = (f64, f64);

fn lerp(a: P, b: P, t: f64) -> P {
    (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
}

/// de Casteljau's evaluation of a Bezier curve in the plane.
fn casteljau(pts: &[P], t: f64) -> P {
    let mut v = pts.to_vec();
    while v.len() > 1 {
        v = v.windows(2).map(|w| lerp(w[0], w[1], t)).collect();
    }
    v[0]
}

struct Brute {
    th: f64,
}

impl Brute {
    fn n0(&self) -> P {
        (1.0, 0.0)
    }
    fn n1(&self) -> P {
        (self.th.cos(), self.th.sin())
    }
    /// Exact Phong: the unit vector in the direction of the interpolation.
    fn phong(&self, t: f64) -> P {
        let (x, y) = lerp(self.n0(), self.n1(), t);
        let a = y.atan2(x);
        (a.cos(), a.sin())
    }
    fn control(&self) -> (Vec<P>, Vec<P>) {
        let c = self.th.cos();
        let (n0, n1) = (self.n0(), self.n1());
        // nA = n0 + (n1 - c n0)/3, nB = n1 + (n0 - c n1)/3, nC = (3 - c)(n0 + n1)/4.
        let na = (
            n0.0 + (n1.0 - c * n0.0) / 3.0,
            n0.1 + (n1.1 - c * n0.1) / 3.0,
        );
        let nb = (
            n1.0 + (n0.0 - c * n1.0) / 3.0,
            n1.1 + (n0.1 - c * n1.1) / 3.0,
        );
        let k = (3.0 - c) / 4.0;
        let nc = (k * (n0.0 + n1.0), k * (n0.1 + n1.1));
        (vec![n0, na, nb, n1], vec![n0, nc, n1])
    }
    /// Taylor to second order about 1/2, the derivatives of `phong` by five-point central
    /// differences (error O(h^4)).
    fn taylor(&self, t: f64) -> P {
        let h = 1e-3;
        let f = |k: f64| self.phong(0.5 + k * h);
        let (m, p1, q1, p2, q2) = (f(0.0), f(1.0), f(-1.0), f(2.0), f(-2.0));
        let d1 = |a: f64, b: f64, c: f64, d: f64| (-a + 8.0 * b - 8.0 * c + d) / (12.0 * h);
        let d2 = |a: f64, b: f64, m: f64, c: f64, d: f64| {
            (-a + 16.0 * b - 30.0 * m + 16.0 * c - d) / (12.0 * h * h)
        };
        let g1 = (d1(p2.0, p1.0, q1.0, q2.0), d1(p2.1, p1.1, q1.1, q2.1));
        let g2 = (
            d2(p2.0, p1.0, m.0, q1.0, q2.0),
            d2(p2.1, p1.1, m.1, q1.1, q2.1),
        );
        let s = t - 0.5;
        (
            m.0 + g1.0 * s + g2.0 * s * s / 2.0,
            m.1 + g1.1 * s + g2.1 * s * s / 2.0,
        )
    }
    fn method(&self, m: CurveMethod, t: f64) -> P {
        let (cubic, quad) = self.control();
        match m {
            CurveMethod::Gouraud => lerp(self.n0(), self.n1(), t),
            CurveMethod::Taylor => self.taylor(t),
            CurveMethod::Quadratic => casteljau(&quad, t),
            CurveMethod::Cubic => casteljau(&cubic, t),
        }
    }
    fn max_error(&self, m: CurveMethod) -> f64 {
        let n = 200_000;
        (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                let (a, b) = (self.method(m, t), self.phong(t));
                ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
            })
            .fold(0.0, f64::max)
            * 255.0
    }
}

const ANGLES: [f64; 7] = [5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 90.0];

#[test]
fn largest_errors_match_brute_force() {
    let t = curve_table(&ANGLES);
    for (i, &a) in ANGLES.iter().enumerate() {
        let b = Brute { th: a.to_radians() };
        for (k, m) in CurveMethod::ALL.into_iter().enumerate() {
            let want = b.max_error(m);
            let got = t.value[k][i];
            assert!(
                (got - want).abs() < 1e-6,
                "{a} deg {m:?}: table {got}, brute force {want}"
            );
        }
        let closed = (1.0 - (a.to_radians() / 2.0).cos()) * 255.0;
        assert!(
            (t.value[0][i] - closed).abs() < 1e-9,
            "gouraud {a}: {} vs closed form {closed}",
            t.value[0][i]
        );
    }
}

#[test]
fn sanity_values_of_method_md() {
    let t = curve_table(&[30.0, 60.0]);
    let want = [[0.44, 0.90, 2.37], [6.6, 7.8, 21.4]];
    for (i, w) in want.iter().enumerate() {
        let got = [t.value[3][i], t.value[2][i], t.value[1][i]];
        for (g, w) in got.iter().zip(w) {
            // method.md quotes 2 or 3 significant digits.
            assert!(
                (g - w).abs() <= 0.006 * w.max(1.0) + 0.005,
                "{got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn end_derivatives_match_finite_differences() {
    for a in ANGLES {
        let s = Span::at_angle(a);
        let h = 1e-6;
        for m in CurveMethod::ALL {
            let [d0, d1] = s.end_derivatives(m);
            // One-sided differences of the method's own curve.
            let f0 = s.eval(m, h);
            let g0 = s.eval(m, 0.0);
            let f1 = s.eval(m, 1.0);
            let g1 = s.eval(m, 1.0 - h);
            for k in 0..3 {
                assert!((d0[k] - (f0[k] - g0[k]) / h).abs() < 1e-5, "{m:?} {a} t=0");
                assert!((d1[k] - (f1[k] - g1[k]) / h).abs() < 1e-5, "{m:?} {a} t=1");
            }
        }
        // The cubic's end derivatives are Phong's exactly; the others' are not.
        let t = curve_table(&[a]);
        assert!(
            t.end_derivative[3][0] < 1e-9,
            "cubic end derivative {a}: {}",
            t.end_derivative[3][0]
        );
        for k in 0..3 {
            assert!(
                t.end_derivative[k][0] > 1e-3,
                "{k} at {a} should not be exact"
            );
        }
    }
}
