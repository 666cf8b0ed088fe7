//! The pipeline the sinks share. Each clock's selected values are copied into a batch; a full
//! batch is formatted into text on a worker thread while the model runs on (or, while the
//! worker is behind, on the calling thread). The texts are written to the writer in order:
//! by the calling thread, so the writer need not be `Send`; or, once the sink has handed the
//! writer to the worker ([`Pipe::writer_thread`]), by the worker, so that the calling thread
//! only steps the model and copies values (and formats a batch while the worker is behind).
//! The first write error is kept for `finish` (a probe cannot return errors).
//!
//! Memory stays bounded: at most [`IN_FLIGHT`] batches (about [`BATCH_BYTES`] of values each,
//! and their text) are on their way, and the calling thread waits for the worker beyond that.
//! A trace shorter than one batch, or one whose worker thread cannot be started, is formatted
//! on the calling thread alone (and, with the writer on the worker, written by it at the end).

use crate::num::{Dst, Row, PIECE, ROW};
use crate::ClockRange;
use std::collections::VecDeque;
use std::io::{self, Write};
use std::mem;
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::{self, JoinHandle};

/// Bytes of values in a full batch.
const BATCH_BYTES: usize = 1 << 20;

/// A growable output buffer written in place: `buf` is all initialised, `buf[..pos]` is output.
#[derive(Default)]
pub(crate) struct Chunk {
    pub(crate) buf: Vec<u8>,
    pub(crate) pos: usize,
}

impl Chunk {
    /// Make `buf[pos..]` at least `n` bytes long.
    #[inline]
    pub(crate) fn reserve(&mut self, n: usize) {
        if self.pos + n > self.buf.len() {
            self.grow(n);
        }
    }

    #[cold]
    #[inline(never)]
    fn grow(&mut self, n: usize) {
        let len = (self.pos + n).max(2 * self.buf.len());
        self.buf.resize(len, 0);
    }

    /// Append `bytes`.
    pub(crate) fn put(&mut self, bytes: &[u8]) {
        self.reserve(bytes.len());
        self.buf[self.pos..self.pos + bytes.len()].copy_from_slice(bytes);
        self.pos += bytes.len();
    }

    pub(crate) fn bytes(&self) -> &[u8] {
        &self.buf[..self.pos]
    }
}

/// The text of a trace format: records from snapshots, and what comes before and after them.
///
/// Batches are not all formatted by the same formatter: the calling thread formats a batch
/// itself (with its own clone) while the worker is behind. So the text of a batch may depend
/// only on its clocks and values and on the values of the record before it.
///
/// The defaults are a format of independent records (one [`Record`] per clock) with nothing
/// before or after them.
pub(crate) trait Records: Record + Clone + Send + 'static {
    /// True when a clock not after the last one is dropped (not formatted).
    const MONOTONIC: bool = false;
    /// Append what precedes the first record.
    fn start(&mut self, _out: &mut Chunk) {}
    /// Append the records of `clocks`, whose values (`width` selected signals each, in order)
    /// are `values`, to `out`; `prev` holds the values of the record before them, `None`
    /// before the first record.
    fn format(
        &mut self,
        clocks: &[u64],
        values: &[u64],
        width: usize,
        _prev: Option<&[u64]>,
        out: &mut Chunk,
    ) {
        append(self, out, clocks, values, width);
    }
    /// Append what follows the last record; `last` is the last clock formatted, if any.
    fn end(&mut self, _last: Option<u64>, _out: &mut Chunk) {}
    /// Clocks in a full batch, for a format that wants its own (FST: a batch is a block);
    /// `None`: about [`BATCH_BYTES`] of values.
    fn batch_clocks(&self) -> Option<usize> {
        None
    }
}

/// One record per clock, written from position 0 of a [`Dst`].
pub(crate) trait Record {
    /// The most bytes a record takes, its scratch included.
    fn room(&self) -> usize;
    /// Write the record of `clock` with `values` (the selected signals, in order) from position
    /// 0 of `buf` (which holds [`Record::room`] bytes) and return its length.
    fn write<D: Dst + ?Sized>(&mut self, buf: &mut D, clock: u64, values: &[u64]) -> usize;
}

