//! The time histories of a run as two tables, `agents` and `edges`: one row per sample per agent
//! and per observed edge, written as CSV or Parquet.

use std::path::{Path, PathBuf};

use super::Recorder;
use super::arrow_tables::{ArrowTablesSlot, MemorySink};
use super::csv_sink::CsvSink;
use super::parquet_sink::ParquetSink;
use super::table_writer::{Names, TableWriter};
use crate::build::{Access, Part};
use crate::error::RecordError;
use crate::run::RunView;
use crate::signal::{Bus, SignalEntry};

/// How a run's tables are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TableFormat {
    /// `agents.csv` and `edges.csv`: text, readable by anything, and readable up to the last
    /// sample even when the process was killed.
    #[default]
    Csv,
    /// `agents.parquet` and `edges.parquet`: typed columns (absent values are nulls), about
    /// 40 % of the bytes and no float formatting; for large runs (pandas, polars).
    Parquet,
}

impl TableFormat {
    /// The two files this format writes.
    pub fn files(self) -> [&'static str; 2] {
        match self {
            TableFormat::Csv => ["agents.csv", "edges.csv"],
            TableFormat::Parquet => ["agents.parquet", "edges.parquet"],
        }
    }
}

/// Writes a run's time histories in a folder: `agents.csv` and `edges.csv`, or with
/// [`TableFormat::Parquet`] the same columns in `agents.parquet` and `edges.parquet`.
///
/// `agents`: `t, agent, graph, x, y, z, vx, vy, vz, phi, theta, psi, formation_error,
/// formation_error_x, formation_error_y, formation_error_z`, then every recorded agent-bus
/// signal (for a vehicle: `thrust, tau_phi, tau_theta, tau_psi`, desired angles, ...). Positions
/// in m, velocities in m/s (inertial), angles in rad; a cell is empty where the agent has no such
/// signal.
///
/// `edges`: one row per sample per edge that carries an observer: `t, agent, neighbor,
/// active, range`, then every recorded edge-bus signal (`range_estimate`, ...).
///
/// The recorder copies each sample's numbers and a thread of its own encodes and writes them
/// (see `table_writer.rs`); [`finish`](Recorder::finish) waits for it, so the files are complete
/// once the run returns, also when it stopped early.
pub struct TableRecorder {
    target: Target,
    writer: Option<TableWriter>,
    agent_signals: Vec<SignalEntry>,
    agent_has: Vec<Vec<bool>>,
    edge_signals: Vec<SignalEntry>,
    edge_rows: Vec<(usize, Vec<bool>)>,
    /// The graphs whose names the writer has.
    graphs_named: usize,
}

/// Where a [`TableRecorder`] puts its tables.
enum Target {
    /// Files in a folder.
    Files(PathBuf, TableFormat),
    /// Arrow batches in memory, left in the slot when the run finishes.
    Memory(ArrowTablesSlot),
}

/// The recorder of `agents.csv` and `edges.csv` (a [`TableRecorder`] in its default format).
pub type CsvRecorder = TableRecorder;

impl TableRecorder {
    /// A recorder writing CSV files into `dir` (created if needed).
    pub fn new(dir: impl AsRef<Path>) -> Self {
        Self::with_format(dir, TableFormat::Csv)
    }

    /// A recorder writing `format` into `dir` (created if needed).
    pub fn with_format(dir: impl AsRef<Path>, format: TableFormat) -> Self {
        Self::to(Target::Files(dir.as_ref().to_path_buf(), format))
    }

    /// A recorder that writes no file but keeps the two tables in memory as Arrow record
    /// batches (the same batches `agents.parquet` and `edges.parquet` are written from), left in
    /// the returned slot when the run finishes.
    pub fn in_memory() -> (Self, ArrowTablesSlot) {
        let slot = ArrowTablesSlot::default();
        (Self::to(Target::Memory(slot.clone())), slot)
    }

    fn to(target: Target) -> Self {
        TableRecorder {
            target,
            writer: None,
            agent_signals: Vec::new(),
            agent_has: Vec::new(),
            edge_signals: Vec::new(),
            edge_rows: Vec::new(),
            graphs_named: 0,
        }
    }
}

/// The columns of `agents` that every agent has, before its recorded signals.
const AGENT_COLUMNS: &str = "t, agent, graph, x, y, z, vx, vy, vz, phi, theta, psi, \
     formation_error, formation_error_x, formation_error_y, formation_error_z";

fn recorded(entries: &[SignalEntry]) -> Vec<SignalEntry> {
    entries.iter().filter(|e| e.record.is_some()).cloned().collect()
}

