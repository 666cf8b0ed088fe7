//! A run: the points of one shard of a grid, measured on `jobs` threads, each appended to the
//! JSON Lines file as it finishes. Points whose key the file already has are skipped (resume);
//! when every point of the shard is in the file, it is rewritten in canonical order, so a
//! finished run's file does not depend on the threads' timing. A grid that grew (a method or
//! a spec added) resumes from the file of the smaller one: its points keep their lines, with
//! their index in the new grid.

use crate::area::Area;
use crate::grid::{Grid, Point};
use crate::point::{measure, Record};
use crate::store::{self, Appender};
use crate::ExploreError;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Shard `k` of `n` (1-based): the points whose index is `k - 1` modulo `n`. Interleaved
/// rather than in blocks, so the costly scenes and specs spread over the shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parse `K/N` with 1 <= K <= N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard: expected K/N with 1 <= K <= N, got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether point `index` is in this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// What a run does.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    pub jobs: usize,
    pub shard: Shard,
    /// The area cache directory (none: areas are not cached on disk).
    pub cache: Option<PathBuf>,
    /// Measure areas (and the grid asks for them).
    pub area: bool,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Points in the shard.
    pub points: usize,
    /// Points found in the file and skipped.
    pub skipped: usize,
    /// Points measured now.
    pub ran: usize,
    /// Bytes of a torn last line cut off the file.
    pub torn: u64,
    /// Every record of the shard, in canonical order.
    pub records: Vec<Record>,
}

/// The available cores (the default of `--jobs`).
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Run the shard's points of `grid` into `o.out`; `tick(done, total)` is called after each
/// point (for a progress bar).
pub fn run(
    grid: &Grid,
    o: &Options,
    tick: &(dyn Fn(usize, usize) + Sync),
) -> Result<Summary, ExploreError> {
    store::check_out(&o.out)?;
    let points: Vec<Point> = grid
        .points()
        .into_iter()
        .filter(|p| o.shard.contains(p.index))
        .collect();
    let keys: HashSet<String> = points.iter().map(|p| grid.key(p)).collect();
    let loaded = store::read(&o.out)?;
    if let Some(r) = loaded
        .lines
        .iter()
        .map(|l| &l.record)
        .find(|r| !keys.contains(&r.key()))
    {
        return Err(ExploreError::io(
            &o.out,
            format!(
                "holds point `{}`, which is not a point of this grid and shard (another grid, or a spec that changed since); give another --out or remove the file",
                r.key()
            ),
        ));
    }
    let done: HashSet<String> = loaded.lines.iter().map(|l| l.record.key()).collect();
    let todo: Vec<&Point> = points
        .iter()
        .filter(|p| !done.contains(&grid.key(p)))
        .collect();
    let appender = Mutex::new(Appender::open(&o.out, loaded.good_len)?);
    let area = Area::new(o.area && grid.area, o.cache.clone());
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(done.len());
    let failure: Mutex<Option<ExploreError>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..o.jobs.clamp(1, todo.len().max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(p) = todo.get(i) else { break };
                if lock(&failure).is_some() {
                    break;
                }
                let r = measure(grid, p, &area);
                if let Err(e) = lock(&appender).push(&r) {
                    *lock(&failure) = Some(e);
                    break;
                }
                tick(finished.fetch_add(1, Ordering::Relaxed) + 1, points.len());
            });
        }
    });
    if let Some(e) = lock(&failure).take() {
        return Err(e);
    }
    drop(appender);
    // Read back what was written: the records of a run are those of its lines, as a merge's;
    // points resumed from a smaller grid take their index in this one.
    let index: HashMap<String, usize> = points.iter().map(|p| (grid.key(p), p.index)).collect();
    let mut lines: Vec<store::Line> = store::read(&o.out)?
        .lines
        .iter()
        .map(|l| match index.get(&l.record.key()) {
            Some(&i) if i != l.record.index => l.reindexed(i),
            _ => l.clone(),
        })
        .collect();
    store::sort(&mut lines);
    store::write_sorted(&o.out, &lines)?;
    Ok(Summary {
        points: points.len(),
        skipped: done.len(),
        ran: todo.len(),
        torn: loaded.torn,
        records: store::records(&lines),
    })
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// The default table and plot paths beside a JSON Lines file: `x.jsonl` gives `x.md` and
/// `x.png`.
pub fn beside(out: &Path) -> (PathBuf, PathBuf) {
    (out.with_extension("md"), out.with_extension("png"))
}
