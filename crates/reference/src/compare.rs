//! Comparing a model frame buffer with a reference image, and drawing the error as a heat map.

use crate::RefImage;
use serde::Serialize;

/// Per-pixel entry of [`ImageDiff::map`] marking a coverage mismatch.
pub const COVERAGE_MISMATCH: i16 = -1;
/// Per-pixel entry of [`ImageDiff::map`] for a pixel neither image covers.
pub const BACKGROUND: i16 = -2;

/// The difference between a model image and a reference image.
///
/// Error statistics are over the pixels both cover; a pixel covered by one and not the other is
/// a coverage mismatch and is counted only there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageDiff {
    pub width: u32,
    pub height: u32,
    /// Pixels covered by both images (the pixels the error statistics are over).
    pub compared: u64,
    /// Pixels covered by exactly one of the two.
    pub coverage_mismatch: u64,
    /// Largest |model - reference| in LSB over the compared pixels.
    pub max_abs: u32,
    /// Mean |model - reference| in LSB over the compared pixels.
    pub mean_abs: f64,
    /// Peak signal-to-noise ratio in dB over the compared pixels (peak: the full scale); None when the
    /// compared pixels are identical (infinite PSNR) or there are none.
    pub psnr: Option<f64>,
    /// (|error| in LSB, pixel count) for every error value that occurs, ascending.
    pub histogram: Vec<(u32, u64)>,
    /// Compared pixels whose error is more than 1 LSB.
    pub over_1lsb: u64,
    /// The first pixel in raster order that breaks the 1 LSB bound (a coverage mismatch or an
    /// error above 1 LSB): (x, y, model, reference).
    pub first_mismatch: Option<(u32, u32, u8, u8)>,
    /// Per pixel: |error| in LSB, [`COVERAGE_MISMATCH`] or [`BACKGROUND`] (for [`heatmap`]).
    #[serde(skip)]
    pub map: Vec<i16>,
}

impl ImageDiff {
    /// Compare `model_px` (covered where `model_covered`) with `reference`.
    ///
    /// # Panics
    /// When the slices are not `width * height` of the reference.
    pub fn between(model_px: &[u8], model_covered: &[bool], reference: &RefImage) -> ImageDiff {
        let n = reference.width as usize * reference.height as usize;
        assert_eq!(model_px.len(), n, "model image size");
        assert_eq!(model_covered.len(), n, "model coverage size");
        let mut hist = vec![0u64; 256];
        let mut map = vec![BACKGROUND; n];
        let mut d = ImageDiff {
            width: reference.width,
            height: reference.height,
            compared: 0,
            coverage_mismatch: 0,
            max_abs: 0,
            mean_abs: 0.0,
            psnr: None,
            histogram: Vec::new(),
            over_1lsb: 0,
            first_mismatch: None,
            map: Vec::new(),
        };
        let mut sum = 0u64;
        let mut sum2 = 0u64;
        let w = reference.width.max(1) as usize;
        for k in 0..n {
            let (mc, rc) = (model_covered[k], reference.covered[k]);
            let (mp, rp) = (model_px[k], reference.pixels[k]);
            let bad = if mc != rc {
                d.coverage_mismatch += 1;
                map[k] = COVERAGE_MISMATCH;
                true
            } else if mc {
                let e = u32::from(mp.abs_diff(rp));
                d.compared += 1;
                hist[e as usize] += 1;
                sum += u64::from(e);
                sum2 += u64::from(e * e);
                d.max_abs = d.max_abs.max(e);
                map[k] = e as i16;
                if e > 1 {
                    d.over_1lsb += 1;
                }
                e > 1
            } else {
                false
            };
            if bad && d.first_mismatch.is_none() {
                d.first_mismatch = Some(((k % w) as u32, (k / w) as u32, mp, rp));
            }
        }
        if d.compared > 0 {
            d.mean_abs = sum as f64 / d.compared as f64;
            if sum2 > 0 {
                let mse = sum2 as f64 / d.compared as f64;
                d.psnr = Some(10.0 * (reference.full_scale.powi(2) / mse).log10());
            }
        }
        d.histogram = hist
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(e, &c)| (e as u32, c))
            .collect();
        d.map = map;
        d
    }

    /// Whether the model is within the bound: no coverage mismatch and no error above 1 LSB.
    pub fn within_1lsb(&self) -> bool {
        self.coverage_mismatch == 0 && self.max_abs <= 1
    }
}

