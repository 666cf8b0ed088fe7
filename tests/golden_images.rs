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
//!   **tolerance**: every pixel within [`REF_MAX_ABS_LSB`] (1 LSB) of the golden, and at most
//!   [`REF_MAX_DIFFERING_FRACTION`] (0.1%) of the pixels differing at all. Floats can differ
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

use image::{DynamicImage, GrayImage, ImageFormat, Rgb, RgbImage};
use rayon::prelude::*;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use shadelsi_suite::simulate;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How to (re)generate the golden images.
const BLESS_HOW: &str =
    "run `SHADELSI_BLESS=1 cargo test --test golden_images` and review the new images";

/// Reference images: the largest allowed difference of one pixel, in LSB.
const REF_MAX_ABS_LSB: u32 = 1;

/// Reference images: the largest allowed fraction of pixels that differ at all.
const REF_MAX_DIFFERING_FRACTION: f64 = 0.001;

/// How a rendered image must match its golden.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Tolerance {
    /// Bit-exact.
    Exact,
    /// Float rendering: [`REF_MAX_ABS_LSB`] and [`REF_MAX_DIFFERING_FRACTION`].
    Float,
}

/// One rendered image and where its golden lives.
struct Rendered {
    /// `model` or `reference`: the subdirectory of `tests/golden/`.
    kind: &'static str,
    /// `<scene>-<method>`.
    name: String,
    width: u32,
    height: u32,
    /// Row-major 8-bit grey.
    pixels: Vec<u8>,
    tolerance: Tolerance,
}

impl Rendered {
    fn label(&self) -> String {
        format!("{}/{}", self.kind, self.name)
    }
    fn golden_path(&self) -> PathBuf {
        golden_dir(self.kind).join(format!("{}.png", self.name))
    }
    fn actual_path(&self) -> PathBuf {
        failures_dir(self.kind).join(format!("{}.actual.png", self.name))
    }
    fn diff_path(&self) -> PathBuf {
        failures_dir(self.kind).join(format!("{}.diff.png", self.name))
    }
    fn image(&self) -> GrayImage {
        GrayImage::from_raw(self.width, self.height, self.pixels.clone())
            .expect("pixel count matches the image size")
    }
}

fn golden_dir(kind: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("golden")
        .join(kind)
}

/// `<target dir>/golden-failures/<kind>` (`CARGO_TARGET_TMPDIR` is `<target dir>/tmp`).
fn failures_dir(kind: &str) -> PathBuf {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent()
        .unwrap_or(tmp)
        .join("golden-failures")
        .join(kind)
}

fn blessing() -> bool {
    std::env::var("SHADELSI_BLESS").is_ok_and(|v| v == "1")
}

/// Write a line to the real stderr, past the test harness's output capture (for what blessing
/// did, which should be seen even though the test passes).
fn note(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

fn scene(name: &str) -> ScreenScene {
    shadelsi_scene::builtin(name).unwrap_or_else(|| panic!("built-in scene {name} does not load"))
}

fn scene_names() -> Vec<&'static str> {
    shadelsi_scene::builtin_list()
        .into_iter()
        .map(|(n, _)| n)
        .collect()
}

