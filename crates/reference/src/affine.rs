//! Screen-space barycentrics and depth for exact Phong, computed here and not taken from the
//! setup, so that the reference stays an independent check of it. The arithmetic is the plain
//! one (the same operations, in the same order, as the setup's affine polynomials: the two
//! agree to the last bit, so exact Phong and the chip's methods cover the same pixels at
//! depth ties).

use shadelsi_scene::math::V3;

/// `a + bx (x - ox) + by (y - oy)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    pub origin: [f64; 2],
    pub a: f64,
    pub bx: f64,
    pub by: f64,
}

impl Affine {
    /// The value at screen point (x, y).
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        self.bx * dx + (self.by * dy + self.a)
    }

    /// `k0 self + k1 b + k2 c`, coefficient by coefficient (one origin).
    fn combine(p: &[Affine; 3], k: [f64; 3]) -> Affine {
        let f = |c: fn(&Affine) -> f64| (c(&p[0]) * k[0] + c(&p[1]) * k[1]) + c(&p[2]) * k[2];
        Affine {
            origin: p[0].origin,
            a: f(|q| q.a),
            bx: f(|q| q.bx),
            by: f(|q| q.by),
        }
    }

    fn finite(&self) -> bool {
        self.a.is_finite() && self.bx.is_finite() && self.by.is_finite()
    }
}

/// The barycentrics (l0, l1, l2) of a screen triangle as affine functions with origin at
/// vertex 0; None for a triangle of zero or non-finite area.
pub fn barycentrics(p: &[V3; 3]) -> Option<[Affine; 3]> {
    let o = [p[0][0], p[0][1]];
    let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1]];
    let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1]];
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // l1 = (dx e2y - dy e2x) / det, l2 = (e1x dy - e1y dx) / det, l0 = 1 - l1 - l2.
    let l1 = Affine {
        origin: o,
        a: 0.0,
        bx: e2[1] / det,
        by: -e2[0] / det,
    };
    let l2 = Affine {
        origin: o,
        a: 0.0,
        bx: -e1[1] / det,
        by: e1[0] / det,
    };
    let l0 = Affine {
        origin: o,
        a: (1.0 - l1.a) - l2.a,
        bx: (0.0 - l1.bx) - l2.bx,
        by: (0.0 - l1.by) - l2.by,
    };
    Some([l0, l1, l2])
}

/// The depth of a screen triangle, affine in screen space: `l0 z0 + l1 z1 + l2 z2`; None
/// where it is not finite.
pub fn depth(bary: &[Affine; 3], p: &[V3; 3]) -> Option<Affine> {
    let z = Affine::combine(bary, [p[0][2], p[1][2], p[2][2]]);
    z.finite().then_some(z)
}
