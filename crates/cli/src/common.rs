//! What every subcommand shares: the scene/method/spec arguments, loading them with errors
//! that name the file and place, atomic output files, exit codes and progress bars.

use anyhow::{anyhow, Result};
use clap::Args;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Exit status for a comparison that failed.
pub const EXIT_FAIL: i32 = 1;
/// Exit status for bad input or usage.
pub const EXIT_INPUT: i32 = 2;

/// A failed comparison (exit 1), as opposed to bad input (exit 2).
#[derive(Debug)]
pub struct Failed(pub String);
impl std::fmt::Display for Failed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for Failed {}

/// The arguments every subcommand takes.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// A scene file (JSON) or the name of a built-in scene (`shadelsi scenes` lists them).
    #[arg(long, default_value = shadelsi_scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Shading method: gouraud, bishop, kai-quad, kai-cubic, kai-smooth, kai-adaptive.
    #[arg(long, default_value = "kai-cubic")]
    pub method: String,
    /// Hardware specification file (default: the built-in hw-spec/shadelsi.json).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// Output file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl Common {
    pub fn spec(&self) -> Result<Spec> {
        load_spec(self.spec.as_deref())
    }
    /// The scene, its frame size checked against `--spec` (the built-in spec without it).
    pub fn scene(&self) -> Result<ScreenScene> {
        load_scene(&self.scene, &self.spec()?)
    }
    pub fn method(&self) -> Result<Method> {
        parse_method(&self.method)
    }
    /// The output path, or `default` when none was given.
    pub fn out_or(&self, default: impl Into<PathBuf>) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default.into())
    }
    /// A file-name stem for default outputs: `<scene>-<method>`.
    pub fn stem(&self) -> String {
        let scene = Path::new(&self.scene)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.scene.clone());
        format!("{scene}-{}", self.method)
    }
}

/// A built-in scene or a scene file, checked against `spec`; its warnings go to stderr.
pub fn load_scene(name: &str, spec: &Spec) -> Result<ScreenScene> {
    let limits = shadelsi_scene::Limits::from_spec(spec);
    let s = shadelsi_scene::resolve_for(name, &limits).map_err(|e| anyhow!("{e}"))?;
    for w in &s.warnings {
        eprintln!("warning: {name}: {w}");
    }
    Ok(s)
}

pub fn load_spec(path: Option<&Path>) -> Result<Spec> {
    match path {
        Some(p) => Spec::load(p).map_err(|e| anyhow!("{e}")),
        None => Ok(Spec::builtin()),
    }
}

static ADAPTIVE_BOUND: std::sync::OnceLock<shadelsi_setup::adaptive::Bound> =
    std::sync::OnceLock::new();

/// The global `--adaptive-bound` and `--adaptive-mean`, set once by `main`.
pub fn set_adaptive_bound(b: shadelsi_setup::adaptive::Bound) {
    let _ = ADAPTIVE_BOUND.set(b);
}

/// `m` with the `--adaptive-bound` given (kai-adaptive carries its bound).
pub fn with_bound(m: Method) -> Method {
    match (m, ADAPTIVE_BOUND.get()) {
        (Method::KaiAdaptive(_), Some(&b)) => Method::KaiAdaptive(b),
        _ => m,
    }
}

pub fn parse_method(s: &str) -> Result<Method> {
    Method::parse(s).map(with_bound).ok_or_else(|| {
        anyhow!(
            "--method: unknown method `{s}`, expected one of {}",
            Method::names()
        )
    })
}

pub use crate::output::write_atomic;

/// Encode an 8-bit grey image as PNG into `w`.
pub fn write_png_gray(w: &mut dyn Write, width: u32, height: u32, px: &[u8]) -> Result<()> {
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf).write_image_gray(width, height, px)?;
    w.write_all(&buf)?;
    Ok(())
}

/// Encode an RGB image as PNG into `w`.
pub fn write_png_rgb(w: &mut dyn Write, width: u32, height: u32, px: &[u8]) -> Result<()> {
    use image::ImageEncoder;
    let mut buf = Vec::new();
    image::codecs::png::PngEncoder::new(&mut buf).write_image(
        px,
        width,
        height,
        image::ExtendedColorType::Rgb8,
    )?;
    w.write_all(&buf)?;
    Ok(())
}

trait GrayExt {
    fn write_image_gray(self, w: u32, h: u32, px: &[u8]) -> image::ImageResult<()>;
}
impl<W: Write> GrayExt for image::codecs::png::PngEncoder<W> {
    fn write_image_gray(self, w: u32, h: u32, px: &[u8]) -> image::ImageResult<()> {
        use image::ImageEncoder;
        self.write_image(px, w, h, image::ExtendedColorType::L8)
    }
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}

/// clap's parser of a count that must be at least 1 (`--runs 0` is an error, not one run).
pub fn at_least_one(s: &str) -> std::result::Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".to_string()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// A duration in nanoseconds, in a readable unit.
pub fn fmt_ns(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.3} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.3} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.3} us", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

/// The triangles per mode of a setup, as one summary line.
pub fn mode_line(s: &shadelsi_setup::SetupStats, spec: &Spec) -> String {
    format!("  triangles per mode: {}", s.per_mode_line(spec))
}

/// The register-range contract's counts of a setup, as one summary line.
pub fn range_line(s: &shadelsi_setup::SetupStats) -> String {
    let r = &s.range;
    format!(
        "  range contract: spans proven by bound {}, by exact walk {}; split {} (d {}, s {}, z {}) into {} spans, {} clamped pixels",
        r.proven_bound,
        r.proven_exact,
        r.split,
        r.left_range[0],
        r.left_range[1],
        r.left_range[2],
        r.split_pieces,
        r.clamped_pixels
    )
}
