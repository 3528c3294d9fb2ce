//! Evaluating the network: x(0), F(t, x), switching and the delayed messages.

use super::mailbox::Mailbox;
use super::{AgentParts, Buffers, Edge, Network, Topology};
use crate::body::BodyState;
use crate::formation::MAX_OFFSET_ORDER;
use crate::inner_loop::InnerLoopIo;
use crate::integrate::OdeSystem;
use crate::observer::{EdgeIo, InactiveEdgePolicy};
use crate::protocol::{Neighbors, ProtocolIo};

impl Network {
    /// The initial state x(0): the plants' initial conditions from the spec, then the initial
    /// states of observers, protocols and inner loops, computed by one evaluation at t = 0 in
    /// the order of the graph active at t = 0 (an inner loop's filter may start at the value of
    /// the virtual input the protocol computes at t = 0, for instance).
    pub fn initial_state(&mut self) -> Vec<f64> {
        let mut x = self.x0.clone();
        self.active = self.schedule.graph_at(0.0);
        self.update_graph(0.0, &mut x);
        self.write_formation(0.0);
        self.phase_a(0.0, &x);
        let Network { agents, edges, topologies, buffers, active, policy, layouts, .. } = self;
        let topo = &topologies[*active];
        let strides = Strides::of(layouts);
        let mut dx = std::mem::take(&mut buffers.scratch);
        for &i in topo.order() {
            let i = i as usize;
            let a = &agents[i];
            let mut stage = Stage::new(0.0, i, buffers, strides);
            if let Some(o) = &a.agent_observer {
                o.init(0.0, stage.agent_bus, &mut x[a.agent_observer_x.clone()]);
            }
            stage.agent_observer(a, &x, &mut dx);
            for e in a.edges.clone() {
                let edge = &edges[e];
                let Some(observer) = a.observer_for(edge) else {
                    continue;
                };
                stage.measure_edge(a, e, edge);
                let io = stage.edge_io(e, edge, topo.edge_fresh(e));
                observer.init(&io, &mut x[edge.observer_x.clone()]);
            }
            stage.edges(a, edges, topo, *policy, &x, &mut dx);
            if let Some(p) = &a.protocol {
                p.init(0.0, stage.agent_bus, &mut x[a.protocol_x.clone()]);
            }
            stage.protocol(a, topo, &x, &mut dx);
            if let Some(l) = &a.inner_loop {
                l.init(0.0, stage.agent_bus, &mut x[a.inner_loop_x.clone()]);
            }
            stage.inner_loop(a, &x, &mut dx);
            stage.plant(a, &x, &mut dx);
        }
        buffers.scratch = dx;
        buffers.snapshot.copy_from_slice(&buffers.message);
        buffers.delayed.copy_from_slice(&buffers.message);
        x
    }

    /// Starts a step: messages that arrive delayed are now those of the previous step's first
    /// stage.
    pub fn begin_step(&mut self) {
        let b = &mut self.buffers;
        std::mem::swap(&mut b.delayed, &mut b.snapshot);
    }

    /// Ends the first stage of a step: its messages are kept for the next step's delayed edges.
    pub fn end_first_stage(&mut self) {
        let b = &mut self.buffers;
        b.snapshot.copy_from_slice(&b.message);
    }

    /// Activates the graph of time t (call at a switching time, after the step that ends there).
    /// Under [`InactiveEdgePolicy::Freeze`], the observers of edges that become active are
    /// restarted from the measurements at t.
    pub fn switch_graph(&mut self, t: f64, x: &mut [f64]) {
        let next = self.schedule.graph_at(t);
        self.activate(next, t, x);
    }

    /// For a state-dependent schedule (range-limited communication): after a step ending at t,
    /// asks the schedule for its graph and activates it if it changed. A graph seen before is
    /// reused; a new one is compiled once. Returns whether the graph changed.
    pub fn update_graph(&mut self, t: f64, x: &mut [f64]) -> bool {
        if !self.dynamic {
            return false;
        }
        for (i, a) in self.agents.iter().enumerate() {
            self.buffers.bodies[i] = a.plant.body(&x[a.plant_x.clone()]);
        }
        let Some(graph) = self.schedule.update(t, &self.buffers.bodies) else { return false };
        let signature = graph.edges();
        let next = match self.topologies.iter().position(|topo| topo.signature() == signature.as_slice()) {
            Some(k) => k,
            None => {
                let agent_edges: Vec<_> = self.agents.iter().map(|a| a.edges.clone()).collect();
                let mut topo =
                    Topology::compile(&graph, &self.edges, &agent_edges, &self.reference_weight, &self.leaders);
                topo.rename(format!("{}@{t:.3}s", graph.name()));
                self.topologies.push(topo);
                self.topologies.len() - 1
            }
        };
        let changed = next != self.active;
        self.activate(next, t, x);
        changed
    }

