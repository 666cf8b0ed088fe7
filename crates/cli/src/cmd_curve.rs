//! `shadelsi curve`: the paper's one-dimensional analysis (`shadelsi_analysis::curve`): per
//! angle between n0 and n1, the largest distance of Gouraud, Bishop's Taylor, the quadratic
//! and the cubic from the normalised normal, and of their end derivatives, in LSB.

use crate::common::write_atomic;
use anyhow::{anyhow, bail, Result};
use shadelsi_analysis::{curve, figures};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Angles between n0 and n1, degrees, comma separated.
    #[arg(long, default_value = "10,20,30,45,60,90")]
    pub angles: String,
    /// Print one JSON object: {"angles_deg": [...], "gouraud": [...], "taylor": [...],
    /// "quadratic": [...], "cubic": [...]}, the largest value errors times 255.
    #[arg(long)]
    pub json: bool,
    /// Also write a file, in the format its extension names: `.png` the plot of error
    /// against angle (log scale), `.json` the JSON object, `.md` the table.
    #[arg(long, value_name = "FILE.png|.json|.md")]
    pub out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let angles = curve::parse_angles(&a.angles).map_err(|e| anyhow!(e))?;
    let t = curve::curve_table(&angles);
    if a.json {
        outln!("{}", t.json());
    } else {
        outln!("largest |n_method(t) - n_hat(t)| over t in [0, 1], and of dn/dt at t = 0, 1; LSB (times 255)\n");
        out!("{}", t.markdown());
    }
    if let Some(p) = &a.out {
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        let bytes = match ext.to_ascii_lowercase().as_str() {
            "png" => {
                let max = angles.iter().copied().fold(90.0, f64::max);
                figures::curve_plot(&angles, max.ceil()).map_err(|e| anyhow!(e))?
            }
            "json" => format!("{}\n", t.json()).into_bytes(),
            "md" => t.markdown().into_bytes(),
            _ => bail!(
                "--out {}: cannot write {}; the extension says the format: .png (the plot), \
                 .json (the JSON object) or .md (the table)",
                p.display(),
                if ext.is_empty() {
                    "a file without an extension".to_string()
                } else {
                    format!("a `.{ext}` file")
                }
            ),
        };
        write_atomic(p, |f: &mut dyn Write| Ok(f.write_all(&bytes)?))?;
        if !a.json {
            outln!("wrote {}", p.display());
        }
    }
    Ok(())
}
