//! The claims ledger of docs/paper.md (one row per claim of the paper, with the figure that
//! measures it and a verdict), and the smaller tables it draws on: the bus-bound stress
//! meshes, the one- against two-dimensional Mach bands, and the bench figures.

use crate::curve::{curve_table, fmt_lsb, CurveMethod, CurveTable, Span, LSB};
use crate::report::{Ctx, CURVE_ANGLES};
use crate::scanline::{line_table, LineMethod, Scanline};
use crate::scenes;
use shadelsi_hw::pixels_per_clock;
use shadelsi_reference::machband::MachTable;
use shadelsi_reference::RefMethod;
use shadelsi_scene::math::{add, length, scale, sub};
use shadelsi_scene::ScreenScene;
use shadelsi_setup::Method;
use shadelsi_spec::Spec;

/// Pixels per clock of a synthetic stress mesh (`shadelsi_scene::stress_scene`).
#[derive(Debug, Clone, PartialEq)]
pub struct StressRow {
    pub triangles: usize,
    pub method: Method,
    pub avg_span: f64,
    pub words: usize,
    pub pixels: u64,
    pub clocks: u64,
    pub ppc: f64,
}

/// One scene and method's throughput row (`triangles`: those the setup drew).
fn throughput_row(spec: &Spec, scene: &ScreenScene, m: Method) -> Result<StressRow, String> {
    let (ppc, avg, counters, setup) = scenes::throughput_of(spec, scene, m)?;
    Ok(StressRow {
        triangles: setup.triangles,
        method: m,
        avg_span: avg,
        words: setup.words,
        pixels: counters.pixels,
        clocks: counters.clocks,
        ppc,
    })
}

/// The stress meshes of `shadelsi bench` (2,000 and 100,000 triangles in its frame) with
/// Gouraud and the cubic.
pub fn stress_rows(spec: &Spec) -> Result<Vec<StressRow>, String> {
    let mut v = Vec::new();
    for n in [2_000, 100_000] {
        let scene = shadelsi_lab::bench::stress_scene(n);
        for m in [Method::Gouraud, Method::KaiCubic] {
            v.push(StressRow {
                triangles: n,
                ..throughput_row(spec, &scene, m)?
            });
        }
    }
    Ok(v)
}

/// The scene files under `dir`, sorted by name and loaded; none when `dir` does not exist.
fn corpus_scenes(dir: &std::path::Path) -> Result<Vec<shadelsi_scene::ScreenScene>, String> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<std::path::PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| shadelsi_scene::load(f).map_err(|e| e.to_string()))
        .collect()
}

/// The scene files under `dir` framed at 1920x1080 (the corpus's full-HD frames), sorted by
/// name; none when `dir` does not exist.
pub fn corpus_full_hd(dir: &std::path::Path) -> Result<Vec<shadelsi_scene::ScreenScene>, String> {
    let [w, h] = shadelsi_lab::bench::STRESS_SIZE;
    Ok(corpus_scenes(dir)?
        .into_iter()
        .filter(|s| (s.width, s.height) == (w, h))
        .collect())
}

/// Pixels per clock of the scene files under `dir` (sorted by name) with Gouraud and the
/// cubic; an empty list when the directory does not exist.
pub fn corpus_rows(spec: &Spec, dir: &std::path::Path) -> Result<Vec<(String, StressRow)>, String> {
    let mut v = Vec::new();
    for scene in corpus_scenes(dir)? {
        for m in [
            Method::Gouraud,
            Method::KaiCubic,
            Method::KaiAdaptive(shadelsi_setup::adaptive::DEFAULT_BOUND),
        ] {
            v.push((
                format!("{} ({}x{})", scene.name, scene.width, scene.height),
                throughput_row(spec, &scene, m)?,
            ));
        }
    }
    Ok(v)
}

/// The second spec (a faster front end), relative to the repository root.
pub const SECOND_SPEC: &str = "hw-spec/shadelsi-2.json";

/// One scene and method on each of several specs.
pub type SpecRows = Vec<(String, Method, Vec<StressRow>)>;

