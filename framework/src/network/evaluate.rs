//! Evaluating the network: the two phases of F(t, x) for one agent, x(0), switching, and the
//! delayed messages.
//!
//! [`Evaluation`] holds every buffer of one evaluation as [`Shared`] parts, so that one agent's
//! phase can run on any thread; `step.rs` decides which thread runs which agent and when.

use std::sync::atomic::Ordering;

use super::shared::{Shared, SharedRead};
use super::{AgentKind, AgentSlot, Buffers, Edge, Network, Topology};
use crate::body::BodyState;
use crate::formation::{Formation, MAX_OFFSET_ORDER};
use crate::inner_loop::InnerLoopIo;
use crate::integrate::OdeSystem;
use crate::observer::{EdgeIo, InactiveEdgePolicy};
use crate::protocol::{Neighbors, ProtocolIo};
use crate::reference::Reference;
use crate::sensor::MeasureContext;
use crate::signal::SliceSignal;

use super::mailbox::Mailbox;

/// The size from which a network evaluated on one thread prefetches the next agent's numbers:
/// below it (a few hundred kilobytes at about 4 KB per agent) everything stays in cache, and
/// the hints would only cost instructions (about 5 % of the paper run's).
const PREFETCH_FROM_AGENTS: usize = 64;

/// Where the state of a stage comes from.
#[derive(Clone, Copy)]
pub(super) enum StageInput {
    /// The state x itself (the first stage of a step, or F(t, x) for another integrator).
    State,
    /// A trial state of an adaptive step, in x: read as `State`, but not an accepted state
    /// (sampled sensors hold their last sample).
    Trial,
    /// y = x + c h k of the previous stage, which is added to the derivative sum with weight
    /// `weight` (the sum starts over when `restart`).
    Combined { ch: f64, weight: f64, restart: bool },
}

/// What phase 2 of an agent does besides writing its derivative.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Finish {
    /// Nothing.
    None,
    /// The last stage of an RK4 step: x += h/6 (sum + k) for the agent's block.
    Rk4 { h6: f64 },
    /// The initialisation pass at t = 0: every part writes its initial state first.
    Initialise,
}

/// Every buffer of one evaluation, shared by the threads that run it.
pub(super) struct Evaluation<'a> {
    pub t: f64,
    pub input: StageInput,
    pub finish: Finish,
    pub kinds: &'a [AgentKind],
    pub agents: &'a [AgentSlot],
    pub edges: &'a [Edge],
    pub topology: &'a Topology,
    pub policy: InactiveEdgePolicy,
    pub formation: Option<(&'a dyn Formation, SliceSignal, SliceSignal)>,
    pub moving_formation: bool,
    /// x, and the stage's state, derivative and derivative sum (the last three are x, the
    /// output and unused for a plain evaluation).
    pub x: Shared<'a, f64>,
    pub y: Shared<'a, f64>,
    pub k: Shared<'a, f64>,
    pub sum: Shared<'a, f64>,
    pub bodies: Shared<'a, BodyState>,
    pub state_message: Shared<'a, f64>,
    pub input_message: Shared<'a, f64>,
    pub delayed: &'a [f64],
    pub input_index: &'a [u32],
    /// The (whole, packed) offset of every input-derived number of a message.
    pub input_pairs: &'a [(u32, u32)],
    /// One whole message per thread, for the parts of the agent it evaluates to publish in.
    pub publish_scratch: Shared<'a, f64>,
    pub agent_bus: Shared<'a, f64>,
    pub edge_bus: Shared<'a, f64>,
    pub offsets: Shared<'a, f64>,
    pub done: &'a [std::sync::atomic::AtomicU32],
    pub epoch: u32,
    pub strides: Strides,
    /// The key of every node's random draws.
    pub node_keys: &'a [u64],
    /// The links, when they are not ideal (none during the initialisation pass: the agents
    /// start knowing each other's messages), and where their signals go on the edge bus.
    pub links: Option<super::links::LinkView<'a>>,
    pub link_signals: Option<(usize, usize)>,
    /// Whether the stage's state is an accepted one (the first stage of a step, x(0)): sampled
    /// sensors sample only then.
    pub accepted: bool,
}

