//! Communication graphs: who receives from whom, with what weight.
//!
//! A [`CommGraph`] is a petgraph `DiGraph` whose node k is agent k and whose edge j→i, with
//! weight a_ij > 0, means that agent i receives from agent j (j ∈ N_i). In RON a graph is
//! written as in-neighbour lists:
//!
//! ```ron
//! (name: "G1", receives: {"uav2": ["uav1"], "uav3": [("uav2", 0.5), "uav1"]})
//! ```

use std::collections::{BTreeMap, HashMap, VecDeque};

use petgraph::Direction;
use petgraph::algo::{kosaraju_scc, toposort};
use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;
use serde::{Deserialize, Serialize};

use crate::error::BuildError;

/// One in-neighbour in a graph spec: a name, `"uav1"` (weight 1), or a name with its weight
/// a_ij > 0, `("uav1", 0.5)`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(untagged)]
pub enum NeighborSpec {
    /// A neighbour with weight 1.
    Name(String),
    /// A neighbour with the weight a_ij.
    Weighted(String, f64),
}

impl NeighborSpec {
    fn parts(&self) -> (&str, f64) {
        match self {
            NeighborSpec::Name(n) => (n, 1.0),
            NeighborSpec::Weighted(n, w) => (n, *w),
        }
    }
}

/// A graph as written in a spec.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GraphSpec {
    /// A name to show (`G1`).
    pub name: String,
    /// For each receiving agent, the agents it receives from: `{"uav2": ["uav1"]}` means uav2
    /// receives from uav1 (a_21 = 1).
    #[serde(default)]
    pub receives: BTreeMap<String, Vec<NeighborSpec>>,
}

/// A directed, weighted communication graph over the agents of a network.
#[derive(Clone, Debug)]
pub struct CommGraph {
    name: String,
    graph: DiGraph<(), f64>,
}

/// The order in which the agents of one graph are evaluated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EvaluationOrder {
    /// Agent indices, senders before receivers wherever the graph allows.
    pub order: Vec<usize>,
    /// `position[i]`: where agent i is in `order`.
    pub position: Vec<usize>,
    /// Whether the graph has a directed cycle (some edges then deliver delayed messages).
    pub has_cycle: bool,
}

impl EvaluationOrder {
    /// Whether the edge j→i delivers the sender's current message: j is evaluated before i.
    pub fn is_fresh(&self, sender: usize, receiver: usize) -> bool {
        self.position[sender] < self.position[receiver]
    }
}

impl CommGraph {
    /// A graph with `n` agents and no edge.
    pub fn empty(name: impl Into<String>, n: usize) -> Self {
        let mut graph = DiGraph::with_capacity(n, 0);
        for _ in 0..n {
            graph.add_node(());
        }
        CommGraph { name: name.into(), graph }
    }

    /// Adds the edge j→i (i receives from j) with weight a_ij.
    pub fn add_edge(&mut self, sender: usize, receiver: usize, weight: f64) {
        self.graph.add_edge(NodeIndex::new(sender), NodeIndex::new(receiver), weight);
    }

    /// Builds a graph from its spec, checking names and weights.
    pub fn from_spec(spec: &GraphSpec, agents: &[String]) -> Result<Self, BuildError> {
        Self::from_spec_indexed(spec, agents, &index_of(agents))
    }

    /// [`from_spec`](CommGraph::from_spec) with the agents' indices by name made once
    /// ([`index_of`]), for schedules of many graphs over many agents.
    pub fn from_spec_indexed(
        spec: &GraphSpec,
        agents: &[String],
        by_name: &HashMap<&str, usize>,
    ) -> Result<Self, BuildError> {
        let index = |name: &str, role: &str| -> Result<usize, BuildError> {
            by_name.get(name).copied().ok_or_else(|| {
                BuildError::field(
                    format!("receives.{role}"),
                    format!("names `{name}`, which is not an agent; the agents are {}", list(agents)),
                )
            })
        };
        let mut g = CommGraph::empty(&spec.name, agents.len());
        let mut seen = Vec::new();
        for (receiver, senders) in &spec.receives {
            let i = index(receiver, receiver)?;
            seen.clear();
            for s in senders {
                let (sender, w) = s.parts();
                let j = index(sender, &format!("{receiver}[{sender}]"))?;
                if i == j {
                    return Err(BuildError::field(
                        format!("receives.{receiver}"),
                        "lists the agent itself: a graph has no self-loop",
                    ));
                }
                if seen.contains(&j) {
                    return Err(BuildError::field(format!("receives.{receiver}"), format!("lists `{sender}` twice")));
                }
                if !(w.is_finite() && w > 0.0) {
                    return Err(BuildError::field(
                        format!("receives.{receiver}[{sender}]"),
                        format!("weight must be a positive number, got {w}"),
                    ));
                }
                seen.push(j);
                g.add_edge(j, i, w);
            }
        }
        Ok(g)
    }

