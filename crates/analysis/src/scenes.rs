//! The per-scene tables of docs/results.md, computed through the libraries' public APIs: the
//! model against the float reference (`shadelsi_reference::compare`), the Mach bands
//! (`shadelsi_reference::machband`) and the chip's pixels per clock (`shadelsi_hw`), with the
//! model run and its written pixels from `shadelsi_lab`.

use rayon::prelude::*;
use shadelsi_hw::{pixels_per_clock, Counters};
use shadelsi_lab::model::ModelImage;
use shadelsi_reference::compare::ImageDiff;
use shadelsi_reference::machband::MachTable;
use shadelsi_reference::{render, RefImage, RefMethod};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::{Method, SetupStats};
use shadelsi_spec::Spec;

/// The built-in scenes, in their listed order.
pub fn builtin_scenes() -> Result<Vec<ScreenScene>, String> {
    shadelsi_scene::builtin_list()
        .into_iter()
        .map(|(n, _)| {
            shadelsi_scene::builtin(n).ok_or_else(|| format!("built-in scene {n} does not load"))
        })
        .collect()
}

/// The model's image against a reference image, over the pixels the run writes (from the
/// spans it was sent, as `shadelsi compare` counts them).
pub fn diff(run: &ModelImage, reference: &RefImage) -> ImageDiff {
    ImageDiff::between(&run.pixels, &run.covered, reference)
}

/// Set the scene up for `method` and run the model on it, untraced (`shadelsi_lab`'s run).
pub fn run_model(spec: &Spec, scene: &ScreenScene, method: Method) -> Result<ModelImage, String> {
    shadelsi_lab::model::run_model(spec, scene, method).map_err(|e| e.to_string())
}

/// One cell of the compare tables and the throughput table.
pub struct Cell {
    pub scene: String,
    pub method: Method,
    pub same: ImageDiff,
    pub phong: ImageDiff,
    pub ok: bool,
    pub counters: Counters,
    pub avg_span: f64,
    pub table_words: u64,
    pub modes: Vec<String>,
}

/// Every scene with every chip method: the model against the same method in f64 and against
/// exact Phong, and its clocks.
pub fn cells(spec: &Spec, scenes: &[ScreenScene]) -> Result<Vec<Cell>, String> {
    let jobs: Vec<(&ScreenScene, Method)> = scenes
        .iter()
        .flat_map(|s| Method::ALL.into_iter().map(move |m| (s, m)))
        .collect();
    jobs.par_iter()
        .map(|&(scene, m)| {
            let run = run_model(spec, scene, m)?;
            let same = diff(&run, &render(scene, RefMethod::Same(m), spec));
            let phong = diff(&run, &render(scene, RefMethod::Phong, spec));
            let st = &run.setup;
            // kai-adaptive mixes modes per triangle (its corpus table counts them).
            let modes = if matches!(m, Method::KaiAdaptive(_)) {
                vec!["mixed".to_string()]
            } else {
                scene
                    .materials
                    .iter()
                    .filter_map(|mat| {
                        shadelsi_setup::choose_mode(&spec.modes(), m, mat).map(|x| x.name.clone())
                    })
                    .collect()
            };
            Ok(Cell {
                scene: scene.name.clone(),
                method: m,
                ok: run.status.errors == 0 && !run.truncated,
                counters: run.counters,
                avg_span: if st.spans > 0 {
                    st.pixels as f64 / st.spans as f64
                } else {
                    0.0
                },
                table_words: st.table_words as u64,
                modes,
                same,
                phong,
            })
        })
        .collect()
}

fn rows<'a>(
    cells: &'a [Cell],
    scenes: &'a [ScreenScene],
) -> impl Iterator<Item = (&'a ScreenScene, Vec<&'a Cell>)> {
    scenes
        .iter()
        .map(move |s| (s, cells.iter().filter(|c| c.scene == s.name).collect()))
}

fn header(first: &str) -> String {
    let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    format!(
        "| {first} | {} |\n|---|{}\n",
        names.join(" | "),
        "---:|".repeat(names.len())
    )
}

