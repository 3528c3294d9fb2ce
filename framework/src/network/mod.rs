//! The network: agents, references and edges, assembled once from a spec and evaluated as one
//! ordinary differential equation ẋ = F(t, x) over one contiguous state vector.
//!
//! # Parts and kinds
//! Parts hold parameters and signal handles, never state. Agents whose parts come from the same
//! specs (the agents of one template without overrides, say) therefore share one set of built
//! parts, an *agent kind*: a network of 10⁵ quadrotors builds one quadrotor. A part must not
//! depend on which agent it serves (its build sees the agent's name only for messages).
//!
//! # State
//! The engine owns the whole state x. Agent i has one contiguous block of it, laid out as
//! `[plant | agent observer | protocol | inner loop | observer of edge 1 | observer of edge 2 | ...]`;
//! parts read and write only their slices. A network can be cloned, reset and replayed by
//! copying a vector.
//!
//! # One evaluation of F(t, x)
//! 1. *References and plants.* Every reference writes its message and body at t; every plant
//!    computes its body (ground truth) and publishes its state-derived message signals
//!    ([`Plant::observe`]); every agent's on-board sensors measure. None of this depends on the
//!    order of agents.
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
//! signals are always current. (State- and input-derived signals live in separate buffers, so
//! that a receiver never reads a buffer its sender is writing.)
//!
//! # Threads
//! A network keeps a [`team`] of threads that spin between evaluations (the caller is one of
//! them). Phase 1 is split over threads by contiguous chunks of agents; phase 2 follows a
//! [`thread_plan`] per graph, in which each thread owns whole subtrees of the graph, takes its
//! agents in the graph's order and waits, before an agent, for its fresh senders that other
//! threads evaluate. Every agent computes from
//! exactly the values it would see on one thread, so a run's outputs do not depend on the
//! number of threads.
//!
//! # Switching
//! The graph changes only at the schedule's switching times, which the integrator never steps
//! over. For each graph of the schedule the engine compiles, once, the evaluation order and the
//! in-edges of every agent (a flat array per graph), so a switch swaps one index.

mod assemble;
mod blow_up;
mod evaluate;
mod links;
pub(crate) mod mailbox;
pub(crate) mod shared;
mod step;
mod team;
mod thread_plan;
mod topology;

use std::ops::Range;

use nalgebra::Vector3;

use crate::body::BodyState;
use crate::build::{Access, Part, Port};
use crate::formation::Formation;
use crate::inner_loop::InnerLoop;
use crate::observer::{AgentObserver, EdgeObserver, InactiveEdgePolicy};
use crate::plant::Plant;
use crate::protocol::Protocol;
use crate::reference::Reference;
use crate::schedule::GraphSchedule;
use crate::sensor::{EdgeSensor, Sensor};
use crate::signal::{Bus, SignalEntry, SignalLayouts, SliceSignal};

pub use links::LinkStats;
pub use step::Threads;
pub use topology::Topology;

/// A network assembled from a spec, ready to run.
pub struct Network {
    agent_names: Vec<String>,
    reference_names: Vec<String>,
    kinds: Vec<AgentKind>,
    agents: Vec<AgentSlot>,
    references: Vec<Box<dyn Reference>>,
    reference_ports: Vec<Vec<Port>>,
    edges: Vec<Edge>,
    schedule: Box<dyn GraphSchedule>,
    topologies: Vec<Topology>,
    active: usize,
    dynamic: bool,
    /// Whether a state-dependent schedule assigns edge slots.
    slots: bool,
    leaders: Vec<usize>,
    bounds: crate::spec::BoundsSpec,
    reference_weight: Vec<f64>,
    policy: InactiveEdgePolicy,
    formation: Option<Box<dyn Formation>>,
    formation_signal: Option<(SliceSignal, SliceSignal)>,
    layouts: SignalLayouts,
    state_dim: usize,
    /// The plants' initial states, agent after agent.
    plant_x0: Vec<f64>,
    /// The key of every node's random draws (agents, then references), from the run's seed and
    /// the node's name.
    node_keys: Vec<u64>,
    /// The clocks of the sampled parts (sensors), which the run lands on.
    clocks: Vec<crate::clock::SampleClock>,
    /// The links of the edges between agents, unless they are ideal.
    links: Option<links::Links>,
    /// Where the engine writes each linked edge's message age and whether its newest packet was
    /// lost (edge bus), with links.
    link_signals: Option<(usize, usize)>,
    buffers: Buffers,
    threads: team::Team,
}

