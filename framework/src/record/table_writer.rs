//! The thread that turns a run's samples into files (CSV text or Parquet columns), so that the
//! encoding (most of what recording costs) happens beside the simulation instead of inside it.
//!
//! The recorder hands over a [`Block`] of raw numbers per sample and takes an empty one back;
//! a few blocks circulate between the two threads, so after the first samples nothing is
//! allocated, and a slow disk only makes the recorder wait for a free block. What the thread
//! does with a block is its [`TableSink`]'s business (`csv_sink.rs`, `parquet_sink.rs`).

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

use crate::error::RecordError;

/// The blocks in circulation: enough for the writer to stay busy while the recorder fills one.
const BLOCKS: usize = 4;

/// The numbers of one sample, in row order. A NaN stands for an empty cell (the values
/// recorded are finite, which the run checks before every sample).
#[derive(Default)]
pub(super) struct Block {
    /// The sample's time.
    pub t: f64,
    /// The active graph (an index into [`Names::graphs`]).
    pub graph: usize,
    /// The names of graphs compiled since the last block (a state-dependent schedule makes new
    /// ones during the run), appended to [`Names::graphs`].
    pub new_graphs: Vec<String>,
    /// One row per agent, [`Names::agent_width`] numbers each.
    pub agents: Vec<f64>,
    /// One row per written edge: receiver, sender (node indices), active (0 or 1), then
    /// [`Names::edge_width`] numbers.
    pub edges: Vec<f64>,
}

/// The names the rows refer to by index, and the rows' widths.
pub(super) struct Names {
    pub agents: Vec<String>,
    pub nodes: Vec<String>,
    pub graphs: Vec<String>,
    pub agent_width: usize,
    pub edge_width: usize,
}

/// Blocks passed one way between the threads: a queue that never holds more than [`BLOCKS`]
/// (so it never allocates after its creation, unlike a channel's first wait) and can be closed.
struct Handover {
    queue: Mutex<(VecDeque<Box<Block>>, bool)>,
    ready: Condvar,
}

impl Handover {
    fn new() -> Arc<Self> {
        Arc::new(Handover { queue: Mutex::new((VecDeque::with_capacity(BLOCKS), false)), ready: Condvar::new() })
    }

    fn put(&self, block: Box<Block>) {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        q.0.push_back(block);
        self.ready.notify_one();
    }

    /// The next block; `None` once the queue is closed and empty.
    fn take(&self) -> Option<Box<Block>> {
        let mut q = self.queue.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if let Some(block) = q.0.pop_front() {
                return Some(block);
            }
            if q.1 {
                return None;
            }
            q = self.ready.wait(q).unwrap_or_else(|e| e.into_inner());
        }
    }

    fn close(&self) {
        self.queue.lock().unwrap_or_else(|e| e.into_inner()).1 = true;
        self.ready.notify_all();
    }
}

/// Closes the recorder's supply of empty blocks when the writer thread ends, however it ends.
struct CloseOnExit(Arc<Handover>);

impl Drop for CloseOnExit {
    fn drop(&mut self) {
        self.0.close();
    }
}

/// Where the writer thread puts the blocks: one encoding of `agents` and `edges` tables.
pub(super) trait TableSink: Send + 'static {
    /// Encodes one sample's rows.
    fn write(&mut self, names: &Names, block: &Block) -> Result<(), RecordError>;
    /// Flushes and closes the files (called once, also when the run stopped early).
    fn finish(&mut self) -> Result<(), RecordError>;
}

/// The recorder's end of the writer thread.
pub(super) struct TableWriter {
    full: Arc<Handover>,
    empty: Arc<Handover>,
    thread: Option<JoinHandle<Result<(), RecordError>>>,
}

impl TableWriter {
    /// Starts the thread handing every block to `sink`.
    pub fn start(names: Names, sink: impl TableSink) -> Result<Self, RecordError> {
        let (full, empty) = (Handover::new(), Handover::new());
        for _ in 0..BLOCKS {
            empty.put(Box::default());
        }
        let (from, to) = (full.clone(), empty.clone());
        let thread = std::thread::Builder::new()
            .name("cohort-tables".into())
            .spawn(move || {
                let _closes = CloseOnExit(to.clone());
                write_blocks(names, sink, &from, &to)
            })
            .map_err(|e| RecordError::Other(format!("cannot start the table writer thread: {e}")))?;
        Ok(TableWriter { full, empty, thread: Some(thread) })
    }

    /// An empty block to fill (waits while the writer holds them all).
    pub fn block(&mut self) -> Result<Box<Block>, RecordError> {
        match self.empty.take() {
            Some(block) => Ok(block),
            None => Err(self.stop().err().unwrap_or_else(|| RecordError::Other("the table writer stopped".into()))),
        }
    }

    /// Hands a filled block to the writer.
    pub fn write(&mut self, block: Box<Block>) -> Result<(), RecordError> {
        if self.thread.is_none() {
            return Err(RecordError::Other("the table writer stopped".into()));
        }
        self.full.put(block);
        Ok(())
    }

    /// Writes what was handed over, flushes the files and ends the thread; its first error, if
    /// any. Calling it again does nothing.
    pub fn stop(&mut self) -> Result<(), RecordError> {
        self.full.close();
        match self.thread.take().map(JoinHandle::join) {
            None => Ok(()),
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(RecordError::Other("the table writer thread panicked".into())),
        }
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

/// The thread's loop: encode every block it receives, hand it back empty, close at the end.
fn write_blocks(
    mut names: Names,
    mut sink: impl TableSink,
    full: &Handover,
    empty: &Handover,
) -> Result<(), RecordError> {
    let mut result = Ok(());
    while let Some(mut block) = full.take() {
        names.graphs.append(&mut block.new_graphs);
        if result.is_ok() {
            result = sink.write(&names, &block);
        }
        block.agents.clear();
        block.edges.clear();
        if result.is_err() {
            break;
        }
        empty.put(block);
    }
    // what was written stays readable: a sink closes its files also after a failed block
    let closed = sink.finish();
    result.and(closed)
}