/// The scene files under `dir` (sorted by name) with Gouraud, the quadratic, the cubic and
/// kai-adaptive (its default bound), on each of `specs`; an empty list when the directory does not exist.
pub fn corpus_spec_rows(specs: &[Spec], dir: &std::path::Path) -> Result<SpecRows, String> {
    let mut v = Vec::new();
    for scene in corpus_scenes(dir)? {
        for m in [
            Method::Gouraud,
            Method::KaiQuad,
            Method::KaiCubic,
            Method::KaiAdaptive(shadelsi_setup::adaptive::DEFAULT_BOUND),
        ] {
            let rows = specs
                .iter()
                .map(|s| throughput_row(s, &scene, m))
                .collect::<Result<_, _>>()?;
            let name = format!("{} ({}x{})", scene.name, scene.width, scene.height);
            v.push((name, m, rows));
        }
    }
    Ok(v)
}

/// A table of [`corpus_spec_rows`]: words and pixels per clock on each spec, by name.
pub fn corpus_spec_markdown(specs: &[Spec], rows: &SpecRows, dir: &str) -> String {
    if rows.is_empty() {
        return format!("No scene files (`*.json`) under `{dir}` at this commit.\n");
    }
    let mut s = String::from("| scene | method |");
    for sp in specs {
        s += &format!(" {0}: words | {0}: clocks | {0}: pixels/clock |", sp.name);
    }
    s += "\n|---|---|";
    s += &"---:|---:|---:|".repeat(specs.len());
    s += "\n";
    for (name, m, r) in rows {
        s += &format!("| {name} | {} |", m.name());
        for r in r {
            s += &format!(" {} | {} | {:.3} |", r.words, r.clocks, r.ppc);
        }
        s += "\n";
    }
    s
}

pub fn corpus_markdown(rows: &[(String, StressRow)], dir: &str) -> String {
    if rows.is_empty() {
        return format!("No scene files (`*.json`) under `{dir}` at this commit.\n");
    }
    let mut s = String::from(
        "| scene | triangles drawn | method | avg span (px) | command words | pixels | clocks | pixels/clock |\n\
         |---|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for (name, r) in rows {
        s += &format!(
            "| {name} | {} | {} | {:.1} | {} | {} | {} | {:.3} |\n",
            r.triangles,
            r.method.name(),
            r.avg_span,
            r.words,
            r.pixels,
            r.clocks,
            r.ppc
        );
    }
    s
}

pub fn stress_markdown(rows: &[StressRow]) -> String {
    let [w, h] = shadelsi_lab::bench::STRESS_SIZE;
    let mut s = format!(
        "| stress mesh ({w}x{h}) | method | avg span (px) | command words | pixels | clocks | pixels/clock |\n\
         |---|---|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        s += &format!(
            "| {} triangles | {} | {:.1} | {} | {} | {} | {:.3} |\n",
            r.triangles,
            r.method.name(),
            r.avg_span,
            r.words,
            r.pixels,
            r.clocks,
            r.ppc
        );
    }
    s
}

fn row(t: &MachTable, m: RefMethod) -> Option<&shadelsi_reference::machband::MachStats> {
    t.rows.iter().find(|r| r.method == m)
}

/// The 2-D counterpart of the scanline table: per scene with shared edges, the dI/dx jump at
/// scanline crossings (mean / max, LSB per pixel) of exact Phong, the cubic and kai-smooth.
pub fn two_d_markdown(tables: &[MachTable]) -> String {
    let ms = [
        RefMethod::Phong,
        RefMethod::Same(Method::KaiCubic),
        RefMethod::Same(Method::KaiSmooth),
    ];
    let mut s = String::from(
        "| scene (crossings) | phong mean / max | kai-cubic mean / max | kai-smooth mean / max |\n|---|---:|---:|---:|\n",
    );
    for t in tables
        .iter()
        .filter(|t| t.rows.first().is_some_and(|r| r.crossings > 0))
    {
        s += &format!("| {} ({}) |", t.scene, t.rows[0].crossings);
        for m in ms {
            if let Some(r) = row(t, m) {
                s += &format!(
                    " {} / {} |",
                    scenes::fmt_mach(r.deriv.mean),
                    scenes::fmt_mach(r.deriv.max)
                );
            }
        }
        s.push('\n');
    }
    s
}

