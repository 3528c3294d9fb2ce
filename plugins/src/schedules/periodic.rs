//! A periodic schedule: graph k of a list on [kP, (k+1)P), cycling through the list.
//!
//! The paper's Section 5 switches every 5 s through G_(1), …, G_(4).

use serde::{Deserialize, Serialize};

use cohort::graph::{CommGraph, GraphSpec};
use cohort::prelude::*;
use cohort::schedule::Outline;

/// Cycles through a list of graphs, each for `period` seconds (the paper's Section 5).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PeriodicSpec {
    /// P > 0, the time each graph lasts, s.
    pub period: f64,
    /// The graphs, in the order they come.
    pub graphs: Vec<GraphSpec>,
}

/// The built schedule.
pub struct Periodic {
    period: f64,
    graphs: Vec<CommGraph>,
}

#[cohort::plugin("Periodic", contract = &[])]
impl ScheduleSpec for PeriodicSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        ensure_positive("period", self.period)?;
        if outline.duration / self.period > 1e7 {
            return Err(BuildError::field(
                "period",
                format!(
                    "is {} s: {:.1e} switches over the {} s run, more than 1e7 (each switch ends an RK4 step)",
                    self.period,
                    outline.duration / self.period,
                    outline.duration
                ),
            ));
        }
        if self.graphs.is_empty() {
            return Err(BuildError::field("graphs", "must list at least one graph"));
        }
        Ok(Box::new(Periodic { period: self.period, graphs: super::build_graphs(&self.graphs, outline.agents)? }))
    }
}

impl Periodic {
    /// The index of the interval [kP, (k+1)P) holding t (a time within 1e-9 P of a switch
    /// counts as the switch).
    fn interval(&self, t: f64) -> u64 {
        (t / self.period + 1e-9).floor().max(0.0) as u64
    }
}

impl GraphSchedule for Periodic {
    fn graphs(&self) -> &[CommGraph] {
        &self.graphs
    }

    fn graph_at(&self, t: f64) -> usize {
        (self.interval(t) % self.graphs.len() as u64) as usize
    }

    fn next_switch(&self, t: f64) -> Option<f64> {
        if self.graphs.len() < 2 {
            return None;
        }
        Some((self.interval(t) + 1) as f64 * self.period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycles_through_its_graphs_and_switches_on_the_period() {
        let agents: Vec<String> = vec!["a".into(), "b".into()];
        let g = |name: &str| GraphSpec { name: name.into(), receives: Default::default() };
        let spec = PeriodicSpec { period: 5.0, graphs: vec![g("G1"), g("G2"), g("G3")] };
        let s =
            spec.build(&Outline { agents: &agents, leaders: &[0], duration: 20.0, seed: Default::default() }).unwrap();
        assert_eq!([0.0, 4.999, 5.0, 10.0, 15.0, 16.0].map(|t| s.graph_at(t)), [0, 0, 1, 2, 0, 0]);
        assert_eq!(s.next_switch(0.0), Some(5.0));
        assert_eq!(s.next_switch(5.0), Some(10.0));
        assert_eq!(s.switches_until(20.0), vec![5.0, 10.0, 15.0, 20.0]);
    }
}
