//! `agents.parquet` and `edges.parquet`: the table writer's Parquet encoding, for runs too large
//! for text (the paper run's tables take 4.1 MB instead of 10.9 MB, and no float is formatted).
//!
//! The columns are those of the CSV files, with their types (`arrow_rows.rs`, which gathers
//! them). The leading columns (time and names, which repeat from row to row) are
//! dictionary-encoded, the numbers plain, and every page is compressed with LZ4. Rows go to disk
//! in row groups of [`GROUP_ROWS`] as the run goes; the file's footer, without which a reader
//! sees nothing, is written when the run ends, also when it stopped early or failed (only a
//! killed process leaves a file that does not open: the CSV files stay the default for that
//! reason).

use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use parquet::schema::types::ColumnPath;

use super::arrow_rows::{ArrowRows, RunRows, TableKind};
use super::table_writer::{Block, Names, TableSink};
use crate::error::RecordError;

/// The rows of one row group.
const GROUP_ROWS: usize = 1 << 16;

/// One Parquet file being written.
struct ParquetFile {
    path: PathBuf,
    writer: Option<ArrowWriter<File>>,
}

impl ParquetFile {
    fn create(
        dir: &Path,
        name: &str,
        rows: &ArrowRows,
        kind: TableKind,
        header: &[String],
    ) -> Result<Self, RecordError> {
        let path = dir.join(name);
        let file = File::create(&path).map_err(|source| RecordError::Io { path: path.clone(), source })?;
        let mut properties = WriterProperties::builder()
            .set_compression(Compression::LZ4_RAW)
            .set_dictionary_enabled(false)
            .set_max_row_group_row_count(Some(GROUP_ROWS))
            .set_created_by(format!("cohort {}", env!("CARGO_PKG_VERSION")));
        for name in &header[..kind.leading().min(header.len())] {
            properties = properties.set_column_dictionary_enabled(ColumnPath::from(name.as_str()), true);
        }
        let properties = properties.build();
        let writer = ArrowWriter::try_new(file, rows.schema().clone(), Some(properties)).map_err(|e| fail(&path, e))?;
        Ok(ParquetFile { path, writer: Some(writer) })
    }

    /// Hands a batch of rows to the Parquet writer, which encodes them then: often enough that
    /// the encoding runs beside the simulation rather than all at the end.
    fn write(&mut self, batch: &RecordBatch) -> Result<(), RecordError> {
        match self.writer.as_mut() {
            Some(w) => w.write(batch).map_err(|e| fail(&self.path, e)),
            None => Err(fail(&self.path, "the file was already closed")),
        }
    }

    /// Writes the last rows and the footer.
    fn close(&mut self, rows: &mut ArrowRows) -> Result<(), RecordError> {
        let flushed = match rows.take() {
            Ok(Some(batch)) => self.write(&batch),
            Ok(None) => Ok(()),
            Err(e) => Err(fail(&self.path, e)),
        };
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
    rows: RunRows,
    agents: ParquetFile,
    edges: ParquetFile,
}

impl ParquetSink {
    /// Creates `agents.parquet` and `edges.parquet` in `dir` with the columns of the headers.
    pub fn create(dir: &Path, agent_header: &[String], edge_header: &[String]) -> Result<Self, RecordError> {
        let rows = RunRows::new(agent_header, edge_header);
        Ok(ParquetSink {
            agents: ParquetFile::create(dir, "agents.parquet", &rows.agents, TableKind::Agents, agent_header)?,
            edges: ParquetFile::create(dir, "edges.parquet", &rows.edges, TableKind::Edges, edge_header)?,
            rows,
        })
    }
}

impl TableSink for ParquetSink {
    fn write(&mut self, names: &Names, block: &Block) -> Result<(), RecordError> {
        let (agents, edges) = (&mut self.agents, &mut self.edges);
        self.rows.push_block(names, block, |kind, batch| match kind {
            TableKind::Agents => agents.write(&batch),
            TableKind::Edges => edges.write(&batch),
        })
    }

    fn finish(&mut self) -> Result<(), RecordError> {
        let agents = self.agents.close(&mut self.rows.agents);
        let edges = self.edges.close(&mut self.rows.edges);
        agents.and(edges)
    }
}
