//! Building parts from their specs: the context a part is built in, and the wiring it declares.
//!
//! Every plugin kind comes in two halves, as in "parse, don't validate": a *spec* (a serde type,
//! named in RON through typetag) and the *part* it builds (the runtime object the engine calls).
//! `build` is where a spec is checked, where the part learns what it needs of its plant
//! ([`BuildContext::capability`]), and where
//! it declares the signals it reads and writes ([`crate::signal`]).
//!
//! Parts of one agent are built from the plant outward (plant, inner loop, protocol, observers,
//! sensors), so that a part can ask whether a later stage of the pipeline reads an optional
//! signal before it decides to compute it ([`BuildContext::is_read`]).

use std::fmt;

use nalgebra::Vector3;

mod external;
mod sampling;
mod wrapping;

pub use wrapping::ServedRead;

use crate::capability::{Capability, Provider};
use crate::error::BuildError;
use crate::metric::Metric;
use crate::signal::{
    AgentBus, Bus, BusBuffer, EdgeBus, MessageBus, Role, Signal, SignalLayouts, SignalValue, SliceSignal,
};
pub use crate::signal_use::{Access, Senders};

/// Constants of the world every part may use.
#[derive(Clone, Debug)]
pub struct World {
    /// Gravitational acceleration in the inertial frame, m/s² (for instance `(0, 0, -9.81)` with z up).
    pub gravity: Vector3<f64>,
    /// The run's seed, from which random parts (noise, say) derive their draws
    /// ([`crate::random`]).
    pub seed: crate::random::RunSeed,
    /// The fluids of the world by name (`world.media`), for the plants that move through one
    /// ([`crate::medium`]); empty: every fluid is at rest.
    pub media: crate::medium::Media,
}

/// Which part of a node something belongs to, in the order an agent is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// The engine itself (it writes `formation_offset` on every edge).
    Engine,
    /// A reference trajectory (a virtual leader).
    Reference,
    /// The k-th on-board sensor of an agent.
    Sensor(usize),
    /// The agent's own observer (per agent, not per edge).
    AgentObserver,
    /// The k-th sensor on the agent's edges from other agents.
    EdgeSensor(usize),
    /// The observer on each of the agent's edges from other agents.
    EdgeObserver,
    /// The k-th sensor on the agent's edge from its reference.
    ReferenceSensor(usize),
    /// The observer on the agent's edge from its reference.
    ReferenceObserver,
    /// The consensus protocol.
    Protocol,
    /// The inner loop that turns the protocol's virtual input into the plant's inputs.
    InnerLoop,
    /// The plant.
    Plant,
}

impl Part {
    /// The stage at which the part's writes on a bus are done: a plant writes the agent bus
    /// from its state, before any control law ([`crate::plant::Plant::measure_state`]).
    pub fn write_stage(&self, bus: Bus) -> u8 {
        match (self, bus) {
            (Part::Plant, Bus::Agent) => 0,
            _ => self.stage(),
        }
    }

    /// The position of the part in an agent's evaluation: a part may read what parts of a
    /// smaller stage wrote in the same evaluation.
    pub fn stage(&self) -> u8 {
        match self {
            Part::Engine | Part::Reference => 0,
            Part::Sensor(_) => 1,
            Part::AgentObserver => 2,
            Part::EdgeSensor(_) | Part::ReferenceSensor(_) => 3,
            Part::EdgeObserver | Part::ReferenceObserver => 4,
            Part::Protocol => 5,
            Part::InnerLoop => 6,
            Part::Plant => 7,
        }
    }

    /// Whether the part works on edges from the reference (rather than from other agents).
    pub fn on_reference_edge(&self) -> bool {
        matches!(self, Part::ReferenceSensor(_) | Part::ReferenceObserver)
    }

