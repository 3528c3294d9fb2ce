//! The directed edges i←j of a model: the edges of the schedule's graphs, the edge slots of a
//! state-dependent schedule, and each leader's edge from its reference.

use std::ops::Range;

/// One directed edge i←j that may ever carry information: an edge of some graph of the
/// schedule, an edge slot, or the edge from a leader's reference.
#[derive(Clone, Debug)]
pub(crate) struct Edge {
    pub receiver: usize,
    /// The sending node (an agent, or a reference after the agents). For an edge slot of a
    /// state-dependent schedule the run assigns it ([`crate::run::RunState`] keeps its edges).
    pub sender: usize,
    pub reference: bool,
    /// Whether the edge has a sender: false for an edge slot that no edge of the current graph
    /// holds (its `sender` is then meaningless).
    pub assigned: bool,
    /// Where the edge's observer state lies in x (empty without an observer).
    pub observer_x: Range<usize>,
}

/// What one edge is, for recorders and reports.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeInfo {
    /// The receiving agent i.
    pub receiver: usize,
    /// The sending node j (an agent index, or `agent_count() + r` for reference r).
    pub sender: usize,
    /// Whether the sender is a reference.
    pub from_reference: bool,
    /// Whether the edge carries an observer.
    pub has_observer: bool,
    /// Whether the edge has a sender now (always, but for the free edge slots of a
    /// state-dependent schedule, see [`GraphSchedule::edge_slots`](crate::schedule::GraphSchedule::edge_slots)).
    pub assigned: bool,
}

impl Edge {
    pub(crate) fn info(&self) -> EdgeInfo {
        EdgeInfo {
            receiver: self.receiver,
            sender: self.sender,
            from_reference: self.reference,
            has_observer: !self.observer_x.is_empty(),
            assigned: self.assigned,
        }
    }
}
