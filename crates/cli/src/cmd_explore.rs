//! `shadelsi explore`: the design-space explorer. Runs a grid file's points (or merges the
//! JSON Lines files of several runs or shards) with `shadelsi_explore`, and writes the table
//! and the plot of the Pareto frontier; docs/explore.md describes it.

use crate::common::{at_least_one, write_atomic};
use anyhow::{anyhow, bail, Result};
use shadelsi_explore::point::{Record, Status};
use shadelsi_explore::run::{self, Shard};
use shadelsi_explore::{frontier, grid::Grid, plot, store};
use shadelsi_progress::Progress;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The grid file (JSON; docs/explore.md gives the format).
    #[arg(required_unless_present = "merge", conflicts_with = "merge")]
    pub grid: Option<PathBuf>,
    /// Merge these JSON Lines files (of runs or shards) instead of running a grid.
    #[arg(long, num_args = 1.., value_name = "FILE.jsonl")]
    pub merge: Vec<PathBuf>,
    /// The JSON Lines file: one line per point; a run resumes what it already holds.
    #[arg(long, value_name = "FILE.jsonl")]
    pub out: PathBuf,
    /// Points run at once (default: the available cores).
    #[arg(long, value_parser = at_least_one)]
    pub jobs: Option<usize>,
    /// Run only shard K of N (1 <= K <= N): the points whose index is K-1 modulo N.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    pub shard: Option<String>,
    /// The area cache directory, one file per generated RTL (default: explore-cache beside --out).
    #[arg(long, value_name = "DIR")]
    pub cache: Option<PathBuf>,
    /// Do not synthesize with yosys (no cells and flip-flops).
    #[arg(long)]
    pub no_area: bool,
    /// The Markdown table (default: --out with the extension .md).
    #[arg(long, value_name = "FILE.md")]
    pub table: Option<PathBuf>,
    /// The Pareto plot (default: --out with the extension .png).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    store::check_out(&a.out).map_err(|e| anyhow!("{e}"))?;
    let records = if a.merge.is_empty() {
        explore(&a)?
    } else {
        let paths: Vec<&Path> = a.merge.iter().map(PathBuf::as_path).collect();
        let (lines, torn) = store::merge(&paths).map_err(|e| anyhow!("{e}"))?;
        if torn > 0 {
            eprintln!("warning: {torn} of the files end in a torn line (an interrupted run); it is left out");
        }
        write_atomic(&a.out, |w| {
            Ok(w.write_all(store::sorted_text(&lines).as_bytes())?)
        })?;
        outln!("merged {} points from {} files", lines.len(), paths.len());
        store::records(&lines)
    };
    let (table, png) = run::beside(&a.out);
    let table = a.table.clone().unwrap_or(table);
    let png = a.plot.clone().unwrap_or(png);
    let md = frontier::markdown(&records);
    let bytes = plot::png(&records).map_err(|e| anyhow!("{e}"))?;
    write_atomic(&table, |w| Ok(w.write_all(md.as_bytes())?))?;
    write_atomic(&png, |w| Ok(w.write_all(&bytes)?))?;
    let count = |s: Status| records.iter().filter(|r| r.status == s).count();
    outln!(
        "points: {} ok, {} invalid, {} failed",
        count(Status::Ok),
        count(Status::Invalid),
        count(Status::Failed)
    );
    for p in [&a.out, &table, &png] {
        outln!("wrote {}", p.display());
    }
    Ok(())
}

/// Run the grid's shard into `--out`, with a progress bar.
fn explore(a: &Args) -> Result<Vec<Record>> {
    let Some(grid_path) = &a.grid else {
        bail!("give a grid file or --merge");
    };
    let grid = Grid::load(grid_path).map_err(|e| anyhow!("{e}"))?;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(|e| anyhow!(e))?,
        None => Shard::ALL,
    };
    let cache = a.cache.clone().unwrap_or_else(|| {
        a.out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .join("explore-cache")
    });
    let o = run::Options {
        out: a.out.clone(),
        jobs: a.jobs.unwrap_or_else(run::default_jobs),
        shard,
        cache: Some(cache),
        area: !a.no_area,
    };
    let total = grid
        .points()
        .iter()
        .filter(|p| shard.contains(p.index))
        .count();
    let bar = Mutex::new(Progress::new(total as u64, "exploring", "points"));
    let tick = |done: usize, _total: usize| {
        if let Ok(mut b) = bar.lock() {
            b.set(done as u64);
        }
    };
    let s = run::run(&grid, &o, &tick).map_err(|e| anyhow!("{e}"))?;
    if let Ok(b) = bar.into_inner() {
        b.finish();
    }
    if s.torn > 0 {
        eprintln!(
            "warning: {}: cut a torn last line of {} bytes (an interrupted run)",
            a.out.display(),
            s.torn
        );
    }
    outln!(
        "shard {}/{}: {} points, {} already in {}, {} run on {} jobs",
        shard.k,
        shard.n,
        s.points,
        s.skipped,
        a.out.display(),
        s.ran,
        o.jobs
    );
    Ok(s.records)
}