    /// Whether the part reads the edges of one kind (`from_reference`: the edge from the
    /// agent's reference; otherwise its edges from other agents): the protocol reads both, an
    /// edge's observer only its own kind.
    pub fn sees_edge(&self, from_reference: bool) -> bool {
        match self {
            Part::Protocol => true,
            Part::EdgeObserver => !from_reference,
            Part::ReferenceObserver => from_reference,
            _ => false,
        }
    }
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Part::Engine => write!(f, "engine"),
            Part::Reference => write!(f, "reference"),
            Part::Sensor(k) => write!(f, "sensors[{k}]"),
            Part::AgentObserver => write!(f, "agent_observer"),
            Part::EdgeSensor(k) => write!(f, "edge_sensors[{k}]"),
            Part::EdgeObserver => write!(f, "observer"),
            Part::ReferenceSensor(k) => write!(f, "reference.sensors[{k}]"),
            Part::ReferenceObserver => write!(f, "reference.observer"),
            Part::Protocol => write!(f, "protocol"),
            Part::InnerLoop => write!(f, "inner_loop"),
            Part::Plant => write!(f, "plant"),
        }
    }
}

/// One declared use of a signal by one part of one node.
#[derive(Clone, Debug)]
pub struct Port {
    /// The part.
    pub part: Part,
    /// The bus.
    pub bus: Bus,
    /// The signal's name.
    pub name: String,
    /// Write or read.
    pub access: Access,
    /// For a message read, or an edge read ([`BuildContext::read_edge_from`]): which senders it
    /// is read from (on their edges).
    pub from: Senders,
    /// The Rust type it was declared with ([`crate::signal::SignalValue::TYPE_NAME`], `slice`).
    pub ty: &'static str,
    /// Its length in numbers.
    pub dim: usize,
    /// For a message write: published from the plant's state ([`BuildContext::publish_state`]).
    pub from_state: bool,
    /// For a use declared by a part built inside another ([`BuildContext::build_wrapped`]): the
    /// wrapped plugin's name, whose contract the use belongs to; `None` for the part's own plugin.
    pub wrapped: Option<&'static str>,
    /// For a write: the period of the samples it is written at, s, when its part samples on a
    /// clock and holds between ([`BuildContext::mark_sampled`]).
    pub sample_period: Option<f64>,
    /// For a read: the part reads it at its samples ([`BuildContext::require_sampled`]).
    pub needs_samples: bool,
    /// For a write: how many samples after it was taken a sample is delivered (a camera's
    /// pipeline, [`BuildContext::mark_late`]); 0 for a sample delivered when taken.
    pub frames_late: u32,
    /// For a read at samples: how many samples late the part can fuse a sample at the time it
    /// was taken ([`BuildContext::buffer_frames`]); `None` for a part that takes each sample as
    /// of now.
    pub frames_buffered: Option<u32>,
    /// For a read that the wrapping part serves ([`BuildContext::build_wrapped_reading`]): the
    /// name the wrapped part asked for; `name` is the wrapping part's signal it reads instead.
    pub asked: Option<&'static str>,
    /// For an agent-bus write: a value another program sets while the run is stopped and the
    /// engine holds ([`BuildContext::write_external`]).
    pub external: Option<ExternalDecl>,
}

/// An external input as its part declared it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExternalDecl {
    /// Its value at t = 0 (its length is the signal's).
    pub initial: Vec<f64>,
    /// The sampled law that sets it ([`BuildContext::write_driven`]), if one does: `None` for
    /// an input that whoever steps the run sets.
    pub driver: Option<String>,
}

impl Port {
    /// The name the part's contract knows the signal by: the one it asked for, for a served read.
    pub fn contract_name(&self) -> &str {
        self.asked.unwrap_or(&self.name)
    }
}

/// The context a part is built in.
pub struct BuildContext<'a> {
    node: &'a str,
    part: Part,
    world: &'a World,
    plant: Option<&'a dyn Provider>,
    layouts: &'a mut SignalLayouts,
    ports: &'a mut Vec<Port>,
    wrapped: Option<&'static str>,
    served: Vec<ServedRead>,
}

