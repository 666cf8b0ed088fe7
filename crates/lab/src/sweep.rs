//! The width sweep: for each fraction-bit count F of one register group, the spec edited by
//! [`shadelsi_spec::edit::with_frac`] (an invalid edit is reported, not run), then
//!
//! * every regression scene is set up and run on the model and compared with the
//!   same-method float reference: the largest error in LSB;
//! * the span length at which the 1 LSB bound first breaks is measured directly: for each
//!   length L of [`lengths`] the scene [`shadelsi_scene::span_scene`] (one triangle whose top
//!   row is exactly L pixels, with strongly curved normals) is run on the model and compared;
//!   reported is the smallest L whose maximum error exceeds 1 LSB (or none up to the
//!   longest). For the depth group the error measured on these scenes is that of the z-buffer
//!   instead: the largest |model - reference| of the stored depth in z-buffer steps
//!   (`depth.zbuf_bits`), the reference being floor(z 2^zbuf_bits) of the exact depth. (A
//!   single triangle has no visibility to get wrong, and an occlusion test only sees errors
//!   of one sign.)

use crate::compare::{compare_with, Against, Comparison};
use crate::LabError;
use rayon::prelude::*;
use serde::Serialize;
use shadelsi_reference::{render_with, DepthRule, RefImage, RefMethod};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::edit::{with_frac, Group};
use shadelsi_spec::Spec;

/// The shortest span length of the synthetic scenes.
pub const SHORTEST_LENGTH: u32 = 16;

/// Span lengths of the synthetic scenes: powers of two from [`SHORTEST_LENGTH`] up to the
/// spec's longest span (`frame.max_span`, which ends the list when it is no power of two).
pub fn lengths(spec: &Spec) -> Vec<u32> {
    let max = spec.frame.max_span.max(1);
    let mut v: Vec<u32> = std::iter::successors(Some(SHORTEST_LENGTH.min(max)), |&l| {
        l.checked_mul(2).filter(|&n| n <= max)
    })
    .collect();
    if v.last() != Some(&max) {
        v.push(max);
    }
    v
}

/// An error that stands for "the bound is broken": the chip raised an error or the
/// coverage differs.
pub const BROKEN: u32 = 255;

/// One scene compared on the model.
#[derive(Debug, Clone, Serialize)]
pub struct SceneResult {
    pub scene: String,
    pub max_abs: u32,
    pub over_1lsb: u64,
    pub coverage_mismatch: u64,
    pub chip_errors: u32,
}

impl SceneResult {
    fn of(c: &Comparison, scene: &ScreenScene) -> SceneResult {
        SceneResult {
            scene: scene.name.clone(),
            max_abs: c.diff.max_abs,
            over_1lsb: c.diff.over_1lsb,
            coverage_mismatch: c.diff.coverage_mismatch,
            chip_errors: c.model.status.errors,
        }
    }
    /// The error for the sweep: the pixel error, or [`BROKEN`] when the chip raised errors
    /// or coverage differs.
    pub fn effective(&self) -> u32 {
        if self.chip_errors != 0 || self.coverage_mismatch != 0 {
            BROKEN
        } else {
            self.max_abs
        }
    }
}

/// One fraction-bit count.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub frac: u32,
    pub width: Option<u32>,
    /// Load widths of the group (f, D1, D2, D3; or z, dz).
    pub loads: Vec<u32>,
    /// Why the edited spec is invalid, if it is.
    pub invalid: Option<String>,
    /// Largest error over the regression scenes (LSB).
    pub max_abs: Option<u32>,
    pub scenes: Vec<SceneResult>,
    /// Largest error per synthetic span length (LSB; z-buffer steps for the depth group).
    pub spans: Vec<(u32, u32)>,
    /// The smallest span length whose error exceeds 1 LSB; None: none up to the longest.
    pub break_len: Option<u32>,
}

/// What is swept.
#[derive(Debug, Clone)]
pub struct SweepSpec<'a> {
    pub base: &'a Spec,
    pub group: Group,
    /// Fraction-bit counts, in order.
    pub bits: &'a [u32],
    /// The method whose chip mode is exercised.
    pub method: Method,
    /// The regression scenes.
    pub scenes: &'a [ScreenScene],
}

