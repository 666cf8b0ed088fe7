//! The golden-image mechanism of the suite (tests/golden_images.rs, tests/corpus.rs): compare
//! rendered 8-bit grey images with the PNGs under `tests/golden/<kind>/`, bit-exactly or with
//! the float tolerance, write `*.actual.png` and `*.diff.png` under
//! `<target>/golden-failures/<kind>/` on a failure, and (re)write the goldens only when
//! `SHADELSI_BLESS=1`. See tests/golden_images.rs for the rules.

use image::{DynamicImage, GrayImage, ImageFormat, Rgb, RgbImage};
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// How to (re)generate the golden images.
const BLESS_HOW: &str = "run `SHADELSI_BLESS=1 cargo test --release --test golden_images` \
    (or `--test corpus` for the corpus) and review the new images";

/// Reference images: the largest allowed difference of one pixel, in LSB.
pub const REF_MAX_ABS_LSB: u32 = 1;

/// Reference images: the largest allowed fraction of pixels that differ at all.
pub const REF_MAX_DIFFERING_FRACTION: f64 = 0.001;

/// How a rendered image must match its golden.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Tolerance {
    /// Bit-exact.
    Exact,
    /// Float rendering: [`REF_MAX_ABS_LSB`] and [`REF_MAX_DIFFERING_FRACTION`].
    Float,
}

/// One rendered image and where its golden lives.
pub struct Rendered {
    /// `model` or `reference`: the subdirectory of `tests/golden/`.
    pub kind: &'static str,
    /// `<scene>-<method>`.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Row-major 8-bit grey.
    pub pixels: Vec<u8>,
    pub tolerance: Tolerance,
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

/// `<target dir>/golden-failures/<kind>`, from the test binary's place
/// (`<target dir>/<profile>/deps/<test>`; `CARGO_TARGET_TMPDIR` is only set for test crates).
fn failures_dir(kind: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap_or_default();
    let target = exe.ancestors().nth(3).unwrap_or(Path::new("target"));
    target.join("golden-failures").join(kind)
}

fn blessing() -> bool {
    std::env::var("SHADELSI_BLESS").is_ok_and(|v| v == "1")
}

/// Write a line to the real stderr, past the test harness's output capture (for what blessing
/// did, which should be seen even though the test passes).
fn note(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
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
pub fn run_all(kind: &str, rendered: Vec<Rendered>) {
    if blessing() {
        let done: Vec<Result<String, String>> = rendered.par_iter().map(bless).collect();
        let mut errors = Vec::new();
        for r in done {
            match r {
                Ok(line) => note(&format!("golden: {line}")),
                Err(e) => errors.push(e),
            }
        }
        for p in orphans(kind, &rendered) {
            match std::fs::remove_file(&p) {
                Ok(()) => note(&format!("golden: removed orphan {}", p.display())),
                Err(e) => errors.push(format!("cannot remove orphan {}: {e}", p.display())),
            }
        }
        assert!(errors.is_empty(), "blessing failed:\n{}", errors.join("\n"));
        return;
    }
    for p in orphans(kind, &rendered) {
        note(&format!(
            "golden: warning: {} is not produced by any scene/method; \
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