/// Whole-frame traces of the scene files under `dir` (sorted by name), three timed runs each;
/// none when the directory does not exist.
pub fn frame_trace_rows(
    spec: &Spec,
    dir: &std::path::Path,
) -> Result<Vec<shadelsi_lab::bench::FrameTraces>, String> {
    corpus_scenes(dir)?
        .iter()
        .map(|scene| {
            shadelsi_lab::bench::frame_trace_figures(spec, scene, 3).map_err(|e| e.to_string())
        })
        .collect()
}

/// The whole-frame trace table: per scene, each format's size and rate against the untraced
/// model's.
pub fn frame_trace_markdown(rows: &[shadelsi_lab::bench::FrameTraces], dir: &str) -> String {
    let mut s = format!(
        "Whole frames of the scene files in `{dir}` (kai-cubic, all signals), each traced to a \
         new file three times (`shadelsi_lab::bench::frame_trace_figures`; the medians, the \
         chip's construction and the file's writing included; timing: this block is not checked \
         against a fresh run).\n\n\
         | scene | clocks | untraced | CSV | VCD | FST |\n| --- | ---: | ---: | ---: | ---: | ---: |\n"
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {:.1} M clocks/s |",
            r.scene,
            r.clocks,
            r.untraced_clocks_per_s / 1e6
        );
        for t in &r.traces {
            s += &format!(
                " {:.1} MB, {:.2} M clocks/s ({:.1}x) |",
                t.bytes as f64 / 1e6,
                t.clocks_per_s / 1e6,
                t.slowdown
            );
        }
        s += "\n";
    }
    s
}

/// The bench figures: `full` from `shadelsi bench --json --no-scenes`, `model` from
/// `shadelsi bench --json --model-only --triangles 2000`.
pub fn bench_markdown(
    full: &serde_json::Value,
    model: &serde_json::Value,
    full_cmd: &str,
    model_cmd: &str,
) -> String {
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let met = |ok: bool| if ok { "met" } else { "not met" };
    let mut s = format!(
        "`shadelsi {model_cmd}` and `shadelsi {full_cmd}`, medians of their runs, in one invocation \
         each (timing: this block is not checked against a fresh run).\n\n\
         | figure | value | target |\n| --- | --- | --- |\n"
    );
    let setup = f(full, "setup_seconds");
    let [w, h] = shadelsi_lab::bench::STRESS_SIZE;
    s += &format!(
        "| setup, {}-triangle stress mesh at {w}x{h}, kai-cubic | {:.3} s ({:.0} triangles/s) | < 1 s: {} |\n",
        f(full, "stress_triangles"),
        setup,
        f(full, "setup_triangles_per_s"),
        met(setup < 1.0)
    );
    let m = f(model, "model_clocks_per_s");
    s += &format!(
        "| model, no probe, {}-triangle mesh ({} clocks, {} build) | {:.1} M clocks/s | 100 M: {} |\n",
        f(model, "stress_triangles"),
        f(model, "model_clocks"),
        model["model_build"].as_str().unwrap_or("?"),
        m / 1e6,
        met(m >= 1e8)
    );
    let ms = f(full, "model_clocks_per_s");
    s += &format!(
        "| model, no probe, {}-triangle stress mesh (bus-bound) | {:.1} M clocks/s | 100 M: {} |\n",
        f(full, "stress_triangles"),
        ms / 1e6,
        met(ms >= 1e8)
    );
    let selected = format!(
        "`{}` only",
        full["vcd_selected_signals"].as_str().unwrap_or("?")
    );
    for (k, what, signals) in [
        ("csv", "CSV trace", "all signals"),
        ("vcd", "VCD", "all signals"),
        ("fst", "FST", "all signals"),
        ("vcd_selected", "VCD", selected.as_str()),
    ] {
        let r = f(full, &format!("{k}_slowdown"));
        let cps = f(
            full,
            &format!("{k}_clocks_per_s").replace("csv_", "csv_trace_"),
        );
        s += &format!(
            "| {what} to a file, {signals}, first {} clocks | {:.1}x the untraced rate ({:.2} M clocks/s) | <= 10x: {}; >= 10 M clocks/s: {} |\n",
            f(full, "trace_window_clocks"),
            r,
            cps / 1e6,
            met(r <= 10.0),
            met(cps >= 1e7)
        );
    }
    s += &format!(
        "| reference renderer, exact Phong | {:.1} M pixels/s | |\n",
        f(full, "reference_pixels_per_s") / 1e6
    );
    s
}

