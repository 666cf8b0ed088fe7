//! The Pareto frontier of each scene: the measured points no other point of the same scene
//! beats on both pixels per clock (higher is better) and mean error against exact Phong
//! (lower is better); and the Markdown table of the frontier and of every point.

use crate::point::{Record, Status};
use shadelsi_reference::machband::fmt_num;

/// For each record, whether it is on its scene's frontier (only [`Status::Ok`] points are).
pub fn frontier(records: &[Record]) -> Vec<bool> {
    let obj = |r: &Record| Some((r.pixels_per_clock?, r.error_mean?)).filter(|_| r.is_ok());
    records
        .iter()
        .map(|a| {
            let Some((pa, ea)) = obj(a) else { return false };
            !records.iter().any(|b| {
                b.scene == a.scene
                    && obj(b).is_some_and(|(pb, eb)| pb >= pa && eb <= ea && (pb > pa || eb < ea))
            })
        })
        .collect()
}

/// The scenes of `records`, in order of first appearance.
pub fn scenes(records: &[Record]) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for r in records {
        if !v.contains(&r.scene) {
            v.push(r.scene.clone());
        }
    }
    v
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or_else(|| "-".into(), |x| x.to_string())
}

fn f3(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.3}"))
}

/// Mean errors with one digit more: two points a frontier tells apart must not print alike.
fn f4(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.4}"))
}

fn status(r: &Record) -> String {
    let s = match r.status {
        Status::Ok => "ok",
        Status::Invalid => "invalid",
        Status::Failed => "failed",
    };
    match &r.reason {
        Some(why) => format!("{s}: {}", why.replace('|', "\\|").replace('\n', " ")),
        None => s.into(),
    }
}

/// The table of the frontier per scene (by pixels per clock, highest first) and of every
/// point (in the records' order, `*` marking the frontier). `records` should be sorted
/// ([`crate::store::sort`]).
pub fn markdown(records: &[Record]) -> String {
    let on = frontier(records);
    let mut s = String::from(
        "Pareto frontier per scene (pixels per clock higher, mean error against exact Phong lower; errors in LSB):\n\n\
         | scene | spec | method | pixels/clock | max error | mean error | p99 error | edge jump (LSB) | cells | flip-flops |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for scene in scenes(records) {
        let mut f: Vec<&Record> = records
            .iter()
            .zip(&on)
            .filter(|(r, &o)| o && r.scene == scene)
            .map(|(r, _)| r)
            .collect();
        f.sort_by(|a, b| {
            b.pixels_per_clock
                .unwrap_or(0.0)
                .total_cmp(&a.pixels_per_clock.unwrap_or(0.0))
                .then(a.index.cmp(&b.index))
        });
        for r in f {
            s += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.scene,
                r.spec.id,
                r.method,
                f3(r.pixels_per_clock),
                opt(r.error_max),
                f4(r.error_mean),
                opt(r.error_p99),
                r.edge_jump.map_or_else(|| "-".into(), fmt_num),
                opt(r.cells),
                opt(r.flip_flops)
            );
        }
    }
    s += &format!(
        "\nAll {} points (`*`: on the frontier):\n\n\
         | # | spec | method | scene | pixels/clock | clocks | words | max | mean | p99 | edge jump | cells | flip-flops | status |\n\
         |---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
        records.len()
    );
    for (r, &o) in records.iter().zip(&on) {
        s += &format!(
            "| {}{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.index,
            if o { " *" } else { "" },
            r.spec.id,
            r.method,
            r.scene,
            f3(r.pixels_per_clock),
            opt(r.clocks),
            opt(r.words),
            opt(r.error_max),
            f4(r.error_mean),
            opt(r.error_p99),
            r.edge_jump.map_or_else(|| "-".into(), fmt_num),
            opt(r.cells),
            opt(r.flip_flops),
            status(r)
        );
    }
    s
}