/// The lengths of one node's buffer on each bus.
#[derive(Clone, Copy)]
pub(super) struct Strides {
    pub message: usize,
    /// The packed input-derived part of a message.
    pub input: usize,
    pub agent: usize,
    pub edge: usize,
}

impl Strides {
    fn of(layouts: &crate::signal::SignalLayouts, buffers: &Buffers) -> Self {
        Strides {
            message: layouts.message.stride(),
            input: buffers.input_pairs.len(),
            agent: layouts.agent.stride(),
            edge: layouts.edge.stride(),
        }
    }
}

impl Evaluation<'_> {
    /// Phase 1 for the references (on one thread, alongside the agents' phase 1).
    pub fn references_in_place(&self, references: &[Box<dyn Reference>]) {
        let n = self.agents.len();
        let ms = self.strides.message;
        for (r, reference) in references.iter().enumerate() {
            let node = n + r;
            let is = self.strides.input;
            // SAFETY: phase 1; only this thread touches the references' parts.
            unsafe {
                let message = self.state_message.part_mut(node * ms..(node + 1) * ms);
                message.fill(0.0);
                self.bodies.part_mut(node..node + 1)[0] = reference.evaluate(self.t, message);
                // a reference's signals are never stale: the input-derived ones in both buffers
                pack(self.input_pairs, message, self.input_message.part_mut(node * is..(node + 1) * is));
            }
        }
    }

    /// Phase 1 for agent i: its stage state, body, state-derived message and measurements (and
    /// its formation offsets when they move).
    ///
    /// # Safety
    /// Runs while no other thread touches agent i's parts of the buffers (each agent's phase 1
    /// runs on one thread, after the previous evaluation's phase 2 ended everywhere).
    pub unsafe fn phase_one(&self, i: usize) {
        let slot = &self.agents[i];
        let kind = &self.kinds[slot.kind as usize];
        let block = slot.block();
        let s = self.strides;
        if let StageInput::Combined { ch, weight, restart } = self.input {
            // SAFETY: agent i's blocks; x and k (the previous stage's derivative) are read only.
            let (x, k, y, sum) = unsafe {
                (
                    self.x.part(block.clone()),
                    self.k.part(block.clone()),
                    self.y.part_mut(block.clone()),
                    self.sum.part_mut(block.clone()),
                )
            };
            stage_state(y, sum, x, k, ch, weight, restart);
        }
        // SAFETY: the caller's promise: these are agent i's parts.
        let (state, body_out, message, bus) = unsafe {
            (
                self.state(slot.at(&kind.plant_x)),
                &mut self.bodies.part_mut(i..i + 1)[0],
                self.state_message.part_mut(i * s.message..(i + 1) * s.message),
                self.agent_bus.part_mut(i * s.agent..(i + 1) * s.agent),
            )
        };
        if self.moving_formation
            && let Some((f, _, _)) = self.formation
        {
            let block = (MAX_OFFSET_ORDER + 1) * f.dim();
            // SAFETY: agent i's offsets.
            let p = unsafe { self.offsets.part_mut(i * block..(i + 1) * block) };
            for (k, out) in p.chunks_exact_mut(f.dim()).enumerate() {
                f.offset_derivative(i, self.t, k, out);
            }
        }
        let body = kind.plant.observe(state, message, bus);
        *body_out = body;
        let at = MeasureContext { t: self.t, accepted: self.accepted, own: self.node_keys[i], other: 0 };
        for sensor in &kind.sensors {
            sensor.measure_in(&at, &body, bus);
        }
    }

    /// Phase 2 for agent i, on thread `thread`: observers, protocol, inner loop and the plant's
    /// derivative, then what `finish` asks for, and the agent's *done* flag.
    ///
    /// # Safety
    /// Runs after phase 1 of every agent, while no other thread touches agent i's parts or
    /// uses the number `thread`, and once every fresh sender of agent i in `topology` is done
    /// (its flag holds `epoch`).
    pub unsafe fn phase_two(&self, i: usize, thread: usize) {
        let slot = &self.agents[i];
        let kind = &self.kinds[slot.kind as usize];
        let s = self.strides;
        let t = self.t;
        let edges = slot.edges.clone();
        let init = self.finish == Finish::Initialise;
        // SAFETY: agent i's parts, by the caller's promise; what is read of other nodes (bodies,
        // state-derived messages, offsets) was written in phase 1, and fresh senders' input-derived
        // messages are final (see `Mailbox`).
        let (dx, agent_bus, own_message, edge_bus, bodies, state_message) = unsafe {
            (
                self.k.part_mut(slot.block()),
                self.agent_bus.part_mut(i * s.agent..(i + 1) * s.agent),
                self.publish_scratch.part_mut(thread * s.message..(thread + 1) * s.message),
                self.edge_bus.part_mut(edges.start * s.edge..edges.end * s.edge),
                self.bodies.reader().part(0..self.bodies.len()),
                self.state_message.reader().part(0..self.state_message.len()),
            )
        };
        // parts publish into a whole message (their handles are offsets in it); its input-derived
        // numbers are the agent's own, unpacked here and packed back at the end
        // SAFETY: agent i's packed input-derived message.
        let packed = unsafe { self.input_message.part_mut(i * s.input..(i + 1) * s.input) };
        unpack(self.input_pairs, packed, own_message);
        let dx_of = |r: &std::ops::Range<usize>| r.start - slot.x..r.end - slot.x;
        let mailbox = Mailbox::new(
            state_message,
            self.input_message.reader(),
            self.delayed,
            self.input_index,
            s.message,
            s.input,
            i,
            self.links.as_ref(),
        );
        if self.moving_formation {
            self.write_edge_offsets(slot, edge_bus);
        }

        // agent observer
        if let Some(o) = &kind.agent_observer {
            let r = slot.at(&kind.agent_observer_x);
            if init {
                // SAFETY: agent i's own state; nothing else refers to it during the call.
                o.init(t, agent_bus, unsafe { self.x.part_mut(r.clone()) });
            }
            // SAFETY: agent i's state, not written while this slice lives.
            o.evaluate(t, agent_bus, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
        }

        // edge sensors and observers: every edge of the current graph is measured; an edge with
        // an observer is measured and observed when it is active or the policy is `Run`, and its
        // observer is held (zero derivative) otherwise, its outputs those of its held state
        let body = &bodies[i];
        let own_key = self.node_keys[i];
        let links = self.links.as_ref().zip(self.link_signals);
        for e in edges.clone() {
            let edge = &self.edges[e];
            let active = self.topology.edge_active(e);
            let observer = kind.observer_for(edge);
            let observe = observer.is_some() && edge.assigned && (active || self.policy == InactiveEdgePolicy::Run);
            // x(0): every observer of an assigned edge starts from its edge's measurements at
            // t = 0, also one that the freeze policy holds until its edge first becomes active
            // (it is restarted then, and keeps what `EdgeObserver::restart` keeps of this start)
            let start = init && observer.is_some() && edge.assigned;
            // a held observer shows the estimates of its held state: it is evaluated at every
            // accepted state (x(0) among them), its derivative discarded
            let show = self.accepted && observer.is_some() && edge.assigned;
            let bus = &mut edge_bus[(e - edges.start) * s.edge..(e - edges.start + 1) * s.edge];
            if let Some((links, (age, lost))) = links {
                let r = links.row[e];
                if r != super::links::NOT_LINKED {
                    bus[age] = t - links.held_time[r as usize];
                    bus[lost] = links.lost[r as usize];
                }
            }
            if active || observe || start {
                let sensors = if edge.reference { &kind.reference_sensors } else { &kind.edge_sensors };
                let at =
                    MeasureContext { t, accepted: self.accepted, own: own_key, other: self.node_keys[edge.sender] };
                for sensor in sensors {
                    sensor.measure_in(&at, body, &bodies[edge.sender], bus);
                }
            }
            let r = edge.observer_x.clone();
            match observer {
                Some(o) if observe || show => {
                    let mut io = EdgeIo {
                        t,
                        agent_bus,
                        edge_bus: bus,
                        neighbor: mailbox.view_edge(e, edge.sender, self.topology.edge_fresh(e)),
                    };
                    if init {
                        // SAFETY: agent i's own state.
                        o.init(&io, unsafe { self.x.part_mut(r.clone()) });
                    }
                    // SAFETY: agent i's state.
                    o.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
                    if !observe {
                        dx[dx_of(&r)].fill(0.0);
                    }
                }
                _ => dx[dx_of(&r)].fill(0.0),
            }
        }

        // protocol
        if let Some(p) = &kind.protocol {
            let r = slot.at(&kind.protocol_x);
            if init {
                // SAFETY: agent i's own state.
                p.init(t, agent_bus, unsafe { self.x.part_mut(r.clone()) });
            }
            let mut io = ProtocolIo {
                t,
                agent_bus,
                neighbors: Neighbors::new(self.topology.in_edges(i), edge_bus, edges.start, s.edge, mailbox),
                message: own_message,
            };
            // SAFETY: agent i's state.
            p.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
        }

        // inner loop
        if let Some(l) = &kind.inner_loop {
            let r = slot.at(&kind.inner_loop_x);
            if init {
                // SAFETY: agent i's own state.
                l.init(t, agent_bus, unsafe { self.x.part_mut(r.clone()) });
            }
            let mut io = InnerLoopIo { t, agent_bus, message: own_message };
            // SAFETY: agent i's state.
            l.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
        }

        // plant
        let r = slot.at(&kind.plant_x);
        // SAFETY: agent i's state.
        kind.plant.derivative(t, unsafe { self.state(r.clone()) }, agent_bus, &mut dx[dx_of(&r)], own_message);

        pack(self.input_pairs, own_message, packed);

        if let Finish::Rk4 { h6 } = self.finish {
            // SAFETY: agent i's block of x and of the derivative sum.
            let (x, sum) = unsafe { (self.x.part_mut(slot.block()), self.sum.part(slot.block())) };
            rk4_update(x, sum, dx, h6);
        }
        // only the agents another thread waits for raise their flag (none on one thread): a
        // flag written by one core and read by another is a cache line that changes hands
        if self.topology.thread_plan().is_awaited(i) {
            self.done[i].store(self.epoch, Ordering::Release);
        }
    }

    /// Asks the processor to bring agent i's numbers of phase 2 into cache while another agent
    /// is evaluated: in a large network the order of a graph jumps around memory (a network of
    /// fewer than [`PREFETCH_FROM_AGENTS`] stays in cache, and one thread skips the hints).
    #[inline]
    pub fn prefetch(&self, i: usize) {
        let slot = &self.agents[i];
        let s = self.strides;
        let block = slot.block();
        let state = match self.input {
            StageInput::State | StageInput::Trial => &self.x,
            StageInput::Combined { .. } => &self.y,
        };
        state.prefetch(block.clone());
        self.k.prefetch(block);
        self.agent_bus.prefetch(i * s.agent..(i + 1) * s.agent);
        self.edge_bus.prefetch(slot.edges.start * s.edge..slot.edges.end * s.edge);
        self.input_message.prefetch(i * s.input..(i + 1) * s.input);
        for edge in &self.edges[slot.edges.clone()] {
            let j = edge.sender;
            self.bodies.prefetch(j..j + 1);
            self.state_message.prefetch(j * s.message..(j + 1) * s.message);
        }
    }

    /// Part of the stage's state (x, or y = x + c h k).
    ///
    /// # Safety
    /// No thread writes `range` of that buffer while the slice lives.
    #[inline]
    unsafe fn state(&self, range: std::ops::Range<usize>) -> &[f64] {
        // SAFETY: the caller's promise.
        unsafe {
            match self.input {
                StageInput::State | StageInput::Trial => self.x.reader().part(range),
                StageInput::Combined { .. } => self.y.reader().part(range),
            }
        }
    }

    /// d_ij^(k) = p_i^(k) − p_j^(k) on agent i's edges (d = p_i from a reference).
    fn write_edge_offsets(&self, slot: &AgentSlot, edge_bus: &mut [f64]) {
        let Some((f, offset, derivatives)) = self.formation else { return };
        let dim = f.dim();
        let block = (MAX_OFFSET_ORDER + 1) * dim;
        // SAFETY: offsets are written in phase 1 only.
        let offsets = unsafe { self.offsets.reader().part(0..self.offsets.len()) };
        let es = self.strides.edge;
        for e in slot.edges.clone() {
            let edge = &self.edges[e];
            let bus = &mut edge_bus[(e - slot.edges.start) * es..(e - slot.edges.start + 1) * es];
            write_offsets(edge, offsets, block, dim, offset, derivatives, bus);
        }
    }
}