/// Append the records of `clocks` (with `width` values each from `values`) to `out`. Records
/// that fit a [`Row`] are written there, with no range checks.
#[inline(always)]
pub(crate) fn append<R: Record>(
    r: &mut R,
    out: &mut Chunk,
    clocks: &[u64],
    values: &[u64],
    width: usize,
) {
    let room = r.room();
    for (clock, values) in rows(clocks, values, width) {
        let pos = out.pos;
        if room <= ROW {
            out.reserve(ROW + PIECE);
            if let Some(row) = out
                .buf
                .get_mut(pos..pos + ROW + PIECE)
                .and_then(|s| <&mut [u8; ROW + PIECE]>::try_from(s).ok())
            {
                out.pos += r.write(&mut Row::new(row), clock, values);
                continue;
            }
        }
        out.reserve(room);
        out.pos += r.write(&mut out.buf[pos..], clock, values);
    }
}

/// The clocks of a batch with their values (`width` each).
#[inline]
fn rows<'a>(
    clocks: &'a [u64],
    values: &'a [u64],
    width: usize,
) -> impl Iterator<Item = (u64, &'a [u64])> + 'a {
    clocks
        .iter()
        .enumerate()
        .map(move |(k, &c)| (c, &values[k * width..(k + 1) * width]))
}

/// Clocks and their values, and the text they were formatted to.
#[derive(Default)]
struct Job {
    clocks: Vec<u64>,
    values: Vec<u64>,
    /// The values of the record before the batch (empty before the first record).
    prev: Vec<u64>,
    first: bool,
    /// True once `out` holds the batch's text.
    formatted: bool,
    out: Chunk,
}

impl Job {
    /// Append the batch's text to `out` (which may hold the text before the first record).
    fn format<F: Records>(&mut self, fmt: &mut F, width: usize) {
        let prev = if self.first {
            None
        } else {
            Some(&self.prev[..])
        };
        fmt.format(&self.clocks, &self.values, width, prev, &mut self.out);
        self.formatted = true;
    }
}

/// A batch handed on, in the order its text is to be written.
enum Slot {
    /// Being formatted by the worker; its text comes back on `done`, in order.
    Worker,
    /// Formatted here.
    Here(Job),
}

/// The worker thread: batches go over on `jobs`, and come back on `done` (with their text, or
/// written already when the worker owns the writer).
struct Worker<W> {
    jobs: SyncSender<Job>,
    done: Receiver<Job>,
    handle: Handle<W>,
}

enum Handle<W> {
    /// A worker that only formats.
    Formats(JoinHandle<()>),
    /// A worker that owns the writer: it hands it back, with its first write error, when
    /// `jobs` closes (`None` if it never got the writer).
    Writes(JoinHandle<Option<(W, Option<io::Error>)>>),
}

/// The worker's loop: format the jobs that come unformatted, write each job's text to `w` (if
/// it owns the writer) in the order the jobs come, and hand every job back. A write error stops
/// it (the sink then writes nothing more).
fn serve<F: Records, V: Write>(
    jobs: Receiver<Job>,
    done: Sender<Job>,
    mut fmt: F,
    width: usize,
    mut w: Option<V>,
) -> Option<(V, Option<io::Error>)> {
    while let Ok(mut job) = jobs.recv() {
        if !job.formatted {
            job.format(&mut fmt, width);
        }
        if let Some(v) = w.as_mut() {
            if let Err(e) = v.write_all(job.out.bytes()) {
                return w.map(|w| (w, Some(e)));
            }
        }
        if done.send(job).is_err() {
            break;
        }
    }
    w.map(|w| (w, None))
}

/// Batches the worker holds at most (one being worked on, the others waiting): enough that it
/// does not run dry while this thread formats a batch itself.
const WORKER_JOBS: usize = 3;
/// Batches handed on whose text is not written yet, at most.
const IN_FLIGHT: usize = 5;

/// Batches snapshots, has them formatted by `F` (on a worker thread once a batch fills, or
/// here while the worker is behind), and writes the text to `W` in order: here, or on the
/// worker once it owns the writer ([`Pipe::writer_thread`]).
pub(crate) struct Pipe<W: Write, F: Records> {
    /// `None` while the worker owns it, and once `finish` has taken it.
    w: Option<W>,
    /// True once `finish` has run.
    closed: bool,
    error: Option<io::Error>,
    /// The formatter of this thread.
    fmt: F,
    worker: Option<Worker<W>>,
    /// False once a worker could not be started: every batch is then formatted here.
    spawn: bool,
    /// True once the text before the first record is formatted.
    started: bool,
    /// The batch being filled.
    batch: Job,
    /// Batches handed on, oldest first (when the worker only formats), and how many of them
    /// the worker has.
    slots: VecDeque<Slot>,
    at_worker: usize,
    /// Jobs done with, for reuse.
    spare: Vec<Job>,
    /// The last clock taken, and whether any record was handed on before the batch.
    last: Option<u64>,
    shipped: bool,
    /// The values of the last record handed on.
    prev: Vec<u64>,
    /// Indices into the snapshot of the selected signals.
    sel: Vec<usize>,
    /// True when `sel` is `0..sel.len()`.
    identity: bool,
    /// The selected signals as a probe's wanted set.
    wanted: u64,
    /// Clocks in a full batch.
    cap: usize,
    /// The window's clocks: others are not recorded.
    clocks: ClockRange,
}

impl<W: Write, F: Records> Pipe<W, F> {
    pub(crate) fn new(w: W, fmt: F, sel: Vec<usize>, clocks: ClockRange) -> Pipe<W, F> {
        let cap = fmt
            .batch_clocks()
            .unwrap_or((BATCH_BYTES / (8 * (sel.len() + 1))).clamp(64, 1 << 16));
        Pipe {
            w: Some(w),
            closed: false,
            error: None,
            fmt,
            worker: None,
            spawn: true,
            started: false,
            batch: Job::default(),
            slots: VecDeque::new(),
            at_worker: 0,
            spare: Vec::new(),
            last: None,
            shipped: false,
            prev: Vec::new(),
            identity: sel.iter().enumerate().all(|(k, &i)| k == i),
            wanted: crate::window::wanted(&sel),
            sel,
            cap,
            clocks,
        }
    }

    /// The formatter, before anything is formatted (for settings).
    pub(crate) fn formatter(&mut self) -> Option<&mut F> {
        if self.started {
            return None;
        }
        Some(&mut self.fmt)
    }

    /// True once a write has failed; the sink then writes nothing more.
    #[inline]
    pub(crate) fn failed(&self) -> bool {
        self.error.is_some()
    }

    /// The sinks' [`shadelsi_hw::Probe::wanted`]: the selected signals.
    #[inline(always)]
    pub(crate) fn wanted(&self) -> u64 {
        self.wanted
    }

    /// The sinks' probe: add the snapshot `values` of `clock` if the window holds it and no
    /// write has failed.
    #[inline]
    pub(crate) fn clock(&mut self, clock: u64, values: &[u64]) {
        if self.clocks.contains(clock) && !self.failed() {
            self.push(clock, values);
        }
    }

    /// Add the snapshot `values` of `clock`.
    #[inline]
    fn push(&mut self, clock: u64, values: &[u64]) {
        if F::MONOTONIC && self.last.is_some_and(|l| clock <= l) {
            return;
        }
        self.last = Some(clock);
        let b = &mut self.batch;
        if b.clocks.is_empty() {
            b.clocks.reserve(self.cap);
            b.values.reserve(self.cap * self.sel.len());
        }
        b.clocks.push(clock);
        if self.identity {
            b.values.extend_from_slice(&values[..self.sel.len()]);
        } else {
            b.values.extend(self.sel.iter().map(|&i| values[i]));
        }
        if b.clocks.len() >= self.cap {
            self.ship();
        }
    }

    /// Append the text before the first record to `out`, once.
    fn start(&mut self, out: &mut Chunk) {
        if !self.started {
            self.started = true;
            self.fmt.start(out);
        }
    }

    /// Hand the batch on (to the worker if it has room, else formatted here), and write the
    /// text of the batches done.
    #[cold]
    #[inline(never)]
    fn ship(&mut self) {
        let next = self.spare.pop().unwrap_or_default();
        let mut job = mem::replace(&mut self.batch, next);
        if self.error.is_some() || job.clocks.is_empty() {
            self.recycle(job);
            return;
        }
        // The text before the first record goes first in the first batch's text.
        self.start(&mut job.out);
        let width = self.sel.len();
        job.first = !self.shipped;
        job.prev.clear();
        job.prev.extend_from_slice(&self.prev);
        self.shipped = true;
        self.prev.clear();
        self.prev
            .extend_from_slice(&job.values[job.values.len() - width..]);
        if self.w.is_none() {
            self.ship_to_writer(job);
            return;
        }
        if self.worker.is_none() && self.spawn {
            self.start_worker();
        }
        let mut job = Some(job);
        if let Some(wk) = self
            .worker
            .as_ref()
            .filter(|_| self.at_worker < WORKER_JOBS)
        {
            if let Some(j) = job.take() {
                match wk.jobs.send(j) {
                    Ok(()) => {
                        self.slots.push_back(Slot::Worker);
                        self.at_worker += 1;
                    }
                    Err(mpsc::SendError(j)) => job = Some(j),
                }
            }
        }
        if let Some(mut j) = job {
            j.format(&mut self.fmt, width);
            self.slots.push_back(Slot::Here(j));
        }
        self.drain(IN_FLIGHT);
    }

    /// Hand `job` to the worker that owns the writer: formatted here first while the worker
    /// is behind, so that the two threads share the formatting. Waits while [`IN_FLIGHT`]
    /// batches are on their way.
    fn ship_to_writer(&mut self, mut job: Job) {
        let Some(wk) = &self.worker else {
            return self.recycle(job);
        };
        let mut back = Vec::new();
        back.extend(wk.done.try_iter());
        self.at_worker -= back.len();
        if self.at_worker >= WORKER_JOBS {
            job.format(&mut self.fmt, self.sel.len());
        }
        let sent = wk.jobs.send(job).is_ok();
        for j in back {
            self.recycle(j);
        }
        if sent {
            self.at_worker += 1;
        } else {
            // The worker stopped at a write error: take the error (and the writer) back.
            self.stop_worker();
        }
    }

    /// Write the text of the batches done, oldest first, until at most `keep` are in flight
    /// (waiting for the worker when that needs it).
    fn drain(&mut self, keep: usize) {
        while let Some(slot) = self.slots.pop_front() {
            let wait = self.slots.len() >= keep;
            match slot {
                Slot::Here(job) => self.write_job(job),
                Slot::Worker => {
                    let got = match &self.worker {
                        Some(wk) if wait => wk.done.recv().ok(),
                        Some(wk) => wk.done.try_recv().ok(),
                        None => None,
                    };
                    match got {
                        Some(job) => {
                            self.at_worker -= 1;
                            self.write_job(job);
                        }
                        None if wait => {
                            // The worker is gone with the batch: nothing more can be written
                            // in order.
                            self.at_worker -= 1;
                            self.lost_worker();
                        }
                        None => {
                            self.slots.push_front(Slot::Worker);
                            return;
                        }
                    }
                }
            }
        }
    }

    /// Start a worker that only formats.
    fn start_worker(&mut self) {
        let (jobs, job_rx) = mpsc::sync_channel::<Job>(WORKER_JOBS);
        let (done_tx, done) = mpsc::channel::<Job>();
        let fmt = self.fmt.clone();
        let width = self.sel.len();
        let spawned = thread::Builder::new()
            .name("shadelsi-trace".to_string())
            .spawn(move || {
                serve::<F, io::Sink>(job_rx, done_tx, fmt, width, None);
            });
        match spawned {
            Ok(handle) => {
                self.worker = Some(Worker {
                    jobs,
                    done,
                    handle: Handle::Formats(handle),
                })
            }
            // No thread: format here from now on.
            Err(_) => self.spawn = false,
        }
    }

    fn lost_worker(&mut self) {
        if self.error.is_none() {
            self.error = Some(io::Error::other("the trace formatting thread stopped"));
        }
    }

    /// Write the text of `job` and keep the job for reuse.
    fn write_job(&mut self, job: Job) {
        self.write(job.out.bytes());
        self.recycle(job);
    }

    fn recycle(&mut self, mut job: Job) {
        job.clocks.clear();
        job.values.clear();
        job.formatted = false;
        job.out.pos = 0;
        self.spare.push(job);
    }

    fn write(&mut self, bytes: &[u8]) {
        if self.error.is_some() || bytes.is_empty() {
            return;
        }
        if let Some(w) = self.w.as_mut() {
            if let Err(e) = w.write_all(bytes) {
                self.error = Some(e);
            }
        }
    }

    /// Stop the worker (after it has done what it holds) and take back the writer it owns,
    /// with its write error.
    fn stop_worker(&mut self) {
        let Some(wk) = self.worker.take() else {
            return;
        };
        drop(wk.jobs);
        for job in wk.done.iter() {
            self.at_worker = self.at_worker.saturating_sub(1);
            self.recycle(job);
        }
        match wk.handle {
            Handle::Formats(h) => {
                if h.join().is_err() {
                    self.lost_worker();
                }
            }
            Handle::Writes(h) => match h.join() {
                Ok(Some((w, e))) => {
                    self.w = Some(w);
                    if self.error.is_none() {
                        self.error = e;
                    }
                }
                // The writer is lost with the thread.
                Ok(None) | Err(_) => self.lost_worker(),
            },
        }
    }

    /// Format and write everything still pending and the end of the trace; stop the worker.
    fn close(&mut self) {
        self.closed = true;
        self.ship();
        self.drain(0);
        self.stop_worker();
        if self.error.is_some() {
            return;
        }
        let mut end = self.spare.pop().unwrap_or_default().out;
        end.pos = 0;
        self.start(&mut end);
        self.fmt.end(self.last, &mut end);
        self.write(end.bytes());
    }

    /// Write what is pending and return the writer, or the first error.
    pub(crate) fn finish(mut self) -> io::Result<W> {
        self.close();
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.w
            .take()
            .ok_or_else(|| io::Error::other("the trace writer was already taken"))
    }
}

impl<W: Write + Send + 'static, F: Records> Pipe<W, F> {
    /// Hand the writer to a worker thread, which then writes the text as well as formatting
    /// it: the calling thread only batches the values (and formats a batch while the worker
    /// is behind). Only before the first batch; if no thread can be started, nothing changes.
    pub(crate) fn writer_thread(&mut self) {
        if self.started || self.worker.is_some() || self.w.is_none() {
            return;
        }
        let (jobs, job_rx) = mpsc::sync_channel::<Job>(IN_FLIGHT);
        let (done_tx, done) = mpsc::channel::<Job>();
        // The writer goes over only once the thread is there (a failed spawn would drop it).
        let (give, take) = mpsc::sync_channel::<W>(1);
        let fmt = self.fmt.clone();
        let width = self.sel.len();
        let spawned = thread::Builder::new()
            .name("shadelsi-trace".to_string())
            .spawn(move || {
                let w = take.recv().ok()?;
                serve(job_rx, done_tx, fmt, width, Some(w))
            });
        let Ok(handle) = spawned else {
            return;
        };
        if let Some(w) = self.w.take() {
            if let Err(mpsc::SendError(w)) = give.send(w) {
                // The thread is gone already: keep writing here.
                self.w = Some(w);
                return;
            }
        }
        self.worker = Some(Worker {
            jobs,
            done,
            handle: Handle::Writes(handle),
        });
    }
}

impl<W: Write, F: Records> Drop for Pipe<W, F> {
    /// A sink dropped without `finish` still writes what it holds (as a `BufWriter` does);
    /// errors are ignored there. While unwinding from a panic only the worker is stopped.
    fn drop(&mut self) {
        if self.closed {
            return;
        }
        if thread::panicking() {
            self.stop_worker();
            return;
        }
        self.close();
    }
}
