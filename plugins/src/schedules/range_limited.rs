//! Range-limited communication: an edge exists while its agents are close enough.

use serde::{Deserialize, Serialize};

use cohort::graph::CommGraph;
use cohort::prelude::*;
use cohort::schedule::Outline;

/// Agent i receives from agent j while they are within range: the edge appears when
/// |ξ_i − ξ_j| < `connect_range` and disappears when |ξ_i − ξ_j| > `disconnect_range`
/// (hysteresis, so that it does not flicker). No edge enters a leader. Checked after every
/// step; whether each graph has a spanning tree from the leaders is reported per interval in
/// the summary.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename = "RangeLimited", deny_unknown_fields)]
pub struct RangeLimitedSpec {
    /// The range under which an edge appears, m.
    pub connect_range: f64,
    /// The range over which it disappears (at least `connect_range`), m.
    pub disconnect_range: f64,
}

/// The most agents a range-limited network may have (its observers are laid out for every
/// ordered pair).
pub const MAX_AGENTS: usize = 300;

/// The built schedule.
pub struct RangeLimited {
    connect: f64,
    disconnect: f64,
    pairs: Vec<(usize, usize)>,
    linked: Vec<bool>,
    initialised: bool,
    current: Vec<CommGraph>,
    n: usize,
}

#[typetag::serde(name = "RangeLimited")]
impl ScheduleSpec for RangeLimitedSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn GraphSchedule>, BuildError> {
        ensure_positive("connect_range", self.connect_range)?;
        if !(self.disconnect_range.is_finite() && self.disconnect_range >= self.connect_range) {
            return Err(BuildError::field(
                "disconnect_range",
                format!("must be at least connect_range = {}, got {}", self.connect_range, self.disconnect_range),
            ));
        }
        let n = outline.agents.len();
        if n > MAX_AGENTS {
            return Err(BuildError::Other(format!(
                "a range-limited network may have at most {MAX_AGENTS} agents (every ordered pair is a possible edge), this one has {n}"
            )));
        }
        let pairs: Vec<(usize, usize)> = (0..n)
            .filter(|i| !outline.leaders.contains(i))
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (j, i)))
            .collect();
        Ok(Box::new(RangeLimited {
            connect: self.connect_range,
            disconnect: self.disconnect_range,
            linked: vec![false; pairs.len()],
            pairs,
            initialised: false,
            current: vec![CommGraph::empty("in range", n)],
            n,
        }))
    }
}

cohort::register_plugin!(Schedule, "RangeLimited", RangeLimitedSpec);

impl GraphSchedule for RangeLimited {
    fn graphs(&self) -> &[CommGraph] {
        &self.current
    }

    fn graph_at(&self, _t: f64) -> usize {
        0
    }

    fn next_switch(&self, _t: f64) -> Option<f64> {
        None
    }

    fn possible_edges(&self) -> Option<Vec<(usize, usize)>> {
        Some(self.pairs.clone())
    }

    fn update(&mut self, _t: f64, bodies: &[BodyState]) -> Option<CommGraph> {
        let mut changed = !self.initialised;
        self.initialised = true;
        for (k, &(j, i)) in self.pairs.iter().enumerate() {
            let d = (bodies[i].position - bodies[j].position).norm();
            let now = if self.linked[k] { d <= self.disconnect } else { d < self.connect };
            changed |= now != self.linked[k];
            self.linked[k] = now;
        }
        if !changed {
            return None;
        }
        let mut g = CommGraph::empty("in range", self.n);
        for (k, &(j, i)) in self.pairs.iter().enumerate() {
            if self.linked[k] {
                g.add_edge(j, i, 1.0);
            }
        }
        Some(g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn at(x: f64) -> BodyState {
        BodyState { position: Vector3::new(x, 0.0, 0.0), ..Default::default() }
    }

    #[test]
    fn edges_follow_the_range_with_hysteresis() {
        let agents = vec!["l".to_string(), "f".to_string()];
        let outline = Outline { agents: &agents, leaders: &[0], duration: 1.0 };
        let mut s = RangeLimitedSpec { connect_range: 2.0, disconnect_range: 3.0 }.build(&outline).unwrap();
        assert_eq!(s.possible_edges(), Some(vec![(0, 1)]), "no edge into the leader");
        let edges = |g: Option<CommGraph>| g.map(|g| g.edges().len());
        assert_eq!(edges(s.update(0.0, &[at(0.0), at(2.5)])), Some(0), "the first update gives the graph");
        assert_eq!(edges(s.update(0.1, &[at(0.0), at(1.9)])), Some(1), "connects under 2 m");
        assert_eq!(edges(s.update(0.2, &[at(0.0), at(2.9)])), None, "stays between 2 and 3 m");
        assert_eq!(edges(s.update(0.3, &[at(0.0), at(3.1)])), Some(0), "disconnects over 3 m");
        assert_eq!(edges(s.update(0.4, &[at(0.0), at(2.5)])), None, "and stays so between 2 and 3 m");
    }
}
