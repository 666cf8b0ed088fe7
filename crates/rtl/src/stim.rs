//! The stimulus of a co-simulation and the model's side of it.
//!
//! A [`Stimulus`] is a list of command words with optional `wait` points. The model is driven
//! exactly like the RTL harnesses drive the RTL: one word per clock while the FIFO takes it; at
//! a `wait`, an idle bus (not valid, no end-of-stream) until the chip is quiescent; after the
//! last entry, end-of-stream until the chip is done. With no `wait` this is
//! `shadelsi_hw::Driver` itself (the same code `shadelsi trace` runs).

use crate::RtlError;
use shadelsi_hw::{BusIn, Chip, Driver, Probe, Status};
use shadelsi_spec::Spec;
use shadelsi_trace::{CsvSink, Window};
use std::io::Write;
use std::path::Path;

/// One stimulus entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// A command word.
    Word(u64),
    /// Idle the bus until the chip is quiescent.
    Wait,
}

/// Command words and wait points.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stimulus {
    pub entries: Vec<Entry>,
}

impl Stimulus {
    /// Plain command words.
    pub fn from_words(words: &[u64]) -> Stimulus {
        Stimulus {
            entries: words.iter().map(|&w| Entry::Word(w)).collect(),
        }
    }

    /// A single-step vector: the prefix, a wait for quiescence, the command, another wait.
    pub fn vector(prefix: &[u64], command: &[u64]) -> Stimulus {
        let mut entries: Vec<Entry> = prefix.iter().map(|&w| Entry::Word(w)).collect();
        entries.push(Entry::Wait);
        entries.extend(command.iter().map(|&w| Entry::Word(w)));
        entries.push(Entry::Wait);
        Stimulus { entries }
    }

    /// The words only, when there is no wait point.
    pub fn plain_words(&self) -> Option<Vec<u64>> {
        self.entries
            .iter()
            .map(|e| match e {
                Entry::Word(w) => Some(*w),
                Entry::Wait => None,
            })
            .collect()
    }

    /// The file both harnesses read: one hex word per line (`width` bits, zero-padded), and
    /// `wait` lines.
    pub fn to_text(&self, bus_width: u32) -> String {
        let digits = bus_width.div_ceil(4) as usize;
        let mut s = String::with_capacity(self.entries.len() * (digits + 1));
        for e in &self.entries {
            match e {
                Entry::Word(w) => {
                    s.push_str(&format!("{w:0digits$x}"));
                }
                Entry::Wait => s.push_str("wait"),
            }
            s.push('\n');
        }
        s
    }

    /// Parse the text form (blank lines are skipped).
    pub fn parse(text: &str) -> Result<Stimulus, RtlError> {
        let mut entries = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() {
                continue;
            }
            if t == "wait" {
                entries.push(Entry::Wait);
                continue;
            }
            let w = u64::from_str_radix(t, 16).map_err(|e| {
                RtlError::Other(format!("line {}: `{t}` is not a hex word: {e}", i + 1))
            })?;
            entries.push(Entry::Word(w));
        }
        Ok(Stimulus { entries })
    }

    pub fn write(&self, path: &Path, bus_width: u32) -> Result<(), RtlError> {
        std::fs::write(path, self.to_text(bus_width)).map_err(|e| RtlError::io(path, e))
    }
}

/// Drive `stim` through `chip` with `probe`, until done or `max_clocks`. True when done.
pub fn run_model<P: Probe>(
    chip: &mut Chip,
    stim: &Stimulus,
    probe: &mut P,
    max_clocks: Option<u64>,
) -> bool {
    let limit = max_clocks.unwrap_or(u64::MAX);
    if let Some(words) = stim.plain_words() {
        let mut d = Driver::new(&words);
        return d.run(chip, probe, limit);
    }
    const IDLE: BusIn = BusIn {
        valid: false,
        data: 0,
        eos: false,
    };
    const EOS: BusIn = BusIn {
        valid: false,
        data: 0,
        eos: true,
    };
    let mut next = 0;
    while chip.counters().clocks < limit {
        let bus = match stim.entries.get(next) {
            Some(Entry::Wait) => {
                if chip.quiescent() {
                    next += 1;
                    continue;
                }
                IDLE
            }
            Some(Entry::Word(w)) => BusIn {
                valid: true,
                data: *w,
                eos: false,
            },
            None => {
                if chip.done() {
                    break;
                }
                EOS
            }
        };
        if chip.step_probed(bus, probe) && bus.valid {
            next += 1;
        }
    }
    chip.done()
}

/// The model's run of a stimulus.
#[derive(Debug, Clone)]
pub struct ModelRun {
    pub clocks: u64,
    pub done: bool,
    pub status: Status,
    pub frame_buffer: Vec<u8>,
}

/// Run the model on `stim` with a frame-buffer memory of `mem` pixels and write its CSV trace
/// (every signal, every clock) to `csv`.
pub fn model_trace(
    spec: &Spec,
    stim: &Stimulus,
    mem: (u32, u32),
    csv: &Path,
    max_clocks: Option<u64>,
) -> Result<ModelRun, RtlError> {
    let f = std::fs::File::create(csv).map_err(|e| RtlError::io(csv, e))?;
    let mut chip = Chip::new(spec, mem.0, mem.1);
    let mut sink = CsvSink::for_chip(std::io::BufWriter::new(f), &chip, &Window::all())
        .map_err(|e| RtlError::Other(e.to_string()))?;
    let done = run_model(&mut chip, stim, &mut sink, max_clocks);
    let mut w = sink.finish().map_err(|e| RtlError::io(csv, e))?;
    w.flush().map_err(|e| RtlError::io(csv, e))?;
    Ok(ModelRun {
        clocks: chip.counters().clocks,
        done,
        status: *chip.status(),
        frame_buffer: chip.frame_buffer().to_vec(),
    })
}
