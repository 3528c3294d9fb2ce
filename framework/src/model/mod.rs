//! The model: a network assembled from a spec, immutable and shareable.
//!
//! A [`Model`] is what [`Model::assemble`](crate::assemble) makes of a spec once: the agents
//! and their parts, the edges that may ever carry information, the compiled graphs of the
//! schedule, the layouts of the buses and of the state. It holds no number that a run changes:
//! those live in a [`RunState`](crate::run::RunState), as Drake keeps a system's state in its
//! context, so that one model serves any number of runs (a sweep's, a snapshot's, another
//! program's), one after another or side by side.
//!
//! # Parts and kinds
//! Parts hold parameters and signal handles, never state. Agents whose parts come from the same
//! specs (the agents of one template without overrides, say) therefore share one set of built
//! parts, an *agent kind*: a network of 10⁵ quadrotors builds one quadrotor. A part must not
//! depend on which agent it serves (its build sees the agent's name only for messages).
//!
//! # State
//! Agent i has one contiguous block of the state x, laid out as
//! `[plant | agent observer | protocol | inner loop | observer of edge 1 | observer of edge 2 | ...]`;
//! parts read and write only their slices.

mod agent_kind;
mod edge;
mod external_input;
pub(crate) mod topology;

use std::ops::Range;

use nalgebra::Vector3;

use crate::body::BodyState;
use crate::build::{Part, Port};
use crate::clock::SampleClock;
use crate::formation::Formation;
use crate::observer::InactiveEdgePolicy;
use crate::random::RunSeed;
use crate::reference::Reference;
use crate::schedule::GraphSchedule;
use crate::signal::{EdgeBus, MessageBus, SignalLayouts, SliceSignal};

pub(crate) use agent_kind::{AgentKind, AgentSlot};
pub(crate) use edge::Edge;
pub use edge::EdgeInfo;
pub use external_input::ExternalInput;
pub use topology::{ActiveEdge, Topology};

/// A network assembled from a spec: what every run of it shares.
pub struct Model {
    pub(crate) agent_names: Vec<String>,
    pub(crate) reference_names: Vec<String>,
    pub(crate) kinds: Vec<AgentKind>,
    pub(crate) agents: Vec<AgentSlot>,
    pub(crate) references: Vec<Box<dyn Reference>>,
    pub(crate) reference_ports: Vec<Vec<Port>>,
    /// The edges as a run starts (a run with edge slots assigns them: [`crate::run::RunState`]).
    pub(crate) edges: Vec<Edge>,
    pub(crate) schedule: Box<dyn GraphSchedule>,
    /// The schedule's graphs, compiled.
    pub(crate) topologies: Vec<Topology>,
    /// Whether the graph follows the state (the schedule has possible edges or edge slots).
    pub(crate) dynamic: bool,
    /// Whether a state-dependent schedule assigns edge slots.
    pub(crate) slots: bool,
    pub(crate) leaders: Vec<usize>,
    pub(crate) bounds: crate::spec::BoundsSpec,
    /// For each edge, its weight when it comes from a reference.
    pub(crate) reference_weight: Vec<f64>,
    pub(crate) policy: InactiveEdgePolicy,
    pub(crate) formation: Option<Box<dyn Formation>>,
    /// Where the engine writes d_ij and its derivatives on the edge bus.
    pub(crate) formation_signal: Option<FormationSignals>,
    pub(crate) layouts: SignalLayouts,
    pub(crate) state_dim: usize,
    /// The length of the largest agent's block of the state.
    pub(crate) largest_block: usize,
    /// The plants' initial states, agent after agent.
    pub(crate) plant_x0: Vec<f64>,
    /// The spec's seed.
    pub(crate) seed: RunSeed,
    /// The media of `world.media` that no part feels.
    pub(crate) unfelt_media: Vec<String>,
    /// The clocks of the sampled parts (sensors), which the run lands on.
    pub(crate) clocks: Vec<SampleClock>,
    /// The links of the edges between agents, unless they are ideal.
    pub(crate) links: Option<crate::run::links::LinkModel>,
    /// Where the engine writes each linked edge's message age and whether its newest packet was
    /// lost (edge bus), with links.
    pub(crate) link_signals: Option<(usize, usize)>,
    /// Where the engine keeps, for observers that take discrete updates, what they have seen.
    pub(crate) update_marks: UpdateMarks,
    /// For each number of a message, its place among the packed input-derived numbers
    /// ([`crate::signal::NOT_PACKED`] for a state-derived one).
    pub(crate) input_index: Vec<u32>,
    /// The (whole, packed) offset of every input-derived number of a message.
    pub(crate) input_pairs: Vec<(u32, u32)>,
}

