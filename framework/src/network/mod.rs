//! The network: agents, references and edges, assembled once from a spec and evaluated as one
//! ordinary differential equation ẋ = F(t, x) over one contiguous state vector.
//!
//! # State
//! The engine owns the whole state x. Agent i has one contiguous block of it, laid out as
//! `[plant | agent observer | protocol | inner loop | observer of edge 1 | observer of edge 2 | ...]`;
//! parts read and write only their slices. Parts themselves hold parameters and signal handles,
//! never state, so a network can be cloned, reset and replayed by copying a vector.
//!
//! # One evaluation of F(t, x)
//! 1. *References and plants.* Every reference writes its message and body at t; every plant
//!    computes its body (ground truth) and publishes its state-derived message signals; every
//!    agent's on-board sensors measure. None of this depends on the order of agents.
//! 2. *Control, in the order of the current graph.* Agents are taken in a topological order of
//!    the current graph (senders before receivers; ties by agent index), and for each agent:
//!    agent observer; for each edge i←j with a running observer or in the current graph, the
//!    edge sensors and the edge observer; the protocol (with the current graph's neighbours);
//!    the inner loop; the plant's derivative, which publishes the input-derived signals.
//!
//! So a receiver sees the current input-derived signals (an acceleration, say) of every
//! neighbour evaluated before it. **On a graph with a directed cycle** no such order exists:
//! the strongly connected components are taken in topological order and the agents of one
//! component by index, and an edge from an agent evaluated later (an edge that closes a cycle)
//! delivers the input-derived signals its sender published at the first stage of the *previous*
//! step, held through the four stages of the current one: a communication delay of one step.
//! The same holds for edges outside the current graph that feed a running observer. State-derived
//! signals are always current.
//!
//! # Switching
//! The graph changes only at the schedule's switching times, which the integrator never steps
//! over. For each graph of the schedule the engine compiles, once, the evaluation order and the
//! in-edges of every agent (a flat array per graph), so a switch swaps one index.

mod assemble;
mod evaluate;
pub(crate) mod mailbox;
mod topology;

use std::ops::Range;

use nalgebra::Vector3;

use crate::body::BodyState;
use crate::build::{Part, Port};
use crate::formation::Formation;
use crate::inner_loop::InnerLoop;
use crate::observer::{AgentObserver, EdgeObserver, InactiveEdgePolicy};
use crate::plant::Plant;
use crate::protocol::Protocol;
use crate::reference::Reference;
use crate::schedule::GraphSchedule;
use crate::sensor::{EdgeSensor, Sensor};
use crate::signal::{Bus, SignalLayouts, SliceSignal};

pub use topology::Topology;

/// A network assembled from a spec, ready to run.
pub struct Network {
    agent_names: Vec<String>,
    reference_names: Vec<String>,
    agents: Vec<AgentParts>,
    references: Vec<Box<dyn Reference>>,
    edges: Vec<Edge>,
    schedule: Box<dyn GraphSchedule>,
    topologies: Vec<Topology>,
    active: usize,
    dynamic: bool,
    leaders: Vec<usize>,
    reference_weight: Vec<f64>,
    policy: InactiveEdgePolicy,
    formation: Option<Box<dyn Formation>>,
    formation_signal: Option<(SliceSignal, SliceSignal)>,
    layouts: SignalLayouts,
    ports: Vec<Vec<Port>>,
    state_dim: usize,
    x0: Vec<f64>,
    buffers: Buffers,
}

/// The engine-owned scratch of one evaluation.
struct Buffers {
    bodies: Vec<BodyState>,
    message: Vec<f64>,
    delayed: Vec<f64>,
    snapshot: Vec<f64>,
    input_derived: Vec<bool>,
    agent_bus: Vec<f64>,
    edge_bus: Vec<f64>,
    scratch: Vec<f64>,
    /// p_i^(k)(t) of every agent: orders 0..=MAX_OFFSET_ORDER, `dim` numbers each.
    offsets: Vec<f64>,
}

/// The parts of one agent and where its state lies.
struct AgentParts {
    plant: Box<dyn Plant>,
    sensors: Vec<Box<dyn Sensor>>,
    agent_observer: Option<Box<dyn AgentObserver>>,
    edge_sensors: Vec<Box<dyn EdgeSensor>>,
    edge_observer: Option<Box<dyn EdgeObserver>>,
    reference_sensors: Vec<Box<dyn EdgeSensor>>,
    reference_observer: Option<Box<dyn EdgeObserver>>,
    protocol: Option<Box<dyn Protocol>>,
    inner_loop: Option<Box<dyn InnerLoop>>,
    plant_x: Range<usize>,
    agent_observer_x: Range<usize>,
    protocol_x: Range<usize>,
    inner_loop_x: Range<usize>,
    edges: Range<usize>,
    names: Vec<(Part, &'static str)>,
}

/// One directed edge i←j that may ever carry information: an edge of some graph of the
/// schedule, or the edge from a leader's reference.
#[derive(Clone, Debug)]
struct Edge {
    receiver: usize,
    sender: usize,
    reference: bool,
    observer_x: Range<usize>,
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
}

impl Network {
    /// The number of agents.
    pub fn agent_count(&self) -> usize {
        self.agent_names.len()
    }

