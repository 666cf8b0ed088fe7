//! `shadelsi explore`: the design-space explorer. Runs a grid file's points (or merges the
//! JSON Lines files of several runs or shards) with `shadelsi_explore`, and writes the table
//! and the plot of the Pareto frontier; docs/explore.md describes it.

use crate::common::{at_least_one, write_atomic};
use anyhow::{anyhow, bail, Result};
use shadelsi_explore::grid::Grid;
use shadelsi_explore::point::Status;
use shadelsi_explore::run::{self, Shard};
use shadelsi_explore::session::{self, Job};
use shadelsi_progress::Progress;
use std::path::PathBuf;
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
    let grid = match &a.grid {
        Some(g) if a.merge.is_empty() => Some(Grid::load(g).map_err(|e| anyhow!("{e}"))?),
        _ => None,
    };
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(|e| anyhow!(e))?,
        None => Shard::ALL,
    };
    let jobs = a.jobs.unwrap_or_else(run::default_jobs);
    let job = match &grid {
        Some(grid) => Job::Run {
            grid,
            options: run::Options {
                out: a.out.clone(),
                jobs,
                shard,
                cache: Some(
                    a.cache
                        .clone()
                        .unwrap_or_else(|| session::default_cache(&a.out)),
                ),
                area: !a.no_area,
            },
        },
        None if a.merge.is_empty() => bail!("give a grid file or --merge"),
        None => Job::Merge {
            paths: a.merge.clone(),
            out: a.out.clone(),
        },
    };
    for (id, kept) in grid.iter().flat_map(|g| &g.same_as) {
        eprintln!("note: variant {id} is the same spec as {kept}: not a point of its own");
    }
    let total = grid.as_ref().map_or(0, |g| {
        g.points()
            .iter()
            .filter(|p| shard.contains(p.index))
            .count()
    });
    let bar = Mutex::new(
        grid.as_ref()
            .map(|_| Progress::new(total as u64, "exploring", "points")),
    );
    let tick = |done: usize, _total: usize| {
        if let Ok(mut b) = bar.lock() {
            if let Some(b) = b.as_mut() {
                b.set(done as u64);
            }
        }
    };
    let d = session::explore(job, a.table.clone(), a.plot.clone(), &tick)
        .map_err(|e| anyhow!("{e}"))?;
    if let Ok(Some(b)) = bar.into_inner() {
        b.finish();
    }
    // `--table -` or `--plot -`: standard output, which the library leaves to the CLI.
    if d.table.as_os_str() == "-" {
        write_atomic(&d.table, |w| Ok(w.write_all(d.markdown.as_bytes())?))?;
    }
    if d.png.as_os_str() == "-" {
        write_atomic(&d.png, |w| Ok(w.write_all(&d.png_bytes)?))?;
    }
    match &d.run {
        Some(s) => {
            if s.torn > 0 {
                eprintln!(
                    "warning: {}: cut a torn last line of {} bytes (an interrupted run)",
                    d.out.display(),
                    s.torn
                );
            }
            outln!(
                "shard {}/{}: {} points, {} already in {}, {} run on {} jobs",
                shard.k,
                shard.n,
                s.points,
                s.skipped,
                d.out.display(),
                s.ran,
                jobs
            );
        }
        None => {
            if d.torn_files > 0 {
                eprintln!(
                    "warning: {} of the files end in a torn line (an interrupted run); it is left out",
                    d.torn_files
                );
            }
            outln!(
                "merged {} points from {} files",
                d.records.len(),
                a.merge.len()
            );
        }
    }
    let count = |s: Status| d.records.iter().filter(|r| r.status == s).count();
    outln!(
        "points: {} ok, {} invalid, {} failed",
        count(Status::Ok),
        count(Status::Invalid),
        count(Status::Failed)
    );
    for p in [&d.out, &d.table, &d.png] {
        outln!("wrote {}", p.display());
    }
    Ok(())
}
