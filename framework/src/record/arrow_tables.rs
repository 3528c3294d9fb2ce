//! A run's tables kept in memory as Arrow record batches (no file): the table writer's sink for
//! a program that hands the tables on (the Python package exports them as Arrow streams). The
//! batches are those `agents.parquet` and `edges.parquet` are written from (`arrow_rows.rs`).

use std::sync::{Arc, Mutex};

use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;

use super::arrow_rows::{RunRows, TableKind};
use super::table_writer::{Block, Names, TableSink};
use crate::error::RecordError;

/// One table: its schema and its rows in batches.
#[derive(Clone, Debug)]
pub struct ArrowTable {
    /// The columns and their types.
    pub schema: SchemaRef,
    /// The rows, in order.
    pub batches: Vec<RecordBatch>,
}

impl ArrowTable {
    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.batches.iter().map(RecordBatch::num_rows).sum()
    }
}

/// The two tables of a run, `agents` and `edges`.
#[derive(Clone, Debug)]
pub struct RunArrowTables {
    /// One row per sample per agent.
    pub agents: ArrowTable,
    /// One row per sample per observed edge.
    pub edges: ArrowTable,
}

/// Where a recorder that keeps its tables in memory leaves them when the run finishes
/// ([`TableRecorder::in_memory`](super::TableRecorder::in_memory)).
#[derive(Clone, Debug, Default)]
pub struct ArrowTablesSlot(Arc<Mutex<Option<RunArrowTables>>>);

impl ArrowTablesSlot {
    /// The tables, once the run has finished (`None` before, or if it never started).
    pub fn take(&self) -> Option<RunArrowTables> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

/// The in-memory sink of the table writer.
pub(super) struct MemorySink {
    rows: RunRows,
    agents: Vec<RecordBatch>,
    edges: Vec<RecordBatch>,
    slot: ArrowTablesSlot,
}

impl MemorySink {
    pub fn new(agent_header: &[String], edge_header: &[String], slot: ArrowTablesSlot) -> Self {
        MemorySink { rows: RunRows::new(agent_header, edge_header), agents: Vec::new(), edges: Vec::new(), slot }
    }
}

impl TableSink for MemorySink {
    fn write(&mut self, names: &Names, block: &Block) -> Result<(), RecordError> {
        let (agents, edges) = (&mut self.agents, &mut self.edges);
        self.rows.push_block(names, block, |kind, batch| {
            match kind {
                TableKind::Agents => agents.push(batch),
                TableKind::Edges => edges.push(batch),
            }
            Ok(())
        })
    }

    fn finish(&mut self) -> Result<(), RecordError> {
        let arrow = |e: arrow_schema::ArrowError| RecordError::Other(format!("cannot gather the table's rows: {e}"));
        self.agents.extend(self.rows.agents.take().map_err(arrow)?);
        self.edges.extend(self.rows.edges.take().map_err(arrow)?);
        let tables = RunArrowTables {
            agents: ArrowTable { schema: self.rows.agents.schema().clone(), batches: std::mem::take(&mut self.agents) },
            edges: ArrowTable { schema: self.rows.edges.schema().clone(), batches: std::mem::take(&mut self.edges) },
        };
        *self.slot.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(tables);
        Ok(())
    }
}
