//! Experiments over the chip: runs of the model on a scene compared with the float reference,
//! and studies over variants of the spec.
//!
//! - [`model`]: the setup and the model on a scene, and which pixels the run writes (from the
//!   setup's spans, by the one fill rule in `shadelsi-raster`).
//! - [`compare`]: the model against the reference of the same method or of exact Phong, with
//!   the verdict `shadelsi compare` reports.
//! - [`sweep`]: register fraction bits against error, and the span length where 1 LSB breaks;
//!   [`plot`] draws it, with the pixel font of [`font`].
//! - [`bench`]: the simulator's speed (untraced and traced to trace files) and the chip's
//!   pixels per clock, as `shadelsi bench` reports them.
//! - [`colour`]: the model's frame in colour through a material plane beside the frame buffer
//!   (`shadelsi render --rgb`).
//!
//! The CLI (`shadelsi compare`, `shadelsi sweep`, `shadelsi bench`, `shadelsi render`) calls
//! these and only parses and prints; tests call the same functions. It uses the spec, scene,
//! raster, setup, hw, reference and trace crates (trace only for the bench's traced runs); it
//! must not depend on the RTL or CLI crates.

pub mod bench;
pub mod colour;
pub mod compare;
pub mod font;
pub mod model;
pub mod plot;
pub mod sweep;

/// Errors of an experiment: bad input (a scene the setup refuses, a plot that cannot be
/// drawn).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LabError {
    /// The setup refused a scene.
    #[error("{scene}: {message}")]
    Setup { scene: String, message: String },
    /// The plot could not be drawn.
    #[error("plot: {0}")]
    Plot(String),
}