    /// Makes topology `next` the active one at time t, restarting the observers of the edges
    /// that become active under the freeze policy.
    fn activate(&mut self, next: usize, t: f64, x: &mut [f64]) {
        if next == self.active {
            return;
        }
        let previous = self.active;
        self.active = next;
        if self.policy != InactiveEdgePolicy::Freeze {
            return;
        }
        self.phase_a(t, x);
        let Network { agents, edges, topologies, buffers, layouts, .. } = self;
        let strides = Strides::of(layouts);
        let (old, new) = (&topologies[previous], &topologies[next]);
        for (i, a) in agents.iter().enumerate() {
            let mut stage = Stage::new(t, i, buffers, strides);
            for e in a.edges.clone() {
                let edge = &edges[e];
                let Some(observer) = a.observer_for(edge) else {
                    continue;
                };
                if new.edge_active(e) && !old.edge_active(e) {
                    stage.measure_edge(a, e, edge);
                    let io = stage.edge_io(e, edge, new.edge_fresh(e));
                    observer.restart(&io, &mut x[edge.observer_x.clone()]);
                }
            }
        }
    }

    /// The next switching time of the schedule after t.
    pub fn next_switch(&self, t: f64) -> Option<f64> {
        self.schedule.next_switch(t)
    }

    /// Phase 1 of an evaluation: references, plant bodies, state-derived messages, sensors.
    fn phase_a(&mut self, t: f64, x: &[f64]) {
        if self.formation.as_ref().is_some_and(|f| !f.is_constant()) {
            self.write_formation(t);
        }
        let n = self.agent_count();
        let Buffers { bodies, message, agent_bus, .. } = &mut self.buffers;
        let ms = self.layouts.message.stride();
        let bs = self.layouts.agent.stride();
        for (r, reference) in self.references.iter().enumerate() {
            let node = n + r;
            bodies[node] = reference.evaluate(t, &mut message[node * ms..(node + 1) * ms]);
        }
        for (i, a) in self.agents.iter().enumerate() {
            let xp = &x[a.plant_x.clone()];
            let body = a.plant.body(xp);
            bodies[i] = body;
            a.plant.publish_state(xp, &body, &mut message[i * ms..(i + 1) * ms]);
            let bus = &mut agent_bus[i * bs..(i + 1) * bs];
            a.plant.measure_state(xp, bus);
            for s in &a.sensors {
                s.measure(t, &body, bus);
            }
        }
    }

    /// Writes d_ij(t) and its derivatives on every edge's bus.
    pub(super) fn write_formation(&mut self, t: f64) {
        let (Some(f), Some((offset, derivatives))) = (&self.formation, self.formation_signal) else { return };
        let es = self.layouts.edge.stride();
        let dim = f.dim();
        // p_i^(k)(t) once per agent, then d_ij^(k) = p_i^(k) − p_j^(k) per edge
        let block = (MAX_OFFSET_ORDER + 1) * dim;
        for (i, p) in self.buffers.offsets.chunks_exact_mut(block).enumerate() {
            for (k, out) in p.chunks_exact_mut(dim).enumerate() {
                f.offset_derivative(i, t, k, out);
            }
        }
        let offsets = &self.buffers.offsets;
        for (e, edge) in self.edges.iter().enumerate() {
            let bus = &mut self.buffers.edge_bus[e * es..(e + 1) * es];
            let out = &mut derivatives.get_mut(bus)[..block];
            let p_i = &offsets[edge.receiver * block..(edge.receiver + 1) * block];
            if edge.reference {
                out.copy_from_slice(p_i);
            } else {
                let p_j = &offsets[edge.sender * block..(edge.sender + 1) * block];
                for ((o, a), b) in out.iter_mut().zip(p_i).zip(p_j) {
                    *o = a - b;
                }
            }
            bus.copy_within(derivatives.offset()..derivatives.offset() + dim, offset.offset());
        }
    }
}

impl OdeSystem for Network {
    fn dim(&self) -> usize {
        self.state_dim
    }

    /// F(t, x): one evaluation of the whole network (see the module documentation).
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.phase_a(t, x);
        let Network { agents, edges, topologies, buffers, active, policy, layouts, .. } = self;
        let topo = &topologies[*active];
        let strides = Strides::of(layouts);
        for &i in topo.order() {
            let i = i as usize;
            let a = &agents[i];
            let mut stage = Stage::new(t, i, buffers, strides);
            stage.agent_observer(a, x, dx);
            stage.edges(a, edges, topo, *policy, x, dx);
            stage.protocol(a, topo, x, dx);
            stage.inner_loop(a, x, dx);
            stage.plant(a, x, dx);
        }
    }
}

impl AgentParts {
    /// The observer that runs on an edge of this agent, if any.
    fn observer_for(&self, edge: &Edge) -> Option<&dyn crate::observer::EdgeObserver> {
        if edge.reference { self.reference_observer.as_deref() } else { self.edge_observer.as_deref() }
    }
}

