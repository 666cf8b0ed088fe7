//! The register-range contract (hw-spec/README.md, "The register-range contract").
//!
//! The array adds modulo 2^W, so a channel's f register equals the exact forward-difference
//! sum F_k = sum_j C(k, j) q_j of its loaded start values q_j (integers at the register's LSB)
//! exactly when F_k lies in the register's range; an intermediate D register may wrap. For
//! every span the setup proves, for each channel (d, s and the depth z), that F_k is in range
//! at every pixel k of the span: first by an interval bound ([`ChannelRange::bound_proves`]),
//! and where that is not tight enough by computing every F_k exactly
//! ([`ChannelRange::first_exit`]). A span on which some F_k leaves the range is split: its
//! in-range runs go as spans of their own, and a pixel whose own start value is out of range
//! goes alone with the value clamped to where the output stage cannot tell it from the true
//! one ([`ChannelRange::clamp`]).

use crate::load::RegLoad;
use serde::Serialize;
use shadelsi_spec::{Fixed, Load, RegId};

/// What the contract did over a setup: each span (after re-seeding at `frame.max_span`) is
/// counted once, in `proven_bound`, `proven_exact` or `split`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RangeStats {
    /// Spans proven in range by the interval bound.
    pub proven_bound: usize,
    /// Spans the bound left open, proven by every pixel's exact register value.
    pub proven_exact: usize,
    /// Spans on which a channel's f register would leave its range: split.
    pub split: usize,
    /// The spans sent for the split spans (in-range runs and single clamped pixels).
    pub split_pieces: usize,
    /// Single-pixel spans whose f start value was clamped.
    pub clamped_pixels: usize,
    /// Split spans by the channel whose register left its range first: d, s, z.
    pub left_range: [usize; 3],
}

impl RangeStats {
    pub fn add(&mut self, o: &RangeStats) {
        self.proven_bound += o.proven_bound;
        self.proven_exact += o.proven_exact;
        self.split += o.split;
        self.split_pieces += o.split_pieces;
        self.clamped_pixels += o.clamped_pixels;
        for (a, b) in self.left_range.iter_mut().zip(o.left_range) {
            *a += b;
        }
    }
}

/// Index of the depth channel in [`RangeStats::left_range`].
pub const Z_CHANNEL: usize = 2;

/// Beyond this many register LSBs a start value is not taken as an exact integer.
const MAX_UNITS: f64 = 1.2676506002282294e30; // 2^100

/// One channel of a mode as the contract sees it: the loads of f, D1 .. D_degree, the range of
/// the f register, and the interval outside which the output no longer depends on f.
#[derive(Debug, Clone, Copy)]
pub struct ChannelRange {
    loads: [Option<RegLoad>; 4],
    degree: usize,
    /// The f register's range in register LSBs, both ends included.
    lo: i128,
    hi: i128,
    /// The same in real units.
    lo_real: f64,
    hi_real: f64,
    /// The output stage sees f only through clamp(f, clamp[0], clamp[1]).
    clamp: [f64; 2],
    /// Half a carried LSB of each load (0 above the degree).
    half_lsb: [f64; 4],
}

impl ChannelRange {
    /// `loads[j]` is the load of register j (f, D1, ...) for j up to `degree`; `reg` the
    /// register format; `clamp` the output stage's clamp interval for this channel (it is cut to
    /// the register's range).
    pub fn new(loads: &[Load], reg: Fixed, clamp: [f64; 2]) -> ChannelRange {
        let degree = loads.len() - 1;
        let mut l = [None; 4];
        let mut half_lsb = [0.0; 4];
        for (j, ld) in loads.iter().enumerate() {
            half_lsb[j] = 0.5 * ld.carried.lsb();
            l[j] = Some(RegLoad::new(
                RegId {
                    chan: 0,
                    idx: j as u8,
                },
                *ld,
            ));
        }
        let (lo, hi) = if reg.signed {
            (-(1i128 << (reg.width - 1)), (1i128 << (reg.width - 1)) - 1)
        } else {
            (0, (1i128 << reg.width) - 1)
        };
        let lsb = reg.lsb();
        let (lo_real, hi_real) = (lo as f64 * lsb, hi as f64 * lsb);
        ChannelRange {
            loads: l,
            degree,
            lo,
            hi,
            lo_real,
            hi_real,
            clamp: [clamp[0].max(lo_real), clamp[1].min(hi_real)],
            half_lsb,
        }
    }

