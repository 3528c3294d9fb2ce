//! A schedule given as a sequence of switches: graph σ_k is active on [t_k, t_{k+1}).

use cohort::graph::CommGraph;
use cohort::prelude::*;

/// The graphs and the switches (t_k, σ_k), t_0 = 0 < t_1 < …: σ(t) = σ_k for t_k ≤ t < t_{k+1},
/// the last graph staying active after the last switch. Built by the `Scripted` and
/// `RandomSwitching` specs, which differ only in where the sequence comes from.
pub struct SwitchingSequence {
    graphs: Vec<CommGraph>,
    times: Vec<f64>,
    index: Vec<usize>,
}

impl SwitchingSequence {
    /// The schedule of `graphs` switching to `index[k]` at `times[k]`. The caller guarantees
    /// what its spec checked: as many times as indices, at least one, `times` strictly
    /// increasing from 0 and every index a graph.
    pub(crate) fn new(graphs: Vec<CommGraph>, times: Vec<f64>, index: Vec<usize>) -> Self {
        debug_assert!(!times.is_empty() && times.len() == index.len() && times[0] == 0.0);
        debug_assert!(times.windows(2).all(|w| w[0] < w[1]) && index.iter().all(|&g| g < graphs.len()));
        SwitchingSequence { graphs, times, index }
    }

    /// The entry of the sequence active at t (a time within 1e-12 s after a switch counts as it).
    fn entry(&self, t: f64) -> usize {
        self.times.partition_point(|&s| s <= t + 1e-12).saturating_sub(1)
    }
}

impl GraphSchedule for SwitchingSequence {
    fn graphs(&self) -> &[CommGraph] {
        &self.graphs
    }

    fn graph_at(&self, t: f64) -> usize {
        self.index[self.entry(t)]
    }

    fn next_switch(&self, t: f64) -> Option<f64> {
        self.times.get(self.entry(t) + 1).copied()
    }
}
