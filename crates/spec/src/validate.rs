//! `Spec::validate`: every constraint the model and the setup rely on, one function per section
//! of the spec. The checks run in a fixed order and the first failure is the error, naming the
//! file and the field.

mod mode_table;

use crate::{mask, Fixed, Spec, SpecError, MODEL_PIPELINE_STAGES};

/// The file being checked: builds its field errors and checks the shapes sections share.
struct Check<'a> {
    file: &'a str,
}

impl Check<'_> {
    fn err(&self, field: &str, msg: String) -> SpecError {
        SpecError::Field {
            file: self.file.to_string(),
            field: field.to_string(),
            msg,
        }
    }

    /// A width field within `lo..=hi` bits.
    fn width(&self, field: &str, w: u32, lo: u32, hi: u32) -> Result<(), SpecError> {
        if w < lo || w > hi {
            Err(self.err(
                field,
                format!("expected a width from {lo} to {hi} bits, got {w}"),
            ))
        } else {
            Ok(())
        }
    }

    /// A fixed-point format: a width of 2 to 64 bits that holds its fraction and sign.
    fn fixed(&self, field: &str, f: &Fixed) -> Result<(), SpecError> {
        self.width(&format!("{field}.width"), f.width, 2, 64)?;
        if f.frac + u32::from(f.signed) > f.width {
            return Err(self.err(
                &format!("{field}.frac"),
                format!(
                    "fraction bits ({}) plus sign exceed the width ({})",
                    f.frac, f.width
                ),
            ));
        }
        Ok(())
    }
}

impl Spec {
    /// Check every constraint the model and the setup rely on.
    pub fn validate(&self, file: &str) -> Result<(), SpecError> {
        let c = Check { file };
        self.check_clock(&c)?;
        self.check_bus(&c)?;
        self.check_frame(&c)?;
        self.check_formats(&c)?;
        self.check_loads(&c)?;
        self.check_depth(&c)?;
        self.check_output(&c)?;
        self.check_ranges(&c)?;
        self.check_opcodes(&c)?;
        self.check_payloads(&c)?;
        self.check_timing(&c)?;
        self.check_modes(&c)
    }

    /// The clock period.
    fn check_clock(&self, c: &Check) -> Result<(), SpecError> {
        if self.clock.period_ns == 0 {
            return Err(c.err("clock.period_ns", "expected a period above 0 ns".into()));
        }
        Ok(())
    }

    /// The bus, opcode and mode-field widths and the FIFO depth.
    fn check_bus(&self, c: &Check) -> Result<(), SpecError> {
        c.width("bus.width", self.bus.width, 8, 64)?;
        c.width("bus.opcode_bits", self.bus.opcode_bits, 1, 8)?;
        c.width("bus.mode_bits", self.bus.mode_bits, 1, 3)?;
        if self.bus.fifo_depth == 0 || self.bus.fifo_depth > 1 << 16 {
            return Err(c.err(
                "bus.fifo_depth",
                format!("expected 1 to 65536 words, got {}", self.bus.fifo_depth),
            ));
        }
        Ok(())
    }

    /// The frame's coordinate and count fields and the longest span.
    fn check_frame(&self, c: &Check) -> Result<(), SpecError> {
        c.width("frame.coord_bits", self.frame.coord_bits, 1, 16)?;
        c.width("frame.count_bits", self.frame.count_bits, 1, 16)?;
        if self.frame.max_span == 0 || u64::from(self.frame.max_span) > mask(self.frame.count_bits)
        {
            return Err(c.err(
                "frame.max_span",
                format!(
                    "expected 1 to 2^count_bits - 1 = {}, got {}",
                    mask(self.frame.count_bits),
                    self.frame.max_span
                ),
            ));
        }
        Ok(())
    }

    /// The formats of the two channels and of depth.
    fn check_formats(&self, c: &Check) -> Result<(), SpecError> {
        c.fixed("channels.d", &self.channels.d)?;
        c.fixed("channels.s", &self.channels.s)?;
        c.fixed("depth", &self.depth.fixed())?;
        Ok(())
    }

