//! `agents.csv` and `edges.csv`: the table writer's CSV encoding. Every number has Rust's
//! shortest round-trip `{}` form (so it reads back to the same bits); an absent value is an
//! empty cell.

use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::table_writer::{Block, Names, TableSink};
use crate::error::RecordError;

type Writer = csv::Writer<BufWriter<File>>;

/// One CSV file being written.
struct CsvFile {
    path: PathBuf,
    writer: Writer,
}

impl CsvFile {
    /// Creates `name` in `dir` and writes its header.
    fn create(dir: &Path, name: &str, header: &[String]) -> Result<Self, RecordError> {
        let path = dir.join(name);
        let file = File::create(&path).map_err(|source| RecordError::Io { path: path.clone(), source })?;
        let mut file =
            CsvFile { writer: csv::WriterBuilder::new().from_writer(BufWriter::with_capacity(1 << 16, file)), path };
        file.writer.write_record(header).map_err(|e| file.fail(e))?;
        Ok(file)
    }

    fn fail(&self, e: csv::Error) -> RecordError {
        RecordError::Io { path: self.path.clone(), source: std::io::Error::other(e) }
    }
}

/// The CSV encoding of a run's tables.
pub(super) struct CsvSink {
    agents: CsvFile,
    edges: CsvFile,
    cell: String,
}

impl CsvSink {
    /// Creates `agents.csv` and `edges.csv` in `dir` with their headers.
    pub fn create(dir: &Path, agent_header: &[String], edge_header: &[String]) -> Result<Self, RecordError> {
        Ok(CsvSink {
            agents: CsvFile::create(dir, "agents.csv", agent_header)?,
            edges: CsvFile::create(dir, "edges.csv", edge_header)?,
            cell: String::with_capacity(32),
        })
    }
}

impl TableSink for CsvSink {
    fn write(&mut self, names: &Names, block: &Block) -> Result<(), RecordError> {
        write_agents(names, block, &mut self.agents.writer, &mut self.cell).map_err(|e| self.agents.fail(e))?;
        write_edges(names, block, &mut self.edges.writer, &mut self.cell).map_err(|e| self.edges.fail(e))
    }

    fn finish(&mut self) -> Result<(), RecordError> {
        for file in [&mut self.agents, &mut self.edges] {
            file.writer.flush().map_err(|source| RecordError::Io { path: file.path.clone(), source })?;
        }
        Ok(())
    }
}

fn number(w: &mut Writer, cell: &mut String, v: f64) -> csv::Result<()> {
    if v.is_nan() {
        return w.write_field(b"");
    }
    cell.clear();
    let _ = write!(cell, "{v}");
    w.write_field(cell.as_bytes())
}

fn write_agents(names: &Names, block: &Block, w: &mut Writer, cell: &mut String) -> csv::Result<()> {
    let graph = names.graphs[block.graph].as_bytes();
    let width = names.agent_width;
    for (name, row) in names.agents.iter().zip(block.agents.chunks_exact(width)) {
        number(w, cell, block.t)?;
        w.write_field(name.as_bytes())?;
        w.write_field(graph)?;
        for v in row {
            number(w, cell, *v)?;
        }
        w.write_record(None::<&[u8]>)?;
    }
    Ok(())
}

fn write_edges(names: &Names, block: &Block, w: &mut Writer, cell: &mut String) -> csv::Result<()> {
    for row in block.edges.chunks_exact(3 + names.edge_width) {
        number(w, cell, block.t)?;
        w.write_field(names.nodes[row[0] as usize].as_bytes())?;
        w.write_field(names.nodes[row[1] as usize].as_bytes())?;
        w.write_field(if row[2] != 0.0 { b"1" } else { b"0" })?;
        for v in &row[3..] {
            number(w, cell, *v)?;
        }
        w.write_record(None::<&[u8]>)?;
    }
    Ok(())
}
