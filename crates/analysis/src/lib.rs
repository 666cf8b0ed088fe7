//! The paper's own analysis, reproduced, and the report generator of the docs.
//!
//! * [`curve`]: the one-dimensional argument of the seed (section 2): along a span from unit n0
//!   to unit n1, Gouraud, Bishop's Taylor, the paper's quadratic and its cubic against the
//!   normalised normal, in value and in end derivative (`shadelsi curve`).
//! * [`figures`]: the error against angle and the paper's Figure 1 (the normal's path).
//! * [`scanline`]: Figures 2 and 3 and equation 9: the derivative jump at a shared scanline
//!   point and the free control points that remove it.
//! * [`scenes`]: the per-scene tables of docs/results.md (model against the float reference,
//!   Mach bands, pixels per clock) through the libraries' public APIs.
//! * [`ledger`]: the claims ledger of docs/paper.md.
//! * [`adaptive`]: kai-adaptive beside kai-cubic on the corpus (speed, error, edge jumps).
//! * [`callgrind`]: instructions per traced clock, counted by valgrind.
//! * [`report`]: one list of generated blocks and the command that rebuilds or checks them
//!   (`shadelsi report`).
//!
//! It depends on the library crates (spec, scene, setup, hw, reference, lab) and must not
//! depend on the CLI crate. The sweep and bench sections quote what `shadelsi sweep` and
//! `shadelsi bench --json` print (their logic is `shadelsi_lab`'s), so they run the binary by
//! path.

pub mod adaptive;
pub mod callgrind;
pub mod curve;
pub mod figures;
pub mod ledger;
pub mod plot;
pub mod report;
pub mod scanline;
pub mod scenes;
