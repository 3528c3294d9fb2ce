//! Laying out the run: the state vector (each agent's block, its edges' observers last), the
//! plants' initial states, the compiled topologies, the sampling clocks and the packing of
//! input-derived message signals.

use super::check::Checked;
use super::edges::Edges;
use super::report::Reporter;
use super::resolve::Resolved;
use crate::clock::SampleClock;
use crate::error::SpecError;
use crate::graph::list;
use crate::model::{AgentKind, AgentSlot, Topology};
use crate::schedule::GraphSchedule;
use crate::signal::{NOT_PACKED, SignalLayouts};
use crate::spec::NetworkSpec;

/// Where each agent's block and each edge's observer sit in x.
pub(super) struct StateLayout {
    pub(super) agents: Vec<AgentSlot>,
    pub(super) state_dim: usize,
}

/// Agent i's block is its kind's plant, agent observer, protocol and inner loop, then the
/// observer of each of its edges; it sets each edge's `observer_x`.
pub(super) fn lay_out_state(kinds: &[AgentKind], agent_kind: &[u32], edges: &mut Edges) -> StateLayout {
    let mut offset = 0;
    let mut agents = Vec::with_capacity(agent_kind.len());
    for (i, &k) in agent_kind.iter().enumerate() {
        let kind = &kinds[k as usize];
        let x = offset;
        offset += kind.inner_loop_x.end;
        for e in edges.agent_edges[i].clone() {
            let edge = &mut edges.edges[e];
            let dim = if edge.reference { kind.reference_observer_len } else { kind.edge_observer_len };
            edge.observer_x = offset..offset + dim;
            offset += dim;
        }
        agents.push(AgentSlot { kind: k, x, x_len: offset - x, edges: edges.agent_edges[i].clone() });
    }
    StateLayout { agents, state_dim: offset }
}

/// The plants' initial states, one after another (the rest of x(0) is computed at the start).
pub(super) fn plant_initial_states(
    kinds: &[AgentKind],
    layout: &StateLayout,
    resolved: &[Resolved<'_>],
    report: &Reporter<'_>,
) -> Result<Vec<f64>, SpecError> {
    let mut x0 = Vec::new();
    for (slot, res) in layout.agents.iter().zip(resolved) {
        let kind = &kinds[slot.kind as usize];
        let name = &res.spec.name;
        let start = x0.len();
        x0.resize(start + kind.plant_x.len(), 0.0);
        kind.plant.initial_state(&res.spec.initial, &mut x0[start..]).map_err(|e| {
            report.build(format!("agents `{name}`.initial"), &["agents".into(), format!("\"{name}\"")], e)
        })?;
    }
    Ok(x0)
}

/// Each graph of the schedule compiled against the edges; with a fixed set of graphs each must
/// have a directed spanning tree (the paper's Assumption 1) unless the spec allows otherwise.
pub(super) fn compile_topologies(
    spec: &NetworkSpec,
    checked: &Checked,
    schedule: &dyn GraphSchedule,
    edges: &Edges,
    dynamic: bool,
    report: &Reporter<'_>,
) -> Result<Vec<Topology>, SpecError> {
    let names = &checked.agent_names;
    let leaders = checked.leaders();
    let mut topologies = Vec::with_capacity(schedule.graphs().len());
    for graph in schedule.graphs() {
        let topo = Topology::compile(graph, &edges.edges, &edges.agent_edges, &edges.reference_weight, &leaders);
        // a state-dependent schedule's graphs are known only during the run: the summary
        // reports the intervals without a spanning tree
        if !topo.unreachable().is_empty() && !spec.topology.allow_unreachable && !dynamic {
            let missing: Vec<String> = topo.unreachable().iter().map(|&k| names[k].clone()).collect();
            let root = if leaders.is_empty() {
                "any agent".to_string()
            } else {
                list(&leaders.iter().map(|&k| names[k].clone()).collect::<Vec<_>>())
            };
            return Err(report.invalid(
                format!("topology.schedule, graph `{}`", graph.name()),
                format!(
                    "has no directed spanning tree rooted at {root}: no path reaches {} (the paper's Assumption 1 needs one in every interval; set `allow_unreachable: true` in `topology` to run anyway)",
                    list(&missing)
                ),
                &["topology".into(), "schedule".into()],
                graph.name(),
            ));
        }
        topologies.push(topo);
    }
    Ok(topologies)
}

/// One clock per distinct sample period of the sensors.
pub(super) fn sample_clocks(kinds: &[AgentKind]) -> Vec<SampleClock> {
    let mut periods: Vec<f64> = Vec::new();
    for kind in kinds {
        let of_kind = kind
            .sensors
            .iter()
            .filter_map(|s| s.sample_period())
            .chain(kind.edge_sensors.iter().chain(&kind.reference_sensors).filter_map(|s| s.sample_period()));
        for p in of_kind {
            if !periods.contains(&p) {
                periods.push(p);
            }
        }
    }
    periods.into_iter().map(SampleClock::new).collect()
}

/// The packing of a message's input-derived numbers: the index of each in the packed list
/// ([`NOT_PACKED`] for the others), the (full, packed) pairs, and the packed length.
pub(super) struct InputPacking {
    pub(super) index: Vec<u32>,
    pub(super) pairs: Vec<(u32, u32)>,
    pub(super) len: usize,
}

pub(super) fn input_packing(layouts: &SignalLayouts) -> InputPacking {
    let (index, len) = layouts.message.packed_input_derived();
    let pairs =
        index.iter().enumerate().filter(|(_, k)| **k != NOT_PACKED).map(|(full, k)| (full as u32, *k)).collect();
    InputPacking { index, pairs, len }
}
