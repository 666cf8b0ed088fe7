//! The buffered writer the sinks share: a reused line buffer, and the first write error kept for
//! `finish` (a probe cannot return errors).

use std::io::{self, BufWriter, Write};

/// Bytes buffered before a write reaches the underlying writer.
const CAPACITY: usize = 1 << 16;

pub(crate) struct Out<W: Write> {
    w: BufWriter<W>,
    /// The record being built; reused, never shrunk.
    pub(crate) line: Vec<u8>,
    error: Option<io::Error>,
}

impl<W: Write> Out<W> {
    pub(crate) fn new(w: W) -> Out<W> {
        Out {
            w: BufWriter::with_capacity(CAPACITY, w),
            line: Vec::with_capacity(256),
            error: None,
        }
    }

    /// True once a write has failed; the sink then writes nothing more.
    #[inline]
    pub(crate) fn failed(&self) -> bool {
        self.error.is_some()
    }

    /// Write the line buffer and clear it.
    #[inline]
    pub(crate) fn emit(&mut self) {
        if self.error.is_none() {
            if let Err(e) = self.w.write_all(&self.line) {
                self.error = Some(e);
            }
        }
        self.line.clear();
    }

    /// Flush and return the writer, or the first error.
    pub(crate) fn finish(mut self) -> io::Result<W> {
        self.emit();
        if let Some(e) = self.error {
            return Err(e);
        }
        self.w.into_inner().map_err(|e| e.into_error())
    }
}
