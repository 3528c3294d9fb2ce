//! What the summary says of each switch of the graph: when, to which graph, and which edges
//! between agents it added and removed (`q2→q3`: q3 starts receiving from q2).

use serde::Serialize;

use crate::model::Topology;
use crate::run::RunView;

/// The most edges a switch lists of those it added (and of those it removed); the counts are
/// always complete.
pub const LISTED_EDGES: usize = 32;

/// One switch of the graph.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct GraphSwitch {
    /// The switching time, s.
    pub t: f64,
    /// The graph that starts there.
    pub graph: String,
    /// How many edges between agents it has.
    pub edges: usize,
    /// The edges it adds, `sender→receiver` (the first [`LISTED_EDGES`]).
    pub added: Vec<String>,
    /// How many edges it adds.
    pub added_count: usize,
    /// The edges it removes (the first [`LISTED_EDGES`]).
    pub removed: Vec<String>,
    /// How many edges it removes.
    pub removed_count: usize,
}

impl GraphSwitch {
    /// The changes in a line: `+q2→q3, −a1→q1` (`no edge changed` when the graph is the same
    /// set of edges with other weights), with `and k more` when not all are listed.
    pub fn changes(&self) -> String {
        let mut parts: Vec<String> = self.added.iter().map(|e| format!("+{e}")).collect();
        parts.extend(self.removed.iter().map(|e| format!("−{e}")));
        let unlisted = self.added_count + self.removed_count - self.added.len() - self.removed.len();
        if parts.is_empty() {
            return "no edge changed".into();
        }
        let mut line = parts.join(", ");
        if unlisted > 0 {
            line.push_str(&format!(" and {unlisted} more"));
        }
        line
    }
}

/// The edges (sender, receiver) between agents of a graph, sorted.
fn pairs(topology: &Topology, into: &mut Vec<(usize, usize)>) {
    into.clear();
    into.extend(topology.signature().iter().map(|&(j, i, _)| (j, i)));
    into.sort_unstable();
    into.dedup();
}

/// The edges of `after` not in `before`, and those of `before` not in `after` (both sorted).
pub fn edge_changes(before: &[(usize, usize)], after: &[(usize, usize)]) -> (Vec<(usize, usize)>, Vec<(usize, usize)>) {
    let added = after.iter().filter(|e| before.binary_search(e).is_err()).copied().collect();
    let removed = before.iter().filter(|e| after.binary_search(e).is_err()).copied().collect();
    (added, removed)
}

/// Follows the graph from switch to switch.
#[derive(Debug, Default)]
pub(crate) struct SwitchTally {
    previous: Vec<(usize, usize)>,
    current: Vec<(usize, usize)>,
    pub switches: Vec<GraphSwitch>,
}

impl SwitchTally {
    /// Starts from the active graph.
    pub fn start(net: &RunView<'_>) -> SwitchTally {
        let mut tally = SwitchTally::default();
        pairs(net.active_topology(), &mut tally.previous);
        tally
    }

    /// The graph switched at t: what changed since the last one.
    pub fn switched(&mut self, t: f64, net: &RunView<'_>) -> &GraphSwitch {
        let topology = net.active_topology();
        pairs(topology, &mut self.current);
        let (added, removed) = edge_changes(&self.previous, &self.current);
        let name = |&(j, i): &(usize, usize)| format!("{}→{}", net.node_name(j), net.node_name(i));
        self.switches.push(GraphSwitch {
            t,
            graph: topology.name().to_string(),
            edges: self.current.len(),
            added: added.iter().take(LISTED_EDGES).map(name).collect(),
            added_count: added.len(),
            removed: removed.iter().take(LISTED_EDGES).map(name).collect(),
            removed_count: removed.len(),
        });
        std::mem::swap(&mut self.previous, &mut self.current);
        self.switches.last().expect("pushed above")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_are_the_differences_of_the_two_edge_sets() {
        let before = [(0, 1), (1, 2), (3, 0)];
        let after = [(0, 1), (2, 3), (3, 0), (4, 1)];
        assert_eq!(edge_changes(&before, &after), (vec![(2, 3), (4, 1)], vec![(1, 2)]));
        let s = GraphSwitch {
            t: 9.26,
            graph: "in range #3".into(),
            edges: 4,
            added: vec!["q2→q3".into()],
            added_count: 3,
            removed: vec!["a1→q1".into()],
            removed_count: 1,
        };
        assert_eq!(s.changes(), "+q2→q3, −a1→q1 and 2 more");
    }
}
