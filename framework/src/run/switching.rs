//! Changing the graph during a run: at a schedule's switching times, and after every step for a
//! state-dependent schedule (which may compile new graphs, or give edge slots new senders). Under
//! [`InactiveEdgePolicy::Freeze`] the observers of the edges that become active restart.

use std::any::Any;

use super::engine::Engine;
use super::evaluation::{Evaluation, Finish, Source, Stage, StageInput, write_offsets};
use super::mailbox::Mailbox;
use super::scalar::RunScalar;
use super::shared::SharedRead;
use super::state::RunState;
use crate::body::BodyState;
use crate::bus::{AgentBus, EdgeBus};
use crate::graph::CommGraph;
use crate::model::{Model, Topology};
use crate::observer::{EdgeIo, InactiveEdgePolicy};
use crate::sensor::MeasureContext;

impl<R: RunScalar> Engine<'_, R> {
    /// Activates the graph of the run's time t (call at a switching time, after the step that
    /// ends there). Under [`InactiveEdgePolicy::Freeze`], the observers of edges that become
    /// active are restarted from the measurements at t.
    pub fn switch_graph(&mut self) {
        let next = self.model.schedule.graph_at(self.state.t);
        self.activate(next);
    }

    /// For a state-dependent schedule (range-limited communication): after a step ending at the
    /// run's t, asks the schedule for its graph and activates it if it changed. A graph seen
    /// before is reused; a new one is compiled once. Returns whether the graph changed.
    pub fn update_graph(&mut self) -> bool {
        let (model, state) = (self.model, &mut *self.state);
        let Some(schedule) = state.schedule.as_mut() else { return false };
        // a state-dependent schedule runs in runs of their own, never in lanes (a sweep does not
        // pack it, `sweep::lanes`), so its bodies are those of one run
        let (Some(bodies), Some(x)) = (
            (&mut state.bodies as &mut dyn Any).downcast_mut::<Vec<BodyState>>(),
            (&state.x as &dyn Any).downcast_ref::<Vec<f64>>(),
        ) else {
            return false;
        };
        for (i, a) in model.agents.iter().enumerate() {
            let kind = &model.kinds[a.kind as usize];
            bodies[i] = kind.plant.body(&x[a.at(&kind.plant_x)]);
        }
        let t = state.t;
        let Some(graph) = schedule.update(t, bodies) else { return false };
        if model.slots {
            self.assign_slots(&graph);
            return true;
        }
        let signature = graph.edges();
        let own = model.topologies.len();
        let known =
            (0..own + state.graphs.len()).find(|&k| state.topology(model, k).signature() == signature.as_slice());
        let next = match known {
            Some(k) => k,
            None => {
                state.formed += 1;
                state.graphs.push(compile(model, state, &graph, state.formed));
                own + state.graphs.len() - 1
            }
        };
        let changed = next != state.active;
        self.activate(next);
        changed
    }

    /// Gives each edge of `graph` a slot of its receiver (an edge that had one keeps it), starts
    /// the observers of the slots that take a new sender, and makes the graph the active one
    /// (compiled afresh: with slots, a graph seen before may sit in other slots).
    fn assign_slots(&mut self, graph: &CommGraph) {
        let (model, state) = (self.model, &mut *self.state);
        let mut started = Vec::new();
        let edges = state.edges.as_mut().expect("a run with edge slots keeps its edges");
        for (i, slot) in model.agents.iter().enumerate() {
            let wanted = graph.in_neighbors(i);
            let edges = &mut edges[slot.edges.clone()];
            for edge in edges.iter_mut().filter(|e| !e.reference && e.assigned) {
                edge.assigned = wanted.iter().any(|&(j, _)| j == edge.sender);
            }
            for &(j, _) in &wanted {
                if edges.iter().any(|e| !e.reference && e.assigned && e.sender == j) {
                    continue;
                }
                if let Some(k) = edges.iter().position(|e| !e.reference && !e.assigned) {
                    edges[k].sender = j;
                    edges[k].assigned = true;
                    started.push(slot.edges.start + k);
                }
            }
        }
        // edge slots come with a state-dependent schedule, in runs of their own (above)
        let keys = (&state.node_keys as &dyn Any).downcast_ref::<Vec<u64>>();
        if let (Some(links), Some(link_model), Some(keys)) = (&mut state.links, &model.links, keys) {
            let edges = state.edges.as_deref().expect("kept above");
            for &e in &started {
                let edge = &edges[e];
                links.reassign(link_model, e, edge.sender, keys, edge.receiver);
            }
        }
        state.formed += 1;
        let topology = compile(model, state, graph, state.formed);
        // the model's graph at t = 0 stays first; the current one replaces the one before
        state.graphs.clear();
        state.graphs.push(topology);
        state.active = model.topologies.len();
        write_formation(model, state);
        if !started.is_empty() {
            self.start_observers(&started, false);
        }
    }

    /// Measures the edges `edges` at the run's (t, x) and starts their observers afresh
    /// (`restart` keeps what an observer keeps across a freeze).
    fn start_observers(&mut self, edges: &[usize], restart: bool) {
        // the measurements at t: phase 1 of an evaluation at (t, x)
        let t = self.state.t;
        let model = self.model;
        {
            let super::executor::Executor { plans, work, team } = &mut *self.exec;
            let plan = plans.get(model, self.state.topology(model, self.state.active), team.size());
            let stage = Stage::new(t, StageInput::State, Finish::None);
            let eval = Evaluation::new(stage, model, self.state, work, plan, Source::Run, None);
            eval.references_in_place(&model.references);
            // SAFETY: one thread, phase 1 only (the stage's derivative is not written).
            unsafe {
                for i in 0..eval.parts.agents.len() {
                    eval.phase_one(i);
                }
            }
        }
        let state = &mut *self.state;
        let strides = super::evaluation::Strides::of(model);
        let link_view = match (&state.links, &model.links) {
            (Some(l), Some(m)) => Some(l.view(m)),
            _ => None,
        };
        let all_edges = state.edges.as_deref().unwrap_or(&model.edges);
        let topology = {
            let own = model.topologies.len();
            if state.active < own { &model.topologies[state.active] } else { &state.graphs[state.active - own] }
        };
        for &e in edges {
            let edge = &all_edges[e];
            let i = edge.receiver;
            let kind = model.kind(i);
            let Some(observer) = kind.observer_for(edge) else { continue };
            let bus = EdgeBus::of_mut(&mut state.edge_bus[e * strides.edge..(e + 1) * strides.edge]);
            let at = MeasureContext { t, accepted: true, own: state.node_keys[i], other: state.node_keys[edge.sender] };
            for sensor in kind.sensors_for(edge) {
                R::with_edge_sensor(&**sensor, |sensor| {
                    sensor.measure_in(&at, &state.bodies[i], &state.bodies[edge.sender], bus)
                });
            }
            let mailbox = Mailbox {
                state: &state.state_message,
                input: SharedRead::new(&state.input_message),
                delayed: &state.delayed,
                input_index: &model.input_index,
                stride: strides.message,
                input_stride: strides.input,
                receiver: i,
                links: link_view.as_ref(),
            };
            let io = EdgeIo {
                t,
                agent_bus: AgentBus::of(&state.agent_bus[i * strides.agent..(i + 1) * strides.agent]),
                edge_bus: bus,
                neighbor: mailbox.view_edge(e, edge.sender, topology.edge_fresh(e)),
            };
            let z = &mut state.x[edge.observer_x.clone()];
            R::with_edge_observer(
                observer,
                |observer| {
                    if restart { observer.restart(&io, z) } else { observer.init(&io, z) }
                },
            );
        }
    }

    /// Makes topology `next` the active one at the run's time, restarting the observers of the
    /// edges that become active under the freeze policy.
    fn activate(&mut self, next: usize) {
        let (model, state) = (self.model, &mut *self.state);
        if next == state.active {
            return;
        }
        let previous = state.active;
        state.active = next;
        if model.policy != InactiveEdgePolicy::Freeze {
            return;
        }
        let (old, new) = (state.topology(model, previous), state.topology(model, next));
        let restarts: Vec<usize> =
            (0..model.edges.len()).filter(|&e| new.edge_active(e) && !old.edge_active(e)).collect();
        if !restarts.is_empty() {
            self.start_observers(&restarts, true);
        }
    }
}

