//! `shadelsi vcd`: run the model on a scene and write a waveform for GTKWave or Surfer, as a
//! value change dump (VCD) or as FST (`--format fst` or an `.fst` output: the same signals,
//! scopes and times, compressed, about a tenth of the size). The same run and checks as
//! `shadelsi trace` ([`write_trace`]). FST is a format of this command rather than a command
//! of its own because it is the same waveform: one set of flags, chosen like `trace` chooses
//! CSV or JSON Lines. With `--gtkw` a GTKWave save file is written beside the waveform.

use crate::cmd_trace::{write_trace, Output, WindowArgs};
use crate::common::Common;
use anyhow::{bail, Result};
use shadelsi_trace::Format;
use std::path::Path;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Waveform format: vcd or fst (default: from the --out extension, .vcd or .fst; else vcd; a
    /// .vcd or .fst --out must agree with it).
    #[arg(long, value_name = "vcd|fst")]
    pub format: Option<String>,
    /// Also write a GTKWave save file beside the waveform (its name with the extension .gtkw,
    /// so x.vcd and x.fst share x.gtkw): the signals grouped by the chip's blocks, each in a
    /// fitting radix, the first span's clocks in view.
    #[arg(long)]
    pub gtkw: bool,
    #[command(flatten)]
    pub window: WindowArgs,
}

/// The waveform format named by `--format`, else by the extension of `out`.
fn output(format: Option<&str>, out: Option<&Path>) -> Result<Output> {
    let ext = out
        .and_then(|p| p.extension())
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let name = match (format, ext.as_deref()) {
        // A `.vcd` file holding FST (or the reverse) would not open as its name says.
        (Some(f), Some(e @ ("vcd" | "fst")))
            if ["vcd", "fst"].iter().any(|k| f.eq_ignore_ascii_case(k))
                && !f.eq_ignore_ascii_case(e) =>
        {
            bail!(
                "--format {f}: --out {} ends in .{e}; give a matching --out or leave --format out",
                out.map(|p| p.display().to_string()).unwrap_or_default()
            )
        }
        (Some(f), _) => f.to_ascii_lowercase(),
        (None, Some("fst")) => "fst".to_string(),
        _ => "vcd".to_string(),
    };
    match name.as_str() {
        "vcd" => Ok(Output::Text(Format::Vcd)),
        "fst" => Ok(Output::Fst),
        other => bail!(
            "--format: unknown waveform format `{other}`: expected vcd or fst; `shadelsi trace` writes CSV or JSON Lines"
        ),
    }
}

pub fn run(a: Args) -> Result<()> {
    let format = output(a.format.as_deref(), a.common.out.as_deref())?;
    let ext = match format {
        Output::Fst => "fst",
        _ => "vcd",
    };
    let out = a.common.out_or(format!("{}.{ext}", a.common.stem()));
    write_trace(&a.common, &a.window, format, &out, a.gtkw)
}