    /// The names of the agents, in order.
    pub fn agent_names(&self) -> &[String] {
        &self.agent_names
    }

    /// The names of the references; reference r is node `agent_count() + r`.
    pub fn reference_names(&self) -> &[String] {
        &self.reference_names
    }

    /// The name of a node (agent or reference).
    pub fn node_name(&self, node: usize) -> &str {
        let n = self.agent_count();
        if node < n { &self.agent_names[node] } else { &self.reference_names[node - n] }
    }

    /// The dimension of the network's state.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// The layouts of the three buses.
    pub fn layouts(&self) -> &SignalLayouts {
        &self.layouts
    }

    /// The declared signal uses of a node's parts (agents first, then references).
    pub fn ports(&self, node: usize) -> &[Port] {
        &self.ports[node]
    }

    /// Whether agent `agent` writes the agent-bus signal `name`.
    pub fn agent_writes(&self, agent: usize, name: &str) -> bool {
        self.ports[agent]
            .iter()
            .any(|p| p.bus == Bus::Agent && p.access == crate::build::Access::Write && p.name == name)
    }

    /// The graph schedule.
    pub fn schedule(&self) -> &dyn GraphSchedule {
        self.schedule.as_ref()
    }

    /// The compiled topology of every graph of the schedule.
    pub fn topologies(&self) -> &[Topology] {
        &self.topologies
    }

    /// The index of the active graph.
    pub fn active_graph(&self) -> usize {
        self.active
    }

    /// What observers of inactive edges do.
    pub fn policy(&self) -> InactiveEdgePolicy {
        self.policy
    }

    /// The number of edges that may carry information.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// All edges that may carry information.
    pub fn edges(&self) -> Vec<EdgeInfo> {
        (0..self.edges.len()).map(|e| self.edge_info(e)).collect()
    }

    /// One edge.
    pub fn edge_info(&self, edge: usize) -> EdgeInfo {
        let e = &self.edges[edge];
        EdgeInfo {
            receiver: e.receiver,
            sender: e.sender,
            from_reference: e.reference,
            has_observer: !e.observer_x.is_empty(),
        }
    }

    /// Whether an edge is in the active graph (edges from references always are).
    pub fn edge_active(&self, edge: usize) -> bool {
        self.topologies[self.active].edge_active(edge)
    }

