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
    #[command(flatten)]
    pub limits: SceneLimits,
}

/// The help heading of the scene limits.
const LIMITS: &str = "Scene limits";

/// The resource limits of a scene, taken by every command that loads one: past a limit the
/// scene is refused before it is built (see `shadelsi_scene::Limits`, docs/scene-format.md).
/// Each flag names its heading itself: a `next_help_heading` here would also head the options
/// declared after the flattened struct in its command.
#[derive(Args, Debug, Clone)]
pub struct SceneLimits {
    /// Most triangles a scene may have, over all its meshes (refused before they are made).
    #[arg(long, value_name = "N", default_value_t = shadelsi_scene::DEFAULT_MAX_TRIANGLES, help_heading = LIMITS)]
    pub max_triangles: u64,
    /// Most spans (rows of triangles within the frame) a scene may make.
    #[arg(long, value_name = "N", default_value_t = shadelsi_scene::DEFAULT_MAX_SPANS, help_heading = LIMITS)]
    pub max_spans: u64,
    /// Largest scene or OBJ file read, in MiB (only regular files are read).
    #[arg(long, value_name = "MIB", default_value_t = shadelsi_scene::DEFAULT_MAX_FILE_BYTES >> 20, help_heading = LIMITS)]
    pub max_file_mib: u64,
}

impl Default for SceneLimits {
    fn default() -> Self {
        SceneLimits {
            max_triangles: shadelsi_scene::DEFAULT_MAX_TRIANGLES,
            max_spans: shadelsi_scene::DEFAULT_MAX_SPANS,
            max_file_mib: shadelsi_scene::DEFAULT_MAX_FILE_BYTES >> 20,
        }
    }
}

impl SceneLimits {
    /// The scene limits of `spec` with these resource limits.
    pub fn of(&self, spec: &Spec) -> shadelsi_scene::Limits {
        let mut l = shadelsi_scene::Limits::from_spec(spec);
        l.max_triangles = self.max_triangles;
        l.max_spans = self.max_spans;
        l.max_file_bytes = self.max_file_mib.saturating_mul(1 << 20);
        l
    }
}

impl Common {
    pub fn spec(&self) -> Result<Spec> {
        load_spec(self.spec.as_deref())
    }
    /// The scene, its frame size checked against `--spec` (the built-in spec without it).
    pub fn scene(&self) -> Result<ScreenScene> {
        load_scene(&self.scene, &self.spec()?, &self.limits)
    }
    pub fn method(&self) -> Result<Method> {
        parse_method("--method", &self.method)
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
pub fn load_scene(name: &str, spec: &Spec, caps: &SceneLimits) -> Result<ScreenScene> {
    let limits = caps.of(spec);
    let s = shadelsi_scene::resolve_for(name, &limits).map_err(|e| anyhow!("{e}"))?;
    for w in &s.warnings {
        eprintln!("warning: {name}: {w}");
    }
    Ok(s)
}

/// `--triangles` of a synthetic stress mesh, refused past `max` (`--max-triangles`) with the
/// memory it would need, rather than clamped.
pub fn stress_triangles(triangles: usize, max: u64) -> Result<usize> {
    if triangles as u64 > max {
        anyhow::bail!(
            "--triangles: {triangles} triangles would need about {} MiB, more than the limit of \
             {max} triangles (raise it with --max-triangles)",
            shadelsi_scene::estimate_bytes(triangles as u64, triangles as u64) >> 20
        );
    }
    Ok(triangles)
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

/// A chip method given to the flag `flag` (named in the error).
pub fn parse_method(flag: &str, s: &str) -> Result<Method> {
    Method::parse(s).map(with_bound).ok_or_else(|| {
        anyhow!(
            "{flag}: unknown method `{s}`, expected one of {}",
            Method::names()
        )
    })
}

pub use crate::output::write_atomic;

/// Pixels of `output.pixel_bits` bits spread over the grey PNG's 8 bits (`v * 255 / FS`,
/// rounded; one-to-one): a chip with 4-bit pixels writes full scale as 255, not 15.
pub fn png_levels<'a>(spec: &shadelsi_spec::Spec, px: &'a [u8]) -> std::borrow::Cow<'a, [u8]> {
    let fs = shadelsi_spec::mask(spec.output.pixel_bits.min(8)) as u32;
    if fs == 255 {
        return std::borrow::Cow::Borrowed(px);
    }
    let spread = |v: u8| ((u32::from(v).min(fs) * 255 + fs / 2) / fs) as u8;
    std::borrow::Cow::Owned(px.iter().map(|&v| spread(v)).collect())
}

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

/// The triangles per mode of a setup, as one summary line. Only triangles that cover a pixel
/// row are sent; the line says how many of the scene's were not (they need no command).
pub fn mode_line(s: &shadelsi_setup::SetupStats, spec: &Spec) -> String {
    let sent: usize = s.mode_triangles.iter().sum();
    let unsent = s.triangles.saturating_sub(sent);
    let note = if unsent > 0 {
        format!(
            " ({unsent} of {} cover no pixel row and are not sent)",
            s.triangles
        )
    } else {
        String::new()
    };
    format!("  triangles per mode: {}{note}", s.per_mode_line(spec))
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

#[cfg(test)]
mod tests {
    use super::png_levels;

    #[test]
    fn narrow_pixels_fill_the_png_range() {
        // With output.pixel_bits 4 the full scale 15 was written as 15 of 255 (240 LSB dark).
        let mut spec = shadelsi_spec::Spec::builtin();
        assert_eq!(&*png_levels(&spec, &[0, 128, 255]), &[0, 128, 255]);
        spec.output.pixel_bits = 4;
        spec.validate("test").unwrap();
        assert_eq!(&*png_levels(&spec, &[0, 1, 7, 15]), &[0, 17, 119, 255]);
        spec.output.pixel_bits = 5;
        spec.validate("test").unwrap();
        assert_eq!(&*png_levels(&spec, &[0, 1, 16, 31]), &[0, 8, 132, 255]);
    }
}
