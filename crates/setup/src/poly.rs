//! Bivariate polynomials of total degree at most 3 in screen offsets (dx, dy) from an origin,
//! and their restriction to a scanline as forward-difference start values.

use serde::Serialize;

/// Highest total degree held.
pub const MAX_DEGREE: usize = 3;
const N: usize = MAX_DEGREE + 1;

/// `p(x, y) = sum c[i][j] (x - ox)^i (y - oy)^j` over i + j <= 3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Poly2 {
    pub origin: [f64; 2],
    /// `c[i][j]` multiplies `dx^i dy^j`.
    pub c: [[f64; N]; N],
}

impl Poly2 {
    pub fn zero(origin: [f64; 2]) -> Poly2 {
        Poly2 {
            origin,
            c: [[0.0; N]; N],
        }
    }
    pub fn constant(origin: [f64; 2], k: f64) -> Poly2 {
        let mut p = Poly2::zero(origin);
        p.c[0][0] = k;
        p
    }
    /// `a + bx dx + by dy`.
    pub fn affine(origin: [f64; 2], a: f64, bx: f64, by: f64) -> Poly2 {
        let mut p = Poly2::constant(origin, a);
        p.c[1][0] = bx;
        p.c[0][1] = by;
        p
    }
    pub fn add(&self, o: &Poly2) -> Poly2 {
        debug_assert_eq!(self.origin, o.origin);
        let mut r = *self;
        for i in 0..N {
            for j in 0..N - i {
                r.c[i][j] += o.c[i][j];
            }
        }
        r
    }
    pub fn scale(&self, k: f64) -> Poly2 {
        let mut r = *self;
        for row in r.c.iter_mut() {
            for v in row.iter_mut() {
                *v *= k;
            }
        }
        r
    }
    /// The product, truncated at total degree 3 (callers only form products of degree <= 3).
    pub fn mul(&self, o: &Poly2) -> Poly2 {
        let mut r = Poly2::zero(self.origin);
        for i in 0..N {
            for j in 0..N - i {
                let a = self.c[i][j];
                if a == 0.0 {
                    continue;
                }
                for k in 0..N - i - j {
                    for l in 0..N - i - j - k {
                        r.c[i + k][j + l] += a * o.c[k][l];
                    }
                }
            }
        }
        r
    }
    /// Highest total degree with a nonzero coefficient.
    pub fn degree(&self) -> usize {
        let mut d = 0;
        for i in 0..N {
            for j in 0..N - i {
                if self.c[i][j] != 0.0 {
                    d = d.max(i + j);
                }
            }
        }
        d
    }
    /// Evaluate at screen point (x, y).
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let row = self.row(y);
        let dx = x - self.origin[0];
        ((row[3] * dx + row[2]) * dx + row[1]) * dx + row[0]
    }
    /// The cubic in dx along the scanline at screen y: coefficients of dx^0..dx^3.
    pub fn row(&self, y: f64) -> [f64; N] {
        let dy = y - self.origin[1];
        let mut r = [0.0; N];
        for (i, ri) in r.iter_mut().enumerate() {
            let mut acc = 0.0;
            for j in (0..N - i).rev() {
                acc = acc * dy + self.c[i][j];
            }
            *ri = acc;
        }
        r
    }
    /// Partial derivatives (d/dx, d/dy) at (x, y).
    pub fn gradient(&self, x: f64, y: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        let mut g = [0.0; 2];
        for i in 0..N {
            for j in 0..N - i {
                let c = self.c[i][j];
                if i > 0 {
                    g[0] += c * i as f64 * dx.powi(i as i32 - 1) * dy.powi(j as i32);
                }
                if j > 0 {
                    g[1] += c * j as f64 * dx.powi(i as i32) * dy.powi(j as i32 - 1);
                }
            }
        }
        g
    }
    /// Forward-difference start values `[f, D1, D2, D3]` for the span on row `y` starting at
    /// pixel column `x0` (first sample at the pixel centre x0 + 0.5, step one pixel).
    pub fn span_differences(&self, y: f64, x0: f64) -> [f64; N] {
        let r = self.row(y);
        // Taylor shift to the first pixel centre: q(k) = p(a + k).
        let a = x0 - self.origin[0];
        let q0 = ((r[3] * a + r[2]) * a + r[1]) * a + r[0];
        let q1 = (3.0 * r[3] * a + 2.0 * r[2]) * a + r[1];
        let q2 = 3.0 * r[3] * a + r[2];
        let q3 = r[3];
        [q0, q1 + q2 + q3, 2.0 * q2 + 6.0 * q3, 6.0 * q3]
    }
}

/// Forward-difference start values, as above, for a 1-D cubic `q(k) = sum a[i] k^i`.
pub fn differences_1d(a: [f64; N]) -> [f64; N] {
    [
        a[0],
        a[1] + a[2] + a[3],
        2.0 * a[2] + 6.0 * a[3],
        6.0 * a[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_differences_reproduce_the_polynomial() {
        let mut p = Poly2::zero([3.0, 4.0]);
        let cs = [
            (0, 0, 0.7),
            (1, 0, -0.3),
            (0, 1, 0.2),
            (2, 0, 0.01),
            (1, 1, -0.02),
            (0, 2, 0.03),
            (3, 0, -0.0004),
            (2, 1, 0.0003),
            (1, 2, 0.0002),
            (0, 3, -0.0001),
        ];
        for (i, j, v) in cs {
            p.c[i][j] = v;
        }
        let y = 9.5;
        let x0 = 5.0;
        let mut d = p.span_differences(y, x0 + 0.5);
        for k in 0..200 {
            let want = p.eval(x0 + 0.5 + k as f64, y);
            assert!((d[0] - want).abs() < 1e-9 * (1.0 + want.abs()), "k={k}");
            d = [d[0] + d[1], d[1] + d[2], d[2] + d[3], d[3]];
        }
    }

    #[test]
    fn mul_matches_evaluation() {
        let a = Poly2::affine([1.0, 2.0], 0.5, 0.25, -0.125);
        let b = a.mul(&a).mul(&a);
        let (x, y) = (3.5, -1.25);
        let v = a.eval(x, y);
        assert!((b.eval(x, y) - v * v * v).abs() < 1e-12);
        assert_eq!(b.degree(), 3);
    }
}