    /// The plugin (typetag) name of each part of agent `agent`, in the order they are built.
    pub fn part_names(&self, agent: usize) -> &[(Part, &'static str)] {
        &self.agents[agent].names
    }

    /// The state dimension of each part of agent `agent`, for `cohort check`.
    pub fn agent_state_layout(&self, agent: usize) -> Vec<(Part, usize)> {
        let a = &self.agents[agent];
        let mut v = vec![
            (Part::Plant, a.plant_x.len()),
            (Part::AgentObserver, a.agent_observer_x.len()),
            (Part::Protocol, a.protocol_x.len()),
            (Part::InnerLoop, a.inner_loop_x.len()),
        ];
        let obs: usize = a.edges.clone().map(|e| self.edges[e].observer_x.len()).sum();
        v.push((Part::EdgeObserver, obs));
        v
    }

    /// Which agent and part a number of the state belongs to, with its label.
    pub fn describe_state_index(&self, k: usize) -> String {
        for (i, a) in self.agents.iter().enumerate() {
            let name = &self.agent_names[i];
            if a.plant_x.contains(&k) {
                let labels = a.plant.state_labels();
                let local = k - a.plant_x.start;
                let label = labels.get(local).cloned().unwrap_or_else(|| format!("[{local}]"));
                return format!("agent `{name}`, plant state `{label}`");
            }
            for (part, r) in [
                (Part::AgentObserver, &a.agent_observer_x),
                (Part::Protocol, &a.protocol_x),
                (Part::InnerLoop, &a.inner_loop_x),
            ] {
                if r.contains(&k) {
                    return format!("agent `{name}`, {part} state [{}]", k - r.start);
                }
            }
            for e in a.edges.clone() {
                let edge = &self.edges[e];
                if edge.observer_x.contains(&k) {
                    return format!(
                        "agent `{name}`, observer of the edge from `{}`, state [{}]",
                        self.node_name(edge.sender),
                        k - edge.observer_x.start
                    );
                }
            }
        }
        format!("state [{k}]")
    }

    /// How agent `agent` looks (its plant's [`crate::visual::Visual`]).
    pub fn visual(&self, agent: usize) -> crate::visual::Visual {
        self.agents[agent].plant.visual()
    }

    /// The body of reference `r` at time t, evaluated apart from any run (`scratch` is its
    /// message buffer), to draw the reference's whole path.
    pub fn reference_body(&self, r: usize, t: f64, scratch: &mut Vec<f64>) -> BodyState {
        scratch.resize(self.layouts.message.stride(), 0.0);
        self.references[r].evaluate(t, scratch)
    }

    /// The formation offset p_i of agent `agent` at time t (zero without a formation).
    pub fn formation_offset(&self, agent: usize, t: f64) -> Vector3<f64> {
        let mut p = [0.0; 3];
        match &self.formation {
            Some(f) if f.dim() == 3 => f.offset(agent, t, &mut p),
            _ => {}
        }
        Vector3::from(p)
    }

    // ----- what the last evaluation computed (valid after `derivative` or `initial_state`) ----

    /// The ground truth of a node at the last evaluation.
    pub fn body(&self, node: usize) -> &BodyState {
        &self.buffers.bodies[node]
    }

    /// The agent bus of an agent at the last evaluation.
    pub fn agent_bus(&self, agent: usize) -> &[f64] {
        let s = self.layouts.agent.stride();
        &self.buffers.agent_bus[agent * s..(agent + 1) * s]
    }

    /// The bus of an edge at the last evaluation.
    pub fn edge_bus(&self, edge: usize) -> &[f64] {
        let s = self.layouts.edge.stride();
        &self.buffers.edge_bus[edge * s..(edge + 1) * s]
    }

    /// The message of a node at the last evaluation.
    pub fn message(&self, node: usize) -> &[f64] {
        let s = self.layouts.message.stride();
        &self.buffers.message[node * s..(node + 1) * s]
    }

    /// The distance |ξ_j − ξ_i| between the two ends of an edge at the last evaluation.
    pub fn edge_range(&self, edge: usize) -> f64 {
        let e = &self.edges[edge];
        (self.buffers.bodies[e.sender].position - self.buffers.bodies[e.receiver].position).norm()
    }

    /// The formation error of agent i, ξ_i − ξ_id with ξ_id = (1/Ξ_i) Σ_j a_ij (ξ_j + d_ij) over
    /// the current neighbours (the reference included), at the last evaluation. `None` when the
    /// agent has no neighbour or the formation is not three-dimensional.
    pub fn formation_error(&self, agent: usize, t: f64) -> Option<Vector3<f64>> {
        let dim = self.formation.as_ref().map(|f| f.dim()).unwrap_or(3);
        if dim != 3 {
            return None;
        }
        let topo = &self.topologies[self.active];
        let mut sum = Vector3::zeros();
        let mut weight = 0.0;
        let mut p_i = [0.0; 3];
        let mut p_j = [0.0; 3];
        if let Some(f) = &self.formation {
            f.offset(agent, t, &mut p_i);
        }
        for e in topo.in_edges(agent) {
            let sender = e.sender as usize;
            let d = if e.reference {
                Vector3::from(p_i)
            } else {
                if let Some(f) = &self.formation {
                    f.offset(sender, t, &mut p_j);
                }
                Vector3::from(p_i) - Vector3::from(p_j)
            };
            sum += e.weight * (self.buffers.bodies[sender].position + d);
            weight += e.weight;
        }
        (weight > 0.0).then(|| self.buffers.bodies[agent].position - sum / weight)
    }

    /// The first non-finite number among the bodies and recorded signals of the last
    /// evaluation, described.
    pub fn first_non_finite_output(&self) -> Option<(String, f64)> {
        for node in 0..self.buffers.bodies.len() {
            if !self.buffers.bodies[node].is_finite() {
                return Some((format!("the pose or velocity of `{}`", self.node_name(node)), f64::NAN));
            }
        }
        for entry in self.layouts.agent.entries().iter().filter(|e| e.record.is_some()) {
            for i in 0..self.agent_count() {
                let v = &self.agent_bus(i)[entry.offset..entry.offset + entry.dim];
                if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                    return Some((format!("signal `{}` of agent `{}`", entry.name, self.agent_names[i]), *bad));
                }
            }
        }
        for entry in self.layouts.edge.entries().iter().filter(|e| e.record.is_some()) {
            for e in 0..self.edges.len() {
                let v = &self.edge_bus(e)[entry.offset..entry.offset + entry.dim];
                if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                    let edge = &self.edges[e];
                    return Some((
                        format!(
                            "signal `{}` on the edge {}←{}",
                            entry.name,
                            self.node_name(edge.receiver),
                            self.node_name(edge.sender)
                        ),
                        *bad,
                    ));
                }
            }
        }
        None
    }
}