/// y = x + c h k of a stage, and the weighted sum of the stages' derivatives (started over with
/// this one when `restart`). The slices, distinct as arguments, let the loops run in vector
/// registers (taken from the shared buffers inside `phase_one`, they could alias for all the
/// compiler knew).
#[inline]
fn stage_state(y: &mut [f64], sum: &mut [f64], x: &[f64], k: &[f64], ch: f64, weight: f64, restart: bool) {
    if restart {
        for (((y, sum), &x), &k) in y.iter_mut().zip(sum.iter_mut()).zip(x).zip(k) {
            *y = x + ch * k;
            *sum = weight * k;
        }
    } else {
        for (((y, sum), &x), &k) in y.iter_mut().zip(sum.iter_mut()).zip(x).zip(k) {
            *y = x + ch * k;
            *sum += weight * k;
        }
    }
}

/// Copies the input-derived numbers of a whole message into its packed form; `pairs` holds the
/// (whole, packed) offset of each.
#[inline]
fn pack(pairs: &[(u32, u32)], whole: &[f64], packed: &mut [f64]) {
    for &(full, at) in pairs {
        packed[at as usize] = whole[full as usize];
    }
}

/// The inverse of [`pack`]: the packed numbers back into their places in a whole message.
#[inline]
fn unpack(pairs: &[(u32, u32)], packed: &[f64], whole: &mut [f64]) {
    for &(full, at) in pairs {
        whole[full as usize] = packed[at as usize];
    }
}

