//! Shared helpers of the setup tests: a small deterministic generator and random geometry.
#![allow(dead_code)]

use shadelsi_scene::math::{add, dot, normalize, scale, sub, V3};
use shadelsi_scene::Material;

/// SplitMix64: deterministic, so every failure reproduces.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
    /// Uniform integer in [a, b].
    pub fn int(&mut self, a: u64, b: u64) -> u64 {
        a + self.u64() % (b - a + 1)
    }
    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> V3 {
        loop {
            let v = [
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            ];
            let l = dot(v, v);
            if l > 1e-4 && l <= 1.0 {
                return scale(v, 1.0 / l.sqrt());
            }
        }
    }
    /// A unit vector within about `spread` (radians, up to ~pi/2) of `axis`.
    pub fn unit_near(&mut self, axis: V3, spread: f64) -> V3 {
        let t = spread.tan();
        let r = self.unit();
        let v = sub(r, scale(axis, dot(r, axis)));
        normalize(add(axis, scale(v, t * self.f64()))).unwrap_or(axis)
    }
    /// Three unit normals facing the viewer (z > 0), pairwise at most about 2 * spread apart.
    pub fn normals(&mut self, spread: f64) -> [V3; 3] {
        let axis = self.unit_near([0.0, 0.0, 1.0], 0.6);
        [0, 1, 2].map(|_| self.unit_near(axis, spread))
    }
    /// A screen triangle inside `w` x `h`, not a sliver: twice its area is at least 1 and at
    /// least 2% of its longest edge squared. (The channel polynomials are held in monomials
    /// about vertex 0; for a sliver of length L and width W their terms grow like (L/W)^3
    /// and cancel, so f64 tolerances must scale with that; these tests keep to sane shapes.)
    pub fn triangle(&mut self, w: f64, h: f64) -> [V3; 3] {
        loop {
            let p: [V3; 3] =
                [0, 1, 2].map(|_| [self.range(0.0, w), self.range(0.0, h), self.range(0.0, 1.0)]);
            let det = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
            let e2 = |a: usize, b: usize| (p[a][0] - p[b][0]).powi(2) + (p[a][1] - p[b][1]).powi(2);
            let longest = e2(0, 1).max(e2(1, 2)).max(e2(2, 0));
            if det.abs() >= 1.0 && det.abs() >= 0.02 * longest {
                return p;
            }
        }
    }
    /// A triangle of random size inside 1920 x 1080: mostly small (as in a mesh), sometimes
    /// frame-sized.
    pub fn any_triangle(&mut self) -> [V3; 3] {
        let size: f64 = [8.0, 40.0, 200.0, 1000.0, 1900.0][self.int(0, 4) as usize];
        let (sw, sh) = (size, size.min(1079.0));
        let (ox, oy) = (self.range(0.0, 1920.0 - sw), self.range(0.0, 1080.0 - sh));
        let mut p = self.triangle(sw, sh);
        for v in &mut p {
            v[0] += ox;
            v[1] += oy;
        }
        p
    }
    /// Random barycentrics (u, v, w) >= 0 summing to one.
    pub fn barycentrics(&mut self) -> [f64; 3] {
        let (mut a, mut b) = (self.f64(), self.f64());
        if a + b > 1.0 {
            a = 1.0 - a;
            b = 1.0 - b;
        }
        [1.0 - a - b, a, b]
    }
}

pub fn material(specular: f64) -> Material {
    Material {
        ambient: 0.1,
        diffuse: 0.7,
        specular,
        shininess: 20.0,
        ramp: None,
    }
}

/// The unit halfway vector between `l` and the view direction (0, 0, 1).
pub fn halfway(l: V3) -> V3 {
    normalize(add(l, [0.0, 0.0, 1.0])).expect("light not opposite the viewer")
}

pub fn max_abs_diff(a: V3, b: V3) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// The screen point at barycentrics `b` of triangle `p`.
pub fn point(p: &[V3; 3], b: [f64; 3]) -> [f64; 2] {
    [
        b[0] * p[0][0] + b[1] * p[1][0] + b[2] * p[2][0],
        b[0] * p[0][1] + b[1] * p[1][1] + b[2] * p[2][1],
    ]
}

/// Output LSBs of intensity 1 in the built-in spec (`output.pixel_bits` 8).
#[allow(dead_code)]
pub const FS: f64 = 255.0;
