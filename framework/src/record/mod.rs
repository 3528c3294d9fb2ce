//! Recording a run: what is sampled, and where it goes (CSV or Parquet tables, a summary, a viewer).

mod arrow_rows;
mod arrow_tables;
mod csv_sink;
mod excitation_summary;
mod link_summary;
mod parquet_sink;
mod range_signal;
#[cfg(feature = "rerun")]
pub mod rerun;
mod run_folder;
mod run_tables;
mod separation;
mod summary;
mod summary_file;
mod switch_summary;
mod table_writer;

pub use arrow_tables::{ArrowTable, ArrowTablesSlot, RunArrowTables};
pub use excitation_summary::{EdgeExcitation, ExcitationSummary};
pub use link_summary::{EdgeLinkSummary, LinkSummary};
pub use run_folder::{RunFolder, RunFolderError};
pub use run_tables::{CsvRecorder, TableFormat, TableRecorder};
pub use separation::{BRUTE_FORCE_AGENTS, SeparationSummary, closest_pair};
pub use summary::{
    AgentSummary, DEFAULT_RANGE_TOLERANCE, EdgeRangeError, FlagSummary, IntegratorSummary, MetricValues,
    PeakWhileRaised, RangeSummary, SettleTime, Summary, SummaryRecorder, SwitchError, UnreachableInterval,
};
pub use summary_file::{RunSummaryFile, Status, SweepRunSummaryFile};
pub use switch_summary::{GraphSwitch, LISTED_EDGES, edge_changes};

use crate::error::RecordError;
use crate::run::RunView;

/// Something that watches a run at its sampling times.
///
/// Every call comes right after an evaluation of the run at exactly (t, x), so everything the
/// [`RunView`] shows (bodies, buses, the active graph) belongs to that instant.
pub trait Recorder {
    /// The recorder's sampling period, s; `None` for the spec's `sample_period`. Every sampling
    /// time is a time the integrator lands on: a period that is a multiple of the step leaves
    /// the trajectory exactly as without the recorder.
    fn period(&self) -> Option<f64> {
        None
    }

    /// Called once before the first sample.
    fn start(&mut self, _run: &RunView<'_>) -> Result<(), RecordError> {
        Ok(())
    }

    /// One sample at time t (every number is finite; the state is `run.x()`).
    fn sample(&mut self, t: f64, run: &RunView<'_>) -> Result<(), RecordError>;

    /// Called right after the graph switched at time t (after the evaluation at t with the new
    /// graph); a sample at t, if any, follows.
    fn switched(&mut self, _t: f64, _run: &RunView<'_>) -> Result<(), RecordError> {
        Ok(())
    }

    /// Called once at the end, also when the run stopped early; flush files here.
    fn finish(&mut self, _run: &RunView<'_>) -> Result<(), RecordError> {
        Ok(())
    }
}
