//! One graph of the schedule, compiled for evaluation: the order of agents and, per agent, its
//! in-edges as a flat array.

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

use super::edge::Edge;
use crate::graph::CommGraph;

/// An edge of the current graph into one agent, resolved when the graph is compiled.
#[derive(Clone, Copy, Debug)]
pub struct ActiveEdge {
    /// The edge's index in the model (its bus and observer state).
    pub edge: u32,
    /// The sending node (an agent, or a reference after the agents).
    pub sender: u32,
    /// The weight a_ij.
    pub weight: f64,
    /// Whether the sender is evaluated before the receiver in the current order.
    pub fresh: bool,
    /// Whether the sender is a reference.
    pub reference: bool,
}

/// The number of the next compiled topology: an executor plans each compiled topology once.
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// A graph of the schedule, compiled once when the model is assembled (or, for a
/// state-dependent schedule, when the run first meets it).
#[derive(Clone, Debug)]
pub struct Topology {
    id: u64,
    name: String,
    order: Vec<u32>,
    in_edges: Vec<ActiveEdge>,
    in_ranges: Vec<Range<u32>>,
    edge_active: Vec<bool>,
    edge_fresh: Vec<bool>,
    has_cycle: bool,
    unreachable: Vec<usize>,
    signature: Vec<(usize, usize, f64)>,
}

impl Topology {
    /// Compiles `graph` over the network's `edges` (sorted by receiver; each agent's edges
    /// are `agent_edges[i]`). `weights[e]` is the weight of edge e when it is a reference edge.
    pub(crate) fn compile(
        graph: &CommGraph,
        edges: &[Edge],
        agent_edges: &[Range<usize>],
        reference_weight: &[f64],
        leaders: &[usize],
    ) -> Topology {
        let n = graph.node_count();
        let order = graph.evaluation_order();
        let mut edge_active = vec![false; edges.len()];
        let mut edge_fresh = vec![false; edges.len()];
        let mut in_edges = Vec::new();
        let mut in_ranges = Vec::with_capacity(n);
        for (i, own) in agent_edges.iter().enumerate().take(n) {
            let start = in_edges.len() as u32;
            let neighbors = graph.in_neighbors(i);
            for e in own.clone() {
                let edge = &edges[e];
                if edge.reference {
                    edge_active[e] = true;
                    edge_fresh[e] = true;
                    continue;
                }
                if !edge.assigned {
                    continue;
                }
                // an edge outside the graph (feeding a running observer) delivers late
                if let Some(&(_, w)) = neighbors.iter().find(|(j, _)| *j == edge.sender) {
                    edge_fresh[e] = order.is_fresh(edge.sender, i);
                    edge_active[e] = true;
                    in_edges.push(ActiveEdge {
                        edge: e as u32,
                        sender: edge.sender as u32,
                        weight: w,
                        fresh: edge_fresh[e],
                        reference: false,
                    });
                }
            }
            for e in own.clone() {
                if edges[e].reference {
                    in_edges.push(ActiveEdge {
                        edge: e as u32,
                        sender: edges[e].sender as u32,
                        weight: reference_weight[e],
                        fresh: true,
                        reference: true,
                    });
                }
            }
            in_ranges.push(start..in_edges.len() as u32);
        }
        let unreachable =
            if leaders.is_empty() { graph.unreachable_from_any_root() } else { graph.unreachable_from(leaders) };
        Topology {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            signature: graph.edges(),
            name: graph.name().to_string(),
            order: order.order.iter().map(|&k| k as u32).collect(),
            in_edges,
            in_ranges,
            edge_active,
            edge_fresh,
            has_cycle: order.has_cycle,
            unreachable,
        }
    }

    /// A number no other topology compiled in this process has (a renamed copy keeps it).
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// The graph's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub(crate) fn rename(&mut self, name: String) {
        self.name = name;
    }

    /// The graph's edges (sender, receiver, weight), sorted: two topologies with the same
    /// signature are the same graph.
    pub fn signature(&self) -> &[(usize, usize, f64)] {
        &self.signature
    }

    /// The order in which agents are evaluated.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The in-edges of agent i (the reference edge last).
    pub fn in_edges(&self, agent: usize) -> &[ActiveEdge] {
        let r = &self.in_ranges[agent];
        &self.in_edges[r.start as usize..r.end as usize]
    }

    /// Whether edge e is in this graph (edges from references always are).
    pub fn edge_active(&self, edge: usize) -> bool {
        self.edge_active[edge]
    }

    /// Whether edge e delivers its sender's current input-derived signals in this graph's order.
    pub fn edge_fresh(&self, edge: usize) -> bool {
        self.edge_fresh[edge]
    }

    /// Whether the graph has a directed cycle.
    pub fn has_cycle(&self) -> bool {
        self.has_cycle
    }

    /// The agents no leader reaches in this graph (empty when Assumption 1 holds).
    pub fn unreachable(&self) -> &[usize] {
        &self.unreachable
    }
}