/// The largest z-buffer error (in z-buffer steps) of a comparison over the reference's
/// covered pixels; [`BROKEN`] when the chip raised errors or coverage differs.
fn depth_error(c: &Comparison) -> u32 {
    if c.model.status.errors != 0 || c.model.covered != c.reference.covered {
        return BROKEN;
    }
    c.model
        .zbuf
        .iter()
        .zip(&c.reference.depth)
        .zip(&c.reference.covered)
        .filter(|(_, &cov)| cov)
        .map(|((&a, &b), _)| a.abs_diff(b))
        .max()
        .unwrap_or(0)
}

/// The same-method references with exact depth keys, floor(z 2^zbuf_bits): the depth group
/// measures the z-buffer's error against exact depth, not against the chip's own arithmetic.
fn references(scenes: &[ScreenScene], method: Method, base: &Spec) -> Vec<RefImage> {
    let exact = DepthRule::Exact {
        zbuf_bits: base.depth.zbuf_bits,
    };
    scenes
        .par_iter()
        .map(|s| render_with(s, RefMethod::Same(method), base, exact))
        .collect()
}

/// Run the sweep; `tick` is called once per fraction-bit count done (for a progress bar).
pub fn sweep(w: &SweepSpec, tick: &(dyn Fn() + Sync)) -> Result<Vec<Row>, LabError> {
    let refs = references(w.scenes, w.method, w.base);
    let lengths = lengths(w.base);
    let syn: Vec<ScreenScene> = lengths
        .iter()
        .map(|&l| shadelsi_scene::span_scene(l))
        .collect();
    let syn_refs = references(&syn, w.method, w.base);
    w.bits
        .par_iter()
        .map(|&f| {
            let r = row(w, f, &refs, (&lengths, &syn, &syn_refs));
            tick();
            r
        })
        .collect()
}

fn row(
    w: &SweepSpec,
    f: u32,
    refs: &[RefImage],
    (lengths, syn, syn_refs): (&[u32], &[ScreenScene], &[RefImage]),
) -> Result<Row, LabError> {
    let spec = match with_frac(w.base, w.group, f) {
        Ok(s) => s,
        Err(e) => {
            return Ok(Row {
                frac: f,
                width: None,
                loads: vec![],
                invalid: Some(e),
                max_abs: None,
                scenes: vec![],
                spans: vec![],
                break_len: None,
            })
        }
    };
    let run =
        |s: &ScreenScene, r: &RefImage| compare_with(&spec, s, w.method, Against::Same, r.clone());
    let scenes: Vec<SceneResult> = w
        .scenes
        .iter()
        .zip(refs)
        .map(|(s, r)| Ok(SceneResult::of(&run(s, r)?, s)))
        .collect::<Result<_, LabError>>()?;
    let mut spans = Vec::new();
    let mut break_len = None;
    for ((s, r), &l) in syn.iter().zip(syn_refs).zip(lengths) {
        let c = run(s, r)?;
        let e = if w.group == Group::Depth {
            depth_error(&c)
        } else {
            SceneResult::of(&c, s).effective()
        };
        spans.push((l, e));
        if e > 1 && break_len.is_none() {
            break_len = Some(l);
        }
    }
    Ok(Row {
        frac: f,
        width: Some(w.group.format(&spec).width),
        loads: w.group.loads(&spec),
        invalid: None,
        max_abs: scenes.iter().map(SceneResult::effective).max(),
        scenes,
        spans,
        break_len,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_follow_the_specs_longest_span() {
        let mut spec = Spec::builtin();
        assert_eq!(spec.frame.max_span, 2048);
        assert_eq!(lengths(&spec), [16, 32, 64, 128, 256, 512, 1024, 2048]);
        spec.frame.max_span = 3000;
        assert_eq!(
            lengths(&spec),
            [16, 32, 64, 128, 256, 512, 1024, 2048, 3000]
        );
        spec.frame.max_span = 100;
        assert_eq!(lengths(&spec), [16, 32, 64, 100]);
    }
}
