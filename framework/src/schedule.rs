//! Graph schedules: the communication graph as a function of time.

use std::fmt::Debug;

use crate::error::BuildError;
use crate::graph::CommGraph;

/// The spec of a graph schedule.
#[typetag::serde]
pub trait ScheduleSpec: Debug + Send + Sync {
    /// Builds the schedule over the network's agents (graph nodes are agent indices).
    fn build(&self, agents: &[String]) -> Result<Box<dyn GraphSchedule>, BuildError>;
}

/// A piecewise-constant communication graph G(t): a finite list of graphs, and which one is
/// active on each interval [t_k, t_{k+1}) between switching times.
pub trait GraphSchedule: Send + Sync {
    /// The distinct graphs the schedule uses.
    fn graphs(&self) -> &[CommGraph];

    /// The index (in [`graphs`](GraphSchedule::graphs)) of the graph active at t; at a
    /// switching time, the graph that starts there.
    fn graph_at(&self, t: f64) -> usize;

    /// The first switching time strictly after t, if any.
    fn next_switch(&self, t: f64) -> Option<f64>;

    /// The switching times in (0, t_end], in order.
    fn switches_until(&self, t_end: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let mut t = 0.0;
        while let Some(s) = self.next_switch(t) {
            if s > t_end {
                break;
            }
            out.push(s);
            t = s;
        }
        out
    }
}