    /// The graph's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of agents.
    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    /// The petgraph graph (node k is agent k; edge j→i weighted a_ij).
    pub fn digraph(&self) -> &DiGraph<(), f64> {
        &self.graph
    }

    /// The in-neighbours j of agent i with their weights a_ij, by increasing j.
    pub fn in_neighbors(&self, i: usize) -> Vec<(usize, f64)> {
        let mut v: Vec<(usize, f64)> = self
            .graph
            .edges_directed(NodeIndex::new(i), Direction::Incoming)
            .map(|e| (e.source().index(), *e.weight()))
            .collect();
        v.sort_by_key(|&(j, _)| j);
        v
    }

    /// All edges as (sender j, receiver i, a_ij).
    pub fn edges(&self) -> Vec<(usize, usize, f64)> {
        let mut v: Vec<_> =
            self.graph.edge_references().map(|e| (e.source().index(), e.target().index(), *e.weight())).collect();
        v.sort_by_key(|&(j, i, _)| (i, j));
        v
    }

    /// The agents that no directed path from any of `roots` reaches. Empty means the graph has
    /// a directed spanning tree (a forest, with several roots) rooted at `roots`.
    pub fn unreachable_from(&self, roots: &[usize]) -> Vec<usize> {
        let n = self.node_count();
        let mut seen = vec![false; n];
        let mut queue: VecDeque<usize> = roots.iter().copied().filter(|&r| r < n).collect();
        for &r in &queue {
            seen[r] = true;
        }
        while let Some(j) = queue.pop_front() {
            for i in self.graph.neighbors_directed(NodeIndex::new(j), Direction::Outgoing) {
                if !seen[i.index()] {
                    seen[i.index()] = true;
                    queue.push_back(i.index());
                }
            }
        }
        (0..n).filter(|&k| !seen[k]).collect()
    }

    /// The agents outside the reach of the graph's best root, for a network without leaders:
    /// empty when some agent reaches every other (the graph has a directed spanning tree).
    pub fn unreachable_from_any_root(&self) -> Vec<usize> {
        let n = self.node_count();
        if n == 0 {
            return Vec::new();
        }
        // A root of a spanning tree, if any, lies in the first strongly connected component of
        // a topological order of the components (kosaraju_scc gives them in reverse order).
        let sccs = kosaraju_scc(&self.graph);
        let first = sccs.last().map(|c| c[0].index()).unwrap_or(0);
        self.unreachable_from(&[first])
    }

    /// The order in which agents are evaluated: a topological order (senders first) when the
    /// graph is acyclic, ties broken by agent index. With cycles, the strongly connected
    /// components are taken in topological order and the agents of one component by index; an
    /// edge inside a component from a later to an earlier agent then delivers a delayed message.
    pub fn evaluation_order(&self) -> EvaluationOrder {
        let n = self.node_count();
        let (order, has_cycle) = match toposort(&self.graph, None) {
            Ok(_) => (self.kahn_by_index(), false),
            Err(_) => (self.components_by_index(), true),
        };
        let mut position = vec![0; n];
        for (p, &k) in order.iter().enumerate() {
            position[k] = p;
        }
        EvaluationOrder { order, position, has_cycle }
    }

    /// With cycles: the strongly connected components (found without recursion, so that a
    /// component of 10⁵ agents fits the stack) in topological order, the ready component with
    /// the smallest agent first, and the agents of a component by index.
    fn components_by_index(&self) -> Vec<usize> {
        let n = self.node_count();
        let mut components = kosaraju_scc(&self.graph);
        for c in &mut components {
            c.sort();
        }
        let mut component_of = vec![0usize; n];
        for (k, c) in components.iter().enumerate() {
            for v in c {
                component_of[v.index()] = k;
            }
        }
        let mut indegree = vec![0usize; components.len()];
        for e in self.graph.edge_references() {
            let (a, b) = (component_of[e.source().index()], component_of[e.target().index()]);
            if a != b {
                indegree[b] += 1;
            }
        }
        let first = |k: usize| components[k][0].index();
        let mut ready: std::collections::BinaryHeap<std::cmp::Reverse<(usize, usize)>> =
            (0..components.len()).filter(|&k| indegree[k] == 0).map(|k| std::cmp::Reverse((first(k), k))).collect();
        let mut order = Vec::with_capacity(n);
        while let Some(std::cmp::Reverse((_, k))) = ready.pop() {
            order.extend(components[k].iter().map(|v| v.index()));
            for v in &components[k] {
                for w in self.graph.neighbors_directed(*v, Direction::Outgoing) {
                    let c = component_of[w.index()];
                    if c != k {
                        indegree[c] -= 1;
                        if indegree[c] == 0 {
                            ready.push(std::cmp::Reverse((first(c), c)));
                        }
                    }
                }
            }
        }
        order
    }

