//! A setup as JSON, streamed: each triangle's record is written as soon as its batch is set up
//! and then dropped, so memory stays bounded by the command stream and one batch of records
//! (the whole setup of a large mesh as one `serde_json::Value` took gigabytes).

use crate::{setup_streaming, Method, Setup, SetupError, SetupOptions};
use shadelsi_scene::ScreenScene;
use shadelsi_spec::Spec;
use std::io::Write;

/// How much a JSON setup holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detail {
    /// Totals, warnings, power tables and ambient values only.
    Summary,
    /// Also a record per triangle (mode, channel polynomials, TRI values and words) and the
    /// command words.
    Triangle,
    /// Also each span's start values and words.
    Span,
}

impl Detail {
    pub const NAMES: [&'static str; 3] = ["summary", "triangle", "span"];
    pub fn parse(s: &str) -> Option<Detail> {
        match s {
            "summary" => Some(Detail::Summary),
            "triangle" => Some(Detail::Triangle),
            "span" => Some(Detail::Span),
            _ => None,
        }
    }
}

fn io(e: impl std::fmt::Display) -> SetupError {
    SetupError::Output(format!("writing the JSON failed: {e}"))
}

fn field<T: serde::Serialize + ?Sized>(
    w: &mut dyn Write,
    name: &str,
    v: &T,
) -> Result<(), SetupError> {
    write!(w, ",\n\"{name}\": ").map_err(io)?;
    serde_json::to_writer(&mut *w, v).map_err(io)
}

/// Set up `scene` and write it to `w` as one JSON object with the fields of [`Setup`] (and
/// `words`, the command words in hex), one triangle record a line. Returns the setup without
/// its records.
pub fn write_json(
    spec: &Spec,
    scene: &ScreenScene,
    method: Method,
    detail: Detail,
    w: &mut dyn Write,
) -> Result<Setup, SetupError> {
    write!(w, "{{\"scene\": ").map_err(io)?;
    serde_json::to_writer(&mut *w, &scene.name).map_err(io)?;
    field(w, "method", &method)?;
    field(w, "spec", &spec.name)?;
    field(w, "width", &scene.width)?;
    field(w, "height", &scene.height)?;
    let opts = SetupOptions {
        detail: detail == Detail::Span,
        skip_triangles: detail == Detail::Summary,
    };
    if detail != Detail::Summary {
        write!(w, ",\n\"triangles\": [").map_err(io)?;
    }
    let mut first = true;
    let s = setup_streaming(spec, scene, method, opts, &mut |t| {
        let sep = if first { "\n" } else { ",\n" };
        first = false;
        w.write_all(sep.as_bytes()).map_err(|e| e.to_string())?;
        serde_json::to_writer(&mut *w, &t).map_err(|e| e.to_string())
    })
    .map_err(|e| match e {
        SetupError::Output(m) => io(m),
        e => e,
    })?;
    if detail != Detail::Summary {
        write!(w, "\n]").map_err(io)?;
    }
    field(w, "stats", &s.stats)?;
    field(w, "warnings", &s.warnings)?;
    field(w, "power_tables", &s.power_tables)?;
    field(w, "ambient", &s.ambient)?;
    if detail != Detail::Summary {
        let digits = spec.bus.width.div_ceil(4) as usize;
        write!(w, ",\n\"words\": [").map_err(io)?;
        for (i, word) in s.words.iter().enumerate() {
            let sep = if i == 0 { "" } else { "," };
            write!(w, "{sep}\"{word:0digits$x}\"").map_err(io)?;
        }
        write!(w, "]").map_err(io)?;
    }
    writeln!(w, "\n}}").map_err(io)?;
    Ok(s)
}
