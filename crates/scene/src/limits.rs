//! What a scene is checked against: the chip it is for (its screen coordinates and error
//! budget), and the resources a scene may ask for. A scene is estimated before anything large
//! is made: a procedural mesh's triangles from its counts, a file's size from its metadata,
//! the spans of the projected triangles from their rows. Past a limit the scene is refused,
//! naming the figure and the limit; each limit can be raised (`--max-triangles`,
//! `--max-spans`, `--max-file-mib` on the command line). docs/scene-format.md documents them.

use std::io::Read;
use std::path::Path;

/// Most triangles a scene may have, over all its meshes (2^22, 4,194,304): at about
/// [`BYTES_PER_TRIANGLE`] each, about 512 MiB.
pub const DEFAULT_MAX_TRIANGLES: u64 = 1 << 22;
/// Most spans (covered rows of triangles, within the frame) a scene may make (2^23,
/// 8,388,608): at about [`BYTES_PER_SPAN`] each, about 1.3 GiB.
pub const DEFAULT_MAX_SPANS: u64 = 1 << 23;
/// Largest scene or OBJ file read, in bytes (256 MiB).
pub const DEFAULT_MAX_FILE_BYTES: u64 = 256 << 20;
/// Peak memory of a render per input triangle, measured with `/usr/bin/time -v shadelsi
/// render` on 20 icospheres at subdivision 6 (1.64M triangles, few spans each: 182 MB, 111
/// bytes a triangle), rounded up.
pub const BYTES_PER_TRIANGLE: u64 = 128;
/// Peak memory of a render per span, measured the same way on one triangle listed 100,000
/// times over a 64x48 frame (4.8M spans: 786 MB, 164 bytes a span), rounded up.
pub const BYTES_PER_SPAN: u64 = 168;

/// The memory a scene of `triangles` triangles making `spans` spans is estimated to need.
pub fn estimate_bytes(triangles: u64, spans: u64) -> u64 {
    triangles
        .saturating_mul(BYTES_PER_TRIANGLE)
        .saturating_add(spans.saturating_mul(BYTES_PER_SPAN))
}

/// What a scene is checked against: the chip it is for (its screen coordinates, and the
/// error budget of its power table for the glossy-material warning), and the resource limits.
#[derive(Debug, Clone)]
pub struct Limits {
    /// `frame.coord_bits` of the hw-spec: a frame side is at most `2^coord_bits - 1`.
    pub coord_bits: u32,
    /// Most triangles over all meshes ([`DEFAULT_MAX_TRIANGLES`]).
    pub max_triangles: u64,
    /// Most spans the projected triangles may cover ([`DEFAULT_MAX_SPANS`]).
    pub max_spans: u64,
    /// Largest scene or OBJ file, in bytes ([`DEFAULT_MAX_FILE_BYTES`]).
    pub max_file_bytes: u64,
    spec: std::sync::Arc<shadelsi_spec::Spec>,
}

impl Limits {
    /// The limits of `spec`, with the default resource limits.
    pub fn from_spec(spec: &shadelsi_spec::Spec) -> Limits {
        Limits {
            coord_bits: spec.frame.coord_bits.clamp(1, 31),
            max_triangles: DEFAULT_MAX_TRIANGLES,
            max_spans: DEFAULT_MAX_SPANS,
            max_file_bytes: DEFAULT_MAX_FILE_BYTES,
            spec: std::sync::Arc::new(spec.clone()),
        }
    }
    /// The limits of the built-in hw-spec.
    pub fn builtin() -> Limits {
        static L: std::sync::OnceLock<Limits> = std::sync::OnceLock::new();
        L.get_or_init(|| Limits::from_spec(&shadelsi_spec::Spec::builtin()))
            .clone()
    }
    /// The spec these limits are of (for its error budget).
    pub fn spec(&self) -> &shadelsi_spec::Spec {
        &self.spec
    }
    /// Largest frame side, `2^coord_bits - 1`.
    pub fn max_side(&self) -> u32 {
        (1u32 << self.coord_bits) - 1
    }
}

/// The bytes of a regular file of at most `max` bytes, or why not (a device, FIFO or
/// directory is refused before anything is read; `/dev/zero` would never end).
pub(crate) fn read_regular(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| crate::error::io_message(&e))?;
    if !meta.is_file() {
        return Err(
            "not a regular file (a device, FIFO or directory is not read as a scene or mesh)"
                .to_string(),
        );
    }
    let too_large = |n: u64| {
        format!(
            "the file is {n} bytes, more than the limit of {max} bytes ({} MiB; raise it with \
             --max-file-mib)",
            max >> 20
        )
    };
    if meta.len() > max {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    let f = std::fs::File::open(path).map_err(|e| crate::error::io_message(&e))?;
    // The file may grow after the check: read at most one byte past the limit.
    f.take(max.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| crate::error::io_message(&e))?;
    if bytes.len() as u64 > max {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}