fn verdict_row(claim: &str, command: &str, measured: String, verdict: &str, why: &str) -> String {
    format!("| {claim} | `{command}` | {measured} | {verdict} | {why} |\n")
}

fn agrees(ok: bool) -> &'static str {
    if ok {
        "agrees"
    } else {
        "disagrees"
    }
}

/// The ledger: one row per claim of the paper, measured by the code of this commit.
pub fn ledger_markdown(c: &mut Ctx) -> Result<String, String> {
    let mut s = String::from(
        "| claim (seed) | command | measured | verdict | why |\n|---|---|---|---|---|\n",
    );
    s += &verdict_row(
        "Eq. 1: Phong's lighting model, ambient plus diffuse plus specular",
        "shadelsi reference --method phong",
        "the reference renders method.md section 1's form; the printed form has two terms for three coefficients".into(),
        "agrees in part",
        "the model it names is Phong's; the printed equation is garbled (ambient times n.T, no separate diffuse term)",
    );
    s += &curve_rows();
    s += &scanline_rows(c)?;
    s += &scene_rows(c)?;
    Ok(s)
}

fn curve_rows() -> String {
    let t = curve_table(&CURVE_ANGLES);
    let at = |a: f64| CURVE_ANGLES.iter().position(|&x| x == a).unwrap_or(0);
    let i30 = at(30.0);
    let [ty, q, cu] = [1, 2, 3];
    let s30 = Span::at_angle(30.0);
    let mut s = String::new();
    // Eq. 2 and 4: |n'|^2 = 1 - 2 A t(1-t) exactly.
    let ident = (0..=100)
        .map(|k| {
            let tt = f64::from(k) / 100.0;
            let l = length(s30.linear(tt));
            (l * l - (1.0 - 2.0 * (1.0 - s30.c) * tt * (1.0 - tt))).abs()
        })
        .fold(0.0, f64::max);
    s += &verdict_row(
        "Eq. 2, 4: Phong's normal is n'/\\|n'\\|, 1/\\|n'\\| = (1 - 2A t(1-t))^(-1/2)",
        "shadelsi curve",
        format!("identity off by {ident:.1e} at 30 deg"),
        agrees(ident < 1e-12),
        "the exact relation; the cubic is its first order in A",
    );
    // Eq. 3: the printed expansion (5 - c)/4 (n0(1-t) + n1 t) against the full second order.
    let eq3 = (0..=1000)
        .map(|k| {
            let tt = f64::from(k) / 1000.0;
            length(sub(
                scale(s30.linear(tt), (5.0 - s30.c) / 4.0),
                s30.phong(tt),
            ))
        })
        .fold(0.0, f64::max)
        * LSB;
    s += &verdict_row(
        "Eq. 3: Bishop's expansion about t = 1/2 is (5 - n0.n1)/4 (n0(1-t) + n1 t); its second-order term vanishes in one variable",
        "shadelsi curve --angles 30",
        format!(
            "printed form {} LSB off at 30 deg; the true second-order series {} LSB",
            fmt_lsb(eq3),
            fmt_lsb(t.value[ty][i30])
        ),
        "disagrees",
        "the series of n'/\\|n'\\| about t = 1/2 has the term -2A/(1+c) sqrt(2/(1+c)) (t-1/2)^2 (n0+n1)/2; the printed form is scaled Gouraud (first order in A, no s^2 term)",
    );
    let tay0 = s30.error_at(CurveMethod::Taylor, 0.0) * LSB;
    let tay_mid = s30.error_at(CurveMethod::Taylor, 0.5) * LSB;
    s += &verdict_row(
        "Sec. 2: Taylor is right at the centre, wrong at the vertices",
        "shadelsi curve --angles 30",
        format!(
            "30 deg: error {} LSB at t = 1/2, {} LSB at t = 0",
            fmt_lsb(tay_mid),
            fmt_lsb(tay0)
        ),
        agrees(tay_mid < 1e-9 && tay0 > 0.1),
        "the expansion's error is largest at the span's ends",
    );
    let exact_ends = t.end_derivative[cu].iter().all(|&e| e < 1e-9);
    let cubic_end_value = CURVE_ANGLES
        .iter()
        .map(|&a| {
            let sp = Span::at_angle(a);
            sp.error_at(CurveMethod::Cubic, 0.0)
                .max(sp.error_at(CurveMethod::Cubic, 1.0))
        })
        .fold(0.0, f64::max)
        * LSB;
    let worst_d = t.end_derivative[cu].iter().copied().fold(0.0, f64::max);
    s += &verdict_row(
        "Eq. 4 to 7: value and first derivative exact at t = 0, 1 for every A",
        "shadelsi curve",
        format!(
            "cubic at 10 to 90 deg: end value error {}, end d/dt error {} LSB (quadratic's d/dt {} LSB at 30 deg)",
            fmt_lsb(cubic_end_value),
            fmt_lsb(worst_d),
            fmt_lsb(t.end_derivative[q][i30])
        ),
        agrees(exact_ends && cubic_end_value < 1e-9),
        "3(nA - n0) = n1 - c n0 and 3(n1 - nB) = c n1 - n0 are Phong's end derivatives",
    );
    // Eq. 5 as printed: Bernstein weights without the 3s do not sum to 1.
    let printed_sum = 4.0 * 0.125;
    s += &verdict_row(
        "Eq. 5 as printed: weights (1-t)^3, (1-t)^2 t, (1-t) t^2, t^3",
        "shadelsi curve",
        format!("printed weights sum to {printed_sum} at t = 1/2; with the factors 3 the cubic is {} LSB off at 30 deg", fmt_lsb(t.value[cu][i30])),
        "disagrees as printed",
        "OCR or typesetting drops the 3s of B1, B2 (method.md section 4)",
    );
    s += &derivative_rows(&t, &s30);
    s
}

