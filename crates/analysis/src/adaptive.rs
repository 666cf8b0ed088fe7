//! kai-adaptive against kai-cubic on the corpus at 1920x1080 (docs/results.md, block
//! `adaptive-corpus`): pixels per
//! clock, command words, the error against exact Phong, the largest value jump across a shared
//! edge (`machband`) and the triangles per mode.

use shadelsi_lab::compare::{compare, Against};
use shadelsi_reference::machband::machband;
use shadelsi_reference::RefMethod;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::adaptive::DEFAULT_BOUND;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;

/// One scene and method.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveRow {
    pub scene: String,
    pub method: Method,
    pub ppc: f64,
    pub words: usize,
    pub clocks: u64,
    pub phong_max: u32,
    pub phong_mean: f64,
    /// Largest value jump across a shared edge, LSB.
    pub jump_max: f64,
    /// `mode n, ...`.
    pub modes: String,
}

/// The methods compared: kai-cubic and kai-adaptive with its default bound.
pub const METHODS: [Method; 2] = [Method::KaiCubic, Method::KaiAdaptive(DEFAULT_BOUND)];

/// The row of `method` on `scene`.
pub fn row(spec: &Spec, scene: &ScreenScene, method: Method) -> Result<AdaptiveRow, String> {
    let c = compare(spec, scene, method, Against::Phong).map_err(|e| e.to_string())?;
    let m = machband(scene, RefMethod::Same(method));
    Ok(AdaptiveRow {
        scene: scene.name.clone(),
        method,
        ppc: shadelsi_hw::pixels_per_clock(&c.model.counters),
        words: c.model.setup.words,
        clocks: c.model.counters.clocks,
        phong_max: c.diff.max_abs,
        phong_mean: c.diff.mean_abs,
        jump_max: m.value.max,
        modes: c.model.setup.per_mode_line(spec),
    })
}

/// The rows of every 1920x1080 scene file under `dir` (sorted by name), both methods each.
pub fn corpus_rows(spec: &Spec, dir: &std::path::Path) -> Result<Vec<AdaptiveRow>, String> {
    let mut v = Vec::new();
    for scene in crate::ledger::corpus_full_hd(dir)? {
        for m in METHODS {
            v.push(row(spec, &scene, m)?);
        }
    }
    Ok(v)
}

pub fn markdown(rows: &[AdaptiveRow]) -> String {
    if rows.is_empty() {
        return "No 1920x1080 scene files at this commit.\n".into();
    }
    let mut s = String::from(
        "| scene | method | pixels/clock | command words | clocks | Phong max (LSB) | Phong mean (LSB) | edge value jump max (LSB) | triangles per mode |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {:.3} | {} | {} | {} | {:.4} | {:.3} | {} |\n",
            r.scene,
            r.method.name(),
            r.ppc,
            r.words,
            r.clocks,
            r.phong_max,
            r.phong_mean,
            r.jump_max,
            r.modes
        );
    }
    s
}