/// The last stage of an RK4 step: x += h/6 (sum + k), with sum = k₁ + 2 k₂ + 2 k₃.
#[inline]
fn rk4_update(x: &mut [f64], sum: &[f64], k: &[f64], h6: f64) {
    for ((x, &sum), &k) in x.iter_mut().zip(sum).zip(k) {
        *x += h6 * (sum + k);
    }
}

/// d_ij and its derivatives on one edge's bus.
fn write_offsets(
    edge: &Edge,
    offsets: &[f64],
    block: usize,
    dim: usize,
    offset: SliceSignal,
    derivatives: SliceSignal,
    bus: &mut [f64],
) {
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

/// Waits until agent `j` is done with the evaluation `epoch`.
#[inline]
pub(super) fn wait_for(done: &std::sync::atomic::AtomicU32, epoch: u32) {
    super::team::wait_until(|| done.load(Ordering::Acquire) == epoch);
}

impl Network {
    /// The buffers of an evaluation at t, with `x` the state (and the stage buffers of the
    /// network's own RK4 step).
    pub(super) fn evaluation<'a>(
        &'a mut self,
        t: f64,
        x: &'a mut [f64],
        out: Option<&'a mut [f64]>,
        input: StageInput,
        finish: Finish,
    ) -> Evaluation<'a> {
        let strides = Strides::of(&self.layouts, &self.buffers);
        let Network {
            kinds,
            agents,
            edges,
            topologies,
            active,
            policy,
            formation,
            formation_signal,
            buffers,
            node_keys,
            links,
            link_signals,
            ..
        } = self;
        let Buffers {
            bodies,
            state_message,
            input_message,
            delayed,
            input_index,
            input_pairs,
            publish_scratch,
            agent_bus,
            edge_bus,
            offsets,
            stage_state,
            stage_derivative,
            derivative_sum,
            done,
            epoch,
            ..
        } = buffers;
        let formation = match (formation.as_deref(), *formation_signal) {
            (Some(f), Some((o, d))) => Some((f, o, d)),
            _ => None,
        };
        let moving_formation = formation.is_some_and(|(f, _, _)| !f.is_constant());
        *epoch = epoch.wrapping_add(1);
        let epoch = *epoch;
        let k = match out {
            Some(out) => Shared::new(out),
            None => Shared::new(stage_derivative.as_mut_slice()),
        };
        Evaluation {
            t,
            input,
            finish,
            kinds,
            agents,
            edges,
            topology: &topologies[*active],
            policy: *policy,
            formation,
            moving_formation,
            x: Shared::new(x),
            y: Shared::new(stage_state.as_mut_slice()),
            k,
            sum: Shared::new(derivative_sum.as_mut_slice()),
            bodies: Shared::new(bodies.as_mut_slice()),
            state_message: Shared::new(state_message.as_mut_slice()),
            input_message: Shared::new(input_message.as_mut_slice()),
            delayed,
            input_index,
            input_pairs,
            publish_scratch: Shared::new(publish_scratch.as_mut_slice()),
            agent_bus: Shared::new(agent_bus.as_mut_slice()),
            edge_bus: Shared::new(edge_bus.as_mut_slice()),
            offsets: Shared::new(offsets.as_mut_slice()),
            done,
            epoch,
            strides,
            node_keys,
            accepted: matches!(input, StageInput::State),
            links: if finish == Finish::Initialise { None } else { links.as_ref().map(|l| l.view()) },
            link_signals: *link_signals,
        }
    }

    /// One evaluation on this thread alone: phase 1 for every node, then phase 2 in the
    /// active graph's order.
    pub(super) fn evaluate_here(
        &mut self,
        t: f64,
        x: &mut [f64],
        out: Option<&mut [f64]>,
        input: StageInput,
        finish: Finish,
    ) {
        let references = std::mem::take(&mut self.references);
        {
            let eval = self.evaluation(t, x, out, input, finish);
            eval.references_in_place(&references);
            // SAFETY: one thread runs every agent, phase 1 for all before phase 2 for any, and
            // phase 2 in the graph's order (every fresh sender before its receivers).
            unsafe {
                for i in 0..eval.agents.len() {
                    eval.phase_one(i);
                }
                let order = eval.topology.order();
                let prefetch = order.len() >= PREFETCH_FROM_AGENTS;
                for (k, &i) in order.iter().enumerate() {
                    if prefetch && let Some(&next) = order.get(k + 1) {
                        eval.prefetch(next as usize);
                    }
                    eval.phase_two(i as usize, 0);
                }
            }
        }
        self.references = references;
    }

    /// The initial state x(0): the plants' initial conditions from the spec, then the initial
    /// states of observers, protocols and inner loops, computed by one evaluation at t = 0 in
    /// the order of the graph active at t = 0 (an inner loop's filter may start at the value of
    /// the virtual input the protocol computes at t = 0, for instance).
    pub fn initial_state(&mut self) -> Vec<f64> {
        let mut x = vec![0.0; self.state_dim];
        let mut from = 0;
        for slot in &self.agents {
            let plant = slot.at(&self.kinds[slot.kind as usize].plant_x);
            x[plant.clone()].copy_from_slice(&self.plant_x0[from..from + plant.len()]);
            from += plant.len();
        }
        self.active = self.schedule.graph_at(0.0);
        self.update_graph(0.0, &mut x);
        self.write_formation(0.0);
        let mut dx = vec![0.0; x.len()];
        self.evaluate_here(0.0, &mut x, Some(&mut dx), StageInput::State, Finish::Initialise);
        let b = &mut self.buffers;
        b.snapshot.copy_from_slice(&b.input_message);
        b.delayed.copy_from_slice(&b.input_message);
        if let Some(links) = &mut self.links {
            links.start(&b.state_message, &b.input_message);
        }
        x
    }

    /// Starts a step at t: messages that arrive delayed are now those of the previous step's
    /// first stage, and each linked edge takes the newest packet that has arrived.
    pub fn begin_step(&mut self, t: f64) {
        let b = &mut self.buffers;
        std::mem::swap(&mut b.delayed, &mut b.snapshot);
        if let Some(links) = &mut self.links {
            links.deliver(t);
        }
    }

    /// Ends the first stage of a step at t: its messages are kept for the next step's delayed
    /// edges, and sent as a packet when one is due.
    pub fn end_first_stage(&mut self, t: f64) {
        let b = &mut self.buffers;
        b.snapshot.copy_from_slice(&b.input_message);
        if let Some(links) = &mut self.links
            && links.due(t)
        {
            links.send(t, &b.state_message, &b.input_message);
        }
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
            let kind = &self.kinds[a.kind as usize];
            self.buffers.bodies[i] = kind.plant.body(&x[a.at(&kind.plant_x)]);
        }
        let Some(graph) = self.schedule.update(t, &self.buffers.bodies) else { return false };
        if self.slots {
            self.assign_slots(&graph, t, x);
            return true;
        }
        let signature = graph.edges();
        let next = match self.topologies.iter().position(|topo| topo.signature() == signature.as_slice()) {
            Some(k) => k,
            None => {
                let agent_edges: Vec<_> = self.agents.iter().map(|a| a.edges.clone()).collect();
                let mut topo =
                    Topology::compile(&graph, &self.edges, &agent_edges, &self.reference_weight, &self.leaders);
                topo.rename(format!("{}@{t:.3}s", graph.name()));
                topo.plan_threads(&self.agent_costs(), self.threads.size());
                self.topologies.push(topo);
                self.topologies.len() - 1
            }
        };
        let changed = next != self.active;
        self.activate(next, t, x);
        changed
    }

    /// Gives each edge of `graph` a slot of its receiver (an edge that had one keeps it), starts
    /// the observers of the slots that take a new sender, and makes the graph the active one
    /// (compiled afresh: with slots, a graph seen before may sit in other slots).
    fn assign_slots(&mut self, graph: &crate::graph::CommGraph, t: f64, x: &mut [f64]) {
        let mut started = Vec::new();
        for (i, slot) in self.agents.iter().enumerate() {
            let wanted = graph.in_neighbors(i);
            let edges = &mut self.edges[slot.edges.clone()];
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
        if let Some(links) = &mut self.links {
            for &e in &started {
                let edge = &self.edges[e];
                links.reassign(e, edge.sender, &self.node_keys, edge.receiver);
            }
        }
        let agent_edges: Vec<_> = self.agents.iter().map(|a| a.edges.clone()).collect();
        let mut topo = Topology::compile(graph, &self.edges, &agent_edges, &self.reference_weight, &self.leaders);
        topo.rename(format!("{}@{t:.3}s", graph.name()));
        topo.plan_threads(&self.agent_costs(), self.threads.size());
        // the graph at t = 0 stays first; the current one replaces the one before
        self.topologies.truncate(1);
        self.topologies.push(topo);
        self.active = self.topologies.len() - 1;
        self.write_formation(t);
        if !started.is_empty() {
            self.start_observers(&started, t, x, false);
        }
    }

    /// Measures the edges `edges` at (t, x) and starts their observers afresh (`restart` keeps
    /// what an observer keeps across a freeze).
    fn start_observers(&mut self, edges: &[usize], t: f64, x: &mut [f64], restart: bool) {
        // the measurements at t: phase 1 of an evaluation at (t, x)
        let references = std::mem::take(&mut self.references);
        let mut unused = vec![0.0; x.len()];
        {
            let eval = self.evaluation(t, x, Some(&mut unused), StageInput::State, Finish::None);
            eval.references_in_place(&references);
            // SAFETY: one thread.
            unsafe {
                for i in 0..eval.agents.len() {
                    eval.phase_one(i);
                }
            }
        }
        self.references = references;
        let strides = Strides::of(&self.layouts, &self.buffers);
        let link_view = self.links.as_ref().map(|l| l.view());
        for &e in edges {
            let edge = &self.edges[e];
            let i = edge.receiver;
            let kind = &self.kinds[self.agents[i].kind as usize];
            let Some(observer) = kind.observer_for(edge) else { continue };
            let b = &mut self.buffers;
            let bus = &mut b.edge_bus[e * strides.edge..(e + 1) * strides.edge];
            let sensors = if edge.reference { &kind.reference_sensors } else { &kind.edge_sensors };
            let at = MeasureContext { t, accepted: true, own: self.node_keys[i], other: self.node_keys[edge.sender] };
            for sensor in sensors {
                sensor.measure_in(&at, &b.bodies[i], &b.bodies[edge.sender], bus);
            }
            let mailbox = Mailbox::new(
                &b.state_message,
                SharedRead::new(&b.input_message),
                &b.delayed,
                &b.input_index,
                strides.message,
                strides.input,
                i,
                link_view.as_ref(),
            );
            let io = EdgeIo {
                t,
                agent_bus: &mut b.agent_bus[i * strides.agent..(i + 1) * strides.agent],
                edge_bus: bus,
                neighbor: mailbox.view_edge(e, edge.sender, self.topologies[self.active].edge_fresh(e)),
            };
            let z = &mut x[edge.observer_x.clone()];
            if restart { observer.restart(&io, z) } else { observer.init(&io, z) }
        }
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
        let (old, new) = (&self.topologies[previous], &self.topologies[next]);
        let restarts: Vec<usize> =
            (0..self.edges.len()).filter(|&e| new.edge_active(e) && !old.edge_active(e)).collect();
        if !restarts.is_empty() {
            self.start_observers(&restarts, t, x, true);
        }
    }

    /// The next switching time of the schedule after t.
    pub fn next_switch(&self, t: f64) -> Option<f64> {
        self.schedule.next_switch(t)
    }

    /// The next sampling time after t of a sampled part (a sensor with a clock), which the run
    /// lands on so that each sample is taken at its time.
    pub fn next_sample_time(&self, t: f64) -> Option<f64> {
        let send = self.links.as_ref().and_then(|l| l.next_send(t));
        self.clocks.iter().map(|c| c.next_after(t)).chain(send).reduce(f64::min)
    }

    /// Writes p_i^(k)(t) of every agent and d_ij(t) with its derivatives on every edge's bus.
    pub(super) fn write_formation(&mut self, t: f64) {
        let (Some(f), Some((offset, derivatives))) = (&self.formation, self.formation_signal) else { return };
        let es = self.layouts.edge.stride();
        let dim = f.dim();
        let block = (MAX_OFFSET_ORDER + 1) * dim;
        for (i, p) in self.buffers.offsets.chunks_exact_mut(block).enumerate() {
            for (k, out) in p.chunks_exact_mut(dim).enumerate() {
                f.offset_derivative(i, t, k, out);
            }
        }
        for (e, edge) in self.edges.iter().enumerate() {
            let bus = &mut self.buffers.edge_bus[e * es..(e + 1) * es];
            write_offsets(edge, &self.buffers.offsets, block, dim, offset, derivatives, bus);
        }
    }

    /// The relative work of each agent's phase 2: one, plus one half per observed edge.
    pub(super) fn agent_costs(&self) -> Vec<f64> {
        self.agents
            .iter()
            .map(|a| 1.0 + 0.5 * a.edges.clone().filter(|&e| !self.edges[e].observer_x.is_empty()).count() as f64)
            .collect()
    }
}