#[derive(Clone, Copy)]
struct Strides {
    message: usize,
    agent: usize,
    edge: usize,
}

impl Strides {
    fn of(layouts: &crate::signal::SignalLayouts) -> Self {
        Strides { message: layouts.message.stride(), agent: layouts.agent.stride(), edge: layouts.edge.stride() }
    }
}

/// The buffers one agent works on during its evaluation.
struct Stage<'b> {
    t: f64,
    bodies: &'b [BodyState],
    body: &'b BodyState,
    agent_bus: &'b mut [f64],
    own_message: &'b mut [f64],
    mailbox: Mailbox<'b>,
    edge_bus: &'b mut [f64],
    edge_stride: usize,
}

impl<'b> Stage<'b> {
    fn new(t: f64, i: usize, buffers: &'b mut Buffers, s: Strides) -> Self {
        let Buffers { bodies, message, delayed, agent_bus, edge_bus, input_derived, .. } = buffers;
        let (before, rest) = message.split_at_mut(i * s.message);
        let (own_message, after) = rest.split_at_mut(s.message);
        Stage {
            t,
            bodies,
            body: &bodies[i],
            agent_bus: &mut agent_bus[i * s.agent..(i + 1) * s.agent],
            own_message,
            mailbox: Mailbox::new(before, after, i, delayed, input_derived, s.message),
            edge_bus,
            edge_stride: s.edge,
        }
    }

    fn agent_observer(&mut self, a: &AgentParts, x: &[f64], dx: &mut [f64]) {
        if let Some(o) = &a.agent_observer {
            let r = a.agent_observer_x.clone();
            o.evaluate(self.t, self.agent_bus, &x[r.clone()], &mut dx[r]);
        }
    }

    fn measure_edge(&mut self, a: &AgentParts, e: usize, edge: &Edge) {
        let sensors = if edge.reference { &a.reference_sensors } else { &a.edge_sensors };
        let s = self.edge_stride;
        let bus = &mut self.edge_bus[e * s..(e + 1) * s];
        let other = &self.bodies[edge.sender];
        for sensor in sensors {
            sensor.measure(self.t, self.body, other, bus);
        }
    }

    fn edge_io(&mut self, e: usize, edge: &Edge, fresh: bool) -> EdgeIo<'_> {
        let s = self.edge_stride;
        EdgeIo {
            t: self.t,
            agent_bus: self.agent_bus,
            edge_bus: &mut self.edge_bus[e * s..(e + 1) * s],
            neighbor: self.mailbox.view(edge.sender, fresh),
        }
    }

    /// Edge sensors and observers: every edge of the current graph is measured; an edge with an
    /// observer is measured and observed when it is active or the policy is `Run`, and its
    /// observer is held (zero derivative) otherwise.
    fn edges(
        &mut self,
        a: &AgentParts,
        edges: &[Edge],
        topo: &Topology,
        policy: InactiveEdgePolicy,
        x: &[f64],
        dx: &mut [f64],
    ) {
        for e in a.edges.clone() {
            let edge = &edges[e];
            let active = topo.edge_active(e);
            let observer = a.observer_for(edge);
            let observe = observer.is_some() && (active || policy == InactiveEdgePolicy::Run);
            if active || observe {
                self.measure_edge(a, e, edge);
            }
            let r = edge.observer_x.clone();
            match observer {
                Some(o) if observe => {
                    let mut io = self.edge_io(e, edge, topo.edge_fresh(e));
                    o.evaluate(&mut io, &x[r.clone()], &mut dx[r]);
                }
                _ => dx[r].fill(0.0),
            }
        }
    }

    fn protocol(&mut self, a: &AgentParts, topo: &Topology, x: &[f64], dx: &mut [f64]) {
        let Some(p) = &a.protocol else { return };
        let r = a.protocol_x.clone();
        let i = self.mailbox_receiver();
        let mut io = ProtocolIo {
            t: self.t,
            agent_bus: self.agent_bus,
            neighbors: Neighbors::new(topo.in_edges(i), self.edge_bus, self.edge_stride, self.mailbox),
            message: self.own_message,
        };
        p.evaluate(&mut io, &x[r.clone()], &mut dx[r]);
    }

    fn inner_loop(&mut self, a: &AgentParts, x: &[f64], dx: &mut [f64]) {
        let Some(l) = &a.inner_loop else { return };
        let r = a.inner_loop_x.clone();
        let mut io = InnerLoopIo { t: self.t, agent_bus: self.agent_bus, message: self.own_message };
        l.evaluate(&mut io, &x[r.clone()], &mut dx[r]);
    }

    fn plant(&mut self, a: &AgentParts, x: &[f64], dx: &mut [f64]) {
        let r = a.plant_x.clone();
        a.plant.derivative(self.t, &x[r.clone()], self.agent_bus, &mut dx[r], self.own_message);
    }

    fn mailbox_receiver(&self) -> usize {
        self.mailbox.receiver()
    }
}
