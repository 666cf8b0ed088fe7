//! `shadelsi sweep`: vary the fraction bits of one register group and measure what they buy.
//! The spec edit is [`shadelsi_spec::edit::with_frac`], the experiment
//! [`shadelsi_lab::sweep::sweep`] (its doc says what is measured), the plot
//! [`shadelsi_lab::plot::plot`]; this parses, writes the plot and prints the table.

use crate::common::{
    load_scene, load_spec, parse_method, progress, write_atomic, write_png_rgb, SceneLimits,
};
use anyhow::{anyhow, bail, Result};
use shadelsi_lab::plot::{plot, PLOT_H, PLOT_W};
use shadelsi_lab::sweep::{lengths, sweep, Row, SweepSpec};
use shadelsi_scene::ScreenScene;
use shadelsi_spec::edit::Group;
use std::path::PathBuf;

#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupArg {
    /// channels.d (diffuse channel: f, D1, D2, D3).
    D,
    /// channels.s (specular-argument channel).
    S,
    /// depth (z and dz; depth.zbuf_bits is unchanged).
    Depth,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene resource limits.
    #[command(flatten)]
    pub limits: SceneLimits,
    /// Register group whose fraction bits are swept.
    #[arg(long, value_enum)]
    pub group: GroupArg,
    /// Fraction-bit counts `A..B` (inclusive) or a single count.
    #[arg(long, value_name = "A..B")]
    pub bits: String,
    /// Method whose chip mode is exercised.
    #[arg(long, default_value = "kai-cubic")]
    pub mode_method: String,
    /// Comma-separated regression scenes (built-in names or files); default: every built-in
    /// scene.
    #[arg(long)]
    pub scenes: Option<String>,
    /// Base hardware specification (default: the built-in one).
    #[arg(long)]
    pub spec: Option<PathBuf>,
    /// The plot (PNG); default `sweep-<group>.png`.
    #[arg(long, value_name = "plot.png")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn parse_bits(s: &str) -> Result<Vec<u32>> {
    let bad = || anyhow!("--bits: expected A..B or a single number, got `{s}`");
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (a.trim(), b.trim().trim_start_matches('=')),
        None => (s.trim(), s.trim()),
    };
    let a: u32 = a.parse().map_err(|_| bad())?;
    let b: u32 = b.parse().map_err(|_| bad())?;
    if a > b {
        bail!("--bits: the range {a}..{b} is empty");
    }
    if b > 64 {
        bail!("--bits: at most 64 fraction bits, got {b}");
    }
    Ok((a..=b).collect())
}

pub fn run(a: Args) -> Result<()> {
    let group = match a.group {
        GroupArg::D => Group::D,
        GroupArg::S => Group::S,
        GroupArg::Depth => Group::Depth,
    };
    let bits = parse_bits(&a.bits)?;
    let method = parse_method("--mode-method", &a.mode_method)?;
    let base = load_spec(a.spec.as_deref())?;
    let names: Vec<String> = match &a.scenes {
        Some(s) => s
            .split(',')
            .map(|x| x.trim().to_string())
            .filter(|x| !x.is_empty())
            .collect(),
        None => shadelsi_scene::builtin_list()
            .into_iter()
            .map(|(n, _)| n.to_string())
            .collect(),
    };
    if names.is_empty() {
        bail!("--scenes: no scene given");
    }
    let scenes: Vec<ScreenScene> = names
        .iter()
        .map(|n| load_scene(n, &base, &a.limits))
        .collect::<Result<_>>()?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("sweep-{}.png", group.field().replace('.', "-"))));
    let pb = progress(bits.len() as u64, "sweeping");
    let w = SweepSpec {
        base: &base,
        group,
        bits: &bits,
        method,
        scenes: &scenes,
    };
    let rows = sweep(&w, &|| pb.inc(1)).map_err(|e| anyhow!("{e}"))?;
    pb.finish_and_clear();
    let png = plot(&rows).map_err(|e| anyhow!("{e}"))?;
    write_atomic(&out, |f| write_png_rgb(f, PLOT_W, PLOT_H, &png))?;
    if a.json {
        let v = serde_json::json!({
            "group": group.field(), "method": method.name(), "scenes": names,
            "base_spec": base.name, "width_rule": "width = max(old width, int bits + frac + sign); loads keep the low bits they drop",
            "lengths": lengths(&base), "rows": rows, "plot": out.display().to_string(),
        });
        outln!("{v}");
    } else {
        print_table(&rows, group, &base, method, &names);
        outln!("wrote {}", out.display());
    }
    Ok(())
}

fn print_table(
    rows: &[Row],
    group: Group,
    base: &shadelsi_spec::Spec,
    method: shadelsi_setup::Method,
    names: &[String],
) {
    let lengths = lengths(base);
    let (shortest, longest) = (lengths[0], lengths[lengths.len() - 1]);
    outln!(
        "sweep of {}.frac (shipped: {}), mode of {}, scenes {}",
        group.field(),
        group.format(base).frac,
        method,
        names.join(",")
    );
    outln!("  width = max(shipped width, integer bits + frac + sign), loads keep the low bits they drop;");
    outln!("  errors in LSB vs the same method in f64");
    outln!(
        "  {:>4} {:>5} {:>12} {:>14} {:>16}  {}",
        "frac",
        "width",
        "loads",
        "max error",
        "break span (px)",
        if group == Group::Depth {
            format!("per-length max z-buffer error in steps ({shortest}..{longest})")
        } else {
            format!("per-length max error ({shortest}..{longest})")
        }
    );
    let join = |v: &mut dyn Iterator<Item = u32>, sep: &str| {
        v.map(|l| l.to_string()).collect::<Vec<_>>().join(sep)
    };
    for r in rows {
        match &r.invalid {
            Some(e) => outln!("  {:>4} {:>5} invalid spec: {e}", r.frac, "-"),
            None => outln!(
                "  {:>4} {:>5} {:>12} {:>14} {:>16}  {}",
                r.frac,
                r.width.unwrap_or(0),
                join(&mut r.loads.iter().copied(), ","),
                r.max_abs.unwrap_or(0),
                r.break_len
                    .map_or(format!("none <= {longest}"), |l| l.to_string()),
                join(&mut r.spans.iter().map(|(_, e)| *e), " ")
            ),
        }
    }
}