/// Where the engine writes d_ij (`formation_offset`) and d_ij with its derivatives
/// (`formation_offset_derivatives`) on the edge bus.
pub(crate) type FormationSignals = (SliceSignal<EdgeBus>, SliceSignal<EdgeBus>);

/// The offsets of [`crate::build::UPDATE_MARK`] (two numbers: the samples taken and the time of
/// the packet held at the last update) on the agent bus and on the edge bus, when some agent or
/// edge observer takes discrete updates.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct UpdateMarks {
    pub agent: Option<usize>,
    pub edge: Option<usize>,
}

impl Model {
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

    /// The number of nodes: agents, then references.
    pub fn node_count(&self) -> usize {
        self.agent_names.len() + self.reference_names.len()
    }

    /// The name of a node (agent or reference).
    pub fn node_name(&self, node: usize) -> &str {
        let n = self.agent_count();
        if node < n { &self.agent_names[node] } else { &self.reference_names[node - n] }
    }

    /// The dimension of a run's state.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// The length of the largest agent's block of the state.
    pub fn largest_block(&self) -> usize {
        self.largest_block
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

    /// The compiled topology of every graph of the schedule (a state-dependent schedule's
    /// graphs are compiled during the run: [`crate::run::RunView::topology`]).
    pub fn topologies(&self) -> &[Topology] {
        &self.topologies
    }

    /// Whether the graph follows the state (a state-dependent schedule such as `RangeLimited`).
    pub fn is_state_dependent(&self) -> bool {
        self.dynamic
    }

    /// What observers of inactive edges do.
    pub fn policy(&self) -> InactiveEdgePolicy {
        self.policy
    }

    /// The number of edges that may carry information.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// All edges that may carry information, as a run starts (a run with edge slots gives them
    /// senders: [`crate::run::RunView::edges`]).
    pub fn edges(&self) -> Vec<EdgeInfo> {
        self.edges.iter().map(Edge::info).collect()
    }

    /// The edges into agent `agent` (indices into the edges), its reference's last.
    pub fn agent_edges(&self, agent: usize) -> Range<usize> {
        self.agents[agent].edges.clone()
    }

    /// The rates (Hz) of the sampling clocks: its sampled sensors' and its links' packets.
    pub fn sample_rates(&self) -> Vec<f64> {
        let links = self.links.as_ref().and_then(|l| l.rate());
        self.clocks.iter().map(|c| 1.0 / c.period()).chain(links).collect()
    }

    /// The first part (its plugin's name and its slot) written for `f64` alone, which a run in
    /// lanes calls one lane at a time ([`crate::by_lane`]), if any.
    pub fn part_without_lanes(&self) -> Option<String> {
        self.name_first(AgentKind::part_without_lanes)
    }

    /// The first part (its plugin's name and its slot) without a dual form, which a sensitivity
    /// run cannot differentiate through, if any.
    pub fn part_without_duals(&self) -> Option<String> {
        self.name_first(AgentKind::part_without_duals)
    }

    fn name_first(&self, find: fn(&AgentKind) -> Option<Part>) -> Option<String> {
        self.kinds.iter().find_map(|kind| {
            let part = find(kind)?;
            let name = kind.names.iter().find(|(p, _)| *p == part).map_or("?", |(_, n)| *n);
            Some(format!("`{name}` ({part})"))
        })
    }

    /// Whether the spec's links are not ideal (packets at a rate, delayed or lost).
    pub fn has_links(&self) -> bool {
        self.links.is_some()
    }

    /// The plugin (typetag) name of each part of agent `agent`, in the order they are built.
    pub fn part_names(&self, agent: usize) -> &[(Part, &'static str)] {
        &self.kind(agent).names
    }

    /// The state dimension of each part of agent `agent`, for `cohort check`.
    pub fn agent_state_layout(&self, agent: usize) -> Vec<(Part, usize)> {
        let k = self.kind(agent);
        let obs: usize = self.agents[agent].edges.clone().map(|e| self.edges[e].observer_x.len()).sum();
        vec![
            (Part::Plant, k.plant_x.len()),
            (Part::AgentObserver, k.agent_observer_x.len()),
            (Part::Protocol, k.protocol_x.len()),
            (Part::InnerLoop, k.inner_loop_x.len()),
            (Part::EdgeObserver, obs),
        ]
    }

    /// How agent `agent` looks (its plant's [`crate::visual::Visual`]).
    pub fn visual(&self, agent: usize) -> crate::visual::Visual {
        self.kind(agent).plant.visual()
    }

    /// The body of reference `r` at time t, evaluated apart from any run (`scratch` is its
    /// message buffer), to draw the reference's whole path.
    pub fn reference_body(&self, r: usize, t: f64, scratch: &mut Vec<f64>) -> BodyState {
        scratch.resize(self.layouts.message.stride(), 0.0);
        self.references[r].evaluate(t, MessageBus::of_mut(scratch))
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

    /// The dimension of the formation's offsets (0 without a formation).
    pub fn formation_dim(&self) -> usize {
        self.formation.as_ref().map_or(0, |f| f.dim())
    }

    /// The bounds past which a run of this model stops (the spec's `bounds`).
    pub fn bounds(&self) -> &crate::spec::BoundsSpec {
        &self.bounds
    }

    /// Changes the bounds past which a run stops (before the model is shared).
    pub fn set_bounds(&mut self, bounds: crate::spec::BoundsSpec) {
        self.bounds = bounds;
    }

    /// The agents that follow a reference (empty: a leaderless network).
    pub fn leaders(&self) -> &[usize] {
        &self.leaders
    }

    /// The media `world.media` declares that no part feels: no plant names them as its
    /// medium, or those that do have no drag (a wind or current there changes nothing).
    pub fn unfelt_media(&self) -> &[String] {
        &self.unfelt_media
    }

    /// The spec's seed, from which the random parts draw (a run may take another:
    /// [`crate::simulate::Simulation::reset`]).
    pub fn seed(&self) -> RunSeed {
        self.seed
    }

    pub(crate) fn kind(&self, agent: usize) -> &AgentKind {
        &self.kinds[self.agents[agent].kind as usize]
    }

    /// The length of an agent's block of formation offsets p_i^(k), k = 0..=MAX_OFFSET_ORDER.
    pub(crate) fn offset_block(&self) -> usize {
        (crate::formation::MAX_OFFSET_ORDER + 1) * self.formation_dim()
    }

    /// The relative work of each agent's phase 2: one, plus one half per observed edge.
    pub(crate) fn agent_costs(&self) -> Vec<f64> {
        self.agents
            .iter()
            .map(|a| 1.0 + 0.5 * a.edges.clone().filter(|&e| !self.edges[e].observer_x.is_empty()).count() as f64)
            .collect()
    }

    /// Which agent and part a number of the state belongs to, with its label, given the run's
    /// edges (the senders of edge slots change during a run).
    pub(crate) fn describe_state_index_with(&self, edges: &[Edge], k: usize) -> String {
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
        for edge in &edges[slot.edges.clone()] {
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
}