/// The rows of eq. 7, the cubic against Taylor, Figure 1 and eq. 8.
fn derivative_rows(t: &CurveTable, s30: &Span) -> String {
    let at = |a: f64| CURVE_ANGLES.iter().position(|&x| x == a).unwrap_or(0);
    let (i30, i90) = (at(30.0), at(90.0));
    let [g, ty, q, cu] = [0, 1, 2, 3];
    let mut s = String::new();
    let printed7 = length(sub(
        scale(sub(s30.cubic_points()[1], s30.cubic_points()[2]), 3.0),
        s30.phong_dt(0.0),
    )) * LSB;
    s += &verdict_row(
        "Eq. 7 as printed: dn/dt(0) = 3(nA - nB)",
        "shadelsi curve --angles 30",
        format!(
            "printed form {} LSB off at 30 deg; 3(nA - n0) {}",
            fmt_lsb(printed7),
            fmt_lsb(t.end_derivative[cu][i30])
        ),
        "disagrees as printed",
        "the derivative at t = 0 is 3(nA - n0)",
    );
    let cub_vs_tay = (0..CURVE_ANGLES.len()).all(|i| t.value[cu][i] < t.value[ty][i]);
    s += &verdict_row(
        "Sec. 1, 2: the cubic is simpler and more accurate than Bishop's Taylor (one dimension)",
        "shadelsi curve --json",
        format!(
            "30 deg: cubic {}, Taylor {}; 90 deg: {} vs {} LSB",
            fmt_lsb(t.value[cu][i30]),
            fmt_lsb(t.value[ty][i30]),
            fmt_lsb(t.value[cu][i90]),
            fmt_lsb(t.value[ty][i90])
        ),
        agrees(cub_vs_tay),
        "smaller at every angle of the table; in two dimensions see the scene rows below",
    );
    s += &verdict_row(
        "Fig. 1: the Bezier path follows Phong's arc, Gouraud's the chord",
        "shadelsi report --only figure1",
        format!(
            "90 deg (the figure): largest distance from the arc cubic {}, quadratic {}, Taylor {}, Gouraud {} LSB",
            fmt_lsb(t.value[cu][i90]),
            fmt_lsb(t.value[q][i90]),
            fmt_lsb(t.value[ty][i90]),
            fmt_lsb(t.value[g][i90])
        ),
        "agrees",
        "the cubic runs inside the arc near its middle (no square root: shorter than unit), touching it and its tangent at both ends",
    );
    // Eq. 8: nC minimises the squared end-derivative error.
    let cost = |p: [f64; 3]| {
        let d0 = sub(scale(sub(p, s30.n0), 2.0), s30.phong_dt(0.0));
        let d1 = sub(scale(sub(s30.n1, p), 2.0), s30.phong_dt(1.0));
        length(d0).powi(2) + length(d1).powi(2)
    };
    let nc = s30.quadratic_points()[1];
    let c0 = cost(nc);
    let worse = (0..3)
        .flat_map(|k| [-1.0, 1.0].map(move |sg| (k, sg)))
        .all(|(k, sg)| {
            let mut e = [0.0; 3];
            e[k] = 1e-3 * sg;
            cost(add(nc, e)) > c0
        });
    s += &verdict_row(
        "Eq. 8 (corrected): nC = (3 - c)(n0 + n1)/4 minimises the end-derivative error; the quadratic beats Taylor",
        "shadelsi curve",
        format!(
            "cost at nC {:.3e}, larger at all six 1e-3 steps: {worse}; 30 deg: quadratic {} vs Taylor {} LSB",
            c0,
            fmt_lsb(t.value[q][i30]),
            fmt_lsb(t.value[ty][i30])
        ),
        if worse && (0..CURVE_ANGLES.len()).all(|i| t.value[q][i] < t.value[ty][i]) { "agrees (corrected)" } else { "disagrees" },
        "the printed nC = (3 nB - n1)/4 is garbled; the least-squares point is (3(nA + nB) - (n0 + n1))/4",
    );
    s
}