/// The engine-owned buffers of an evaluation, each laid out per node, agent or edge.
struct Buffers {
    bodies: Vec<BodyState>,
    /// The state-derived signals of every node's message (written in phase 1).
    state_message: Vec<f64>,
    /// The input-derived signals of every node's message (written in phase 2), packed by
    /// `input_index` ([`BusLayout::packed_input_derived`](crate::signal::BusLayout::packed_input_derived)).
    input_message: Vec<f64>,
    /// The input-derived signals published at the first stage of the previous step, which
    /// edges that deliver late read.
    delayed: Vec<f64>,
    /// The input-derived signals of this step's first stage, to become `delayed`.
    snapshot: Vec<f64>,
    input_index: Vec<u32>,
    /// The (whole, packed) offset of every input-derived number.
    input_pairs: Vec<(u32, u32)>,
    /// A whole message per thread, to publish in (see `Evaluation::phase_two`).
    publish_scratch: Vec<f64>,
    agent_bus: Vec<f64>,
    edge_bus: Vec<f64>,
    /// p_i^(k)(t) of every agent: orders 0..=MAX_OFFSET_ORDER, `dim` numbers each.
    offsets: Vec<f64>,
    /// The RK4 stages: the state at which a stage is evaluated, its derivative, and the
    /// weighted sum of the derivatives so far.
    stage_state: Vec<f64>,
    stage_derivative: Vec<f64>,
    derivative_sum: Vec<f64>,
    /// For each agent, the evaluation in which it last finished phase 2 (see `thread_plan`).
    done: Vec<std::sync::atomic::AtomicU32>,
    /// The number of the current evaluation (wrapping).
    epoch: u32,
}

/// The parts shared by the agents built from the same specs, and the lengths of their states.
struct AgentKind {
    plant: Box<dyn Plant>,
    sensors: Vec<Box<dyn Sensor>>,
    agent_observer: Option<Box<dyn AgentObserver>>,
    edge_sensors: Vec<Box<dyn EdgeSensor>>,
    edge_observer: Option<Box<dyn EdgeObserver>>,
    reference_sensors: Vec<Box<dyn EdgeSensor>>,
    reference_observer: Option<Box<dyn EdgeObserver>>,
    protocol: Option<Box<dyn Protocol>>,
    inner_loop: Option<Box<dyn InnerLoop>>,
    names: Vec<(Part, &'static str)>,
    ports: Vec<Port>,
    /// Where each part's state lies in an agent's block, and how long an edge observer's is.
    plant_x: Range<usize>,
    agent_observer_x: Range<usize>,
    protocol_x: Range<usize>,
    inner_loop_x: Range<usize>,
    edge_observer_len: usize,
    reference_observer_len: usize,
}

impl AgentKind {
    /// The observer that runs on an edge of this kind of agent, if any.
    fn observer_for(&self, edge: &Edge) -> Option<&dyn EdgeObserver> {
        if edge.reference { self.reference_observer.as_deref() } else { self.edge_observer.as_deref() }
    }

    /// Whether the kind's parts write the agent-bus signal `name`.
    fn writes(&self, name: &str) -> bool {
        self.ports.iter().any(|p| p.bus == Bus::Agent && p.access == Access::Write && p.name == name)
    }
}

/// One agent: its kind, where its state block starts, and its edges (sorted by receiver).
#[derive(Clone, Debug)]
struct AgentSlot {
    kind: u32,
    x: usize,
    x_len: usize,
    edges: Range<usize>,
}

impl AgentSlot {
    fn block(&self) -> Range<usize> {
        self.x..self.x + self.x_len
    }

