//! What `shadelsi explore` does, as one call: run a grid's shard into the JSON Lines file, or
//! merge the files of several runs or shards into it, then write the frontier's table and plot
//! beside it. The CLI parses its flags into a [`Job`], calls [`explore`] and prints.

use crate::grid::Grid;
use crate::point::Record;
use crate::run::{self, Options, Summary};
use crate::{frontier, plot, store, ExploreError};
use std::path::{Path, PathBuf};

/// What to do.
pub enum Job<'a> {
    /// Run the points of `options.shard` of the grid into `options.out`.
    Run { grid: &'a Grid, options: Options },
    /// Merge these files into `out`.
    Merge { paths: Vec<PathBuf>, out: PathBuf },
}

/// What was done.
#[derive(Debug, Clone)]
pub struct Done {
    /// The JSON Lines file, the table and the plot written.
    pub out: PathBuf,
    pub table: PathBuf,
    pub png: PathBuf,
    /// Every record, in canonical order.
    pub records: Vec<Record>,
    /// A run's summary (none for a merge).
    pub run: Option<Summary>,
    /// Of a merge: files that end in a torn line (left out).
    pub torn_files: u64,
    /// The table and the plot; a `-` table or plot is not written here (standard output is
    /// the caller's).
    pub markdown: String,
    pub png_bytes: Vec<u8>,
}

/// The default area cache: `explore-cache` beside `out`.
pub fn default_cache(out: &Path) -> PathBuf {
    shadelsi_outfile::parent_dir(out).join("explore-cache")
}

/// Do `job`, then write the table (`table`, default `out` with `.md`) and the plot (`plot`,
/// default `.png`); `tick(done, total)` follows a run's points.
pub fn explore(
    job: Job<'_>,
    table: Option<PathBuf>,
    plot: Option<PathBuf>,
    tick: &(dyn Fn(usize, usize) + Sync),
) -> Result<Done, ExploreError> {
    // The table and the plot are checked before the grid runs (the run writes --out).
    let (t, p) = run::beside(match &job {
        Job::Run { options, .. } => &options.out,
        Job::Merge { out, .. } => out,
    });
    let (table, png) = (table.unwrap_or(t), plot.unwrap_or(p));
    for (flag, path) in [("--table", &table), ("--plot", &png)] {
        if path.as_os_str() != "-" {
            shadelsi_outfile::check(path)
                .map_err(|e| ExploreError::Out(format!("{flag}: {}", e.0)))?;
        }
    }
    let (out, records, summary, torn_files) = match job {
        Job::Run { grid, options } => {
            let s = run::run(grid, &options, tick)?;
            (options.out, s.records.clone(), Some(s), 0)
        }
        Job::Merge { paths, out } => {
            store::check_out(&out)?;
            let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
            let (lines, torn) = store::merge(&refs)?;
            store::write_sorted(&out, &lines)?;
            (out, store::records(&lines), None, torn)
        }
    };
    let bytes = plot::png(&records)?;
    let markdown = frontier::markdown(&records);
    let write = |path: &Path, b: &[u8]| match path.as_os_str() == "-" {
        true => Ok(()),
        false => shadelsi_outfile::write_bytes(path, b).map_err(|e| ExploreError::Out(e.0)),
    };
    write(&table, markdown.as_bytes())?;
    write(&png, &bytes)?;
    Ok(Done {
        out,
        table,
        png,
        records,
        run: summary,
        torn_files,
        markdown,
        png_bytes: bytes,
    })
}