impl OdeSystem for Network {
    fn dim(&self) -> usize {
        self.state_dim
    }

    /// F(t, x): one evaluation of the whole network (see the module documentation), at an
    /// accepted state (sampled sensors sample if they are due).
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        // the evaluation reads x only; it takes it mutably for the initialisation pass
        let mut state = std::mem::take(&mut self.buffers.stage_state);
        state.copy_from_slice(x);
        self.evaluate_parallel(t, &mut state, Some(dx), StageInput::State, Finish::None);
        self.buffers.stage_state = state;
    }
}

impl Network {
    /// F(t, y) at a trial stage of an adaptive step (Dormand–Prince): an evaluation that is not
    /// an accepted state, so sampled sensors hold and no packet is sent or delivered. The
    /// one-step delay of a cycle's edges is that of the last accepted step.
    pub fn trial_derivative(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let mut state = std::mem::take(&mut self.buffers.stage_state);
        state.copy_from_slice(y);
        self.evaluate_parallel(t, &mut state, Some(dy), StageInput::Trial, Finish::None);
        self.buffers.stage_state = state;
    }

    /// k1 = F(t, x) of the last [`first_stage`](Network::first_stage).
    pub fn first_stage_derivative(&self) -> &[f64] {
        &self.buffers.stage_derivative
    }
}