    fn at(&self, local: &Range<usize>) -> Range<usize> {
        self.x + local.start..self.x + local.end
    }
}

/// One directed edge i←j that may ever carry information: an edge of some graph of the
/// schedule, or the edge from a leader's reference.
#[derive(Clone, Debug)]
struct Edge {
    receiver: usize,
    sender: usize,
    reference: bool,
    /// Whether the edge has a sender: false for an edge slot of a state-dependent schedule that
    /// no edge of the current graph holds (its `sender` is then meaningless).
    assigned: bool,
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
    /// Whether the edge has a sender now (always, but for the free edge slots of a
    /// state-dependent schedule, see [`GraphSchedule::edge_slots`]).
    pub assigned: bool,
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
        let n = self.agent_count();
        if node < n { &self.kind(node).ports } else { &self.reference_ports[node - n] }
    }

    /// Whether agent `agent` writes the agent-bus signal `name`.
    pub fn agent_writes(&self, agent: usize, name: &str) -> bool {
        self.kind(agent).writes(name)
    }

    /// The number of distinct sets of parts among the agents (agents of one template without
    /// overrides share theirs).
    pub fn kind_count(&self) -> usize {
        self.kinds.len()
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
            assigned: e.assigned,
        }
    }

    /// The edges into agent `agent` (indices into [`edges`](Network::edges)), its reference's
    /// last.
    pub fn agent_edges(&self, agent: usize) -> Range<usize> {
        self.agents[agent].edges.clone()
    }

    /// The traffic of an edge between agents so far, when the spec's links are not ideal.
    pub fn link_stats(&self, edge: usize) -> Option<LinkStats> {
        self.links.as_ref().and_then(|l| l.stats(edge))
    }

    /// Whether the newest packet sent on a linked edge was lost (false without links).
    pub fn packet_lost(&self, edge: usize) -> bool {
        self.links.as_ref().is_some_and(|l| l.last_lost(edge))
    }

    /// The rates (Hz) of the network's sampling clocks: its sampled sensors' and its links' packets.
    pub fn sample_rates(&self) -> Vec<f64> {
        let links = self.links.as_ref().and_then(|l| l.rate());
        self.clocks.iter().map(|c| 1.0 / c.period()).chain(links).collect()
    }

    /// Whether the spec's links are not ideal (packets at a rate, delayed or lost).
    pub fn has_links(&self) -> bool {
        self.links.is_some()
    }

    /// Whether an edge is in the active graph (edges from references always are).
    pub fn edge_active(&self, edge: usize) -> bool {
        self.topologies[self.active].edge_active(edge)
    }

    /// The plugin (typetag) name of each part of agent `agent`, in the order they are built.
    pub fn part_names(&self, agent: usize) -> &[(Part, &'static str)] {
        &self.kind(agent).names
    }

    /// The state dimension of each part of agent `agent`, for `cohort check`.
    pub fn agent_state_layout(&self, agent: usize) -> Vec<(Part, usize)> {
        let k = self.kind(agent);
        let mut v = vec![
            (Part::Plant, k.plant_x.len()),
            (Part::AgentObserver, k.agent_observer_x.len()),
            (Part::Protocol, k.protocol_x.len()),
            (Part::InnerLoop, k.inner_loop_x.len()),
        ];
        let obs: usize = self.agents[agent].edges.clone().map(|e| self.edges[e].observer_x.len()).sum();
        v.push((Part::EdgeObserver, obs));
        v
    }

    /// Which agent and part a number of the state belongs to, with its label.
    pub fn describe_state_index(&self, k: usize) -> String {
        let i = self.agents.partition_point(|a| a.x + a.x_len <= k);
        let Some(slot) = self.agents.get(i).filter(|a| a.block().contains(&k)) else {
            return format!("state [{k}]");
        };
        let name = &self.agent_names[i];
        let kind = &self.kinds[slot.kind as usize];
        let local = k - slot.x;
        if kind.plant_x.contains(&local) {
            let labels = kind.plant.state_labels();
            let label = labels.get(local).cloned().unwrap_or_else(|| format!("[{local}]"));
            return format!("agent `{name}`, plant state `{label}`");
        }
        for (part, r) in [
            (Part::AgentObserver, &kind.agent_observer_x),
            (Part::Protocol, &kind.protocol_x),
            (Part::InnerLoop, &kind.inner_loop_x),
        ] {
            if r.contains(&local) {
                return format!("agent `{name}`, {part} state [{}]", local - r.start);
            }
        }
        for e in slot.edges.clone() {
            let edge = &self.edges[e];
            if edge.observer_x.contains(&k) {
                return format!(
                    "agent `{name}`, observer of the edge from `{}`, state [{}]",
                    self.node_name(edge.sender),
                    k - edge.observer_x.start
                );
            }
        }
        format!("agent `{name}`, state [{local}]")
    }

    /// How agent `agent` looks (its plant's [`crate::visual::Visual`]).
    pub fn visual(&self, agent: usize) -> crate::visual::Visual {
        self.kind(agent).plant.visual()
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

    fn kind(&self, agent: usize) -> &AgentKind {
        &self.kinds[self.agents[agent].kind as usize]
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

    /// One signal of a node's message at the last evaluation, as a fresh receiver reads it.
    pub fn message_signal(&self, node: usize, entry: &SignalEntry) -> &[f64] {
        let s = self.layouts.message.stride();
        let packed = self.buffers.input_index[entry.offset];
        if packed == crate::signal::NOT_PACKED {
            &self.buffers.state_message[node * s + entry.offset..node * s + entry.offset + entry.dim]
        } else {
            let is = self.buffers.input_message.len() / self.buffers.bodies.len().max(1);
            let at = node * is + packed as usize;
            &self.buffers.input_message[at..at + entry.dim]
        }
    }

    /// The bounds past which a run of this network stops (the spec's `bounds`).
    pub fn bounds(&self) -> &crate::spec::BoundsSpec {
        &self.bounds
    }

    /// Changes the bounds past which a run stops.
    pub fn set_bounds(&mut self, bounds: crate::spec::BoundsSpec) {
        self.bounds = bounds;
    }

    /// The agents that follow a reference (empty: a leaderless network).
    pub fn leaders(&self) -> &[usize] {
        &self.leaders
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

    /// The first number, at the last evaluation, beyond `bounds`: a node's distance from the
    /// origin or speed, a pitch at ±π/2, a recorded signal's magnitude. Returns what it is,
    /// its value and the bound.
    pub fn first_out_of_bounds(&self) -> Option<(String, f64, f64)> {
        let bounds = &self.bounds;
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (node, body) in self.buffers.bodies.iter().enumerate() {
            let name = self.node_name(node);
            let (r, v) = (body.position.norm(), body.velocity.norm());
            if r > bounds.position {
                return Some((format!("the distance of `{name}` from the origin (m)"), r, bounds.position));
            }
            if v > bounds.speed {
                return Some((format!("the speed of `{name}` (m/s)"), v, bounds.speed));
            }
            if bounds.stop_at_euler_singularity && body.euler[1].abs() >= half_pi {
                return Some((
                    format!("the pitch of `{name}` (rad), at the singularity of its roll-pitch-yaw angles,"),
                    body.euler[1],
                    half_pi,
                ));
            }
        }
        for entry in self.layouts.agent.entries().iter().filter(|e| e.record.is_some()) {
            for i in 0..self.agent_count() {
                let v = &self.agent_bus(i)[entry.offset..entry.offset + entry.dim];
                if let Some(big) = v.iter().find(|v| v.abs() > bounds.signal) {
                    return Some((
                        format!("signal `{}` of agent `{}`", entry.name, self.agent_names[i]),
                        *big,
                        bounds.signal,
                    ));
                }
            }
        }
        None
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
