//! The two phases of F(t, x) for one agent.
//!
//! 1. Phase one (any order): the agent's stage state, its body, state-derived message and
//!    measurements, and its formation offsets when they move; the references' messages.
//! 2. Phase two (in the graph's order, senders first): the agent observer; the edge sensors and
//!    observers; the protocol over the current neighbours; the inner loop; the plant's
//!    derivative, which publishes the input-derived messages; then what the stage finishes
//!    with (the next stage's state of the agent's block, or the RK4 update).

use super::evaluation::{Evaluation, Finish, StageInput, pack, unpack, write_offsets};
use super::mailbox::Mailbox;
use super::scalar::RunScalar;
use super::updates::{NO_PACKET, PACKET_UNKNOWN, samples_taken, take_event};
use crate::bus::{AgentBus, EdgeBus, MessageBus};
use crate::formation::MAX_OFFSET_ORDER;
use crate::inner_loop::InnerLoopIo;
use crate::model::AgentSlot;
use crate::observer::{EdgeIo, InactiveEdgePolicy};
use crate::protocol::{Neighbors, ProtocolIo};
use crate::reference::Reference;
use crate::sensor::MeasureContext;

impl<R: RunScalar> Evaluation<'_, R> {
    /// Phase 1 for the references (on one thread, alongside the agents' phase 1).
    pub fn references_in_place(&self, references: &[Box<dyn Reference>]) {
        let n = self.parts.agents.len();
        let ms = self.parts.strides.message;
        for (r, reference) in references.iter().enumerate() {
            let node = n + r;
            let is = self.parts.strides.input;
            // SAFETY: phase 1; only this thread touches the references' parts.
            unsafe {
                let message = self.buffers.state_message.part_mut(node * ms..(node + 1) * ms);
                message.fill(R::zero());
                self.buffers.bodies.part_mut(node..node + 1)[0] =
                    R::evaluate_reference(&**reference, self.stage.t, MessageBus::of_mut(message));
                // a reference's signals are never stale: the input-derived ones in both buffers
                pack(self.parts.input_pairs, message, self.buffers.input_message.part_mut(node * is..(node + 1) * is));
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
        self.claim(i, 1);
        let slot = &self.parts.agents[i];
        let kind = &self.parts.kinds[slot.kind as usize];
        let block = slot.block();
        let s = self.parts.strides;
        if let StageInput::Combined { ch, weight, restart } = self.stage.input {
            // SAFETY: agent i's blocks; x and k (the previous stage's derivative) are read only.
            let (x, k, y, sum) = unsafe {
                (
                    self.buffers.x.part(block.clone()),
                    self.buffers.k.part(block.clone()),
                    self.buffers.y.part_mut(block.clone()),
                    self.buffers.sum.part_mut(block.clone()),
                )
            };
            R::stage_state(y, sum, x, k, ch, weight, restart);
        }
        // SAFETY: the caller's promise: these are agent i's parts.
        let (state, body_out, message, bus) = unsafe {
            (
                self.state(slot.at(&kind.plant_x)),
                &mut self.buffers.bodies.part_mut(i..i + 1)[0],
                MessageBus::of_mut(self.buffers.state_message.part_mut(i * s.message..(i + 1) * s.message)),
                AgentBus::of_mut(self.buffers.agent_bus.part_mut(i * s.agent..(i + 1) * s.agent)),
            )
        };
        if self.parts.moving_formation
            && let Some((f, _, _)) = self.parts.formation
        {
            let block = (MAX_OFFSET_ORDER + 1) * f.dim();
            // SAFETY: agent i's offsets.
            let p = unsafe { self.buffers.offsets.part_mut(i * block..(i + 1) * block) };
            for (k, out) in p.chunks_exact_mut(f.dim()).enumerate() {
                f.offset_derivative(i, self.stage.t, k, out);
            }
        }
        R::with_plant(&*kind.plant, |plant| plant.observe(state, message, bus, body_out));
        let body = &*body_out;
        let at = MeasureContext {
            t: self.stage.t,
            accepted: self.stage.accepted,
            own: self.parts.node_keys[i],
            other: Default::default(),
        };
        for sensor in &kind.sensors {
            R::with_sensor(&**sensor, |sensor| sensor.measure_in(&at, body, bus));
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
        self.claim(i, 2);
        let slot = &self.parts.agents[i];
        let kind = &self.parts.kinds[slot.kind as usize];
        let s = self.parts.strides;
        let t = self.stage.t;
        let edges = slot.edges.clone();
        let init = self.stage.finish == Finish::Initialise;
        // SAFETY: agent i's parts, and thread `thread`'s scratch, by the caller's promise; what is
        // read of other nodes (bodies, state-derived messages, offsets) was written in phase 1,
        // and fresh senders' input-derived messages are final (see `Mailbox`).
        let (dx, agent_bus, own_message, edge_bus, bodies, state_message) = unsafe {
            (
                // a derivative used at once goes to this thread's block (see `Finish::uses_at_once`)
                if self.stage.finish.uses_at_once() {
                    let b = s.block;
                    self.buffers.agent_derivative.part_mut(thread * b..thread * b + slot.x_len)
                } else {
                    self.buffers.k.part_mut(slot.block())
                },
                AgentBus::of_mut(self.buffers.agent_bus.part_mut(i * s.agent..(i + 1) * s.agent)),
                MessageBus::of_mut(self.buffers.publish_scratch.part_mut(thread * s.message..(thread + 1) * s.message)),
                self.buffers.edge_bus.part_mut(edges.start * s.edge..edges.end * s.edge),
                self.buffers.bodies.reader().part(0..self.buffers.bodies.len()),
                self.buffers.state_message.reader().part(0..self.buffers.state_message.len()),
            )
        };
        // parts publish into a whole message (their handles are offsets in it); its input-derived
        // numbers are the agent's own, unpacked here and packed back at the end
        // SAFETY: agent i's packed input-derived message.
        let packed = unsafe { self.buffers.input_message.part_mut(i * s.input..(i + 1) * s.input) };
        unpack(self.parts.input_pairs, packed, own_message.numbers_mut());
        let dx_of = |r: &std::ops::Range<usize>| r.start - slot.x..r.end - slot.x;
        let mailbox = Mailbox {
            state: state_message,
            input: self.buffers.input_message.reader(),
            delayed: self.buffers.delayed,
            input_index: self.parts.input_index,
            stride: s.message,
            input_stride: s.input,
            receiver: i,
            links: self.links.as_ref(),
        };
        if self.parts.moving_formation {
            self.write_edge_offsets(slot, edge_bus);
        }

        // agent observer
        if let Some(o) = &kind.agent_observer {
            let r = slot.at(&kind.agent_observer_x);
            R::with_agent_observer(&**o, |o| {
                if init {
                    // SAFETY: agent i's own state; nothing else refers to it during the call.
                    o.init(t, agent_bus, unsafe { self.buffers.x.part_mut(r.clone()) });
                }
                if let Some(mark) = self.parts.update_marks.agent
                    && self.stage.accepted
                    && o.takes_updates()
                {
                    let samples = samples_taken(kind.sensors.iter().filter_map(|s| s.sample_period()), t);
                    let event = take_event(&mut agent_bus.numbers_mut()[mark..mark + 2], samples, NO_PACKET);
                    if !init && event.any() {
                        // SAFETY: agent i's own state, as for `init`.
                        o.update(t, agent_bus, event, unsafe { self.buffers.x.part_mut(r.clone()) });
                    }
                }
                // SAFETY: agent i's state, not written while this slice lives.
                o.evaluate(t, agent_bus, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
            });
        }

        // edge sensors and observers: every edge of the current graph is measured; an edge with
        // an observer is measured and observed when it is active or the policy is `Run`, and its
        // observer is held (zero derivative) otherwise, its outputs those of its held state
        let body = &bodies[i];
        let own_key = self.parts.node_keys[i];
        let links = self.links.as_ref().zip(self.parts.link_signals);
        for e in edges.clone() {
            let edge = &self.parts.edges[e];
            let active = self.parts.topology.edge_active(e);
            let observer = kind.observer_for(edge);
            let observe =
                observer.is_some() && edge.assigned && (active || self.parts.policy == InactiveEdgePolicy::Run);
            // x(0): every observer of an assigned edge starts from its edge's measurements at
            // t = 0, also one that the freeze policy holds until its edge first becomes active
            // (it is restarted then, and keeps what `EdgeObserver::restart` keeps of this start)
            let start = init && observer.is_some() && edge.assigned;
            // a held observer shows the estimates of its held state: it is evaluated at every
            // accepted state (x(0) among them), its derivative discarded
            let show = self.stage.accepted && observer.is_some() && edge.assigned;
            let bus = &mut edge_bus[(e - edges.start) * s.edge..(e - edges.start + 1) * s.edge];
            let mut packet_time = NO_PACKET;
            if let Some((links, (age, lost))) = links {
                let r = links.row[e];
                if r != super::links::NOT_LINKED {
                    packet_time = links.held_time[r as usize];
                    bus[age] = R::splat(t - packet_time);
                    bus[lost] = R::splat(links.lost[r as usize]);
                }
            }
            let bus = EdgeBus::of_mut(bus);
            if active || observe || start {
                let sensors = if edge.reference { &kind.reference_sensors } else { &kind.edge_sensors };
                let at = MeasureContext {
                    t,
                    accepted: self.stage.accepted,
                    own: own_key,
                    other: self.parts.node_keys[edge.sender],
                };
                for sensor in sensors {
                    R::with_edge_sensor(&**sensor, |sensor| sensor.measure_in(&at, body, &bodies[edge.sender], bus));
                }
            }
            let r = edge.observer_x.clone();
            match observer {
                Some(o) if observe || show => R::with_edge_observer(o, |o| {
                    let mut io = EdgeIo {
                        t,
                        agent_bus,
                        edge_bus: bus,
                        neighbor: mailbox.view_edge(e, edge.sender, self.parts.topology.edge_fresh(e)),
                    };
                    if init {
                        // SAFETY: agent i's own state.
                        o.init(&io, unsafe { self.buffers.x.part_mut(r.clone()) });
                    }
                    if let Some(mark) = self.parts.update_marks.edge
                        && self.stage.accepted
                        && o.takes_updates()
                    {
                        let periods = kind.sensors_for(edge).iter().filter_map(|s| s.sample_period());
                        let mark = &mut io.edge_bus.numbers_mut()[mark..mark + 2];
                        let packet = if init { PACKET_UNKNOWN } else { packet_time };
                        let event = take_event(mark, samples_taken(periods, t), packet);
                        if !init && observe && event.any() {
                            // SAFETY: agent i's own state.
                            o.update(&io, event, unsafe { self.buffers.x.part_mut(r.clone()) });
                        }
                    }
                    // SAFETY: agent i's state.
                    o.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
                    if !observe {
                        dx[dx_of(&r)].fill(R::zero());
                    }
                }),
                _ => dx[dx_of(&r)].fill(R::zero()),
            }
        }

        // protocol
        if let Some(p) = &kind.protocol {
            let r = slot.at(&kind.protocol_x);
            R::with_protocol(&**p, |p| {
                if init {
                    // SAFETY: agent i's own state.
                    p.init(t, agent_bus, unsafe { self.buffers.x.part_mut(r.clone()) });
                }
                let mut io = ProtocolIo {
                    t,
                    agent_bus: &mut *agent_bus,
                    neighbors: Neighbors::new(self.parts.topology.in_edges(i), edge_bus, edges.start, s.edge, mailbox),
                    message: &mut *own_message,
                };
                // SAFETY: agent i's state.
                p.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
            });
        }

        // inner loop
        if let Some(l) = &kind.inner_loop {
            let r = slot.at(&kind.inner_loop_x);
            R::with_inner_loop(&**l, |l| {
                if init {
                    // SAFETY: agent i's own state.
                    l.init(t, agent_bus, unsafe { self.buffers.x.part_mut(r.clone()) });
                }
                let mut io = InnerLoopIo { t, agent_bus: &mut *agent_bus, message: &mut *own_message };
                // SAFETY: agent i's state.
                l.evaluate(&mut io, unsafe { self.state(r.clone()) }, &mut dx[dx_of(&r)]);
            });
        }

        // plant
        let r = slot.at(&kind.plant_x);
        R::with_plant(&*kind.plant, |plant| {
            // SAFETY: agent i's state.
            plant.derivative(t, unsafe { self.state(r.clone()) }, agent_bus, &mut dx[dx_of(&r)], own_message)
        });

        pack(self.parts.input_pairs, own_message.numbers(), packed);

        match self.stage.finish {
            Finish::Prepare { ch, weight } => {
                // SAFETY: agent i's blocks of x, y and the derivative sum; y_i is read by agent i's
                // parts only, which are done
                let (x, y, sum) = unsafe {
                    (
                        self.buffers.x.part(slot.block()),
                        self.buffers.y.part_mut(slot.block()),
                        self.buffers.sum.part_mut(slot.block()),
                    )
                };
                R::stage_state(y, sum, x, dx, ch, weight, false);
            }
            Finish::Rk4 { h6 } => {
                // SAFETY: agent i's block of x and of the derivative sum.
                let (x, sum) = unsafe { (self.buffers.x.part_mut(slot.block()), self.buffers.sum.part(slot.block())) };
                R::rk4_update(x, sum, dx, h6);
            }
            Finish::None | Finish::Initialise => {}
        }
        self.done(i);
    }

    /// d_ij^(k) = p_i^(k) − p_j^(k) on agent i's edges (d = p_i from a reference).
    fn write_edge_offsets(&self, slot: &AgentSlot, edge_bus: &mut [R]) {
        let Some((f, offset, derivatives)) = self.parts.formation else { return };
        let dim = f.dim();
        let block = (MAX_OFFSET_ORDER + 1) * dim;
        // SAFETY: offsets are written in phase 1 only.
        let offsets = unsafe { self.buffers.offsets.reader().part(0..self.buffers.offsets.len()) };
        let parameters = f.offset_parameters();
        let es = self.parts.strides.edge;
        for e in slot.edges.clone() {
            let edge = &self.parts.edges[e];
            let bus = &mut edge_bus[(e - slot.edges.start) * es..(e - slot.edges.start + 1) * es];
            write_offsets(edge, offsets, parameters, block, dim, offset, derivatives, bus);
        }
    }
}
