//! Graph schedules.

mod fixed;
mod periodic;
mod random;
mod range_limited;
mod scripted;
mod switching_sequence;

pub use fixed::{Fixed, FixedSpec};
pub use periodic::{Periodic, PeriodicSpec};
pub use random::RandomSwitchingSpec;
pub use range_limited::{RangeLimited, RangeLimitedSpec};
pub use scripted::ScriptedSpec;
pub use switching_sequence::SwitchingSequence;

use cohort::error::BuildError;
use cohort::graph::{CommGraph, GraphSpec};

/// Builds the graphs of a schedule's field `graphs`, naming the failing one in errors
/// (`graphs[1] (G2).receives.uav2`).
pub(crate) fn build_graphs(graphs: &[GraphSpec], agents: &[String]) -> Result<Vec<CommGraph>, BuildError> {
    graphs.iter().enumerate().map(|(k, g)| build_graph(g, &format!("graphs[{k}] ({})", g.name), agents)).collect()
}

/// Builds one graph, written in the schedule's field `field` (`graph` for `Fixed`), naming it
/// in errors.
pub(crate) fn build_graph(graph: &GraphSpec, field: &str, agents: &[String]) -> Result<CommGraph, BuildError> {
    let by_name = cohort::graph::index_of(agents);
    CommGraph::from_spec_indexed(graph, agents, &by_name).map_err(|e| match e {
        BuildError::Field { field: inner, message } => BuildError::Field { field: format!("{field}.{inner}"), message },
        other => other,
    })
}
