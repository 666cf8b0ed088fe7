//! `shadelsi vcd`: run the model on a scene and write a value change dump for GTKWave. The
//! same run and streaming path as `shadelsi trace` ([`write_trace`]) with the VCD sink: the
//! time scale comes from the spec's clock period, `chip.clk` rises at each clock, the first
//! clock of the window is a full `$dumpvars` and later clocks write only the changes.

use crate::cmd_trace::{write_trace, WindowArgs};
use crate::common::Common;
use anyhow::Result;
use shadelsi_trace::Format;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    #[command(flatten)]
    pub window: WindowArgs,
}

pub fn run(a: Args) -> Result<()> {
    let out = a.common.out_or(format!("{}.vcd", a.common.stem()));
    write_trace(&a.common, &a.window, Format::Vcd, &out)
}
