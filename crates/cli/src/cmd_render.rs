//! `shadelsi render`: simulate a scene on the model and write the frame buffer as a PNG, grey
//! or (`--rgb`) through the materials' colour ramps (`shadelsi_lab::colour`).

use crate::cmd_scenes::load_counted;
use crate::common::{fmt_ns, write_atomic, write_png_gray, write_png_rgb, Common};
use crate::sim::{do_setup, simulate, simulate_plain};
use anyhow::{bail, Result};
use shadelsi_hw::pixels_per_clock;
use shadelsi_setup::SetupOptions;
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
        let (c, r, rgb) = shadelsi_lab::colour::simulate_rgb_with(&spec, scene, &s, |plane| {
            simulate(&spec, scene, &s, plane, None)
        })?;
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
        outln!("{}", crate::common::mode_line(&s.stats, &spec));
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
