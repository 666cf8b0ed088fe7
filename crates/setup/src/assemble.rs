//! Assembly of the command stream: the triangles' words in order, with the state commands
//! (FRAME, AMBIENT, TABLE, MODE) that go between them, and the setup's totals.

use crate::encode::Encoder;
use crate::triangle::TriOut;
use crate::{SetupStats, TriangleSetup};
use rayon::prelude::*;
use shadelsi_spec::Spec;

/// The results of a run of consecutive triangles (in draw order), with one word buffer.
pub(crate) struct ChunkOut {
    pub words: Vec<u64>,
    pub tris: Vec<TriOut>,
}

/// Walks the chunks in order, deciding the state commands; [`Assembler::finish`] then copies
/// every chunk's words with those inserted into the one command stream (in parallel: the
/// stream is large).
pub(crate) struct Assembler<'a> {
    spec: &'a Spec,
    tables: &'a [Vec<u32>],
    ambient: &'a [u32],
    pub stats: SetupStats,
    pub warnings: Vec<String>,
    cur_mat: Option<usize>,
    /// The material whose table is loaded (tables are compared by content, as two materials
    /// may share one).
    cur_table: Option<usize>,
    cur_mode: Option<u32>,
    /// State commands, all in one buffer; per chunk, (position in the chunk's words, end of
    /// its run in `hdr`).
    hdr: Encoder,
    frame_words: usize,
    chunk_words: Vec<Vec<u64>>,
    inserts: Vec<Vec<(usize, usize)>>,
}

impl<'a> Assembler<'a> {
    pub fn new(
        spec: &'a Spec,
        size: (u32, u32),
        tables: &'a [Vec<u32>],
        ambient: &'a [u32],
        warnings: Vec<String>,
    ) -> Assembler<'a> {
        let mut hdr = Encoder::new(spec);
        hdr.header_xy(spec.opcodes.frame, size.0, size.1);
        let frame_words = hdr.len();
        Assembler {
            spec,
            tables,
            ambient,
            stats: SetupStats::default(),
            warnings,
            cur_mat: None,
            cur_table: None,
            cur_mode: None,
            hdr,
            frame_words,
            chunk_words: Vec::new(),
            inserts: Vec::new(),
        }
    }

    /// Take the next chunk; each triangle record is handed to `rec` in draw order.
    pub fn add(
        &mut self,
        chunk: ChunkOut,
        rec: &mut dyn FnMut(TriangleSetup) -> Result<(), String>,
    ) -> Result<(), String> {
        let spec = self.spec;
        let ops = &spec.opcodes;
        let mut ins = Vec::new();
        let mut start = 0;
        for r in chunk.tris {
            let pos = start;
            start = r.end;
            if let Some(w) = r.err {
                self.stats.degenerate += 1;
                self.warnings.push(w);
                continue;
            }
            self.stats.triangles += 1;
            if let Some(t) = r.rec {
                rec(*t)?;
            }
            if r.spans == 0 {
                // Entirely outside the image: nothing to send.
                continue;
            }
            let before = self.hdr.len();
            if self.cur_mat != Some(r.material) {
                let w = spec.output.ambient_fixed().width;
                self.hdr
                    .header(ops.ambient, &[(u64::from(self.ambient[r.material]), w)]);
                self.cur_mat = Some(r.material);
            }
            let tables = self.tables;
            let loaded = self
                .cur_table
                .is_some_and(|c| c == r.material || tables[c] == tables[r.material]);
            if r.table && !loaded {
                let at = self.hdr.len();
                self.hdr.power_table(&tables[r.material]);
                self.stats.table_words += self.hdr.len() - at;
                self.cur_table = Some(r.material);
                self.stats.table_loads += 1;
            }
            if self.cur_mode != Some(r.mode) {
                self.hdr
                    .header(ops.mode, &[(u64::from(r.mode), spec.bus.mode_bits)]);
                self.cur_mode = Some(r.mode);
            }
            if self.hdr.len() > before {
                ins.push((pos, self.hdr.len()));
            }
            if let Some(n) = self.stats.mode_triangles.get_mut(r.mode as usize) {
                *n += 1;
            }
            self.stats.spans += r.spans;
            self.stats.pixels += r.pixels;
            self.stats.reseeded += r.reseeded;
            self.stats.range.add(&r.range);
        }
        self.chunk_words.push(chunk.words);
        self.inserts.push(ins);
        Ok(())
    }

    /// The command stream, and the totals with its length.
    pub fn finish(self) -> (Vec<u64>, SetupStats, Vec<String>) {
        let hdr = self.hdr.into_words();
        let frame_words = self.frame_words;
        let chunk_words = self.chunk_words;
        let total = hdr.len() + chunk_words.iter().map(|w| w.len()).sum::<usize>();
        let mut words = vec![0u64; total];
        let (head, mut rest) = words.split_at_mut(frame_words);
        head.copy_from_slice(&hdr[..frame_words]);
        let mut jobs = Vec::with_capacity(chunk_words.len());
        let mut hpos = frame_words;
        for (cw, ins) in chunk_words.iter().zip(&self.inserts) {
            let hend = ins.last().map_or(hpos, |&(_, e)| e);
            let (dest, r) = rest.split_at_mut(cw.len() + (hend - hpos));
            rest = r;
            jobs.push((dest, cw, ins, hpos));
            hpos = hend;
        }
        debug_assert!(rest.is_empty() && hpos == hdr.len());
        jobs.into_par_iter().for_each(|(dest, cw, ins, mut hpos)| {
            let (mut src, mut out) = (0, 0);
            for &(pos, hend) in ins {
                let n = pos - src;
                dest[out..out + n].copy_from_slice(&cw[src..pos]);
                out += n;
                let m = hend - hpos;
                dest[out..out + m].copy_from_slice(&hdr[hpos..hend]);
                out += m;
                src = pos;
                hpos = hend;
            }
            dest[out..].copy_from_slice(&cw[src..]);
        });
        drop(chunk_words);
        let mut stats = self.stats;
        stats.words = words.len();
        (words, stats, self.warnings)
    }
}
