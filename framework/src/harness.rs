//! Building and calling one part outside a network, for unit tests of plugins.
//!
//! ```
//! # use cohort::harness::Harness;
//! # use cohort::build::Part;
//! let mut h = Harness::new([0.0, 0.0, -9.81]);
//! let ctx = h.context("agent", Part::Sensor(0), None);
//! // spec.build(&mut ctx) ... then h.bus::<AgentBus>() to call the part
//! # drop(ctx);
//! ```

use nalgebra::Vector3;

use crate::build::{BuildContext, Part, Port, World};
use crate::model::ActiveEdge;
use crate::plant::Plant;
use crate::protocol::Neighbors;
use crate::run::mailbox::Mailbox;
use crate::run::shared::SharedRead;
use crate::signal::{Bus, BusBuffer, EdgeBus, MessageBus, NOT_PACKED, Signal, SignalLayouts, SignalValue};

/// The layouts and wiring of a one-agent network under construction.
pub struct Harness {
    world: World,
    layouts: SignalLayouts,
    ports: Vec<Port>,
}

impl Harness {
    /// A harness in a world with this gravity.
    pub fn new(gravity: [f64; 3]) -> Self {
        Harness::in_world(World {
            gravity: Vector3::from(gravity),
            seed: crate::random::RunSeed(0),
            media: crate::medium::Media::default(),
        })
    }

    /// A harness in this world (with media, say).
    pub fn in_world(world: World) -> Self {
        Harness { world, layouts: SignalLayouts::default(), ports: Vec::new() }
    }

    /// A context to build one part in.
    pub fn context<'a>(&'a mut self, node: &'a str, part: Part, plant: Option<&'a dyn Plant>) -> BuildContext<'a> {
        BuildContext::new(
            node,
            part,
            &self.world,
            plant.map(|p| p as &dyn crate::capability::Provider),
            &mut self.layouts,
            &mut self.ports,
        )
    }

    /// A zeroed buffer of bus `B`, as long as its layout so far (`harness.bus::<AgentBus>()`).
    pub fn bus<B: BusBuffer<Number = f64> + ?Sized>(&self) -> Box<B> {
        B::boxed(vec![0.0; self.layouts.bus(B::BUS).stride()])
    }

    /// A handle to a signal some part declared, to write inputs or read outputs in a test
    /// (`harness.signal::<f64, EdgeBus>("range_estimate")`).
    pub fn signal<T: SignalValue, B: BusBuffer + ?Sized>(&self, name: &str) -> Option<Signal<T, B>> {
        let e = self.layouts.bus(B::BUS).find(name)?;
        (e.dim == T::DIM).then(|| Signal::new(e.offset))
    }

    /// The layout of a bus so far (which signals it holds, and which are input-derived).
    pub fn layout(&self, bus: Bus) -> &crate::signal::BusLayout {
        self.layouts.bus(bus)
    }

    /// The uses of signals declared so far.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }

    /// An empty set of in-neighbours with this harness's edge and message layouts, to call a
    /// protocol's [`evaluate`](crate::protocol::Protocol::evaluate) in a test.
    pub fn neighbors(&self) -> NeighborSet {
        NeighborSet {
            edges: Vec::new(),
            edge_buses: Vec::new(),
            messages: Vec::new(),
            input_index: self
                .layouts
                .message
                .input_derived_mask()
                .iter()
                .enumerate()
                .map(|(k, &input)| if input { k as u32 } else { NOT_PACKED })
                .collect(),
            edge_stride: self.layouts.edge.stride(),
            message_stride: self.layouts.message.stride(),
        }
    }
}

/// In-neighbours made by hand: each with its weight, its edge bus and its message, all fresh.
///
/// ```
/// # use cohort::harness::Harness;
/// # use cohort::bus::{EdgeBus, MessageBus};
/// let h = Harness::new([0.0; 3]);
/// let mut set = h.neighbors();
/// // fill an h.bus::<EdgeBus>() and an h.bus::<MessageBus>() through the parts' handles, then
/// set.add(1.0, false, &h.bus::<EdgeBus>(), &h.bus::<MessageBus>());
/// assert_eq!(set.view().len(), 1);
/// ```
pub struct NeighborSet {
    edges: Vec<ActiveEdge>,
    edge_buses: Vec<f64>,
    messages: Vec<f64>,
    /// Input-derived signals at their own offsets in the (whole) messages.
    input_index: Vec<u32>,
    edge_stride: usize,
    message_stride: usize,
}

impl NeighborSet {
    /// Adds the neighbour j with a_ij = `weight`, the bus of the edge i←j and j's message
    /// (each as long as the harness's layout of that bus, or shorter and padded with zeros).
    ///
    /// # Panics
    /// If a buffer is longer than its bus.
    pub fn add(&mut self, weight: f64, is_reference: bool, edge_bus: &EdgeBus, message: &MessageBus) -> &mut Self {
        let (edge_bus, message) = (edge_bus.numbers(), message.numbers());
        assert!(edge_bus.len() <= self.edge_stride, "the edge bus has {} numbers", self.edge_stride);
        assert!(message.len() <= self.message_stride, "a message has {} numbers", self.message_stride);
        let k = self.edges.len() as u32;
        self.edges.push(ActiveEdge { edge: k, sender: k, weight, fresh: true, reference: is_reference });
        let pad = |buffer: &mut Vec<f64>, values: &[f64], stride: usize| {
            buffer.extend_from_slice(values);
            buffer.resize(buffer.len() + stride - values.len(), 0.0);
        };
        pad(&mut self.edge_buses, edge_bus, self.edge_stride);
        pad(&mut self.messages, message, self.message_stride);
        self
    }

    /// The neighbours, as a protocol sees them in [`ProtocolIo`](crate::protocol::ProtocolIo).
    pub fn view(&self) -> Neighbors<'_> {
        // The receiver is numbered after every sender; nothing writes the messages meanwhile.
        let mailbox = Mailbox {
            state: &self.messages,
            input: SharedRead::new(&self.messages),
            delayed: &self.messages,
            input_index: &self.input_index,
            stride: self.message_stride,
            input_stride: self.message_stride,
            receiver: self.edges.len(),
            links: None,
        };
        Neighbors::new(&self.edges, &self.edge_buses, 0, self.edge_stride, mailbox)
    }
}
