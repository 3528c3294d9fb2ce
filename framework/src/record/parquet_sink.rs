//! `agents.parquet` and `edges.parquet`: the table writer's Parquet encoding, for runs too large
//! for text (the paper run's tables take 4.1 MB instead of 10.9 MB, and no float is formatted).
//!
//! The columns are those of the CSV files, with their types: `t` and the numbers as 64-bit
//! floats (an absent value, an empty cell in the CSV, is a null), `agent`, `graph` and
//! `neighbor` as text, `active` as a boolean. The leading columns (time and names, which repeat
//! from row to row) are dictionary-encoded, the numbers plain, and every page is compressed
//! with LZ4. Rows go to disk in row groups of [`GROUP_ROWS`] as the run goes; the file's
//! footer, without which a reader sees nothing, is written when the run ends, also when it
//! stopped early or failed (only a killed process leaves a file that does not open: the CSV
//! files stay the default for that reason).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use parquet::schema::types::ColumnPath;

use super::table_writer::{Block, Names, TableSink};
use crate::error::RecordError;

/// The rows of one row group.
const GROUP_ROWS: usize = 1 << 16;

/// The rows gathered before they are handed to the Parquet writer, which encodes them then:
/// often enough that the encoding runs beside the simulation rather than all at the end.
const BATCH_ROWS: usize = 1 << 12;

/// The columns before the numbers: `agents` has `t, agent, graph`, `edges` has
/// `t, agent, neighbor, active`.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Agents,
    Edges,
}

/// One Parquet file being written, with the columns of its rows not yet written.
struct ParquetFile {
    path: PathBuf,
    kind: Kind,
    schema: SchemaRef,
    writer: Option<ArrowWriter<File>>,
    t: Float64Builder,
    /// `agent`, then `graph` (agents) or `neighbor` (edges).
    texts: [StringBuilder; 2],
    active: BooleanBuilder,
    numbers: Vec<Float64Builder>,
    rows: usize,
}

impl ParquetFile {
    fn create(dir: &Path, name: &str, kind: Kind, header: &[String]) -> Result<Self, RecordError> {
        let path = dir.join(name);
        let leading = if kind == Kind::Agents { 3 } else { 4 };
        let fields: Vec<Field> = header
            .iter()
            .enumerate()
            .map(|(k, h)| match k {
                0 => Field::new(h, DataType::Float64, false),
                1 | 2 => Field::new(h, DataType::Utf8, false),
                3 if kind == Kind::Edges => Field::new(h, DataType::Boolean, false),
                _ => Field::new(h, DataType::Float64, true),
            })
            .collect();
        let schema: SchemaRef = Arc::new(Schema::new(fields));
        let file = File::create(&path).map_err(|source| RecordError::Io { path: path.clone(), source })?;
        let mut properties = WriterProperties::builder()
            .set_compression(Compression::LZ4_RAW)
            .set_dictionary_enabled(false)
            .set_max_row_group_row_count(Some(GROUP_ROWS))
            .set_created_by(format!("cohort {}", env!("CARGO_PKG_VERSION")));
        for name in &header[..leading.min(header.len())] {
            properties = properties.set_column_dictionary_enabled(ColumnPath::from(name.as_str()), true);
        }
        let properties = properties.build();
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(properties)).map_err(|e| fail(&path, e))?;
        let width = header.len().saturating_sub(leading);
        Ok(ParquetFile {
            path,
            kind,
            schema,
            writer: Some(writer),
            t: Float64Builder::with_capacity(BATCH_ROWS),
            texts: [StringBuilder::new(), StringBuilder::new()],
            active: BooleanBuilder::new(),
            numbers: (0..width).map(|_| Float64Builder::with_capacity(BATCH_ROWS)).collect(),
            rows: 0,
        })
    }

    /// Appends one row: its time, its two texts, for an edge whether it is active, then its
    /// numbers (NaN for an absent value).
    fn push(&mut self, t: f64, texts: [&str; 2], active: bool, numbers: &[f64]) -> Result<(), RecordError> {
        self.t.append_value(t);
        self.texts[0].append_value(texts[0]);
        self.texts[1].append_value(texts[1]);
        if self.kind == Kind::Edges {
            self.active.append_value(active);
        }
        for (b, &v) in self.numbers.iter_mut().zip(numbers) {
            if v.is_nan() { b.append_null() } else { b.append_value(v) }
        }
        self.rows += 1;
        if self.rows >= BATCH_ROWS { self.flush_rows() } else { Ok(()) }
    }

    /// Hands the rows gathered so far to the Parquet writer as one batch.
    fn flush_rows(&mut self) -> Result<(), RecordError> {
        if self.rows == 0 {
            return Ok(());
        }
        let mut columns: Vec<ArrayRef> = vec![Arc::new(self.t.finish())];
        columns.extend(self.texts.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        if self.kind == Kind::Edges {
            columns.push(Arc::new(self.active.finish()));
        }
        columns.extend(self.numbers.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        self.rows = 0;
        let batch = RecordBatch::try_new(self.schema.clone(), columns).map_err(|e| fail(&self.path, e))?;
        match self.writer.as_mut() {
            Some(w) => w.write(&batch).map_err(|e| fail(&self.path, e)),
            None => Err(fail(&self.path, "the file was already closed")),
        }
    }

    /// Writes the last rows and the footer.
    fn close(&mut self) -> Result<(), RecordError> {
        let flushed = self.flush_rows();
        let closed = match self.writer.take() {
            Some(w) => w.close().map(|_| ()).map_err(|e| fail(&self.path, e)),
            None => Ok(()),
        };
        flushed.and(closed)
    }
}

fn fail(path: &Path, e: impl ToString) -> RecordError {
    RecordError::Io { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) }
}

/// The Parquet encoding of a run's tables.
pub(super) struct ParquetSink {
    agents: ParquetFile,
    edges: ParquetFile,
}

impl ParquetSink {
    /// Creates `agents.parquet` and `edges.parquet` in `dir` with the columns of the headers.
    pub fn create(dir: &Path, agent_header: &[String], edge_header: &[String]) -> Result<Self, RecordError> {
        Ok(ParquetSink {
            agents: ParquetFile::create(dir, "agents.parquet", Kind::Agents, agent_header)?,
            edges: ParquetFile::create(dir, "edges.parquet", Kind::Edges, edge_header)?,
        })
    }
}

impl TableSink for ParquetSink {
    fn write(&mut self, names: &Names, block: &Block) -> Result<(), RecordError> {
        let graph = names.graphs[block.graph].as_str();
        for (name, row) in names.agents.iter().zip(block.agents.chunks_exact(names.agent_width)) {
            self.agents.push(block.t, [name, graph], false, row)?;
        }
        for row in block.edges.chunks_exact(3 + names.edge_width) {
            let (receiver, sender) = (&names.nodes[row[0] as usize], &names.nodes[row[1] as usize]);
            self.edges.push(block.t, [receiver, sender], row[2] != 0.0, &row[3..])?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), RecordError> {
        let agents = self.agents.close();
        let edges = self.edges.close();
        agents.and(edges)
    }
}