/// Which pixels the model wrote, from its frame buffer and z-buffer (both start at 0): a pixel
/// counts as written when either entry is nonzero. A write of pixel 0 at stored depth 0 leaves
/// no trace; where the reference has exactly that (covered, pixel 0, depth 0) the two cannot be
/// told apart and the model is taken to agree. `compare` and the corpus tests use this.
pub fn model_coverage(frame: &[u8], zbuf: &[u32], reference: &RefImage) -> Vec<bool> {
    (0..frame.len())
        .map(|k| {
            frame[k] != 0
                || zbuf[k] != 0
                || (reference.covered[k] && reference.pixels[k] == 0 && reference.depth[k] == 0)
        })
        .collect()
}

/// The heat-map colour of an error of `e` LSB: black for 0, then dark blue (1), blue, cyan,
/// green, yellow, red and white at 64 LSB and above, on a log2 scale.
pub fn error_colour(e: u32) -> [u8; 3] {
    if e == 0 {
        return [0, 0, 0];
    }
    // Stops at log2(e) = 0, 1, 2, 3, 4, 5, 6.
    const STOPS: [[f64; 3]; 7] = [
        [0.0, 0.0, 140.0],
        [0.0, 90.0, 255.0],
        [0.0, 220.0, 220.0],
        [0.0, 200.0, 0.0],
        [240.0, 230.0, 0.0],
        [255.0, 40.0, 0.0],
        [255.0, 255.0, 255.0],
    ];
    let t = f64::from(e).log2().min(6.0);
    let k = (t.floor() as usize).min(5);
    let f = t - k as f64;
    let mut c = [0u8; 3];
    for (i, ci) in c.iter_mut().enumerate() {
        *ci = (STOPS[k][i] + (STOPS[k + 1][i] - STOPS[k][i]) * f).round() as u8;
    }
    c
}

/// Magenta, for coverage mismatches.
pub const MISMATCH_COLOUR: [u8; 3] = [255, 0, 255];

/// An RGB heat map of a difference (row-major, 3 bytes a pixel): [`error_colour`] of each
/// compared pixel's error, [`MISMATCH_COLOUR`] for coverage mismatches, black for the
/// background (and for zero error).
pub fn heatmap(diff: &ImageDiff) -> Vec<u8> {
    let mut out = Vec::with_capacity(diff.map.len() * 3);
    for &v in &diff.map {
        let c = match v {
            COVERAGE_MISMATCH => MISMATCH_COLOUR,
            BACKGROUND => [0, 0, 0],
            e => error_colour(e as u32),
        };
        out.extend_from_slice(&c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RefMethod, NO_MATERIAL};

    fn img(px: Vec<u8>, covered: Vec<bool>) -> RefImage {
        let n = px.len();
        RefImage {
            width: n as u32,
            height: 1,
            method: RefMethod::Phong,
            intensity: px.iter().map(|&p| f64::from(p)).collect(),
            pixels: px,
            full_scale: 255.0,
            covered,
            material: vec![NO_MATERIAL; n],
            depth: vec![0; n],
            ramps: vec![],
        }
    }

    #[test]
    fn statistics() {
        let r = img(vec![10, 20, 30, 0, 50], vec![true, true, true, false, true]);
        let model = [10, 21, 33, 7, 0];
        let cov = [true, true, true, true, false];
        let d = ImageDiff::between(&model, &cov, &r);
        assert_eq!(d.compared, 3);
        assert_eq!(d.coverage_mismatch, 2);
        assert_eq!(d.max_abs, 3);
        assert!((d.mean_abs - 4.0 / 3.0).abs() < 1e-12);
        assert_eq!(d.histogram, vec![(0, 1), (1, 1), (3, 1)]);
        assert_eq!(d.over_1lsb, 1);
        assert_eq!(d.first_mismatch, Some((2, 0, 33, 30)));
        let mse: f64 = 10.0 / 3.0;
        assert!((d.psnr.unwrap() - 10.0 * (65025.0 / mse).log10()).abs() < 1e-9);
        assert!(!d.within_1lsb());
        let h = heatmap(&d);
        assert_eq!(&h[0..3], &[0, 0, 0]);
        assert_eq!(&h[9..12], &MISMATCH_COLOUR);
        assert_eq!(&h[12..15], &MISMATCH_COLOUR);
    }

    #[test]
    fn identical_images() {
        let r = img(vec![1, 2], vec![true, true]);
        let d = ImageDiff::between(&[1, 2], &[true, true], &r);
        assert!(d.within_1lsb());
        assert_eq!(d.psnr, None);
        assert_eq!(d.first_mismatch, None);
    }

    #[test]
    fn colour_scale_ends() {
        let lum = |c: [u8; 3]| c.iter().map(|&v| u32::from(v)).sum::<u32>();
        assert_eq!(error_colour(0), [0, 0, 0]);
        assert!(lum(error_colour(1)) > 0);
        assert_eq!(error_colour(64), [255, 255, 255]);
        assert_eq!(error_colour(200), [255, 255, 255]);
    }
}
