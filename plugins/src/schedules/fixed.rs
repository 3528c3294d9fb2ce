//! One graph for all time.

use serde::{Deserialize, Serialize};

use cohort::graph::{CommGraph, GraphSpec};
use cohort::prelude::*;
use cohort::schedule::Outline;

/// One graph for all time.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FixedSpec {
    /// The graph.
    pub graph: GraphSpec,
}

/// The built schedule.
pub struct Fixed {
    graphs: Vec<CommGraph>,
}

#[cohort::plugin("Fixed", contract = &[])]
impl ScheduleSpec for FixedSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        let graph = super::build_graph(&self.graph, &format!("graph ({})", self.graph.name), outline.agents)?;
        Ok(Box::new(Fixed { graphs: vec![graph] }))
    }
}

impl GraphSchedule for Fixed {
    fn graphs(&self) -> &[CommGraph] {
        &self.graphs
    }
    fn graph_at(&self, _t: f64) -> usize {
        0
    }
    fn next_switch(&self, _t: f64) -> Option<f64> {
        None
    }
}
