//! `shadelsi render`: simulate a scene on the model and write the frame buffer as a PNG, grey
//! or (`--rgb`) through the materials' colour ramps.

use crate::cmd_scenes::load_counted;
use crate::common::{fmt_ns, write_atomic, write_png_gray, write_png_rgb, Common};
use crate::sim::{do_setup, simulate, simulate_plain};
use anyhow::{anyhow, bail, Result};
use shadelsi_hw::{pixels_per_clock, Chip, Probe, RunResult};
use shadelsi_reference::{colourise, NO_MATERIAL};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{Setup, SetupOptions};
use shadelsi_spec::Spec;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Write RGB: the frame buffer through each material's colour ramp (grey where a
    /// material has none), the same look-up as `reference --rgb`.
    #[arg(long)]
    pub rgb: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Records the material of each pixel's last passing write, as a material plane beside the
/// frame buffer would. The writer's writes come one per pixel of the spans the setup sent, in
/// its order, so the count of writes so far says which triangle, and so which material, is
/// being drawn.
struct MaterialPlane {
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
    fn new(chip: &Chip, scene: &ScreenScene, s: &Setup) -> Result<MaterialPlane> {
        let find = |n: &str| {
            chip.signals()
                .iter()
                .position(|s| s.name == n)
                .ok_or_else(|| anyhow!("internal: the model has no signal {n}"))
        };
        let sig = [
            find("wr.valid")?,
            find("wr.pass")?,
            find("wr.x")?,
            find("wr.y")?,
        ];
        if s.triangles.len() != s.stats.triangles {
            bail!("internal: the setup kept no triangle records");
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

/// Run the chip with the material plane beside it; its RGB image through the ramps.
fn simulate_rgb(spec: &Spec, scene: &ScreenScene, s: &Setup) -> Result<(Chip, RunResult, Vec<u8>)> {
    let mut plane = MaterialPlane::new(&Chip::new(spec, 1, 1), scene, s)?;
    let (chip, r) = simulate(spec, scene, s, &mut plane, None);
    let expected = plane.ends.last().map_or(0, |e| e.0);
    if plane.writes != expected {
        bail!(
            "internal: the chip wrote {} pixels, the draw order has {expected}",
            plane.writes
        );
    }
    let ramps: Vec<_> = scene.materials.iter().map(|m| m.ramp.clone()).collect();
    let rgb = colourise(
        chip.frame_buffer(),
        &plane.plane,
        &ramps,
        spec.output.full_scale(),
    );
    Ok((chip, r, rgb))
}

pub fn run(a: Args) -> Result<()> {
    let spec = a.common.spec()?;
    let loaded = load_counted(&a.common)?;
    let scene = &loaded.scene;
    let method = a.common.method()?;
    let out = a.common.out_or(format!("{}.png", a.common.stem()));
    let t0 = Instant::now();
    let s = do_setup(
        &spec,
        scene,
        method,
        SetupOptions {
            // --rgb needs the records: which triangles were sent, in which order.
            skip_triangles: !a.rgb,
            ..Default::default()
        },
    )?;
    let t1 = Instant::now();
    let (chip, r, rgb) = if a.rgb {
        let (c, r, rgb) = simulate_rgb(&spec, scene, &s)?;
        (c, r, Some(rgb))
    } else {
        let (c, r) = simulate_plain(&spec, scene, &s);
        (c, r, None)
    };
    let t2 = Instant::now();
    if r.status.errors != 0 {
        bail!("the chip raised {}", r.status.describe());
    }
    let (w, h) = (scene.width, scene.height);
    match &rgb {
        Some(px) => write_atomic(&out, |f| write_png_rgb(f, w, h, px))?,
        None => write_atomic(&out, |f| write_png_gray(f, w, h, chip.frame_buffer()))?,
    }
    let c = r.counters;
    let sim_ns = c.clocks as f64 * f64::from(spec.clock.period_ns);
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "image": out.display().to_string(),
            "counters": c, "pixels_per_clock": pixels_per_clock(&c),
            "simulated_ns": sim_ns, "setup_s": (t1 - t0).as_secs_f64(), "sim_s": (t2 - t1).as_secs_f64(),
            "setup": s.stats, "scene_triangles": loaded.counts, "rgb": a.rgb,
        });
        outln!("{v}");
    } else {
        outln!(
            "scene {} ({}x{}), method {}, spec {}",
            scene.name,
            w,
            h,
            method,
            spec.name
        );
        outln!("  scene triangles {}", loaded.counts);
        outln!(
            "  triangles {:>10}   spans {:>10}   command words {:>10}",
            s.stats.triangles,
            s.stats.spans,
            s.stats.words
        );
        outln!("{}", crate::common::range_line(&s.stats));
        outln!(
            "  clocks    {:>10}   pixels {:>9}   pixels/clock {:>9.3}",
            c.clocks,
            c.pixels,
            pixels_per_clock(&c)
        );
        outln!(
            "  written   {:>10}   depth-fail {:>5}   spans started {:>8}",
            c.pixels_written,
            c.depth_fail,
            c.spans
        );
        outln!(
            "  busy      {:>10}   stall {:>10}   idle {:>10}   bus wait {:>8}",
            c.busy_clocks,
            c.stall_clocks,
            c.idle_clocks,
            c.bus_wait_clocks
        );
        outln!(
            "  simulated time {} at {} ns/clock; wall time setup {:.3} s, model {:.3} s",
            fmt_ns(sim_ns),
            spec.clock.period_ns,
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64()
        );
        outln!("wrote {}", out.display());
    }
    Ok(())
}
