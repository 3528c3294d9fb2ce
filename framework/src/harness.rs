//! Building and calling one part outside a network, for unit tests of plugins.
//!
//! ```
//! # use cohort::harness::Harness;
//! # use cohort::build::Part;
//! # use cohort::signal::Bus;
//! let mut h = Harness::new([0.0, 0.0, -9.81]);
//! let ctx = h.context("agent", Part::Sensor(0), None);
//! // spec.build(&mut ctx) ... then h.buffer(Bus::Agent) to call the part
//! # drop(ctx);
//! ```

use nalgebra::Vector3;

use crate::build::{BuildContext, Part, Port, World};
use crate::plant::Plant;
use crate::signal::{Bus, Signal, SignalLayouts, SignalValue};

/// The layouts and wiring of a one-agent network under construction.
pub struct Harness {
    world: World,
    layouts: SignalLayouts,
    ports: Vec<Port>,
}

impl Harness {
    /// A harness in a world with this gravity.
    pub fn new(gravity: [f64; 3]) -> Self {
        Harness {
            world: World { gravity: Vector3::from(gravity) },
            layouts: SignalLayouts::default(),
            ports: Vec::new(),
        }
    }

    /// A context to build one part in.
    pub fn context<'a>(&'a mut self, node: &'a str, part: Part, plant: Option<&'a dyn Plant>) -> BuildContext<'a> {
        BuildContext::new(node, part, &self.world, plant, &mut self.layouts, &mut self.ports)
    }

    /// A zeroed buffer of a bus, as long as its layout so far.
    pub fn buffer(&self, bus: Bus) -> Vec<f64> {
        vec![0.0; self.layouts.bus(bus).stride()]
    }

    /// A handle to a signal some part declared, to write inputs or read outputs in a test.
    pub fn signal<T: SignalValue>(&self, bus: Bus, name: &str) -> Option<Signal<T>> {
        let e = self.layouts.bus(bus).find(name)?;
        (e.dim == T::DIM).then(|| Signal::new(e.offset))
    }

    /// The uses of signals declared so far.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }
}