    /// Kahn's algorithm, always taking the smallest ready index: deterministic and readable.
    fn kahn_by_index(&self) -> Vec<usize> {
        let n = self.node_count();
        let mut indegree: Vec<usize> =
            (0..n).map(|i| self.graph.neighbors_directed(NodeIndex::new(i), Direction::Incoming).count()).collect();
        let mut ready: std::collections::BinaryHeap<std::cmp::Reverse<usize>> =
            (0..n).filter(|&i| indegree[i] == 0).map(std::cmp::Reverse).collect();
        let mut order = Vec::with_capacity(n);
        while let Some(std::cmp::Reverse(j)) = ready.pop() {
            order.push(j);
            for i in self.graph.neighbors_directed(NodeIndex::new(j), Direction::Outgoing) {
                indegree[i.index()] -= 1;
                if indegree[i.index()] == 0 {
                    ready.push(std::cmp::Reverse(i.index()));
                }
            }
        }
        order
    }
}

/// `a`, `b`, `c`: names in backticks, for error messages; past a dozen, the first ten and how
/// many more.
pub fn list(names: &[String]) -> String {
    const SHOWN: usize = 10;
    let quoted = |n: &[String]| n.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
    if names.len() <= SHOWN + 2 {
        quoted(names)
    } else {
        format!("{} and {} more", quoted(&names[..SHOWN]), names.len() - SHOWN)
    }
}

/// The index of every agent by name.
pub fn index_of(agents: &[String]) -> HashMap<&str, usize> {
    agents.iter().enumerate().map(|(k, a)| (a.as_str(), k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (1..=n).map(|k| format!("a{k}")).collect()
    }

    #[test]
    fn a_chain_is_ordered_senders_first_and_spanned_from_its_root() {
        let mut g = CommGraph::empty("chain", 4);
        g.add_edge(3, 1, 1.0); // 1 receives from 3
        g.add_edge(0, 3, 1.0);
        g.add_edge(1, 2, 1.0);
        let o = g.evaluation_order();
        assert_eq!(o.order, vec![0, 3, 1, 2]);
        assert!(!o.has_cycle);
        assert!(o.is_fresh(3, 1) && !o.is_fresh(1, 3));
        assert!(g.unreachable_from(&[0]).is_empty());
        assert_eq!(g.unreachable_from(&[1]), vec![0, 3]);
        assert!(g.unreachable_from_any_root().is_empty());
        let mut forest = CommGraph::empty("forest", 3);
        forest.add_edge(0, 1, 1.0);
        assert!(!forest.unreachable_from_any_root().is_empty());
    }

    #[test]
    fn a_cycle_is_evaluated_by_index_inside_its_component() {
        let mut g = CommGraph::empty("cycle", 3);
        g.add_edge(0, 1, 1.0);
        g.add_edge(1, 2, 1.0);
        g.add_edge(2, 1, 1.0); // 1 <-> 2 form a cycle fed by 0
        let o = g.evaluation_order();
        assert!(o.has_cycle);
        assert_eq!(o.order, vec![0, 1, 2]);
        assert!(o.is_fresh(1, 2));
        assert!(!o.is_fresh(2, 1), "the edge that closes the cycle is delayed");
    }

    #[test]
    fn specs_with_unknown_names_self_loops_or_bad_weights_are_rejected() {
        let agents = names(3);
        let spec = |r: &str, s: NeighborSpec| GraphSpec {
            name: "G".into(),
            receives: [(r.to_string(), vec![s])].into_iter().collect(),
        };
        let err = CommGraph::from_spec(&spec("a2", NeighborSpec::Name("a9".into())), &agents).unwrap_err();
        assert!(err.to_string().contains("`a9`") && err.to_string().contains("`a1`, `a2`, `a3`"), "{err}");
        assert!(CommGraph::from_spec(&spec("a2", NeighborSpec::Name("a2".into())), &agents).is_err());
        assert!(CommGraph::from_spec(&spec("a2", NeighborSpec::Weighted("a1".into(), -1.0)), &agents).is_err());
        let g = CommGraph::from_spec(&spec("a2", NeighborSpec::Weighted("a1".into(), 0.5)), &agents).unwrap();
        assert_eq!(g.in_neighbors(1), vec![(0, 0.5)]);
    }
}
