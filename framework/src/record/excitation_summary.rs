//! What the summary says of the edges' excitation: for every observed edge whose observer
//! records a [`Role::Excitation`] signal (the range error its excitation so far is sure to have
//! removed), its initial range error, when the excitation first sufficed to remove it, and a
//! warning for the edges where it never did and that end with a range error above the report's
//! tolerance (Remark 1: such an edge keeps its range error). An edge whose excitation never
//! sufficed but whose estimate converged anyway is only noted.

use serde::Serialize;

use super::range_signal::range_entry;
use crate::run::RunView;
use crate::signal::Role;

/// The excitation of the observed edges over a run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ExcitationSummary {
    /// The latest time at which an edge's excitation sufficed (`None` if some edge's never did).
    pub all_sufficed_at: Option<f64>,
    /// Per observed edge between agents.
    pub edges: Vec<EdgeExcitation>,
}

/// One edge i←j.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EdgeExcitation {
    pub agent: String,
    pub neighbor: String,
    /// |r̂ − r| at t = 0, m.
    pub initial_error: f64,
    /// The range error the excitation was sure to remove by the end, m.
    pub capacity: f64,
    /// The first sample time at which the capacity reached the initial error, s.
    pub sufficed_at: Option<f64>,
    /// |r̂ − r| at the end, m.
    pub final_error: f64,
}

/// Accumulates the capacities at samples.
#[derive(Debug, Default)]
pub(super) struct ExcitationTally {
    capacity: Option<usize>,
    estimate: usize,
    /// (edge, initial error, first time sufficed)
    edges: Vec<(usize, Option<f64>, Option<f64>)>,
}

impl ExcitationTally {
    pub fn start(net: &RunView<'_>) -> ExcitationTally {
        let capacity = net.layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, Role::Excitation))));
        let (Some(capacity), Some(estimate)) = (capacity, range_entry(net)) else {
            return ExcitationTally::default();
        };
        let edges = (0..net.edge_count())
            .filter(|&e| {
                let info = net.edge_info(e);
                info.has_observer && !info.from_reference
            })
            .map(|e| (e, None, None))
            .collect();
        ExcitationTally { capacity: Some(capacity.offset), estimate: estimate.offset, edges }
    }

    pub fn sample(&mut self, t: f64, net: &RunView<'_>) {
        let Some(capacity) = self.capacity else { return };
        for (e, initial, sufficed) in &mut self.edges {
            if !net.edge_info(*e).assigned {
                continue;
            }
            let bus = net.edge_bus(*e);
            let first = *initial.get_or_insert_with(|| (bus[self.estimate] - net.edge_range(*e)).abs());
            if sufficed.is_none() && bus[capacity] >= first {
                *sufficed = Some(t);
            }
        }
    }

    pub fn finish(&self, net: &RunView<'_>) -> Option<ExcitationSummary> {
        let capacity = self.capacity?;
        let edges: Vec<EdgeExcitation> = self
            .edges
            .iter()
            .filter_map(|&(e, initial, sufficed_at)| {
                let info = net.edge_info(e);
                let bus = net.edge_bus(e);
                Some(EdgeExcitation {
                    agent: net.node_name(info.receiver).to_string(),
                    neighbor: net.node_name(info.sender).to_string(),
                    initial_error: initial?,
                    capacity: bus[capacity],
                    sufficed_at,
                    final_error: (bus[self.estimate] - net.edge_range(e)).abs(),
                })
            })
            .collect();
        let all_sufficed_at = edges.iter().try_fold(0.0f64, |latest, e| e.sufficed_at.map(|t| latest.max(t)));
        Some(ExcitationSummary { all_sufficed_at, edges })
    }
}

impl ExcitationSummary {
    /// The terminal's lines: when every edge was excited enough; a warning for each edge that
    /// never was and ends with a range error above `tolerance`, a count of those that converged
    /// without the guarantee.
    pub fn lines(&self, rows: usize, tolerance: f64) -> Vec<String> {
        let never = |e: &&EdgeExcitation| e.sufficed_at.is_none();
        let stuck: Vec<&EdgeExcitation> =
            self.edges.iter().filter(never).filter(|e| e.final_error.is_nan() || e.final_error > tolerance).collect();
        let lucky = self.edges.iter().filter(never).count() - stuck.len();
        let mut lines = Vec::new();
        if let Some(t) = self.all_sufficed_at {
            lines.push(format!(
                "  excitation: every observed edge was excited enough to remove its initial range error by {t:.2} s"
            ));
        }
        for e in stuck.iter().take(rows) {
            lines.push(format!(
                "  warning: {}←{} was never excited enough: its excitation was sure to remove {:.3e} m of its initial \
                 range error {:.3e} m, and it ends at {:.3e} m (Remark 1: excite it, with a pre-excitation phase for instance)",
                e.agent, e.neighbor, e.capacity, e.initial_error, e.final_error
            ));
        }
        if stuck.len() > rows {
            lines.push(format!(
                "  ... and {} more edges never excited enough (summary.json lists them)",
                stuck.len() - rows
            ));
        }
        if lucky > 0 {
            lines.push(format!(
                "  note: {lucky} observed edge(s) converged although their excitation did not guarantee it (summary.json: excitation)"
            ));
        }
        lines
    }
}
