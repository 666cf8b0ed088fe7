//! The model against the float reference: of the same method (the model's arithmetic must
//! stay within 1 LSB of it, with the same coverage) or of exact Phong (the method's
//! approximation error, reported; only coverage must match).

use crate::model::{run_model, ModelImage};
use crate::LabError;
use shadelsi_reference::compare::ImageDiff;
use shadelsi_reference::{render, RefImage, RefMethod};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;

/// What the model is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Against {
    /// The same method in f64: fail when coverage differs or any pixel is off by more than
    /// 1 LSB.
    Same,
    /// Exact Phong: report the approximation error; fail only when coverage differs.
    Phong,
}

impl Against {
    pub fn name(&self) -> &'static str {
        match self {
            Against::Same => "same",
            Against::Phong => "phong",
        }
    }
    /// The reference this compares `method` with.
    pub fn reference(&self, method: Method) -> RefMethod {
        match self {
            Against::Same => RefMethod::Same(method),
            Against::Phong => RefMethod::Phong,
        }
    }
}

/// One comparison: the reference, the model's run, their difference and the verdict.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub against: Against,
    pub reference: RefImage,
    pub model: ModelImage,
    pub diff: ImageDiff,
}

impl Comparison {
    /// The chip raised no error and drained.
    pub fn chip_ok(&self) -> bool {
        self.model.status.errors == 0 && !self.model.truncated
    }
    /// The comparison passes (see [`Comparison::failure`]).
    pub fn pass(&self) -> bool {
        self.failure().is_none()
    }
    /// Why the comparison fails, or None: the chip raised an error, coverage differs, or
    /// (against the same method) a pixel is off by more than 1 LSB.
    pub fn failure(&self) -> Option<String> {
        if !self.chip_ok() {
            let mut s = format!("the chip raised {}", self.model.status.describe());
            if self.model.truncated {
                s.push_str(", run truncated");
            }
            return Some(s);
        }
        if self.diff.coverage_mismatch > 0 {
            return Some(format!(
                "{} pixels differ in coverage from the reference",
                self.diff.coverage_mismatch
            ));
        }
        if self.against == Against::Same && !self.diff.within_1lsb() {
            let at = self
                .diff
                .first_mismatch
                .map_or(String::new(), |(x, y, m, r)| {
                    format!(" (first at ({x}, {y}): model {m}, reference {r})")
                });
            return Some(format!(
                "max error {} LSB exceeds the 1 LSB bound at {} pixels{at}",
                self.diff.max_abs, self.diff.over_1lsb
            ));
        }
        None
    }
}

/// Render the reference of `method` (or exact Phong), run the model, and compare them.
pub fn compare(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    against: Against,
) -> Result<Comparison, LabError> {
    let reference = render(scene, against.reference(method), spec);
    compare_with(spec, scene, method, against, reference)
}

/// As [`compare`], with the reference image already rendered (the sweep renders each once).
pub fn compare_with(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    against: Against,
    reference: RefImage,
) -> Result<Comparison, LabError> {
    let model = run_model(spec, scene, method)?;
    let diff = ImageDiff::between(&model.pixels, &model.covered, &reference);
    Ok(Comparison {
        against,
        reference,
        model,
        diff,
    })
}

/// One line of the error histogram: `0:123 1:45 ...`.
pub fn histogram_line(d: &ImageDiff) -> String {
    d.histogram
        .iter()
        .map(|(e, c)| format!("{e}:{c}"))
        .collect::<Vec<_>>()
        .join(" ")
}
