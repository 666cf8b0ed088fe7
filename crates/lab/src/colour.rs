//! The model's frame in colour, as `shadelsi render --rgb` writes it: a material plane beside
//! the frame buffer, filled from the writer's writes, and the frame through each material's
//! colour ramp (the same look-up as the reference's colour image).

use shadelsi_hw::{Chip, Probe, RunResult};
use shadelsi_reference::{colourise, NO_MATERIAL};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Setup;
use shadelsi_spec::Spec;

/// Errors of a colour run: the setup or the run do not match what the plane needs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ColourError {
    /// The model lacks a writer signal the plane reads.
    #[error("internal: the model has no signal {0}")]
    NoSignal(String),
    /// The setup was made with `skip_triangles`: it says nothing of which triangles it sent.
    #[error("internal: the setup kept no triangle records")]
    NoTriangles,
    /// The chip wrote another number of pixels than the draw order has.
    #[error("internal: the chip wrote {written} pixels, the draw order has {expected}")]
    WriteCount { written: u64, expected: u64 },
}

/// Records the material of each pixel's last passing write, as a material plane beside the
/// frame buffer would. The writer's writes come one per pixel of the spans the setup sent, in
/// its order, so the count of writes so far says which triangle, and so which material, is
/// being drawn.
pub struct MaterialPlane {
    /// Indices of wr.valid, wr.pass, wr.x, wr.y in the snapshot.
    sig: [usize; 4],
    width: usize,
    /// (writes before which this material ends, material), in draw order.
    ends: Vec<(u64, u16)>,
    next: usize,
    writes: u64,
    plane: Vec<u16>,
}

impl MaterialPlane {
    /// `s` is a setup with its triangle records (not `skip_triangles`): the triangles it sent.
    pub fn new(chip: &Chip, scene: &ScreenScene, s: &Setup) -> Result<MaterialPlane, ColourError> {
        let find = |n: &str| {
            chip.signals()
                .iter()
                .position(|s| s.name == n)
                .ok_or_else(|| ColourError::NoSignal(n.to_string()))
        };
        let sig = [
            find("wr.valid")?,
            find("wr.pass")?,
            find("wr.x")?,
            find("wr.y")?,
        ];
        if s.triangles.len() != s.stats.triangles {
            return Err(ColourError::NoTriangles);
        }
        let mut ends: Vec<(u64, u16)> = Vec::new();
        let mut total = 0u64;
        for t in &s.triangles {
            let mesh = &scene.meshes[t.mesh];
            let v = mesh.triangles[t.triangle].map(|i| {
                let p = mesh.positions[i as usize];
                [p[0], p[1]]
            });
            if let Ok(cov) = shadelsi_raster::Coverage::new(v) {
                cov.for_each_span(scene.width, scene.height, |s| total += u64::from(s.len()));
            }
            let m = t.material.min(NO_MATERIAL as usize - 1) as u16;
            match ends.last_mut() {
                Some(last) if last.1 == m => last.0 = total,
                _ => ends.push((total, m)),
            }
        }
        Ok(MaterialPlane {
            sig,
            width: scene.width as usize,
            ends,
            next: 0,
            writes: 0,
            plane: vec![NO_MATERIAL; scene.width as usize * scene.height as usize],
        })
    }

    /// The writer's writes seen so far (passing or not).
    pub fn writes(&self) -> u64 {
        self.writes
    }

    /// The writes the draw order has: every pixel of every span the setup sent.
    pub fn expected_writes(&self) -> u64 {
        self.ends.last().map_or(0, |e| e.0)
    }

    /// Each pixel's material (row-major; [`NO_MATERIAL`] where nothing was written).
    pub fn plane(&self) -> &[u16] {
        &self.plane
    }
}

impl Probe for MaterialPlane {
    fn clock(&mut self, _clock: u64, v: &[u64]) {
        if v[self.sig[0]] == 0 {
            return;
        }
        while self.next < self.ends.len() && self.writes >= self.ends[self.next].0 {
            self.next += 1;
        }
        self.writes += 1;
        if v[self.sig[1]] != 0 {
            let i = v[self.sig[3]] as usize * self.width + v[self.sig[2]] as usize;
            if let (Some(p), Some(e)) = (self.plane.get_mut(i), self.ends.get(self.next)) {
                *p = e.1;
            }
        }
    }
}

/// Run the chip over the setup's words with the material plane beside it: the chip, the run,
/// and its RGB image through the materials' ramps (grey where a material has none). `s` must
/// keep its triangle records.
pub fn simulate_rgb(
    spec: &Spec,
    scene: &ScreenScene,
    s: &Setup,
) -> Result<(Chip, RunResult, Vec<u8>), ColourError> {
    simulate_rgb_with(spec, scene, s, |plane| {
        let mut chip = Chip::new(spec, scene.width, scene.height);
        let r = shadelsi_hw::run(&mut chip, &s.words, plane, None);
        (chip, r)
    })
}

/// [`simulate_rgb`], with the run made by `run` (a chip over the scene's frame, run over the
/// setup's words with the plane as its probe: the CLI's run, which draws a progress bar). The
/// run must write exactly the draw order's pixels.
pub fn simulate_rgb_with(
    spec: &Spec,
    scene: &ScreenScene,
    s: &Setup,
    run: impl FnOnce(&mut MaterialPlane) -> (Chip, RunResult),
) -> Result<(Chip, RunResult, Vec<u8>), ColourError> {
    let mut plane = MaterialPlane::new(&Chip::new(spec, 1, 1), scene, s)?;
    let (chip, r) = run(&mut plane);
    if plane.writes() != plane.expected_writes() {
        return Err(ColourError::WriteCount {
            written: plane.writes(),
            expected: plane.expected_writes(),
        });
    }
    let ramps: Vec<_> = scene.materials.iter().map(|m| m.ramp.clone()).collect();
    let rgb = colourise(
        chip.frame_buffer(),
        plane.plane(),
        &ramps,
        spec.output.full_scale(),
    );
    Ok((chip, r, rgb))
}
