//! The network's directed edges: the union of the schedule's graphs, the free slots a
//! state-dependent schedule assigns during the run, each leader's edge from its reference, and
//! the links of particular edges.

use std::collections::BTreeSet;
use std::ops::Range;

use super::check::Checked;
use super::report::Reporter;
use crate::error::SpecError;
use crate::graph::list;
use crate::link::LinkSpec;
use crate::model::Edge;
use crate::schedule::GraphSchedule;
use crate::spec::NetworkSpec;

/// Every edge any graph of the run may have, grouped by receiver.
pub(super) struct Edges {
    pub(super) edges: Vec<Edge>,
    /// The edges of each agent, a range of `edges`.
    pub(super) agent_edges: Vec<Range<usize>>,
    /// a_i0 of each edge (0 but on the edge from a reference).
    pub(super) reference_weight: Vec<f64>,
    /// Whether some agent has free edge slots.
    pub(super) slots: bool,
}

impl Edges {
    /// Agent i's edges: from each j of the union of the graphs (or of the schedule's possible
    /// edges), then its free slots, then its reference.
    pub(super) fn of(spec: &NetworkSpec, checked: &Checked, schedule: &dyn GraphSchedule) -> Edges {
        let n = checked.agent_names.len();
        let mut union = BTreeSet::new();
        match schedule.possible_edges() {
            Some(pairs) => union.extend(pairs.into_iter().map(|(j, i)| (i, j))),
            None => {
                for graph in schedule.graphs() {
                    union.extend(graph.edges().into_iter().map(|(j, i, _)| (i, j)));
                }
            }
        }
        let slot_counts: Vec<usize> = (0..n).map(|i| schedule.edge_slots(i)).collect();
        let mut out = Edges {
            edges: Vec::new(),
            agent_edges: Vec::with_capacity(n),
            reference_weight: Vec::new(),
            slots: slot_counts.iter().any(|&k| k > 0),
        };
        let mut push = |edge: Edge, weight: f64| {
            out.edges.push(edge);
            out.reference_weight.push(weight);
        };
        let mut ranges = Vec::with_capacity(n);
        let mut start = 0;
        for (i, leader) in checked.leader_of.iter().enumerate() {
            let mut count = 0;
            for &(_, j) in union.range((i, 0)..(i + 1, 0)) {
                push(Edge { receiver: i, sender: j, reference: false, assigned: true, observer_x: 0..0 }, 0.0);
                count += 1;
            }
            // free edge slots (their sender is a placeholder until a graph assigns them)
            for _ in 0..slot_counts[i] {
                push(Edge { receiver: i, sender: i, reference: false, assigned: false, observer_x: 0..0 }, 0.0);
                count += 1;
            }
            if let Some(node) = *leader {
                let weight = spec.agents[i].reference.as_ref().map_or(1.0, |l| l.weight.get());
                push(Edge { receiver: i, sender: node, reference: true, assigned: true, observer_x: 0..0 }, weight);
                count += 1;
            }
            ranges.push(start..start + count);
            start += count;
        }
        out.agent_edges = ranges;
        out
    }

    /// Whether some graph may have the edge i ← j.
    fn may_have(&self, i: usize, j: usize) -> bool {
        self.slots || self.edges.iter().any(|e| !e.reference && e.receiver == i && e.sender == j)
    }
}

/// The network's link model and the links of particular edges (two agents of the spec, an edge
/// some graph may have, one link each).
pub(super) fn edge_links(
    spec: &NetworkSpec,
    checked: &Checked,
    edges: &Edges,
    report: &Reporter<'_>,
) -> Result<Vec<((usize, usize), LinkSpec)>, SpecError> {
    let link = &spec.topology.link;
    if let Err((field, message)) = link.validate() {
        return Err(report.invalid(
            format!("topology.link.{field}"),
            message,
            &["topology".into(), "link".into()],
            &field,
        ));
    }
    let names = &checked.agent_names;
    let path = || vec!["topology".to_string(), "edge_links".to_string()];
    let mut out: Vec<((usize, usize), LinkSpec)> = Vec::new();
    for (k, el) in spec.topology.edge_links.iter().enumerate() {
        let index = |name: &str, field: &str| {
            names.iter().position(|a| a == name).ok_or_else(|| {
                report.invalid(
                    format!("topology.edge_links[{k}].{field}"),
                    format!("`{name}` is not an agent of the spec ({})", list(names)),
                    &path(),
                    name,
                )
            })
        };
        let (i, j) = (index(&el.agent, "agent")?, index(&el.neighbor, "neighbor")?);
        let model = LinkSpec { rate: None, delay: el.delay.clone(), loss: el.loss.clone() };
        if let Err((field, message)) = model.validate() {
            return Err(report.invalid(format!("topology.edge_links[{k}].{field}"), message, &path(), &field));
        }
        if !edges.may_have(i, j) {
            return Err(report.invalid(
                format!("topology.edge_links[{k}]"),
                format!("no graph of the schedule has the edge {} ← {}", el.agent, el.neighbor),
                &path(),
                &el.agent,
            ));
        }
        if out.iter().any(|(ends, _)| *ends == (i, j)) {
            return Err(report.invalid(
                format!("topology.edge_links[{k}]"),
                format!("the edge {} ← {} has a link already", el.agent, el.neighbor),
                &path(),
                &el.agent,
            ));
        }
        out.push(((i, j), model));
    }
    Ok(out)
}
