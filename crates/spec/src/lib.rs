//! The hardware specification of the shadelsi shading LSI, loaded from `hw-spec/shadelsi.json`.
//!
//! This crate is the single source of truth for widths, fixed-point formats, command opcodes,
//! modes and timing. The built-in default is compiled in (`Spec::builtin`); `Spec::load` reads an
//! override file. Every other crate takes its widths from a [`Spec`]; none restates one.
//!
//! The modules follow the sections of the spec, and every item is re-exported at the crate root:
//! - `format`: [`Fixed`] formats, [`mask`], [`sext`], [`bits_for`], and a register [`Load`];
//! - `bus`: the command bus ([`Bus`]), [`Frame`] fields, [`Opcodes`], and the [`Loads`]
//!   a TRI or SPAN carries;
//! - `array`: the shading array's [`Channels`], [`Depth`] and register names ([`RegId`]), and
//!   its adders ([`wrap_add`], [`step_registers`]);
//! - `output`: the [`Output`] stage and its derived [`OutputShifts`], whose methods are the
//!   output stage's integer arithmetic (tap, table entry, pixel, z key);
//!
//! The adders' and the output stage's arithmetic live here, pure integer functions, so that the
//! hw model and the setup's prediction of the chip's pixels (kai-adaptive) share one definition
//! without the setup depending on the model.
//! - `modes`: the mode table ([`ModeSpec`] as written, [`Mode`] resolved);
//! - `timing`: the [`Clock`] and [`Timing`] (pipeline, adders, span queue);
//! - `validate`: `Spec::validate`, one check per section, run in a fixed order.
//!
//! [`budget`] is the error budget of the output stage; [`edit`] derives edited specs (other
//! fraction bits for a register group, for the sweep).
//!
//! It must not depend on any other shadelsi crate, and it does no I/O except in `Spec::load`.

mod array;
pub mod budget;
mod bus;
pub mod edit;
mod format;
mod modes;
mod output;
mod timing;
mod validate;

pub use array::{
    step_registers, wrap_add, Channels, Depth, RegId, CHANNELS, CHANNEL_NAMES, REGS_PER_CHANNEL,
    REG_NAMES,
};
pub use bus::{
    Bus, Carried, Command, DenseField, DenseLayout, DensePiece, Frame, Loads, Opcodes, Packing,
};
pub use format::{bits_for, mask, sext, Fixed, Load};
pub use modes::{MethodNeeds, Mode, ModeSpec, MAX_MODES, MAX_PHASES, METHODS};
pub use output::{Output, OutputShifts};
pub use timing::{Clock, Timing, MODEL_PIPELINE_STAGES};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The text of the default specification, as shipped in `hw-spec/shadelsi.json`.
pub const BUILTIN_JSON: &str = include_str!("../../../hw-spec/shadelsi.json");

/// A specification error: where it is (file, and line/column or field) and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {msg}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        msg: String,
    },
    #[error("{file}: field `{field}`: {msg}")]
    Field {
        file: String,
        field: String,
        msg: String,
    },
}

/// serde_json's message without the " at line L column C" it appends, for errors that name
/// the place once, as `file:line:column` (the spec, scene and explore files).
pub fn json_message(e: &serde_json::Error) -> String {
    let text = e.to_string();
    let tail = format!(" at line {} column {}", e.line(), e.column());
    text.strip_suffix(&tail).unwrap_or(&text).to_string()
}

/// The whole specification, as the file holds it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub name: String,
    pub version: u32,
    pub clock: Clock,
    pub bus: Bus,
    pub frame: Frame,
    pub channels: Channels,
    pub depth: Depth,
    pub loads: Loads,
    pub output: Output,
    pub opcodes: Opcodes,
    pub modes: Vec<ModeSpec>,
    pub timing: Timing,
}

impl Spec {
    /// The compiled-in default specification.
    pub fn builtin() -> Spec {
        Spec::parse(BUILTIN_JSON, "<built-in hw-spec/shadelsi.json>")
            .expect("the built-in hw-spec is valid (checked by the spec crate's tests)")
    }

