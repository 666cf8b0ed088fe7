//! `shadelsi render`: simulate a scene on the model and write the frame buffer as a PNG.

use crate::common::{fmt_ns, write_atomic, write_png_gray, Common};
use crate::sim::{do_setup, simulate_plain};
use anyhow::{bail, Result};
use shadelsi_hw::pixels_per_clock;
use shadelsi_setup::SetupOptions;
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let spec = a.common.spec()?;
    let scene = a.common.scene()?;
    let method = a.common.method()?;
    let out = a.common.out_or(format!("{}.png", a.common.stem()));
    let t0 = Instant::now();
    let s = do_setup(
        &spec,
        &scene,
        method,
        SetupOptions {
            skip_triangles: true,
            ..Default::default()
        },
    )?;
    let t1 = Instant::now();
    let (chip, r) = simulate_plain(&spec, &scene, &s);
    let t2 = Instant::now();
    if r.status.errors != 0 {
        bail!("the chip raised {}", r.status.describe());
    }
    let (w, h) = (scene.width, scene.height);
    write_atomic(&out, |f| write_png_gray(f, w, h, chip.frame_buffer()))?;
    let c = r.counters;
    let sim_ns = c.clocks as f64 * f64::from(spec.clock.period_ns);
    if a.json {
        let v = serde_json::json!({
            "scene": scene.name, "method": method.name(), "image": out.display().to_string(),
            "counters": c, "pixels_per_clock": pixels_per_clock(&c),
            "simulated_ns": sim_ns, "setup_s": (t1 - t0).as_secs_f64(), "sim_s": (t2 - t1).as_secs_f64(),
            "setup": s.stats,
        });
        println!("{v}");
    } else {
        println!(
            "scene {} ({}x{}), method {}, spec {}",
            scene.name, w, h, method, spec.name
        );
        println!(
            "  triangles {:>10}   spans {:>10}   command words {:>10}",
            s.stats.triangles, s.stats.spans, s.stats.words
        );
        println!("{}", crate::common::range_line(&s.stats));
        println!(
            "  clocks    {:>10}   pixels {:>9}   pixels/clock {:>9.3}",
            c.clocks,
            c.pixels,
            pixels_per_clock(&c)
        );
        println!(
            "  written   {:>10}   depth-fail {:>5}   spans started {:>8}",
            c.pixels_written, c.depth_fail, c.spans
        );
        println!(
            "  busy      {:>10}   stall {:>10}   idle {:>10}   bus wait {:>8}",
            c.busy_clocks, c.stall_clocks, c.idle_clocks, c.bus_wait_clocks
        );
        println!(
            "  simulated time {} at {} ns/clock; wall time setup {:.3} s, model {:.3} s",
            fmt_ns(sim_ns),
            spec.clock.period_ns,
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64()
        );
        println!("wrote {}", out.display());
    }
    Ok(())
}
