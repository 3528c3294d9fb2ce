//! The summary of a run: the numbers a control researcher checks first.
//!
//! [`types`] holds what a summary says (and `summary.json` is written from), [`accumulator`]
//! the recorder that computes it while the run goes, [`table`] its rendering for a terminal.
//! What it says of each agent beyond the formation and the inputs comes from the metrics its
//! parts declare ([`crate::metric`]): the summary itself knows no vehicle.

mod accumulator;
mod table;
mod types;
mod warnings;

pub use accumulator::SummaryRecorder;
pub use types::{
    AgentSummary, DEFAULT_RANGE_TOLERANCE, EdgeRangeError, FlagSummary, IntegratorSummary, MetricValues,
    PeakWhileRaised, RangeSummary, SettleTime, Summary, SwitchError, UnreachableInterval,
};
