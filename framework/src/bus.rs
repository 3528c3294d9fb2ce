//! The three buses, and their buffers as types.
//!
//! A bus buffer is a run of `f64` laid out once per network ([`crate::signal::BusLayout`]). The
//! engine hands a part each buffer as the type of its bus, [`AgentBus`], [`EdgeBus`] or
//! [`MessageBus`], and a [`Signal`](crate::signal::Signal) handle carries the bus it was declared
//! on, so a handle reads and writes only a buffer of that bus. Reading an edge signal from the
//! agent bus does not compile:
//!
//! ```compile_fail,E0308
//! # use cohort::bus::{AgentBus, EdgeBus};
//! # use cohort::signal::Signal;
//! fn range_estimate(estimate: Signal<f64, EdgeBus>, agent_bus: &AgentBus) -> f64 {
//!     estimate.get(agent_bus) // expected `&EdgeBus`, found `&AgentBus`
//! }
//! ```
//!
//! while the same read from the edge bus does:
//!
//! ```
//! # use cohort::bus::EdgeBus;
//! # use cohort::signal::Signal;
//! fn range_estimate(estimate: Signal<f64, EdgeBus>, edge_bus: &EdgeBus) -> f64 {
//!     estimate.get(edge_bus)
//! }
//! ```
//!
//! The buffer types are `#[repr(transparent)]` over `[f64]`: a `&AgentBus` is a slice pointer and
//! costs nothing over `&[f64]`.

use std::fmt;

/// The three buses of a network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Bus {
    /// What a node makes available to the nodes that receive from it.
    Message,
    /// What one agent's parts tell each other.
    Agent,
    /// What is known on board the receiver about one directed edge.
    Edge,
}

impl fmt::Display for Bus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Bus::Message => "message",
            Bus::Agent => "agent",
            Bus::Edge => "edge",
        })
    }
}

/// The buffer of one bus, as its own type.
pub trait BusBuffer: sealed::Sealed {
    /// Which bus the buffer belongs to.
    const BUS: Bus;

    /// Views numbers as a buffer of this bus.
    fn of(numbers: &[f64]) -> &Self;

    /// Views numbers as a buffer of this bus, to write.
    fn of_mut(numbers: &mut [f64]) -> &mut Self;

    /// Owns numbers as a buffer of this bus.
    fn boxed(numbers: Vec<f64>) -> Box<Self>;

    /// The buffer's numbers.
    fn numbers(&self) -> &[f64];

    /// The buffer's numbers, to write.
    fn numbers_mut(&mut self) -> &mut [f64];
}

mod sealed {
    pub trait Sealed {}
}

macro_rules! bus_buffer {
    ($(#[$doc:meta])* $name:ident, $bus:ident) => {
        $(#[$doc])*
        #[repr(transparent)]
        pub struct $name([f64]);

        impl sealed::Sealed for $name {}

        impl BusBuffer for $name {
            const BUS: Bus = Bus::$bus;

            #[inline]
            fn of(numbers: &[f64]) -> &Self {
                // SAFETY: the type is `repr(transparent)` over `[f64]`, so the two references
                // have the same layout and metadata (the length).
                unsafe { &*(numbers as *const [f64] as *const $name) }
            }

            #[inline]
            fn of_mut(numbers: &mut [f64]) -> &mut Self {
                // SAFETY: as in `of`; the exclusive borrow is carried over.
                unsafe { &mut *(numbers as *mut [f64] as *mut $name) }
            }

            fn boxed(numbers: Vec<f64>) -> Box<Self> {
                let raw = Box::into_raw(numbers.into_boxed_slice());
                // SAFETY: as in `of`; the box's allocation is handed over whole.
                unsafe { Box::from_raw(raw as *mut $name) }
            }

            #[inline]
            fn numbers(&self) -> &[f64] {
                &self.0
            }

            #[inline]
            fn numbers_mut(&mut self) -> &mut [f64] {
                &mut self.0
            }
        }

        impl $name {
            /// Views numbers as a buffer of this bus.
            #[inline]
            pub fn of(numbers: &[f64]) -> &Self {
                <Self as BusBuffer>::of(numbers)
            }

            /// Views numbers as a buffer of this bus, to write.
            #[inline]
            pub fn of_mut(numbers: &mut [f64]) -> &mut Self {
                <Self as BusBuffer>::of_mut(numbers)
            }

            /// Owns numbers as a buffer of this bus (a copy of a bus to call a part on, a
            /// buffer in a test).
            pub fn boxed(numbers: Vec<f64>) -> Box<Self> {
                <Self as BusBuffer>::boxed(numbers)
            }

            /// An owned copy of the buffer.
            pub fn to_boxed(&self) -> Box<Self> {
                Self::boxed(self.0.to_vec())
            }

            /// The buffer's numbers.
            #[inline]
            pub fn numbers(&self) -> &[f64] {
                &self.0
            }

            /// The buffer's numbers, to write.
            #[inline]
            pub fn numbers_mut(&mut self) -> &mut [f64] {
                &mut self.0
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{}{:?}", stringify!($name), &self.0)
            }
        }
    };
}

bus_buffer!(
    /// One agent's bus: what its sensors, observers, protocol and inner loop tell each other.
    AgentBus,
    Agent
);
bus_buffer!(
    /// The bus of one directed edge i←j: what is known on board i about it.
    EdgeBus,
    Edge
);
bus_buffer!(
    /// One node's message: what it makes available to the nodes that receive from it.
    MessageBus,
    Message
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_buffer_is_a_view_of_the_same_numbers() {
        let mut numbers = [1.0, 2.0, 3.0];
        AgentBus::of_mut(&mut numbers).numbers_mut()[1] = 5.0;
        assert_eq!(AgentBus::of(&numbers).numbers(), &[1.0, 5.0, 3.0]);
        assert_eq!(std::mem::size_of::<&AgentBus>(), std::mem::size_of::<&[f64]>());
        assert_eq!(<EdgeBus as BusBuffer>::BUS, Bus::Edge);
        let mut owned = MessageBus::boxed(vec![0.0; 2]);
        owned.numbers_mut()[0] = 4.0;
        assert_eq!(owned.to_boxed().numbers(), &[4.0, 0.0]);
    }
}