/// Section 1: max / mean |error| (LSB) of the model against the same method in f64, and a
/// summary line (passes of the 1 LSB bound, coverage mismatches).
pub fn compare_same_markdown(cells: &[Cell], scenes: &[ScreenScene]) -> String {
    let mut s = header("scene");
    for (scene, cs) in rows(cells, scenes) {
        s += &format!("| {} |", scene.name);
        for c in cs {
            s += &format!(" {} / {:.4} |", c.same.max_abs, c.same.mean_abs);
        }
        s.push('\n');
    }
    let pass = cells
        .iter()
        .filter(|c| c.ok && c.same.within_1lsb())
        .count();
    let mism: u64 = cells
        .iter()
        .map(|c| c.same.coverage_mismatch + c.phong.coverage_mismatch)
        .sum();
    s += &format!(
        "\n{pass} of {} within 1 LSB with no coverage mismatch; coverage mismatches over all {} comparisons of sections 1 and 2: {mism}.\n",
        cells.len(),
        2 * cells.len()
    );
    s
}

/// Section 2: max / mean |error| (LSB) against exact Phong, and the share over 1 LSB.
pub fn compare_phong_markdown(cells: &[Cell], scenes: &[ScreenScene]) -> String {
    let mut s = header("scene");
    for (scene, cs) in rows(cells, scenes) {
        s += &format!("| {} |", scene.name);
        for c in cs {
            let pct = if c.phong.compared > 0 {
                100.0 * c.phong.over_1lsb as f64 / c.phong.compared as f64
            } else {
                0.0
            };
            s += &format!(
                " {} / {:.3} ({pct:.1}%) |",
                c.phong.max_abs, c.phong.mean_abs
            );
        }
        s.push('\n');
    }
    s
}

/// Pixels per clock: per scene and method the chip's mode(s), px/clock with the power-table
/// load counted and, in brackets where it differs, without it.
pub fn throughput_markdown(cells: &[Cell], scenes: &[ScreenScene]) -> String {
    let mut s = header("scene (avg span px)");
    for (scene, cs) in rows(cells, scenes) {
        let avg = cs.first().map_or(0.0, |c| c.avg_span);
        s += &format!("| {} ({avg:.1}) |", scene.name);
        for c in cs {
            let ppc = pixels_per_clock(&c.counters);
            let shading = c.counters.clocks.saturating_sub(c.table_words);
            let excl = if shading > 0 {
                c.counters.pixels as f64 / shading as f64
            } else {
                0.0
            };
            let mut modes = c.modes.clone();
            modes.dedup();
            s += &format!(" {} {ppc:.3}", modes.join("+"));
            if c.table_words > 0 {
                s += &format!(" ({excl:.3})");
            }
            s += " |";
        }
        s.push('\n');
    }
    s
}

/// Pixels per clock of one scene and method (for the throughput of big meshes).
pub fn throughput_of(
    spec: &Spec,
    scene: &ScreenScene,
    m: Method,
) -> Result<(f64, f64, Counters, SetupStats), String> {
    let run = run_model(spec, scene, m)?;
    let st = &run.setup;
    let avg = if st.spans > 0 {
        st.pixels as f64 / st.spans as f64
    } else {
        0.0
    };
    Ok((
        pixels_per_clock(&run.counters),
        avg,
        run.counters,
        run.setup,
    ))
}

/// A number of a Mach-band table: 0, two significant digits in scientific form below 1e-3,
/// else 4 significant digits (3 decimals below 10, 1 below 1000).
pub fn fmt_mach(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else if v.abs() < 10.0 {
        format!("{v:.3}")
    } else if v.abs() < 1000.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.0}")
    }
}

/// Section 3: one Mach-band table of a scene as Markdown, with its heading line.
pub fn machband_markdown(t: &MachTable) -> String {
    let first = t.rows.first();
    let mut s = format!(
        "**{}** ({} shared edges, {} scanline crossings)\n\n\
         | method | dI/dx jump mean | p95 | max | I jump mean | p95 | max |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
        t.scene,
        first.map_or(0, |r| r.shared_edges),
        first.map_or(0, |r| r.crossings)
    );
    for r in &t.rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            r.method.name(),
            fmt_mach(r.deriv.mean),
            fmt_mach(r.deriv.p95),
            fmt_mach(r.deriv.max),
            fmt_mach(r.value.mean),
            fmt_mach(r.value.p95),
            fmt_mach(r.value.max)
        );
    }
    s
}