impl<'a> BuildContext<'a> {
    pub(crate) fn new(
        node: &'a str,
        part: Part,
        world: &'a World,
        plant: Option<&'a dyn Provider>,
        layouts: &'a mut SignalLayouts,
        ports: &'a mut Vec<Port>,
    ) -> Self {
        BuildContext { node, part, world, plant, layouts, ports, wrapped: None, served: Vec::new() }
    }

    /// The name of the node (agent or reference) being built.
    pub fn node_name(&self) -> &str {
        self.node
    }

    /// Which part is being built.
    pub fn part(&self) -> Part {
        self.part
    }

    /// The world's constants.
    pub fn world(&self) -> &World {
        self.world
    }

    /// Capability `T` of the agent's plant ([`crate::capability`]): what a part needs of the
    /// plant's model (an attitude controller, a vehicle's mass and inertia). The plant is built
    /// first, so every other part of an agent may ask; the error names the capability, this part
    /// and what the plant provides instead.
    pub fn capability<T: Capability>(&self) -> Result<T, BuildError> {
        let plant = self.plant.ok_or_else(|| {
            BuildError::Other(format!("the {} needs its plant to provide `{}`, and has no plant", self.part, T::NAME))
        })?;
        plant.capabilities().require::<T>(self.part.to_string())
    }

    fn declare(
        &mut self,
        bus: Bus,
        name: &str,
        dim: usize,
        type_name: &'static str,
        access: Access,
    ) -> Result<usize, BuildError> {
        // A reference is a function of time: its signals are never stale, so it does not fix
        // whether a signal is state- or input-derived.
        let input_derived = match (bus, access) {
            (Bus::Message, Access::Write) if !matches!(self.part, Part::Reference | Part::Engine) => Some(true),
            _ => None,
        };
        self.check_access(bus, name, access)?;
        // a read that the wrapping part serves resolves to the wrapper's signal
        let served = if access == Access::Read { self.served_for(bus, name) } else { None };
        let (name, asked) = match served {
            Some((served, asked)) => (served, Some(asked)),
            None => (name, None),
        };
        let entry = self
            .layouts
            .bus_mut(bus)
            .declare(bus, name, dim, type_name, input_derived)
            .map_err(|message| BuildError::Signal { bus, name: name.to_string(), message })?;
        let offset = entry.offset;
        self.ports.push(Port { asked, ..self.port(bus, name, access, type_name, dim) });
        Ok(offset)
    }

    /// A use of `name` by this part, with nothing more said of it yet.
    fn port(&self, bus: Bus, name: &str, access: Access, ty: &'static str, dim: usize) -> Port {
        Port {
            part: self.part,
            bus,
            name: name.to_string(),
            access,
            from: Senders::All,
            ty,
            dim,
            from_state: false,
            wrapped: self.wrapped,
            sample_period: None,
            needs_samples: false,
            frames_late: 0,
            frames_buffered: None,
            asked: None,
            external: None,
        }
    }