fn scanline_rows(c: &mut Ctx) -> Result<String, String> {
    let sl = Scanline::example();
    let rows = line_table(&sl);
    let r = |m: LineMethod| rows.iter().find(|x| x.method == m).cloned();
    let (Some(ph), Some(cu), Some(fr)) = (
        r(LineMethod::Phong),
        r(LineMethod::Cubic),
        r(LineMethod::Free),
    ) else {
        return Err("scanline table incomplete".into());
    };
    // Eq. 9 as printed swaps the spans: (3/b)(n1 - n1B) - (3/a)(n1A - n1).
    let pts0 = sl.points(LineMethod::Cubic, 0);
    let pts1 = sl.points(LineMethod::Cubic, 1);
    let n1 = sl.n[1];
    let printed = sub(
        scale(sub(n1, pts0[2]), 3.0 / sl.b),
        scale(sub(pts1[1], n1), 3.0 / sl.a),
    );
    let mut s = verdict_row(
        "Eq. 9: the jump of dn/dx at P1",
        "shadelsi report --only scanline",
        format!(
            "measured \\|jump\\| {:.5}/px; corrected eq. 9 {:.5}; as printed {:.5}",
            cu.dn_jump,
            cu.eq9,
            length(printed)
        ),
        if (cu.dn_jump - cu.eq9).abs() < 1e-12 { "agrees (corrected)" } else { "disagrees" },
        "as printed a and b are swapped (and the whole sign reversed): each control point's offset belongs to its own span's length (method.md section 8)",
    );
    s += &verdict_row(
        "Sec. 3: Phong shading has Mach bands (its dI/dx jumps at P1)",
        "shadelsi report --only scanline",
        format!(
            "Phong's dI/dx jump {:.3} LSB/px; the cubic's {:.3}",
            ph.di_jump, cu.di_jump
        ),
        agrees(ph.di_jump.abs() > 1e-3 && (ph.di_jump - cu.di_jump).abs() < 1e-9),
        "the cubic has Phong's end derivatives, so exactly Phong's jump",
    );
    s += &verdict_row(
        "Fig. 3: free n1A, n1B in the tangent plane at n1 make the jump zero",
        "shadelsi report --only scanline",
        format!(
            "jump {:.1e} LSB/px (\\|dn/dx\\| {:.1e}); max \\|I - I_phong\\| {:.3} LSB, the cubic's {:.3}",
            fr.di_jump, fr.dn_jump, fr.max_err_vs_phong, cu.max_err_vs_phong
        ),
        agrees(fr.di_jump.abs() < 1e-9),
        "n1B = n1 - (a/3) tau, n1A = n1 + (b/3) tau with one tangent tau: C1 at P1 by construction, at a small cost in accuracy",
    );
    let mach = c.machband()?.to_vec();
    let means = |m: Method| -> (f64, f64) {
        let (mut a, mut b, mut n) = (0.0f64, 0.0f64, 0.0f64);
        for t in mach
            .iter()
            .filter(|t| t.rows.first().is_some_and(|r| r.crossings > 0))
        {
            if let (Some(x), Some(y)) = (
                row(t, RefMethod::Same(m)),
                row(t, RefMethod::Same(Method::KaiCubic)),
            ) {
                a += x.deriv.mean;
                b += y.deriv.mean;
                n += 1.0;
            }
        }
        (a / n.max(1.0), b / n.max(1.0))
    };
    let (smooth, cubic) = means(Method::KaiSmooth);
    s += &verdict_row(
        "Sec. 3, 5: generalised to polygons, the free control points remove the Mach bands Phong cannot",
        "shadelsi machband --scene S",
        format!("dI/dx jump at edge crossings, mean over scenes: kai-smooth {smooth:.3}, kai-cubic {cubic:.3} LSB/px"),
        if smooth < cubic { "agrees in part" } else { "disagrees" },
        "the seed stops at the scanline; the project's triangle extension is C1 at the vertices only, so jumps at crossings between vertices are reduced, not removed",
    );
    Ok(s)
}

