//! What a recorder, a report or another program sees of a run: the model and the state of the
//! run at its last evaluation, read only.

use nalgebra::Vector3;

use super::links::LinkStats;
use super::state::RunState;
use crate::body::BodyState;
use crate::formation::offset_component;
use crate::lane::Real;
use crate::model::{EdgeInfo, Model, Topology};
use crate::signal::SignalEntry;

/// A run seen at its last evaluation: everything it shows (bodies, buses, the active graph)
/// belongs to (t, x) of that evaluation. It is its model too (it dereferences to it), so that a
/// recorder asks both the same way: `run.agent_names()`, `run.body(i)`.
#[derive(Clone, Copy)]
pub struct RunView<'a> {
    model: &'a Model,
    state: &'a RunState,
}

impl std::ops::Deref for RunView<'_> {
    type Target = Model;

    fn deref(&self) -> &Model {
        self.model
    }
}

impl<'a> RunView<'a> {
    /// The view of `state`, a run of `model`.
    pub fn new(model: &'a Model, state: &'a RunState) -> Self {
        RunView { model, state }
    }

    /// The model.
    pub fn model(&self) -> &'a Model {
        self.model
    }

    /// The run's state.
    pub fn state(&self) -> &'a RunState {
        self.state
    }

    /// The time of the state, s.
    pub fn t(&self) -> f64 {
        self.state.t
    }

    /// The state vector.
    pub fn x(&self) -> &'a [f64] {
        &self.state.x
    }

    /// The ground truth of a node.
    pub fn body(&self, node: usize) -> &'a BodyState {
        &self.state.bodies[node]
    }

    /// The agent bus of an agent.
    pub fn agent_bus(&self, agent: usize) -> &'a [f64] {
        let s = self.model.layouts.agent.stride();
        &self.state.agent_bus[agent * s..(agent + 1) * s]
    }

    /// The bus of an edge.
    pub fn edge_bus(&self, edge: usize) -> &'a [f64] {
        let s = self.model.layouts.edge.stride();
        &self.state.edge_bus[edge * s..(edge + 1) * s]
    }

    /// One signal of a node's message, as a fresh receiver reads it.
    pub fn message_signal(&self, node: usize, entry: &SignalEntry) -> &'a [f64] {
        let s = self.model.layouts.message.stride();
        let packed = self.model.input_index[entry.offset];
        if packed == crate::signal::NOT_PACKED {
            &self.state.state_message[node * s + entry.offset..node * s + entry.offset + entry.dim]
        } else {
            let at = node * self.model.input_pairs.len() + packed as usize;
            &self.state.input_message[at..at + entry.dim]
        }
    }

    /// The index of the active graph (into the model's topologies, then the run's).
    pub fn active_graph(&self) -> usize {
        self.state.active
    }

    /// Topology `k`: the model's, then those a state-dependent schedule gave during the run.
    pub fn topology(&self, k: usize) -> &'a Topology {
        self.state.topology(self.model, k)
    }

    /// The active graph, compiled.
    pub fn active_topology(&self) -> &'a Topology {
        self.topology(self.state.active)
    }

    /// Every compiled graph so far: the model's, then the run's.
    pub fn topologies(&self) -> impl Iterator<Item = &'a Topology> + 'a {
        self.model.topologies.iter().chain(&self.state.graphs)
    }

    /// Whether an edge is in the active graph (edges from references always are).
    pub fn edge_active(&self, edge: usize) -> bool {
        self.active_topology().edge_active(edge)
    }

    /// One edge, with its current sender.
    pub fn edge_info(&self, edge: usize) -> EdgeInfo {
        self.state.edges(self.model)[edge].info()
    }

    /// All edges that may carry information, with their current senders.
    pub fn edges(&self) -> Vec<EdgeInfo> {
        self.state.edges(self.model).iter().map(|e| e.info()).collect()
    }

    /// The traffic of an edge between agents so far, when the spec's links are not ideal.
    pub fn link_stats(&self, edge: usize) -> Option<LinkStats> {
        match (&self.state.links, &self.model.links) {
            (Some(l), Some(m)) => l.stats(m, edge),
            _ => None,
        }
    }

    /// Whether the newest packet sent on a linked edge was lost (false without links).
    pub fn packet_lost(&self, edge: usize) -> bool {
        match (&self.state.links, &self.model.links) {
            (Some(l), Some(m)) => l.last_lost(m, edge),
            _ => false,
        }
    }

    /// The distance |ξ_j − ξ_i| between the two ends of an edge.
    pub fn edge_range(&self, edge: usize) -> f64 {
        let e = &self.state.edges(self.model)[edge];
        (self.state.bodies[e.sender].position - self.state.bodies[e.receiver].position).norm()
    }

    /// Which agent and part a number of the state belongs to, with its label.
    pub fn describe_state_index(&self, k: usize) -> String {
        self.model.describe_state_index_with(self.state.edges(self.model), k)
    }

    /// The formation error of agent i, ξ_i − ξ_id with ξ_id = (1/Ξ_i) Σ_j a_ij (ξ_j + d_ij) over
    /// the current neighbours (the reference included), at time t. `None` when the agent has no
    /// neighbour or the formation is not three-dimensional.
    pub fn formation_error(&self, agent: usize, t: f64) -> Option<Vector3<f64>> {
        self.formation_error_of(&self.state.bodies, agent, t)
    }

    /// [`formation_error`](Self::formation_error) of the nodes' `bodies` over any scalar (a dual
    /// run's bodies, with their derivatives), over this run's active graph and formation.
    pub fn formation_error_of<R: Real>(&self, bodies: &[BodyState<R>], agent: usize, t: f64) -> Option<Vector3<R>> {
        let model = self.model;
        let dim = model.formation.as_ref().map(|f| f.dim()).unwrap_or(3);
        if dim != 3 {
            return None;
        }
        let mut sum = Vector3::<R>::zeros();
        let mut weight = 0.0;
        // p_i over R: a sensitivity run's seeded offsets are variables
        let parameters = model.formation.as_ref().and_then(|f| f.offset_parameters());
        let offset = |agent: usize| -> Vector3<R> {
            let mut p = [0.0; 3];
            if let Some(f) = &model.formation {
                f.offset(agent, t, &mut p);
            }
            Vector3::from_fn(|c, _| offset_component(parameters, agent * 3 + c, p[c]))
        };
        let p_i = offset(agent);
        for e in self.active_topology().in_edges(agent) {
            let sender = e.sender as usize;
            let d = if e.reference { p_i } else { p_i - offset(sender) };
            // a_ij (ξ_j + d_ij), the product in either order the same bits
            sum += (bodies[sender].position + d) * R::splat(e.weight);
            weight += e.weight;
        }
        (weight > 0.0).then(|| bodies[agent].position - sum / R::splat(weight))
    }

    /// The first number beyond the model's bounds: a node's distance from the origin or
    /// speed, a pitch at ±π/2, a recorded signal's magnitude. Returns what it is, its value and
    /// the bound.
    pub fn first_out_of_bounds(&self) -> Option<(String, f64, f64)> {
        let model = self.model;
        let bounds = &model.bounds;
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (node, body) in self.state.bodies.iter().enumerate() {
            let name = model.node_name(node);
            let (r, v) = (body.position.norm(), body.velocity.norm());
            if r > bounds.position.get() {
                return Some((format!("the distance of `{name}` from the origin (m)"), r, bounds.position.get()));
            }
            if v > bounds.speed.get() {
                return Some((format!("the speed of `{name}` (m/s)"), v, bounds.speed.get()));
            }
            if bounds.stop_at_euler_singularity && body.euler[1].abs() >= half_pi {
                return Some((
                    format!("the pitch of `{name}` (rad), at the singularity of its roll-pitch-yaw angles,"),
                    body.euler[1],
                    half_pi,
                ));
            }
        }
        for entry in model.layouts.agent.entries().iter().filter(|e| e.record.is_some()) {
            for i in 0..model.agent_count() {
                let v = &self.agent_bus(i)[entry.offset..entry.offset + entry.dim];
                if let Some(big) = v.iter().find(|v| v.abs() > bounds.signal.get()) {
                    return Some((
                        format!("signal `{}` of agent `{}`", entry.name, model.agent_names[i]),
                        *big,
                        bounds.signal.get(),
                    ));
                }
            }
        }
        None
    }

    /// The first non-finite number among the bodies and recorded signals, described.
    pub fn first_non_finite_output(&self) -> Option<(String, f64)> {
        let model = self.model;
        for (node, body) in self.state.bodies.iter().enumerate() {
            if !body.is_finite() {
                return Some((format!("the pose or velocity of `{}`", model.node_name(node)), f64::NAN));
            }
        }
        for entry in model.layouts.agent.entries().iter().filter(|e| e.record.is_some()) {
            for i in 0..model.agent_count() {
                let v = &self.agent_bus(i)[entry.offset..entry.offset + entry.dim];
                if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                    return Some((format!("signal `{}` of agent `{}`", entry.name, model.agent_names[i]), *bad));
                }
            }
        }
        let edges = self.state.edges(model);
        for entry in model.layouts.edge.entries().iter().filter(|e| e.record.is_some()) {
            for (e, edge) in edges.iter().enumerate() {
                let v = &self.edge_bus(e)[entry.offset..entry.offset + entry.dim];
                if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                    return Some((
                        format!(
                            "signal `{}` on the edge {}←{}",
                            entry.name,
                            model.node_name(edge.receiver),
                            model.node_name(edge.sender)
                        ),
                        *bad,
                    ));
                }
            }
        }
        None
    }
}
