//! One point measured: the model run and compared with exact Phong by
//! `shadelsi_lab::compare` (no pipeline of its own), the largest shared-edge value jump of the
//! method by `shadelsi_reference::machband`, and the spec's area from [`crate::area`].

use crate::area::Area;
use crate::grid::{Grid, Point};
use crate::variant::VariantDef;
use serde::{Deserialize, Serialize};
use shadelsi_hw::pixels_per_clock;
use shadelsi_lab::compare::{compare, Against};
use shadelsi_reference::{machband, RefMethod};
use shadelsi_scene::Limits;
use shadelsi_setup::adaptive::{Bound, DEFAULT_BOUND};
use shadelsi_setup::Method;

/// What became of a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Measured: the chip drained without error, coverage equals the reference's.
    Ok,
    /// The spec variant is invalid (`reason` says why); nothing ran.
    Invalid,
    /// The point ran but failed (the spec refused the scene, the setup refused it, the chip
    /// raised an error or coverage differs); `reason` says which, the figures are what ran.
    Failed,
}

/// The spec of a point: its id, hash and the edits of its variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecInfo {
    /// `base/variant`.
    pub id: String,
    pub base: String,
    /// The variant's edits, as the grid writes them.
    pub variant: VariantDef,
    /// The spec's `name`, when the variant is valid.
    pub name: Option<String>,
    /// [`crate::variant::spec_hash`], when the variant is valid.
    pub hash: Option<String>,
}

/// kai-adaptive's bound as the grid and the records write it (in LSB; see
/// `shadelsi_setup::adaptive::Bound`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundDef {
    pub max: u8,
    pub mean: f64,
    pub edge: f64,
}

impl BoundDef {
    pub fn of(b: Bound) -> BoundDef {
        BoundDef {
            max: b.max,
            mean: b.mean(),
            edge: b.edge(),
        }
    }
    /// The bound, or None when a value is out of range.
    pub fn bound(&self) -> Option<Bound> {
        Bound::new(self.max, self.mean, self.edge)
    }
}

/// The method part of a point's key: the method's name, and for kai-adaptive a bound other
/// than the default (so a grid whose bound changed does not resume the old bound's points,
/// and records written before the bound was recorded keep their keys).
pub fn method_key(method: &str, bound: Option<Bound>) -> String {
    match bound {
        Some(b) if b != DEFAULT_BOUND => format!("{method}@{},{},{}", b.max, b.mean(), b.edge()),
        _ => method.to_string(),
    }
}

/// One line of the JSON Lines file (docs/explore.md describes each field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub index: usize,
    pub spec: SpecInfo,
    pub method: String,
    pub scene: String,
    pub status: Status,
    pub reason: Option<String>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub pixels: Option<u64>,
    pub clocks: Option<u64>,
    pub words: Option<u64>,
    pub pixels_per_clock: Option<f64>,
    pub error_max: Option<u32>,
    pub error_mean: Option<f64>,
    pub error_p99: Option<u32>,
    pub edge_jump: Option<f64>,
    pub cells: Option<u64>,
    pub flip_flops: Option<u64>,
    /// Why there is no area (yosys missing, area off, the RTL generator refused the spec).
    pub area_note: Option<String>,
    /// kai-adaptive's bound (other methods: absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive_bound: Option<BoundDef>,
}

/// The key of a point: spec id, spec hash (`-` when invalid), method, scene.
pub fn key(spec: &str, hash: Option<&str>, method: &str, scene: &str) -> String {
    format!("{spec}|{}|{method}|{scene}", hash.unwrap_or("-"))
}

impl Record {
    pub fn key(&self) -> String {
        key(
            &self.spec.id,
            self.spec.hash.as_deref(),
            &method_key(&self.method, self.adaptive_bound.and_then(|b| b.bound())),
            &self.scene,
        )
    }
    /// Measured and fit for the frontier.
    pub fn is_ok(&self) -> bool {
        self.status == Status::Ok
    }
}

/// The 99th percentile (nearest rank) of the compared pixels' error, from the error
/// histogram ([`shadelsi_reference::compare::ImageDiff::histogram`]: (error, count), ascending); 0 with no pixels.
pub fn p99(histogram: &[(u32, u64)]) -> u32 {
    let n: u64 = histogram.iter().map(|h| h.1).sum();
    let rank = (n * 99).div_ceil(100).max(1);
    let mut seen = 0;
    for &(e, c) in histogram {
        seen += c;
        if seen >= rank {
            return e;
        }
    }
    0
}

/// Measure point `p` of `grid`.
pub fn measure(grid: &Grid, p: &Point, area: &Area) -> Record {
    let gs = &grid.specs[p.spec];
    let method = grid.methods[p.method];
    let scene_ref = &grid.scenes[p.scene];
    let mut r = Record {
        index: p.index,
        spec: SpecInfo {
            id: gs.id.clone(),
            base: gs.base.clone(),
            variant: gs.variant.clone(),
            name: gs.spec.as_ref().ok().map(|s| s.name.clone()),
            hash: gs.hash.clone(),
        },
        method: method.name().to_string(),
        scene: scene_ref.name.clone(),
        status: Status::Invalid,
        reason: None,
        width: None,
        height: None,
        pixels: None,
        clocks: None,
        words: None,
        pixels_per_clock: None,
        error_max: None,
        error_mean: None,
        error_p99: None,
        edge_jump: None,
        cells: None,
        flip_flops: None,
        area_note: None,
        adaptive_bound: match method {
            Method::KaiAdaptive(b) => Some(BoundDef::of(b)),
            _ => None,
        },
    };
    let spec = match &gs.spec {
        Ok(s) => s,
        Err(e) => {
            r.reason = Some(e.clone());
            return r;
        }
    };
    r.status = Status::Failed;
    match area.of(spec, gs.hash.as_deref().unwrap_or_default()) {
        Ok(a) => (r.cells, r.flip_flops) = (Some(a.cells), Some(a.flip_flops)),
        Err(note) => r.area_note = Some(note),
    }
    let scene = match shadelsi_scene::resolve_for(&scene_ref.source, &Limits::from_spec(spec)) {
        Ok(s) => s,
        Err(e) => {
            r.reason = Some(e.to_string());
            return r;
        }
    };
    (r.width, r.height) = (Some(scene.width), Some(scene.height));
    let c = match compare(spec, &scene, method, Against::Phong) {
        Ok(c) => c,
        Err(e) => {
            r.reason = Some(e.to_string());
            return r;
        }
    };
    let k = &c.model.counters;
    r.pixels = Some(k.pixels);
    r.clocks = Some(k.clocks);
    r.words = Some(k.words);
    r.pixels_per_clock = Some(pixels_per_clock(k));
    r.error_max = Some(c.diff.max_abs);
    r.error_mean = Some(c.diff.mean_abs);
    r.error_p99 = Some(p99(&c.diff.histogram));
    r.edge_jump = Some(
        machband::machband(&scene, RefMethod::Same(method))
            .value
            .max,
    );
    r.reason = c.failure();
    if r.reason.is_none() {
        r.status = Status::Ok;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p99_is_the_nearest_rank() {
        assert_eq!(p99(&[]), 0, "no pixels");
        assert_eq!(p99(&[(0, 98), (1, 1), (7, 1)]), 1, "rank 99 of 100");
        assert_eq!(p99(&[(0, 98), (7, 2)]), 7);
        assert_eq!(p99(&[(0, 990), (3, 10)]), 0, "rank 990 of 1000");
        assert_eq!(p99(&[(0, 989), (3, 11)]), 3);
    }
}