    /// Each load keeps every integer bit and the sign of its register.
    fn check_loads(&self, c: &Check) -> Result<(), SpecError> {
        let mut loads: Vec<(String, u32, Fixed)> = Vec::new();
        for (name, l, f) in [
            ("loads.d", &self.loads.d, self.channels.d),
            ("loads.s", &self.loads.s, self.channels.s),
        ] {
            for (i, b) in l.iter().enumerate() {
                loads.push((format!("{name}[{i}]"), *b, f));
            }
        }
        loads.push(("loads.z".into(), self.loads.z, self.depth.fixed()));
        loads.push(("loads.dz".into(), self.loads.dz, self.depth.fixed()));
        for (name, l, f) in loads {
            // A load of 0 bits would carry nothing: the register would always start at 0.
            let min = (f.width - f.frac).max(1);
            if l < min || l > f.width {
                return Err(c.err(
                    &name,
                    format!(
                        "expected a load width from {min} (every integer bit and the sign, and at least 1) to the register width {}, got {l}",
                        f.width
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The z-buffer key: the top fraction bits of z.
    fn check_depth(&self, c: &Check) -> Result<(), SpecError> {
        if self.depth.zbuf_bits == 0 || self.depth.zbuf_bits > self.depth.frac.min(32) {
            return Err(c.err(
                "depth.zbuf_bits",
                format!(
                    "expected 1 to min(depth.frac, 32) = {}, got {}",
                    self.depth.frac.min(32),
                    self.depth.zbuf_bits
                ),
            ));
        }
        Ok(())
    }

    /// The output stage, and the channel fraction bits it taps.
    fn check_output(&self, c: &Check) -> Result<(), SpecError> {
        c.width("output.pixel_bits", self.output.pixel_bits, 1, 8)?;
        if self.output.frac > 16 {
            return Err(c.err(
                "output.frac",
                format!("expected 0 to 16 guard bits, got {}", self.output.frac),
            ));
        }
        c.width("output.table_addr_bits", self.output.table_addr_bits, 1, 16)?;
        if self.output.table_frac > 16 {
            return Err(c.err(
                "output.table_frac",
                format!("expected 0 to 16 bits, got {}", self.output.table_frac),
            ));
        }
        if self.output.table_frac > self.output.frac {
            return Err(c.err(
                "output.table_frac",
                format!(
                    "a table entry cannot carry more fraction bits ({}) than the output adder ({})",
                    self.output.table_frac, self.output.frac
                ),
            ));
        }
        if self.channels.d.frac < self.output.frac {
            return Err(c.err(
                "channels.d.frac",
                format!(
                    "the diffuse channel needs at least output.frac = {} fraction bits, got {}",
                    self.output.frac, self.channels.d.frac
                ),
            ));
        }
        if self.output.table_interp_bits > 8 {
            return Err(c.err(
                "output.table_interp_bits",
                format!(
                    "expected 0 to 8 bits, got {}",
                    self.output.table_interp_bits
                ),
            ));
        }
        let addr_frac = self.output.table_addr_bits + self.output.table_interp_bits + 1;
        if self.channels.s.frac < addr_frac {
            return Err(c.err(
                "channels.s.frac",
                format!(
                    "the specular channel needs at least table_addr_bits + table_interp_bits + 1 = {addr_frac} fraction bits, got {}",
                    self.channels.s.frac
                ),
            ));
        }
        Ok(())
    }

    /// Each channel holds the values the setup loads into it: channel d intensities up to
    /// twice the full scale (in output LSB, the diffuse tap's range), with a register wider
    /// than the tap; channel s the table's argument up to N.H = 1.
    fn check_ranges(&self, c: &Check) -> Result<(), SpecError> {
        let (d, o) = (self.channels.d, &self.output);
        if d.int_bits() < o.pixel_bits + 1 {
            return Err(c.err(
                "channels.d.frac",
                format!(
                    "channel d holds intensities up to twice the full scale (the diffuse tap's range, 2^(output.pixel_bits + 1) = {} LSB): it needs at least {} integer bits, got {} ({})",
                    1u64 << (o.pixel_bits + 1),
                    o.pixel_bits + 1,
                    d.int_bits(),
                    d.q()
                ),
            ));
        }
        let tap = o.pixel_bits + 1 + o.frac;
        if tap >= d.width {
            return Err(c.err(
                "channels.d.width",
                format!(
                    "the diffuse tap (output.pixel_bits + 1 + output.frac = {tap} bits) must be narrower than channel d, which has {} bits",
                    d.width
                ),
            ));
        }
        let s = self.channels.s;
        if s.int_bits() < 1 {
            return Err(c.err(
                "channels.s.frac",
                format!(
                    "channel s holds N.H up to 1.0 (the last power-table entry): it needs at least 1 integer bit, got 0 ({})",
                    s.q()
                ),
            ));
        }
        Ok(())
    }

    /// Each opcode fits its field and is used once.
    fn check_opcodes(&self, c: &Check) -> Result<(), SpecError> {
        let ops = &self.opcodes;
        let all = [
            ("opcodes.nop", ops.nop),
            ("opcodes.frame", ops.frame),
            ("opcodes.mode", ops.mode),
            ("opcodes.ambient", ops.ambient),
            ("opcodes.table", ops.table),
            ("opcodes.tri", ops.tri),
            ("opcodes.span", ops.span),
            ("opcodes.span_next", ops.span_next),
            ("opcodes.table_pair", ops.table_pair),
        ];
        for (i, (name, v)) in all.iter().enumerate() {
            if u64::from(*v) > mask(self.bus.opcode_bits) {
                return Err(c.err(
                    name,
                    format!("opcode {v} does not fit in {} bits", self.bus.opcode_bits),
                ));
            }
            if let Some((other, _)) = all[..i].iter().find(|(_, w)| w == v) {
                return Err(c.err(name, format!("opcode {v} is already used by {other}")));
            }
        }
        Ok(())
    }

    /// Each command fits its payload beside the opcode.
    fn check_payloads(&self, c: &Check) -> Result<(), SpecError> {
        let payload = self.bus.width - self.bus.opcode_bits;
        let need = |field: &str, bits: u32| {
            if bits > payload {
                Err(c.err(
                    field,
                    format!(
                        "the command needs {bits} payload bits, the bus has {payload} beside the opcode"
                    ),
                ))
            } else {
                Ok(())
            }
        };
        need("frame.coord_bits", 2 * self.frame.coord_bits)?;
        need("frame.count_bits", self.frame.count_bits)?;
        need(
            "frame.count_bits",
            self.frame.coord_bits + self.frame.count_bits,
        )?;
        need(
            "output.table_addr_bits",
            self.output.table_index_bits() + self.output.table_fixed().width,
        )?;
        need("output.table_frac", 2 * self.output.table_fixed().width)?;
        need("output.frac", self.output.ambient_fixed().width)?;
        Ok(())
    }

    /// The pipeline depth, the span queue and the adder count.
    fn check_timing(&self, c: &Check) -> Result<(), SpecError> {
        if self.timing.pipeline_stages != MODEL_PIPELINE_STAGES {
            return Err(c.err(
                "timing.pipeline_stages",
                format!(
                    "the model implements {MODEL_PIPELINE_STAGES} stages (array, output, writer), got {}",
                    self.timing.pipeline_stages
                ),
            ));
        }
        if self.timing.span_queue == 0 || self.timing.span_queue > 64 {
            return Err(c.err(
                "timing.span_queue",
                format!("expected 1 to 64 spans, got {}", self.timing.span_queue),
            ));
        }
        if self.timing.adders == 0 || self.timing.adders > 8 {
            return Err(c.err(
                "timing.adders",
                format!("expected 1 to 8 adders, got {}", self.timing.adders),
            ));
        }
        Ok(())
    }
}