    fn check_access(&self, bus: Bus, name: &str, access: Access) -> Result<(), BuildError> {
        let part = self.part;
        let allowed = match (bus, access) {
            (_, Access::Rewrite) => {
                return Err(BuildError::Signal {
                    bus,
                    name: name.to_string(),
                    message: "a part rewrites a signal with `BuildContext::rewrite`, once the part it wraps has declared its write".into(),
                });
            }
            (Bus::Message, Access::Write) => true,
            (Bus::Message, Access::Read) => {
                matches!(part, Part::Protocol | Part::EdgeObserver | Part::ReferenceObserver)
            }
            (Bus::Agent, Access::Write) => part != Part::Reference,
            (Bus::Agent, Access::Read) => part != Part::Reference,
            (Bus::Edge, Access::Write) => matches!(
                part,
                Part::Engine
                    | Part::EdgeSensor(_)
                    | Part::EdgeObserver
                    | Part::ReferenceSensor(_)
                    | Part::ReferenceObserver
            ),
            (Bus::Edge, Access::Read) => matches!(part, Part::EdgeObserver | Part::ReferenceObserver | Part::Protocol),
        };
        if !allowed {
            let verb = if access == Access::Write { "write" } else { "read" };
            return Err(BuildError::Signal {
                bus,
                name: name.to_string(),
                message: format!("a {part} may not {verb} signals on the {bus} bus"),
            });
        }
        if matches!(bus, Bus::Edge | Bus::Agent) && part != Part::Engine && name == UPDATE_MARK {
            return Err(BuildError::Signal {
                bus,
                name: name.to_string(),
                message: "is kept by the engine for the discrete updates of observers".into(),
            });
        }
        if bus == Bus::Edge
            && access == Access::Write
            && part != Part::Engine
            && [FORMATION_OFFSET, FORMATION_OFFSET_DERIVATIVES, MESSAGE_AGE, PACKET_LOST].contains(&name)
        {
            return Err(BuildError::Signal {
                bus,
                name: name.to_string(),
                message: if name == MESSAGE_AGE || name == PACKET_LOST {
                    "is written by the engine on every linked edge (from the spec's `topology.link`)".into()
                } else {
                    "is written by the engine from the spec's formation".into()
                },
            });
        }
        Ok(())
    }

    /// Publishes a signal in the node's message. A plant publishes from its state in
    /// [`Plant::publish_state`] and from its inputs in [`Plant::derivative`]; every other part
    /// publishes while the control is computed.
    pub fn publish<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, MessageBus>, BuildError> {
        self.handle(name, Access::Write)
    }

    /// Publishes a signal that a plant computes from its state alone, before any control law of
    /// the stage runs ([`Plant::publish_state`]). Only plants and references may.
    pub fn publish_state<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, MessageBus>, BuildError> {
        Ok(Signal::new(self.declare_state_message(name, T::DIM, T::TYPE_NAME)?))
    }

    /// Like [`publish_state`](BuildContext::publish_state) for a signal whose length is known
    /// only now.
    pub fn publish_state_slice(&mut self, name: &str, dim: usize) -> Result<SliceSignal<MessageBus>, BuildError> {
        Ok(SliceSignal::new(self.declare_state_message(name, dim, "slice")?, dim))
    }

    fn declare_state_message(&mut self, name: &str, dim: usize, type_name: &'static str) -> Result<usize, BuildError> {
        if !matches!(self.part, Part::Plant | Part::Reference) {
            return Err(BuildError::Signal {
                bus: Bus::Message,
                name: name.into(),
                message: format!("only a plant or a reference publishes from its state, not the {}", self.part),
            });
        }
        self.check_access(Bus::Message, name, Access::Write)?;
        let entry = self
            .layouts
            .message
            .declare(Bus::Message, name, dim, type_name, (self.part == Part::Plant).then_some(false))
            .map_err(|message| BuildError::Signal { bus: Bus::Message, name: name.to_string(), message })?;
        let o = entry.offset;
        self.ports.push(Port { from_state: true, ..self.port(Bus::Message, name, Access::Write, type_name, dim) });
        Ok(o)
    }

    /// A handle to a signal of type T on bus B, declared with `access`.
    fn handle<T: SignalValue, B: BusBuffer + ?Sized>(
        &mut self,
        name: &str,
        access: Access,
    ) -> Result<Signal<T, B>, BuildError> {
        Ok(Signal::new(self.declare(B::BUS, name, T::DIM, T::TYPE_NAME, access)?))
    }

    /// Restricts the read just declared to some senders ([`Port::from`]).
    fn from_senders(&mut self, from: Senders) {
        if let Some(p) = self.ports.last_mut() {
            p.from = from;
        }
    }