    /// Whether an interval bound proves every F_k, k < n, in range. `v` holds the real start
    /// values (f, D1, ..) the loads round. G(t) = sum_j C(t, j) v_j is a polynomial of degree
    /// <= 3 with G(k) the unrounded value at pixel k; on t in [0, n - 1] it lies inside the
    /// convex hull of its four Bernstein coefficients. F_k differs from G(k) 2^frac by at most
    /// sum_j C(k, j) / 2 load LSBs (each start value is rounded to nearest), and the f64
    /// arithmetic here by far less than `slack`.
    pub fn bound_proves(&self, v: &[f64; 4], n: u32) -> bool {
        let d = |j: usize| if j <= self.degree { v[j] } else { 0.0 };
        let (d0, d1, d2, d3) = (d(0), d(1), d(2), d(3));
        let l = f64::from(n.max(1) - 1);
        // Power basis of G: a1 t + a2 t^2 + a3 t^3 (t(t-1)/2 and t(t-1)(t-2)/6 expanded),
        // then t = l u and the Bernstein coefficients on u in [0, 1].
        const THIRD: f64 = 1.0 / 3.0;
        let a1 = d1 - 0.5 * d2 + THIRD * d3;
        let a2 = 0.5 * (d2 - d3);
        let a3 = (1.0 / 6.0) * d3;
        let (c1, c2, c3) = (a1 * l, a2 * l * l, a3 * l * l * l);
        let b = [
            d0,
            d0 + THIRD * c1,
            d0 + THIRD * (2.0 * c1 + c2),
            d0 + c1 + c2 + c3,
        ];
        let (mn, mx) = b
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), &x| {
                (a.min(x), z.max(x))
            });
        // sum_j C(l, j) half LSBs (C(l, j) = 0 for j > l, where the products are <= 0).
        let h = &self.half_lsb;
        let acc = h[0]
            + l * h[1]
            + (l * (l - 1.0) * 0.5).max(0.0) * h[2]
            + (l * (l - 1.0) * (l - 2.0) * (1.0 / 6.0)).max(0.0) * h[3];
        let mag = d0.abs() + (d1.abs() + d2.abs() + d3.abs()) * (1.0 + l + l * l + l * l * l);
        let slack = 64.0 * f64::EPSILON * mag + f64::MIN_POSITIVE;
        let lo = mn - acc - slack;
        let hi = mx + acc + slack;
        // NaN fails both tests.
        lo >= self.lo_real && hi <= self.hi_real
    }

    /// The first pixel k < n at which the exact F_k leaves the register's range (None when
    /// none does): the start values rounded as the loads round them, without their wrap, and
    /// stepped as the array steps them (f += D1, D1 += D2, D2 += D3), in i128.
    pub fn first_exit(&self, v: &[f64; 4], n: u32) -> Option<u32> {
        let mut r = [0i128; 4];
        for j in 0..=self.degree {
            let ld = self.loads[j]
                .as_ref()
                .expect("a load for every register to the degree");
            let x = (v[j] * ld.ld.carried.lsb().recip()).round();
            if x.is_nan() || x.abs() >= MAX_UNITS {
                // Not an integer we hold exactly: F_j is the first value it enters.
                return (j as u32 <= n.saturating_sub(1)).then_some(j as u32);
            }
            r[j] = (x as i128) << ld.ld.shift;
        }
        for k in 0..n {
            if r[0] < self.lo || r[0] > self.hi {
                return Some(k);
            }
            for j in 0..self.degree {
                match r[j].checked_add(r[j + 1]) {
                    Some(s) => r[j] = s,
                    None => return (k + 1 < n).then_some(k + 1),
                }
            }
        }
        None
    }

    /// The f start value to load for a single pixel whose value is `f`: `f` itself where its
    /// rounding is in range, otherwise `f` clamped to the output stage's clamp interval (the
    /// pixel is then the same as with `f`, see hw-spec/README.md).
    pub fn clamped(&self, f: f64) -> f64 {
        let mut v = [0.0; 4];
        v[0] = f;
        let one = ChannelRange { degree: 0, ..*self };
        if one.first_exit(&v, 1).is_none() {
            f
        } else if f.is_nan() {
            self.clamp[0]
        } else {
            f.clamp(self.clamp[0], self.clamp[1])
        }
    }

    /// The output stage's clamp interval, cut to the register's range.
    pub fn clamp(&self) -> [f64; 2] {
        self.clamp
    }
}

