//! What the summary says of imperfect links: per edge between agents, the packets sent and
//! lost, and the age of the messages the receiver used (at the samples where the edge was in
//! the graph).

use serde::Serialize;

use crate::build::MESSAGE_AGE;
use crate::run::RunView;

/// The traffic of the links of a run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct LinkSummary {
    /// Packets sent and lost over every edge.
    pub sent: u64,
    pub lost: u64,
    /// The mean and largest message age over every edge and sample where the edge was active, s.
    pub mean_age: f64,
    pub max_age: f64,
    /// Per edge between agents.
    pub edges: Vec<EdgeLinkSummary>,
}

/// The traffic of one edge i←j.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct EdgeLinkSummary {
    pub agent: String,
    pub neighbor: String,
    pub sent: u64,
    pub lost: u64,
    /// Packets dropped because they were still travelling when the kept packets came round.
    pub expired: u64,
    /// The mean and largest age of the message used, over the samples where the edge was active, s.
    pub mean_age: f64,
    pub max_age: f64,
}

/// Accumulates the ages at samples.
#[derive(Debug, Default)]
pub(super) struct LinkTally {
    age: Option<usize>,
    /// (edge, sum of ages, samples, largest age)
    edges: Vec<(usize, f64, u64, f64)>,
}

impl LinkTally {
    pub fn start(net: &RunView<'_>) -> LinkTally {
        if !net.has_links() {
            return LinkTally::default();
        }
        let age = net.layouts().edge.find(MESSAGE_AGE).map(|e| e.offset);
        let edges = (0..net.edge_count()).filter(|&e| net.link_stats(e).is_some()).map(|e| (e, 0.0, 0, 0.0)).collect();
        LinkTally { age, edges }
    }

    pub fn sample(&mut self, net: &RunView<'_>) {
        let Some(age) = self.age else { return };
        for (e, sum, n, max) in &mut self.edges {
            if net.edge_active(*e) && net.edge_info(*e).assigned {
                let a = net.edge_bus(*e)[age];
                *sum += a;
                *n += 1;
                *max = max.max(a);
            }
        }
    }

    pub fn finish(&self, net: &RunView<'_>) -> Option<LinkSummary> {
        self.age?;
        let mut s = LinkSummary { sent: 0, lost: 0, mean_age: 0.0, max_age: 0.0, edges: Vec::new() };
        let (mut sum, mut n) = (0.0, 0u64);
        for &(e, age_sum, samples, max) in &self.edges {
            let stats = net.link_stats(e).unwrap_or_default();
            let info = net.edge_info(e);
            s.sent += stats.sent;
            s.lost += stats.lost;
            sum += age_sum;
            n += samples;
            s.max_age = s.max_age.max(max);
            if samples > 0 || stats.sent > 0 {
                s.edges.push(EdgeLinkSummary {
                    agent: net.node_name(info.receiver).to_string(),
                    neighbor: net.node_name(info.sender).to_string(),
                    sent: stats.sent,
                    lost: stats.lost,
                    expired: stats.expired,
                    mean_age: if samples > 0 { age_sum / samples as f64 } else { 0.0 },
                    max_age: max,
                });
            }
        }
        s.mean_age = if n > 0 { sum / n as f64 } else { 0.0 };
        Some(s)
    }
}