    /// Reads a signal of the messages of the nodes this agent receives from.
    pub fn subscribe<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, MessageBus>, BuildError> {
        self.handle(name, Access::Read)
    }

    /// Reads a signal of the messages of some of the nodes this agent receives from (other
    /// agents only, or its reference only): a sender of the other kind need not publish it.
    pub fn subscribe_from<T: SignalValue>(
        &mut self,
        name: &str,
        from: Senders,
    ) -> Result<Signal<T, MessageBus>, BuildError> {
        let signal = self.handle(name, Access::Read)?;
        self.from_senders(from);
        Ok(signal)
    }

    /// Like [`slice`](BuildContext::slice) for a message read from some senders only.
    pub fn subscribe_slice_from(
        &mut self,
        name: &str,
        dim: usize,
        from: Senders,
    ) -> Result<SliceSignal<MessageBus>, BuildError> {
        let s = self.slice::<MessageBus>(name, dim, Access::Read)?;
        self.from_senders(from);
        Ok(s)
    }

    /// Writes a signal on the agent bus.
    pub fn write<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, AgentBus>, BuildError> {
        self.handle(name, Access::Write)
    }

    /// Reads a signal of the agent bus, written by an earlier part of the same agent.
    pub fn read<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, AgentBus>, BuildError> {
        self.handle(name, Access::Read)
    }

    /// Writes a signal on the bus of each edge the part works on.
    pub fn write_edge<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, EdgeBus>, BuildError> {
        self.handle(name, Access::Write)
    }

    /// Reads a signal of the bus of each edge the part works on.
    pub fn read_edge<T: SignalValue>(&mut self, name: &str) -> Result<Signal<T, EdgeBus>, BuildError> {
        self.handle(name, Access::Read)
    }

    /// Reads a signal of the bus of the part's edges from some senders only (a protocol that
    /// reads what the observers of its edges from other agents write, `Senders::Agents`, needs
    /// nothing on its edge from the reference, which it does not read there).
    pub fn read_edge_from<T: SignalValue>(
        &mut self,
        name: &str,
        from: Senders,
    ) -> Result<Signal<T, EdgeBus>, BuildError> {
        let signal = self.handle(name, Access::Read)?;
        self.from_senders(from);
        Ok(signal)
    }

    /// Declares a signal whose length is known only now, on bus `B`
    /// (`ctx.slice::<AgentBus>("z", n, Access::Write)`).
    pub fn slice<B: BusBuffer + ?Sized>(
        &mut self,
        name: &str,
        dim: usize,
        access: Access,
    ) -> Result<SliceSignal<B>, BuildError> {
        let o = self.declare(B::BUS, name, dim, "slice", access)?;
        Ok(SliceSignal::new(o, dim))
    }

    /// Whether a part built before this one reads the signal: an optional output is worth
    /// computing only if it is read.
    pub fn is_read(&self, bus: Bus, name: &str) -> bool {
        self.ports.iter().any(|p| p.bus == bus && p.access == Access::Read && p.name == name)
    }

    /// The length of `name` on `bus` if a part built before this one (of any agent) declared it:
    /// a part that writes what another reads takes the reader's length (a law computed outside
    /// the engine, which knows its outputs by name only).
    pub fn declared_dim(&self, bus: Bus, name: &str) -> Option<usize> {
        self.layouts.bus(bus).find(name).map(|e| e.dim)
    }

    /// Whether a part built before this one writes the signal (on the agent bus, the plant is
    /// built first): an input worth reading only if some part provides it.
    pub fn is_written(&self, bus: Bus, name: &str) -> bool {
        self.ports.iter().any(|p| p.bus == bus && p.access == Access::Write && p.name == name)
    }

    /// How many numbers of a bus are laid out so far: every signal declared until now lies
    /// below. A wrapper that calls the part it wraps on buffers of its own (at `init`) sizes them
    /// with it.
    pub fn laid_out(&self, bus: Bus) -> usize {
        self.layouts.bus(bus).stride()
    }

