//! Golden images: every built-in scene rendered by the model and by the float reference,
//! compared with the 8-bit grey PNGs in `tests/golden/`.
//!
//! * `tests/golden/model/<scene>-<method>.png`: the model's frame buffer (host setup plus the
//!   cycle-level model, [`shadelsi_suite::simulate`] with the built-in hw-spec) for every
//!   built-in scene and every method of the chip. Compared **bit-exactly**: the model is
//!   integer arithmetic and must not change by a single LSB without the goldens being
//!   re-blessed.
//! * `tests/golden/reference/<scene>-<method>.png`: the f64 reference renderer
//!   ([`shadelsi_reference::render`]) with exact Phong (method name `phong`) and with each of
//!   the chip's methods evaluated in float (`RefMethod::Same`). Compared with a
//!   **tolerance**: every pixel within [`shadelsi_suite::golden::REF_MAX_ABS_LSB`] (1 LSB) of the golden, and at most
//!   [`shadelsi_suite::golden::REF_MAX_DIFFERING_FRACTION`] (0.1%) of the pixels differing at all. Floats can differ
//!   across platforms, compilers and libm implementations (`powf`, `sqrt`, fused
//!   multiply-add) by tiny amounts, and an intensity sitting next to a half LSB can then round
//!   the other way; anything larger or more widespread is a real change.
//!
//! On a failure the test writes `<name>.actual.png` and `<name>.diff.png` (black where equal,
//! red where different: 128 for a 1-LSB difference up to 255 for 255 LSB) into
//! `target/golden-failures/{model,reference}/`, and reports, for every failing image, the
//! number of differing pixels, the largest difference, the first differing pixel (x, y,
//! expected, actual) and the paths of the images. All scenes and methods are checked before the
//! test fails, so one run reports everything.
//!
//! Blessing is explicit: only with `SHADELSI_BLESS=1` does the test (re)write the golden PNGs
//! (and then it passes, printing what it wrote to stderr; images whose pixels did not change
//! are left alone, and golden PNGs no case produces any more are deleted). A missing golden is
//! a failure. After an intended change of the model's arithmetic or of a scene:
//!
//! ```text
//! SHADELSI_BLESS=1 cargo test --test golden_images
//! ```
//!
//! and review the new images (`git diff --stat tests/golden`, then look at them) before
//! committing.

use rayon::prelude::*;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use shadelsi_suite::golden::{run_all, Rendered, Tolerance};
use shadelsi_suite::simulate;

fn scene(name: &str) -> ScreenScene {
    shadelsi_scene::builtin(name).unwrap_or_else(|| panic!("built-in scene {name} does not load"))
}

fn scene_names() -> Vec<&'static str> {
    shadelsi_scene::builtin_list()
        .into_iter()
        .map(|(n, _)| n)
        .collect()
}

#[test]
fn model_frame_buffers_match_goldens() {
    let spec = Spec::builtin();
    let cases: Vec<(&str, Method)> = scene_names()
        .into_iter()
        .flat_map(|s| Method::ALL.into_iter().map(move |m| (s, m)))
        .collect();
    let rendered: Vec<Rendered> = cases
        .par_iter()
        .map(|&(name, method)| {
            let sc = scene(name);
            let (_, _, fb) = simulate(&spec, &sc, method);
            assert_eq!(
                fb.len(),
                sc.width as usize * sc.height as usize,
                "{name}-{}: frame buffer size",
                method.name()
            );
            Rendered {
                kind: "model",
                name: format!("{name}-{}", method.name()),
                width: sc.width,
                height: sc.height,
                pixels: fb,
                tolerance: Tolerance::Exact,
            }
        })
        .collect();
    run_all("model", rendered);
}

#[test]
fn reference_renders_match_goldens() {
    let spec = Spec::builtin();
    let cases: Vec<(&str, RefMethod)> = scene_names()
        .into_iter()
        .flat_map(|s| RefMethod::all().into_iter().map(move |m| (s, m)))
        .collect();
    let rendered: Vec<Rendered> = cases
        .par_iter()
        .map(|&(name, method)| {
            let sc = scene(name);
            let img = shadelsi_reference::render(&sc, method, &spec);
            assert_eq!(
                (img.width, img.height, img.pixels.len()),
                (sc.width, sc.height, sc.width as usize * sc.height as usize),
                "{name}-{}: reference image size",
                method.name()
            );
            Rendered {
                kind: "reference",
                name: format!("{name}-{}", method.name()),
                width: img.width,
                height: img.height,
                pixels: img.pixels,
                tolerance: Tolerance::Float,
            }
        })
        .collect();
    run_all("reference", rendered);
}
