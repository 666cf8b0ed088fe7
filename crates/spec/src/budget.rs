//! The output error budget: an upper bound, from the spec's formats alone, on how far the chip's
//! pixel (before rounding) can be from the float evaluation of the same method, for a
//! material's specular coefficient and shininess (hw-spec/README.md, "Error budget"). Below
//! 1 LSB the 8-bit output is within 1 LSB of the reference.

use crate::{Fixed, Spec, REGS_PER_CHANNEL};

/// The parts of the bound, in output LSB (255 = full intensity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorBound {
    /// Channel d's start-value rounding, accumulated over `frame.max_span` pixels.
    pub d_accumulation: f64,
    /// The diffuse tap truncated to `output.frac` fraction bits, the ambient register's and
    /// the table entries' rounding, and the interpolation's rounding.
    pub output_rounding: f64,
    /// Channel s's start-value rounding over `frame.max_span` pixels, in N.H.
    pub s_accumulation: f64,
    /// The specular term: address quantisation, interpolation and channel s's error, through
    /// the power curve `255 ks t^m`.
    pub specular: f64,
}

impl ErrorBound {
    /// The bound on |chip - reference| before rounding, in LSB.
    pub fn total(&self) -> f64 {
        self.d_accumulation + self.output_rounding + self.specular
    }
}

/// Binomial coefficient C(n, k) as a float.
fn choose(n: u32, k: usize) -> f64 {
    (0..k).fold(1.0, |c, i| c * f64::from(n - i as u32) / (i + 1) as f64)
}

/// sum_k C(n, k) * (half an LSB of the k-th register's load), in the channel's units: the
/// worst error of f after n steps when every start value is rounded to nearest.
fn accumulation(spec: &Spec, reg: Fixed, loads: [u32; REGS_PER_CHANNEL], degree: usize) -> f64 {
    let n = spec.frame.max_span;
    (0..=degree.min(REGS_PER_CHANNEL - 1))
        .map(|k| {
            let lsb_bits = reg.frac as i32 - (reg.width - loads[k]) as i32;
            choose(n, k) * (2f64).powi(-lsb_bits - 1)
        })
        .sum()
}

impl Spec {
    /// The predicted bound for a material with specular coefficient `ks` (0..=1 in the scene
    /// format) and shininess `m`, over every mode of the spec (the highest degree it has).
    pub fn error_bound(&self, ks: f64, m: f64) -> ErrorBound {
        let modes = self.modes();
        let degree = |table: bool| {
            modes
                .iter()
                .filter(|md| !table || md.specular_table)
                .map(|md| md.degree as usize)
                .max()
                .unwrap_or(0)
        };
        let o = &self.output;
        let lsb = f64::from(crate::mask(o.pixel_bits) as u32);
        let d_accumulation = accumulation(self, self.channels.d, self.loads.d, degree(false));
        let s_accumulation = accumulation(self, self.channels.s, self.loads.s, degree(true));
        let interp = o.table_interp_bits;
        let half = |bits: u32| (2f64).powi(-(bits as i32) - 1);
        let output_rounding = (2f64).powi(-(o.frac as i32))
            + half(o.frac)
            + half(o.table_frac)
            + if interp > 0 { half(o.table_frac) } else { 0.0 };
        // The table's argument is off by the address rounding plus channel s's error; h is the
        // entry spacing.
        let h = (2f64).powi(-(o.table_addr_bits as i32));
        let q = half(o.table_addr_bits + interp) + s_accumulation;
        let specular = if ks <= 0.0 || m <= 0.0 {
            0.0
        } else if m >= 1.0 {
            // t^m is convex with slope at most m on [0, 1]: the argument error costs m q, and
            // linear interpolation m (m - 1) h^2 / 8 (its second derivative is at most m (m - 1)).
            let interp_err = if interp > 0 {
                m * (m - 1.0) * h * h / 8.0
            } else {
                0.0
            };
            lsb * ks * (m * q + interp_err)
        } else {
            // 0 < m < 1: t^m is Hölder with exponent m (|a^m - b^m| <= |a - b|^m), steepest at
            // 0. Linear interpolation on the first cell [0, h] is off by at most
            // (m^(m/(1-m)) - m^(1/(1-m))) h^m (at t = m^(1/(1-m)) h), on the others by at most
            // h^2/8 max|f''| <= m (1 - m) h^m / 8.
            let first = m.powf(m / (1.0 - m)) - m.powf(1.0 / (1.0 - m));
            let interp_err = if interp > 0 {
                first.max(m * (1.0 - m) / 8.0) * h.powf(m)
            } else {
                0.0
            };
            lsb * ks * (q.powf(m) + interp_err)
        };
        ErrorBound {
            d_accumulation,
            output_rounding,
            s_accumulation,
            specular,
        }
    }

    /// Whether the spec keeps the chip within 1 LSB of its method for this material.
    pub fn within_1lsb(&self, ks: f64, m: f64) -> bool {
        self.error_bound(ks, m).total() < 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_bound_holds_for_every_specular_and_shininess_up_to_256() {
        let spec = Spec::builtin();
        for i in 0..=20 {
            let ks = f64::from(i) / 20.0;
            for m in [
                0.0, 1.0, 1.5, 2.0, 8.0, 30.0, 60.0, 120.0, 200.0, 255.0, 256.0,
            ] {
                let b = spec.error_bound(ks, m);
                assert!(b.total() < 1.0, "ks {ks} m {m}: {b:?} total {}", b.total());
            }
        }
        // The figures quoted in hw-spec/README.md.
        let b = spec.error_bound(1.0, 256.0);
        assert!((b.total() - 0.48).abs() < 0.01, "{b:?} {}", b.total());
        assert!((b.d_accumulation - 0.0114).abs() < 1e-3, "{b:?}");
        assert!((b.s_accumulation - 9.94e-7).abs() < 1e-8, "{b:?}");
    }

    #[test]
    fn bound_breaks_where_the_table_cannot_follow() {
        let spec = Spec::builtin();
        // Far glossier than the promise, and an exponent below 1 (infinite slope at 0).
        assert!(!spec.within_1lsb(1.0, 2000.0));
        assert!(!spec.within_1lsb(1.0, 0.5));
        // Without interpolation and with the old 48-bit s channel the bound is the old one:
        // met up to about ks m = 25.
        let mut old = Spec::builtin();
        old.output.table_interp_bits = 0;
        old.channels.s = Fixed {
            width: 48,
            frac: 46,
            signed: true,
        };
        old.loads.s = [32, 32, 48, 48];
        assert!(old.within_1lsb(1.0, 20.0));
        assert!(!old.within_1lsb(0.8, 120.0));
    }
}