fn scene_rows(c: &mut Ctx) -> Result<String, String> {
    let period_ns = f64::from(c.spec.clock.period_ns);
    let mhz = 1e3 / period_ns;
    let mach = c.machband()?.to_vec();
    let stress = c.stress()?;
    let (cells, scenes) = c.cells()?;
    let get = |scene: &str, m: Method| cells.iter().find(|x| x.scene == scene && x.method == m);
    let mut s = String::new();
    // Bishop's Mach bands against Gouraud's.
    let (mut worse, mut n, mut vmax) = (0, 0, 0.0f64);
    for t in mach
        .iter()
        .filter(|t| t.rows.first().is_some_and(|r| r.crossings > 0))
    {
        if let (Some(b), Some(g)) = (
            row(t, RefMethod::Same(Method::Bishop)),
            row(t, RefMethod::Same(Method::Gouraud)),
        ) {
            n += 1;
            if b.deriv.mean > g.deriv.mean {
                worse += 1;
            }
            vmax = vmax.max(b.value.max);
        }
    }
    s += &verdict_row(
        "Sec. 1, 2: Taylor gives worse Mach bands than Gouraud (whose intensity is continuous)",
        "shadelsi machband --scene S",
        format!("Bishop's intensity jumps across shared edges up to {vmax:.1} LSB (Gouraud's 0); its mean dI/dx jump is larger than Gouraud's on {worse} of {n} scenes"),
        "agrees in part",
        "Bishop's intensity is discontinuous across edges, which Gouraud's never is; its derivative jumps are smaller on most scenes",
    );
    // Cubic against Taylor on whole scenes (exact Phong).
    let (mut cw, mut nn) = (0, 0);
    for sc in scenes {
        if let (Some(k), Some(b)) = (
            get(&sc.name, Method::KaiCubic),
            get(&sc.name, Method::Bishop),
        ) {
            nn += 1;
            if k.phong.mean_abs < b.phong.mean_abs {
                cw += 1;
            }
        }
    }
    let m = get("matte", Method::KaiCubic).zip(get("matte", Method::Bishop));
    s += &verdict_row(
        "Sec. 1: the cubic is more accurate than Taylor (whole scenes against exact Phong)",
        "shadelsi compare --against phong --scene S --method M",
        format!(
            "kai-cubic's mean error below Bishop's on {cw} of {nn} scenes; diffuse-only matte: {}",
            m.map_or("n/a".into(), |(k, b)| format!("{:.3} vs {:.3} LSB", k.phong.mean_abs, b.phong.mean_abs))
        ),
        "agrees in part",
        "true for the diffuse term; a sharp highlight raises the cubic's short normal to the m-th power (docs/results.md section 5)",
    );
    let same_ok = cells
        .iter()
        .filter(|x| x.ok && x.same.within_1lsb())
        .count();
    s += &verdict_row(
        "Sec. 4: intensity is a polynomial in x, y that forward-difference hardware evaluates",
        "shadelsi compare --scene S --method M",
        format!(
            "{same_ok} of {} scene/method runs of the model within 1 LSB of the method in f64",
            cells.len()
        ),
        agrees(same_ok == cells.len()),
        "the chip's fixed-point forward differences reproduce the polynomials",
    );
    s += &verdict_row(
        "Sec. 2 end: polygons by a cubic Bezier surface over two affine parameters, bicubic in x, y",
        "shadelsi setup --scene triangle --method kai-cubic",
        "the setup's channel polynomials: total degree 3, degree 3 along a scanline".into(),
        "agrees in part",
        "the project uses the total-degree-3 Bezier triangle (method.md section 6): a tensor-product bicubic is degree 6 along a scanline, beyond three adders a channel",
    );
    // Four adders, one pixel a clock; the speed of the Gouraud LSIs.
    let ppc = |scene: &str, m: Method| get(scene, m).map_or(0.0, |x| pixels_per_clock(&x.counters));
    let lin = scenes
        .iter()
        .map(|sc| ppc(&sc.name, Method::Gouraud))
        .fold(f64::MAX, f64::min);
    let cubic1 = ppc("matte", Method::KaiCubic);
    let cubic2 = ppc("coarse", Method::KaiCubic);
    let bus = stress
        .iter()
        .find(|r| r.triangles == 100_000 && r.method == Method::KaiCubic);
    s += &verdict_row(
        "Sec. 4: four additions a pixel; four adders shade one pixel a clock",
        "shadelsi bench",
        format!(
            "cubic, diffuse only (cubic1, matte): {cubic1:.3} px/clock; cubic with specular (cubic2, coarse): {cubic2:.3}; Gouraud at least {lin:.3}; 100k-triangle stress mesh, kai-cubic: {}",
            bus.map_or("n/a".into(), |b| format!("{:.3} ({:.1} px spans)", b.ppc, b.avg_span))
        ),
        "agrees in part",
        "one cubic channel is three additions and runs at about a pixel a clock; diffuse plus specular is two cubic channels, six additions, so the four adders take two clocks a pixel; tiny triangles are bound by the command bus",
    );
    s += &verdict_row(
        "Sec. 4: the speed of the Gouraud LSIs of the day (Ohhashi et al., ISSCC 1988: 10 M pixels/s)",
        "shadelsi bench",
        format!(
            "pixels per clock of the built-in scenes at the hw-spec's {mhz:.0} MHz clock: Gouraud {:.1}, cubic1 {:.1}, cubic2 {:.1} M pixels/s",
            lin * mhz,
            cubic1 * mhz,
            cubic2 * mhz
        ),
        "agrees in part",
        "the diffuse cubic matches the Gouraud rate at the same clock; with a specular term it is half of it",
    );
    Ok(s)
}