impl Recorder for TableRecorder {
    fn start(&mut self, net: &RunView<'_>) -> Result<(), RecordError> {
        if let Target::Files(dir, _) = &self.target {
            std::fs::create_dir_all(dir).map_err(|source| RecordError::Io { path: dir.clone(), source })?;
        }
        self.agent_signals = recorded(net.layouts().agent.entries());
        self.edge_signals = recorded(net.layouts().edge.entries());
        self.agent_has = (0..net.agent_count())
            .map(|i| self.agent_signals.iter().map(|s| net.agent_writes(i, &s.name)).collect())
            .collect();
        self.edge_rows = net
            .edges()
            .iter()
            .enumerate()
            .filter(|(_, e)| e.has_observer && !e.from_reference)
            .map(|(k, e)| {
                let has = self
                    .edge_signals
                    .iter()
                    .map(|s| {
                        s.name == crate::build::FORMATION_OFFSET
                            || ([crate::build::MESSAGE_AGE, crate::build::PACKET_LOST].contains(&s.name.as_str())
                                && net.link_stats(k).is_some())
                            || net.ports(e.receiver).iter().any(|p| {
                                p.bus == Bus::Edge
                                    && p.access == Access::Write
                                    && p.name == s.name
                                    && matches!(p.part, Part::EdgeSensor(_) | Part::EdgeObserver)
                            })
                    })
                    .collect();
                (k, has)
            })
            .collect();

        let mut header: Vec<String> = AGENT_COLUMNS.split(", ").map(String::from).collect();
        for s in &self.agent_signals {
            header.extend(s.record.as_ref().expect("recorded").0.iter().cloned());
        }
        let agent_header = header;
        let mut header: Vec<String> =
            ["t", "agent", "neighbor", "active", "range"].iter().map(|s| s.to_string()).collect();
        for s in &self.edge_signals {
            header.extend(s.record.as_ref().expect("recorded").0.iter().cloned());
        }
        let edge_header = header;
        let names = Names {
            agents: net.agent_names().to_vec(),
            nodes: (0..net.agent_count() + net.reference_names().len()).map(|k| net.node_name(k).to_string()).collect(),
            graphs: net.topologies().map(|g| g.name().to_string()).collect(),
            agent_width: agent_header.len() - 3,
            edge_width: edge_header.len() - 4,
        };
        self.graphs_named = names.graphs.len();
        self.writer = Some(match &self.target {
            Target::Files(dir, TableFormat::Csv) => {
                TableWriter::start(names, CsvSink::create(dir, &agent_header, &edge_header)?)?
            }
            Target::Files(dir, TableFormat::Parquet) => {
                TableWriter::start(names, ParquetSink::create(dir, &agent_header, &edge_header)?)?
            }
            Target::Memory(slot) => {
                TableWriter::start(names, MemorySink::new(&agent_header, &edge_header, slot.clone()))?
            }
        });
        Ok(())
    }

    fn sample(&mut self, t: f64, net: &RunView<'_>) -> Result<(), RecordError> {
        let Some(writer) = self.writer.as_mut() else {
            return Err(RecordError::Other("the table recorder was not started".into()));
        };
        let mut block = writer.block()?;
        block.t = t;
        block.graph = net.active_graph();
        let before = block.new_graphs.len();
        block.new_graphs.extend(net.topologies().skip(self.graphs_named).map(|g| g.name().to_string()));
        self.graphs_named += block.new_graphs.len() - before;
        let row = &mut block.agents;
        for i in 0..net.agent_count() {
            let b = net.body(i);
            row.extend(b.position.iter().chain(b.velocity.iter()).chain(b.euler.iter()));
            match net.formation_error(i, t) {
                Some(e) => {
                    row.push(e.norm());
                    row.extend(e.iter());
                }
                None => row.extend([f64::NAN; 4]),
            }
            let bus = net.agent_bus(i);
            for (s, has) in self.agent_signals.iter().zip(&self.agent_has[i]) {
                if *has {
                    row.extend(&bus[s.offset..s.offset + s.dim]);
                } else {
                    row.extend(std::iter::repeat_n(f64::NAN, s.dim));
                }
            }
        }
        let row = &mut block.edges;
        for (e, has) in &self.edge_rows {
            let info = net.edge_info(*e);
            if !info.assigned {
                continue; // a free edge slot
            }
            let active = if net.edge_active(*e) { 1.0 } else { 0.0 };
            row.extend([info.receiver as f64, info.sender as f64, active, net.edge_range(*e)]);
            let bus = net.edge_bus(*e);
            for (s, has) in self.edge_signals.iter().zip(has) {
                if *has {
                    row.extend(&bus[s.offset..s.offset + s.dim]);
                } else {
                    row.extend(std::iter::repeat_n(f64::NAN, s.dim));
                }
            }
        }
        writer.write(block)
    }

    fn finish(&mut self, _net: &RunView<'_>) -> Result<(), RecordError> {
        self.writer.as_mut().map_or(Ok(()), TableWriter::stop)
    }
}