fn write_png(img: &DynamicImage, path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    img.save_with_format(path, ImageFormat::Png)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn remove_if_present(path: &Path) {
    if let Err(e) = std::fs::remove_file(path) {
        assert!(
            e.kind() == std::io::ErrorKind::NotFound,
            "cannot remove stale {}: {e}",
            path.display()
        );
    }
}

/// Pixel differences between a golden and a rendered image of the same size.
struct Diff {
    differing: u64,
    max_abs: u32,
    /// (x, y, expected, actual) of the first differing pixel in row-major order.
    first: Option<(u32, u32, u8, u8)>,
    /// Black where equal; red `128 + 127 |d| / 255` where different.
    image: RgbImage,
}

fn diff(expected: &GrayImage, actual: &GrayImage) -> Diff {
    let (w, h) = expected.dimensions();
    let mut d = Diff {
        differing: 0,
        max_abs: 0,
        first: None,
        image: RgbImage::new(w, h),
    };
    for (x, y, e) in expected.enumerate_pixels() {
        let (e, a) = (e.0[0], actual.get_pixel(x, y).0[0]);
        let abs = u32::from(e.abs_diff(a));
        if abs != 0 {
            d.differing += 1;
            d.max_abs = d.max_abs.max(abs);
            d.first.get_or_insert((x, y, e, a));
            d.image
                .put_pixel(x, y, Rgb([(128 + 127 * abs / 255) as u8, 0, 0]));
        }
    }
    d
}

/// The most pixels of an image of `n` pixels that may differ under `tolerance`.
fn max_differing(tolerance: Tolerance, n: u64) -> u64 {
    match tolerance {
        Tolerance::Exact => 0,
        Tolerance::Float => (n as f64 * REF_MAX_DIFFERING_FRACTION).floor() as u64,
    }
}

fn within(tolerance: Tolerance, d: &Diff, n: u64) -> bool {
    let max_abs = match tolerance {
        Tolerance::Exact => 0,
        Tolerance::Float => REF_MAX_ABS_LSB,
    };
    d.max_abs <= max_abs && d.differing <= max_differing(tolerance, n)
}

/// The golden as 8-bit grey, or why it cannot be used.
fn load_golden(path: &Path) -> Result<Option<GrayImage>, String> {
    if !path.exists() {
        return Ok(None);
    }
    match image::open(path) {
        Ok(DynamicImage::ImageLuma8(g)) => Ok(Some(g)),
        Ok(other) => Err(format!(
            "{} is not an 8-bit grey PNG (colour type {:?})",
            path.display(),
            other.color()
        )),
        Err(e) => Err(format!("cannot read {}: {e}", path.display())),
    }
}

/// Bless one image: write its golden unless the pixels are already the same. Returns what
/// was done.
fn bless(r: &Rendered) -> Result<String, String> {
    remove_if_present(&r.actual_path());
    remove_if_present(&r.diff_path());
    let path = r.golden_path();
    let actual = r.image();
    let what = match load_golden(&path) {
        Ok(Some(g)) if g.dimensions() == actual.dimensions() => {
            let d = diff(&g, &actual);
            if d.differing == 0 {
                return Ok(format!("unchanged {}", path.display()));
            }
            format!("{} pixels changed", d.differing)
        }
        Ok(Some(g)) => format!("size changed from {}x{}", g.width(), g.height()),
        Ok(None) => "new".to_string(),
        Err(e) => format!("replacing unusable golden: {e}"),
    };
    write_png(&DynamicImage::ImageLuma8(actual), &path)?;
    Ok(format!("wrote {} ({what})", path.display()))
}

/// Compare one image with its golden. `Err` is the failure report.
fn check(r: &Rendered) -> Result<(), String> {
    let label = r.label();
    let golden_path = r.golden_path();
    let (actual_path, diff_path) = (r.actual_path(), r.diff_path());
    remove_if_present(&actual_path);
    remove_if_present(&diff_path);
    let actual = r.image();
    let write_actual = || -> Result<(), String> {
        write_png(&DynamicImage::ImageLuma8(actual.clone()), &actual_path)
    };
    let golden = match load_golden(&golden_path) {
        Ok(Some(g)) => g,
        Ok(None) => {
            write_actual()?;
            return Err(format!(
                "{label}: golden {} is missing; {BLESS_HOW}\n    actual: {}",
                golden_path.display(),
                actual_path.display()
            ));
        }
        Err(e) => {
            write_actual()?;
            return Err(format!(
                "{label}: {e}; {BLESS_HOW}\n    actual: {}",
                actual_path.display()
            ));
        }
    };
    if golden.dimensions() != actual.dimensions() {
        write_actual()?;
        return Err(format!(
            "{label}: size {}x{}, golden is {}x{}\n    golden: {}\n    actual: {}",
            actual.width(),
            actual.height(),
            golden.width(),
            golden.height(),
            golden_path.display(),
            actual_path.display()
        ));
    }
    let n = u64::from(r.width) * u64::from(r.height);
    let d = diff(&golden, &actual);
    if within(r.tolerance, &d, n) {
        return Ok(());
    }
    write_actual()?;
    write_png(&DynamicImage::ImageRgb8(d.image.clone()), &diff_path)?;
    let (x, y, e, a) = d.first.expect("a failing comparison has a differing pixel");
    let tolerance = match r.tolerance {
        Tolerance::Exact => "bit-exact".to_string(),
        Tolerance::Float => format!(
            "at most {REF_MAX_ABS_LSB} LSB per pixel and at most {} pixels ({}%) differing",
            max_differing(r.tolerance, n),
            REF_MAX_DIFFERING_FRACTION * 100.0
        ),
    };
    Err(format!(
        "{label}: {} of {n} pixels differ, max |diff| {} LSB (tolerance: {tolerance}); \
         first differing pixel (x {x}, y {y}): expected {e}, actual {a}\n    \
         golden: {}\n    actual: {}\n    diff:   {}",
        d.differing,
        d.max_abs,
        golden_path.display(),
        actual_path.display(),
        diff_path.display()
    ))
}

/// Golden PNGs of `kind` that no case produces.
fn orphans(kind: &str, rendered: &[Rendered]) -> Vec<PathBuf> {
    let wanted: BTreeSet<PathBuf> = rendered.iter().map(Rendered::golden_path).collect();
    let Ok(entries) = std::fs::read_dir(golden_dir(kind)) else {
        return Vec::new();
    };
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png") && !wanted.contains(p))
        .collect();
    out.sort();
    out
}

/// Bless or check every image of one kind; fails with a summary of all failures.
fn run_all(kind: &str, rendered: Vec<Rendered>) {
    if blessing() {
        let done: Vec<Result<String, String>> = rendered.par_iter().map(bless).collect();
        let mut errors = Vec::new();
        for r in done {
            match r {
                Ok(line) => note(&format!("golden_images: {line}")),
                Err(e) => errors.push(e),
            }
        }
        for p in orphans(kind, &rendered) {
            match std::fs::remove_file(&p) {
                Ok(()) => note(&format!("golden_images: removed orphan {}", p.display())),
                Err(e) => errors.push(format!("cannot remove orphan {}: {e}", p.display())),
            }
        }
        assert!(errors.is_empty(), "blessing failed:\n{}", errors.join("\n"));
        return;
    }
    for p in orphans(kind, &rendered) {
        note(&format!(
            "golden_images: warning: {} is not produced by any scene/method; \
             delete it (blessing does)",
            p.display()
        ));
    }
    let results: Vec<Result<(), String>> = rendered.par_iter().map(check).collect();
    let failures: Vec<String> = results.into_iter().filter_map(Result::err).collect();
    assert!(
        failures.is_empty(),
        "{} of {} {kind} images do not match their goldens:\n{}\n\
         If the change is intended, {BLESS_HOW}.",
        failures.len(),
        rendered.len(),
        failures.join("\n")
    );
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