    /// Declares what the run's summary says of a signal this part writes, for every agent it is
    /// built for ([`crate::metric`]): a vehicle's largest |roll|, say,
    /// `ctx.summarize(Bus::Message, "euler", Metric::max_abs("max_abs_roll", 0, "max|phi|"))`.
    /// Metric keys are unique among an agent's signals.
    pub fn summarize(&mut self, bus: Bus, name: &str, metric: Metric) -> Result<(), BuildError> {
        let error = |message: String| BuildError::Signal { bus, name: name.to_string(), message };
        if bus == Bus::Edge {
            return Err(error("an edge signal has no per-agent summary metric".into()));
        }
        let writes = |p: &Port| p.part == self.part && p.bus == bus && p.access == Access::Write && p.name == name;
        if !self.ports.iter().any(writes) {
            return Err(error(format!("the {} summarizes only a signal it writes", self.part)));
        }
        let taken =
            self.ports.iter().filter(|p| p.access == Access::Write && !(p.bus == bus && p.name == name)).any(|p| {
                self.layouts.bus(p.bus).find(&p.name).is_some_and(|e| e.metrics.iter().any(|m| m.key == metric.key))
            });
        if taken {
            return Err(error(format!("summary metric `{}` is declared on another signal of the agent", metric.key)));
        }
        self.layouts.bus_mut(bus).add_metric(name, metric).map_err(error)
    }

    /// Records a signal this part writes, with one column label per number.
    pub fn record(&mut self, bus: Bus, name: &str, labels: &[&str], role: Role) -> Result<(), BuildError> {
        self.layouts
            .bus_mut(bus)
            .set_record(name, labels.iter().map(|s| s.to_string()).collect(), role)
            .map_err(|message| BuildError::Signal { bus, name: name.to_string(), message })
    }
}

impl BuildContext<'_> {
    /// A mark of the declarations made so far, for [`Self::own_ports_since`].
    pub(crate) fn port_mark(&self) -> usize {
        self.ports.len()
    }

    /// The part's own declarations since `mark` (not those of a part it wraps, which were checked
    /// against their own plugin's contract when that part's `build` returned).
    pub(crate) fn own_ports_since(&self, mark: usize) -> Vec<&Port> {
        self.ports[mark.min(self.ports.len())..]
            .iter()
            .filter(|p| p.part == self.part && p.wrapped == self.wrapped)
            .collect()
    }
}

/// Edge bus, written by the engine when the spec's links are not ideal: the age t − t_m of the
/// message the edge holds (packet m, sent at t_m), s.
pub const MESSAGE_AGE: &str = "message_age";
/// Edge bus, written by the engine when the spec's links are not ideal: 1 when the newest packet
/// sent on the edge was lost, else 0.
pub const PACKET_LOST: &str = "packet_lost";
/// Agent and edge bus, kept by the engine when some observer takes discrete updates: the samples
/// taken and the time of the packet held when the observer was last updated.
pub const UPDATE_MARK: &str = "update_mark";
/// The edge-bus signal the engine writes on every edge i←j: the desired offset
/// d_ij = p_i − p_j of the formation (for an edge from a reference, d = p_i).
pub const FORMATION_OFFSET: &str = "formation_offset";

/// The edge-bus signal with d_ij and its time derivatives up to order
/// [`crate::formation::MAX_OFFSET_ORDER`], `dim` numbers per order (zero beyond the first for a
/// constant formation).
pub const FORMATION_OFFSET_DERIVATIVES: &str = "formation_offset_derivatives";

/// The last segment of a type's path (`SpatialVehicle` for `cohort_plugins::vehicle::SpatialVehicle`).
pub fn short_type_name<T: ?Sized>() -> &'static str {
    let full = std::any::type_name::<T>();
    full.rsplit("::").next().unwrap_or(full)
}
