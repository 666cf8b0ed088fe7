//! The area of a spec: yosys cells and flip-flops of its RTL (`shadelsi_rtl::generate`, then
//! `tools::synth` with the power table as a RAM macro, the count docs/rtl.md quotes first),
//! computed once per spec in a process and cached as `<cache>/<key>.json`, where the key
//! ([`rtl_key`]) hashes what yosys reads: the synthesis script and the generated Verilog it
//! names. So a rerun, a resumed run or another shard sharing the cache directory does not
//! synthesize the same RTL again, and a change of the RTL generator misses the old entry.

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
    /// The spec hash of the spec that first wrote the entry.
    hash: String,
    /// The [`rtl_key`] the file is named by.
    #[serde(default)]
    key: String,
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

    /// The cache file of an [`rtl_key`].
    pub fn cache_file(dir: &Path, key: &str) -> PathBuf {
        dir.join(format!("{key}.json"))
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
        let rtl = shadelsi_rtl::generate(spec).map_err(|e| e.to_string())?;
        let key = rtl_key(&rtl);
        if let Some(dir) = &self.cache {
            if let Some(c) = cached(dir, &key) {
                return c;
            }
        }
        if shadelsi_rtl::tools::find_tool("yosys").is_none() {
            return Err(NO_YOSYS.into());
        }
        let dir = tempfile::tempdir().map_err(|e| format!("a temporary directory: {e}"))?;
        rtl.write(dir.path()).map_err(|e| e.to_string())?;
        let r = shadelsi_rtl::tools::synth(dir.path(), true).map_err(|e| e.to_string())?;
        let cells = Cells {
            cells: r.cells,
            flip_flops: r.flops(),
        };
        if let Some(dir) = &self.cache {
            write_cache(dir, &key, &cache_record(spec, hash, &key, cells))?;
        }
        Ok(cells)
    }
}

/// The synthesis script yosys runs (the power table as a RAM macro).
fn script() -> String {
    shadelsi_rtl::tools::synth_script(true)
}

/// The area cache key of `rtl`: FNV-1a of the synthesis script and of the name and text of
/// each generated file the script reads, in the generator's order.
pub fn rtl_key(rtl: &shadelsi_rtl::Rtl) -> String {
    let script = script();
    let mut text = script.clone();
    for f in rtl.files.iter().filter(|f| script.contains(&f.name)) {
        text.push_str("\n--- ");
        text.push_str(&f.name);
        text.push('\n');
        text.push_str(&f.text);
    }
    crate::variant::fnv_hex(text.as_bytes())
}

/// The cached cells of `key` under `dir`, if it has them.
fn cached(dir: &Path, key: &str) -> Option<Result<Cells, String>> {
    let f = Area::cache_file(dir, key);
    let text = std::fs::read_to_string(&f).ok()?;
    Some(
        serde_json::from_str::<CacheFile>(&text)
            .map(|c| Cells {
                cells: c.cells,
                flip_flops: c.flip_flops,
            })
            .map_err(|e| format!("{}: not an area cache file: {e}", f.display())),
    )
}

fn cache_record(spec: &Spec, hash: &str, key: &str, cells: Cells) -> CacheFile {
    CacheFile {
        hash: hash.into(),
        key: key.into(),
        spec: spec.name.clone(),
        cells: cells.cells,
        flip_flops: cells.flip_flops,
        script: "synth_table_macro.ys".into(),
    }
}

/// Write a cache file, complete or not at all (`shadelsi_outfile`).
fn write_cache(dir: &Path, key: &str, c: &CacheFile) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let f = Area::cache_file(dir, key);
    let text = serde_json::to_string_pretty(c).map_err(|e| e.to_string())? + "\n";
    shadelsi_outfile::write_bytes(&f, text.as_bytes()).map_err(|e| e.0)
}

/// Seed the cache with `cells` as the area of `spec` (what a synthesis would have written;
/// the tests use it to check that the cache is read). Returns the key of the entry.
pub fn seed_cache(dir: &Path, spec: &Spec, cells: Cells) -> Result<String, String> {
    let rtl = shadelsi_rtl::generate(spec).map_err(|e| e.to_string())?;
    let key = rtl_key(&rtl);
    let hash = crate::variant::spec_hash(spec);
    write_cache(dir, &key, &cache_record(spec, &hash, &key, cells))?;
    Ok(key)
}