    /// Read and validate a specification file.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            file: file.clone(),
            source,
        })?;
        Spec::parse(&text, &file)
    }

    /// Parse and validate specification text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Spec, SpecError> {
        let spec: Spec = serde_json::from_str(text).map_err(|e| SpecError::Json {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            msg: json_message(&e),
        })?;
        spec.validate(file)?;
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_is_valid() {
        let s = Spec::builtin();
        assert_eq!(s.modes().len(), 5);
        assert_eq!(s.timing.span_queue, 4);
        assert_eq!(s.channels.d.q(), "s11.36");
    }

    #[test]
    fn quantize_rounds_and_wraps() {
        let f = Fixed {
            width: 8,
            frac: 4,
            signed: true,
        };
        assert_eq!(f.quantize(1.0), 16);
        assert_eq!(f.quantize(-1.03125), -17);
        assert_eq!(f.quantize(8.0), -128); // wraps
        assert_eq!(f.quantize(f64::NAN), 0);
        let u = Fixed {
            width: 8,
            frac: 0,
            signed: false,
        };
        assert_eq!(u.quantize(256.0), 0);
        assert_eq!(u.quantize(255.0), 255);
    }

    fn with(edit: impl Fn(&mut serde_json::Value)) -> Result<Spec, SpecError> {
        let mut v: serde_json::Value = serde_json::from_str(BUILTIN_JSON).unwrap();
        edit(&mut v);
        Spec::parse(&v.to_string(), "t.json")
    }

    #[test]
    fn bad_specs_name_the_field() {
        let e = with(|v| v["channels"]["d"]["width"] = 0.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `channels.d.width`: expected a width from 2 to 64 bits, got 0"
        );
        let e = with(|v| v["channels"]["s"]["width"] = 65.into()).unwrap_err();
        assert!(e.to_string().contains("channels.s.width"), "{e}");
        let e = with(|v| v["depth"]["frac"] = 60.into()).unwrap_err();
        assert!(e.to_string().contains("`depth.frac`"), "{e}");
        let e = with(|v| v["modes"][1]["phases"][0][0][0] = "q.f".into()).unwrap_err();
        assert!(e.to_string().contains("unknown register `q.f`"), "{e}");
        let e = with(|v| {
            v.as_object_mut().unwrap().remove("bus");
        })
        .unwrap_err();
        assert!(e.to_string().contains("missing field `bus`"), "{e}");
        let e = with(|v| v["bogus"] = 1.into()).unwrap_err();
        assert!(e.to_string().contains("unknown field `bogus`"), "{e}");
        let e = with(|v| v["timing"]["span_queue"] = 0.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `timing.span_queue`: expected 1 to 64 spans, got 0"
        );
        let e = with(|v| {
            v["timing"].as_object_mut().unwrap().remove("span_queue");
        })
        .unwrap_err();
        assert!(e.to_string().contains("missing field `span_queue`"), "{e}");
        // TABLE_PAIR: its own opcode, and two entries beside the opcode.
        let e = with(|v| v["opcodes"]["table_pair"] = 4.into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `opcodes.table_pair`: opcode 4 is already used by opcodes.table"
        );
        let e = with(|v| {
            v["output"]["frac"] = 7.into();
            v["output"]["table_frac"] = 7.into();
        })
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: field `output.table_frac`: the command needs 30 payload bits, the bus has 28 beside the opcode"
        );
    }

    #[test]
    fn json_errors_have_line_and_column() {
        let e = Spec::parse("{\n  \"name\": 3\n}", "x.json").unwrap_err();
        match e {
            SpecError::Json { line, column, .. } => assert_eq!((line, column), (2, 11)),
            ref other => panic!("{other}"),
        }
        // The place is named once, as `file:line:column`.
        assert_eq!(
            e.to_string(),
            "x.json:2:11: invalid type: integer `3`, expected a string"
        );
    }
}
