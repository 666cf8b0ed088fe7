//! The design-space explorer (`shadelsi explore`): a grid of spec variants, methods and
//! scenes, run point by point on the model, one JSON line per point, and the Pareto frontier
//! of pixels per clock against error as a Markdown table and a PNG.
//!
//! - [`grid`]: the grid file (base specs, variants, methods, scenes) and its points;
//! - [`variant`]: a variant's edits applied to a base spec (through `shadelsi_spec::edit` and
//!   field edits of the spec's JSON), validated, and the spec's hash;
//! - [`point`]: one point measured (the run and comparison are `shadelsi_lab`'s, the seam
//!   measure `shadelsi_reference::machband`'s) as a [`point::Record`];
//! - [`area`]: yosys cells and flip-flops of a spec, cached per generated RTL (its Verilog and the yosys script);
//! - [`store`]: the JSON Lines file: append per line, resume past a torn last line, merge;
//! - [`run`]: the points of a shard run in parallel, resuming what the file already has;
//! - [`session`]: what `shadelsi explore` does in one call (run or merge, then table and plot);
//! - [`frontier`] and [`plot`]: the Pareto frontier per scene, the table and the plot.
//!
//! It is a crate of its own because it needs the RTL crate (for the area) beside the lab,
//! and the lab must not depend on the RTL. It uses the spec, scene, setup, hw, reference, lab
//! and rtl crates; it must not depend on the CLI or analysis crates.

pub mod area;
pub mod frontier;
pub mod grid;
pub mod plot;
pub mod point;
pub mod run;
pub mod session;
pub mod store;
pub mod variant;

/// An error of the explorer: bad input (a grid or JSONL file, named with the place) or a file
/// that cannot be read or written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExploreError {
    /// A grid or JSONL file is malformed at `line:column`.
    #[error("{file}:{line}:{column}: {msg}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        msg: String,
    },
    /// A field of the grid has a bad value.
    #[error("{file}: field `{field}`: {msg}")]
    Field {
        file: String,
        field: String,
        msg: String,
    },
    /// A file cannot be read or written.
    #[error("{file}: {msg}")]
    Io { file: String, msg: String },
    /// An output file cannot be written (the message names it).
    #[error("{0}")]
    Out(String),
    /// The plot could not be drawn.
    #[error("plot: {0}")]
    Plot(String),
}

impl ExploreError {
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> ExploreError {
        ExploreError::Io {
            file: path.display().to_string(),
            msg: e.to_string(),
        }
    }
}
