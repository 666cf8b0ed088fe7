//! The area of a spec: yosys cells and flip-flops of its RTL (`shadelsi_rtl::generate`, then
//! `tools::synth` with the power table as a RAM macro, the count docs/rtl.md quotes first),
//! computed once per spec hash and cached as `<cache>/<hash>.json`, so a rerun, a resumed run
//! or another shard sharing the cache directory does not synthesize the spec again.

use serde::{Deserialize, Serialize};
use shadelsi_spec::Spec;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// What yosys counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cells {
    pub cells: u64,
    pub flip_flops: u64,
}

/// A cache file.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CacheFile {
    hash: String,
    spec: String,
    cells: u64,
    flip_flops: u64,
    script: String,
}

/// The note of a point whose area is off.
pub const OFF: &str = "area not measured (off)";
/// The note of a point when yosys is not on PATH.
pub const NO_YOSYS: &str = "yosys not installed (scripts/install-hdl-tools.sh)";

type Slot = Arc<OnceLock<Result<Cells, String>>>;

/// Areas by spec hash: the cache directory, and the results of this process (each spec is
/// synthesized by one thread while the others wait for it).
pub struct Area {
    enabled: bool,
    cache: Option<PathBuf>,
    memo: Mutex<HashMap<String, Slot>>,
}

impl Area {
    /// Areas measured when `enabled`, cached under `cache` when given.
    pub fn new(enabled: bool, cache: Option<PathBuf>) -> Area {
        Area {
            enabled,
            cache,
            memo: Mutex::new(HashMap::new()),
        }
    }

    /// The cache file of a spec hash.
    pub fn cache_file(dir: &Path, hash: &str) -> PathBuf {
        dir.join(format!("{hash}.json"))
    }

    /// The area of `spec` (whose hash is `hash`), or why there is none.
    pub fn of(&self, spec: &Spec, hash: &str) -> Result<Cells, String> {
        if !self.enabled {
            return Err(OFF.into());
        }
        let slot = {
            let mut m = self.memo.lock().unwrap_or_else(|p| p.into_inner());
            m.entry(hash.to_string()).or_default().clone()
        };
        slot.get_or_init(|| self.measure(spec, hash)).clone()
    }

    fn measure(&self, spec: &Spec, hash: &str) -> Result<Cells, String> {
        if let Some(dir) = &self.cache {
            let f = Area::cache_file(dir, hash);
            if let Ok(text) = std::fs::read_to_string(&f) {
                let c: CacheFile = serde_json::from_str(&text)
                    .map_err(|e| format!("{}: not an area cache file: {e}", f.display()))?;
                return Ok(Cells {
                    cells: c.cells,
                    flip_flops: c.flip_flops,
                });
            }
        }
        if shadelsi_rtl::tools::find_tool("yosys").is_none() {
            return Err(NO_YOSYS.into());
        }
        let rtl = shadelsi_rtl::generate(spec).map_err(|e| e.to_string())?;
        let dir = tempfile::tempdir().map_err(|e| format!("a temporary directory: {e}"))?;
        rtl.write(dir.path()).map_err(|e| e.to_string())?;
        let r = shadelsi_rtl::tools::synth(dir.path(), true).map_err(|e| e.to_string())?;
        let cells = Cells {
            cells: r.cells,
            flip_flops: r.flops(),
        };
        if let Some(dir) = &self.cache {
            let c = CacheFile {
                hash: hash.into(),
                spec: spec.name.clone(),
                cells: cells.cells,
                flip_flops: cells.flip_flops,
                script: "synth_table_macro.ys".into(),
            };
            write_cache(dir, hash, &c)?;
        }
        Ok(cells)
    }
}

/// Write a cache file, complete or not at all (`shadelsi_outfile`).
fn write_cache(dir: &Path, hash: &str, c: &CacheFile) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let f = Area::cache_file(dir, hash);
    let text = serde_json::to_string_pretty(c).map_err(|e| e.to_string())? + "\n";
    shadelsi_outfile::write_bytes(&f, text.as_bytes()).map_err(|e| e.0)
}

/// Seed the cache of `hash` with `cells` (what a synthesis would have written; the tests use
/// it to check that the cache is read).
pub fn seed_cache(dir: &Path, hash: &str, spec: &str, cells: Cells) -> Result<(), String> {
    let c = CacheFile {
        hash: hash.into(),
        spec: spec.into(),
        cells: cells.cells,
        flip_flops: cells.flip_flops,
        script: "synth_table_macro.ys".into(),
    };
    write_cache(dir, hash, &c)
}
