//! A run's table rows gathered as Arrow columns: what `agents.parquet` and `edges.parquet` are
//! written from, and what a program that keeps the tables in memory (the Python package) gets,
//! so that both hold the same numbers, bit for bit.
//!
//! The columns are those of the CSV files, with their types: `t` and the numbers as 64-bit
//! floats (an absent value, an empty cell in the CSV, is a null), `agent`, `graph` and
//! `neighbor` as text, `active` as a boolean.

use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};

use super::table_writer::{Block, Names};
use crate::error::RecordError;

/// The rows gathered before they are handed on as one batch.
pub(super) const BATCH_ROWS: usize = 1 << 12;

/// The columns before the numbers: `agents` has `t, agent, graph`, `edges` has
/// `t, agent, neighbor, active`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum TableKind {
    Agents,
    Edges,
}

impl TableKind {
    /// How many leading columns (time and names) come before the numbers.
    pub fn leading(self) -> usize {
        match self {
            TableKind::Agents => 3,
            TableKind::Edges => 4,
        }
    }
}

/// The schema of a table with these column names.
pub(super) fn schema(kind: TableKind, header: &[String]) -> SchemaRef {
    let fields: Vec<Field> = header
        .iter()
        .enumerate()
        .map(|(k, h)| match k {
            0 => Field::new(h, DataType::Float64, false),
            1 | 2 => Field::new(h, DataType::Utf8, false),
            3 if kind == TableKind::Edges => Field::new(h, DataType::Boolean, false),
            _ => Field::new(h, DataType::Float64, true),
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// The columns of the rows not yet handed on.
pub(super) struct ArrowRows {
    kind: TableKind,
    schema: SchemaRef,
    t: Float64Builder,
    /// `agent`, then `graph` (agents) or `neighbor` (edges).
    texts: [StringBuilder; 2],
    active: BooleanBuilder,
    numbers: Vec<Float64Builder>,
    rows: usize,
}

impl ArrowRows {
    pub fn new(kind: TableKind, header: &[String]) -> Self {
        let width = header.len().saturating_sub(kind.leading());
        ArrowRows {
            kind,
            schema: schema(kind, header),
            t: Float64Builder::with_capacity(BATCH_ROWS),
            texts: [StringBuilder::new(), StringBuilder::new()],
            active: BooleanBuilder::new(),
            numbers: (0..width).map(|_| Float64Builder::with_capacity(BATCH_ROWS)).collect(),
            rows: 0,
        }
    }

    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// Appends one row: its time, its two texts, for an edge whether it is active, then its
    /// numbers (NaN for an absent value). Returns whether a batch is full.
    pub fn push(&mut self, t: f64, texts: [&str; 2], active: bool, numbers: &[f64]) -> bool {
        self.t.append_value(t);
        self.texts[0].append_value(texts[0]);
        self.texts[1].append_value(texts[1]);
        if self.kind == TableKind::Edges {
            self.active.append_value(active);
        }
        for (b, &v) in self.numbers.iter_mut().zip(numbers) {
            if v.is_nan() { b.append_null() } else { b.append_value(v) }
        }
        self.rows += 1;
        self.rows >= BATCH_ROWS
    }

    /// The rows gathered so far as one batch (`None` if there are none).
    pub fn take(&mut self) -> Result<Option<RecordBatch>, ArrowError> {
        if self.rows == 0 {
            return Ok(None);
        }
        let mut columns: Vec<ArrayRef> = vec![Arc::new(self.t.finish())];
        columns.extend(self.texts.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        if self.kind == TableKind::Edges {
            columns.push(Arc::new(self.active.finish()));
        }
        columns.extend(self.numbers.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        self.rows = 0;
        RecordBatch::try_new(self.schema.clone(), columns).map(Some)
    }
}

/// Both tables' rows.
pub(super) struct RunRows {
    pub agents: ArrowRows,
    pub edges: ArrowRows,
}

impl RunRows {
    pub fn new(agent_header: &[String], edge_header: &[String]) -> Self {
        RunRows {
            agents: ArrowRows::new(TableKind::Agents, agent_header),
            edges: ArrowRows::new(TableKind::Edges, edge_header),
        }
    }

    /// Appends one sample's rows; `full` is called with each table whose batch filled up
    /// (`TableKind` and its batch).
    pub fn push_block(
        &mut self,
        names: &Names,
        block: &Block,
        mut full: impl FnMut(TableKind, RecordBatch) -> Result<(), RecordError>,
    ) -> Result<(), RecordError> {
        let arrow = |e: ArrowError| RecordError::Other(format!("cannot gather the table's rows: {e}"));
        let graph = names.graphs[block.graph].as_str();
        for (name, row) in names.agents.iter().zip(block.agents.chunks_exact(names.agent_width)) {
            if self.agents.push(block.t, [name, graph], false, row)
                && let Some(batch) = self.agents.take().map_err(arrow)?
            {
                full(TableKind::Agents, batch)?;
            }
        }
        for row in block.edges.chunks_exact(3 + names.edge_width) {
            let (receiver, sender) = (&names.nodes[row[0] as usize], &names.nodes[row[1] as usize]);
            if self.edges.push(block.t, [receiver, sender], row[2] != 0.0, &row[3..])
                && let Some(batch) = self.edges.take().map_err(arrow)?
            {
                full(TableKind::Edges, batch)?;
            }
        }
        Ok(())
    }
}