/// Compiles `graph` over the run's edges, named after its number among the graphs the run formed
/// (`in range #3`: the schedule's name for its graphs, then the number; the summary and the
/// recording say when each switch happened and which edges it added and removed).
fn compile<R: RunScalar>(model: &Model, state: &RunState<R>, graph: &CommGraph, number: usize) -> Topology {
    let edges = state.edges.as_deref().unwrap_or(&model.edges);
    let agent_edges: Vec<_> = model.agents.iter().map(|a| a.edges.clone()).collect();
    let mut topology = Topology::compile(graph, edges, &agent_edges, &model.reference_weight, &model.leaders);
    topology.rename(format!("{} #{number}", graph.name()));
    topology
}

/// Writes p_i^(k)(t) of every agent and d_ij(t) with its derivatives on every edge's bus, at the
/// run's time.
pub(crate) fn write_formation<R: RunScalar>(model: &Model, state: &mut RunState<R>) {
    let (Some(f), Some((offset, derivatives))) = (&model.formation, model.formation_signal) else { return };
    let es = model.layouts.edge.stride();
    let dim = f.dim();
    let block = model.offset_block();
    let t = state.t;
    for (i, p) in state.offsets.chunks_exact_mut(block).enumerate() {
        for (k, out) in p.chunks_exact_mut(dim).enumerate() {
            f.offset_derivative(i, t, k, out);
        }
    }
    let edges = state.edges.as_deref().unwrap_or(&model.edges);
    for (e, edge) in edges.iter().enumerate() {
        let bus = &mut state.edge_bus[e * es..(e + 1) * es];
        write_offsets(edge, &state.offsets, f.offset_parameters(), block, dim, offset, derivatives, bus);
    }
}
