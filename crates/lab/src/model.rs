//! The model on a scene: set up, run to the end, and the pixels the run writes.

use crate::LabError;
use shadelsi_hw::{Chip, Counters, NoProbe, Status};
use shadelsi_raster::Coverage;
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{setup, Method, Setup, SetupOptions, SetupStats};
use shadelsi_spec::Spec;

/// The model's frame buffer after a run, and which pixels it wrote.
#[derive(Debug, Clone)]
pub struct ModelImage {
    pub pixels: Vec<u8>,
    /// The pixels some span of the run covers (see [`written_pixels`]).
    pub covered: Vec<bool>,
    /// The z-buffer as the run left it.
    pub zbuf: Vec<u32>,
    pub counters: Counters,
    pub status: Status,
    /// True when the run stopped before the chip drained.
    pub truncated: bool,
    /// The setup's totals, with the register-range contract's counts.
    pub setup: SetupStats,
}

/// The host setup of `scene` for the chip of `spec`, with a triangle record per triangle sent
/// (no per-span detail).
pub fn set_up(spec: &Spec, scene: &ScreenScene, method: Method) -> Result<Setup, LabError> {
    setup(spec, scene, method, SetupOptions::default()).map_err(|e| LabError::Setup {
        scene: scene.name.clone(),
        message: e.to_string(),
    })
}

/// The pixels the setup's spans cover: every pixel of every row of every triangle it sends,
/// by the fill rule the setup itself uses. The z-buffer starts at 0 and the depth test is
/// `key >= stored`, so the first span over a pixel always writes it: these are exactly the
/// pixels a run writes (when the chip raises no error).
pub fn written_pixels(scene: &ScreenScene, s: &Setup) -> Vec<bool> {
    let (w, h) = (scene.width, scene.height);
    let mut covered = vec![false; w as usize * h as usize];
    for t in &s.triangles {
        let mesh = &scene.meshes[t.mesh];
        let p = mesh.triangles[t.triangle].map(|i| mesh.positions[i as usize]);
        let Ok(cov) = Coverage::new(p.map(|v| [v[0], v[1]])) else {
            continue;
        };
        cov.for_each_span(w, h, |sp| {
            let row = sp.y as usize * w as usize;
            covered[row + sp.x0 as usize..=row + sp.x1 as usize].fill(true);
        });
    }
    covered
}

/// Set up `scene` for `method`, run the model on it until it drains, and report the frame
/// buffer with the pixels the run writes.
pub fn run_model(spec: &Spec, scene: &ScreenScene, method: Method) -> Result<ModelImage, LabError> {
    let s = set_up(spec, scene, method)?;
    let mut chip = Chip::new(spec, scene.width, scene.height);
    let r = shadelsi_hw::run(&mut chip, &s.words, &mut NoProbe, None);
    Ok(ModelImage {
        pixels: chip.frame_buffer().to_vec(),
        covered: written_pixels(scene, &s),
        zbuf: chip.z_buffer().to_vec(),
        counters: r.counters,
        status: r.status,
        truncated: r.truncated,
        setup: s.stats,
    })
}