/// How a span stands under the contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Proof {
    /// Every channel by the interval bound.
    Bound,
    /// At least one channel needed the exact walk; all are in range.
    Exact,
    /// Channel `chan` (0 d, 1 s, 2 z) leaves its range first, at pixel `at`.
    Exit { chan: usize, at: u32 },
}

/// The proof for one span over `n` pixels of the channels `(index, range, start values)`.
pub fn prove<'r>(
    chans: impl Iterator<Item = (usize, &'r ChannelRange, [f64; 4])>,
    n: u32,
) -> Proof {
    let mut exact = false;
    let mut exit: Option<(u32, usize)> = None;
    for (c, r, v) in chans {
        if r.bound_proves(&v, n) {
            continue;
        }
        exact = true;
        if let Some(k) = r.first_exit(&v, n) {
            if exit.is_none_or(|(e, _)| k < e) {
                exit = Some((k, c));
            }
        }
    }
    match exit {
        Some((at, chan)) => Proof::Exit { chan, at },
        None if exact => Proof::Exact,
        None => Proof::Bound,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shadelsi_spec::Spec;

    fn s_range(spec: &Spec, degree: usize) -> ChannelRange {
        let loads: Vec<Load> = (0..=degree)
            .map(|idx| {
                spec.load_of(RegId {
                    chan: 1,
                    idx: idx as u8,
                })
            })
            .collect();
        ChannelRange::new(&loads, spec.channels.s, [0.0, 1.0])
    }

    #[test]
    fn the_reported_bishop_value_is_out_of_range_and_clamps_to_zero() {
        let spec = Spec::builtin();
        let r = s_range(&spec, 2);
        let v = [-2.372, 0.5, 0.1, 0.0];
        assert!(!r.bound_proves(&v, 3));
        assert_eq!(r.first_exit(&v, 3), Some(0));
        assert_eq!(r.clamped(-2.372), 0.0);
        assert_eq!(r.clamped(2.5), 1.0);
        assert_eq!(r.clamped(-1.5), -1.5);
        // -1, -0.1, 1.0: in range; -1, 0, 2: leaves it at pixel 2.
        let v = [-1.0, 0.9, 0.2, 0.0];
        assert_eq!(r.first_exit(&v, 3), None);
        assert_eq!(r.first_exit(&[-1.0, 1.0, 1.0, 0.0], 4), Some(2));
    }

    #[test]
    fn the_top_of_the_range_is_exact() {
        let spec = Spec::builtin();
        let r = s_range(&spec, 1);
        let top = 2.0 - spec.channels.s.lsb();
        // f = 2 - 2^-30 (one f load LSB below 2) is in range; one D1 load LSB more is 2.0.
        let lsb30 = (2f64).powi(-30);
        assert_eq!(r.first_exit(&[2.0 - lsb30, lsb30, 0.0, 0.0], 1), None);
        assert_eq!(r.first_exit(&[2.0 - lsb30, lsb30, 0.0, 0.0], 2), Some(1));
        assert!(r.bound_proves(&[top - 1e-3, 0.0, 0.0, 0.0], 2048));
        assert!(!r.bound_proves(&[top, 0.0, 0.0, 0.0], 1));
        // Below the top, but the f load (2^-30) rounds it to 2.0: the bound must allow for
        // the rounding, and the exact walk sees it.
        let near = [top - (2f64).powi(-32), 0.0, 0.0, 0.0];
        assert_eq!(r.first_exit(&near, 1), Some(0));
        assert!(!r.bound_proves(&near, 1));
    }
}
