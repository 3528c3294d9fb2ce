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
//! The buffer types are `#[repr(transparent)]` over `[R]`: a `&AgentBus` is a slice pointer and
//! costs nothing over `&[f64]`. `R` is the run's scalar ([`crate::lane::Real`]), `f64` unless
//! said: `AgentBus<F64x4>` is the agent bus of four runs side by side, and the handles that read
//! `AgentBus` read it too.

use std::fmt;

use crate::lane::Real;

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

/// The buffer of one bus, as its own type, over the scalar `Number` of the run
/// ([`crate::lane::Real`]: `f64` for one run, four runs side by side in
/// [`F64x4`](crate::lane::F64x4), or a dual number).
pub trait BusBuffer: sealed::Sealed {
    /// Which bus the buffer belongs to.
    const BUS: Bus;

    /// The scalar the buffer holds.
    type Number: Real;

    /// The same bus over `f64`: the type a [`Signal`](crate::signal::Signal) handle names, so
    /// that one handle reads the bus over any scalar.
    type Handle: ?Sized;

    /// Views numbers as a buffer of this bus.
    fn of(numbers: &[Self::Number]) -> &Self;

    /// Views numbers as a buffer of this bus, to write.
    fn of_mut(numbers: &mut [Self::Number]) -> &mut Self;

    /// Owns numbers as a buffer of this bus.
    fn boxed(numbers: Vec<Self::Number>) -> Box<Self>;

    /// The buffer's numbers.
    fn numbers(&self) -> &[Self::Number];

    /// The buffer's numbers, to write.
    fn numbers_mut(&mut self) -> &mut [Self::Number];
}

mod sealed {
    pub trait Sealed {}
}

macro_rules! bus_buffer {
    ($(#[$doc:meta])* $name:ident, $bus:ident) => {
        $(#[$doc])*
        #[repr(transparent)]
        pub struct $name<R = f64>([R]);

        impl<R: Real> sealed::Sealed for $name<R> {}

        impl<R: Real> BusBuffer for $name<R> {
            const BUS: Bus = Bus::$bus;
            type Number = R;
            type Handle = $name<f64>;

            #[inline]
            fn of(numbers: &[R]) -> &Self {
                // SAFETY: the type is `repr(transparent)` over `[R]`, so the two references
                // have the same layout and metadata (the length).
                unsafe { &*(numbers as *const [R] as *const $name<R>) }
            }

            #[inline]
            fn of_mut(numbers: &mut [R]) -> &mut Self {
                // SAFETY: as in `of`; the exclusive borrow is carried over.
                unsafe { &mut *(numbers as *mut [R] as *mut $name<R>) }
            }

            fn boxed(numbers: Vec<R>) -> Box<Self> {
                let raw = Box::into_raw(numbers.into_boxed_slice());
                // SAFETY: as in `of`; the box's allocation is handed over whole.
                unsafe { Box::from_raw(raw as *mut $name<R>) }
            }

            #[inline]
            fn numbers(&self) -> &[R] {
                &self.0
            }

            #[inline]
            fn numbers_mut(&mut self) -> &mut [R] {
                &mut self.0
            }
        }

        impl<R: Real> $name<R> {
            /// Views numbers as a buffer of this bus.
            #[inline]
            pub fn of(numbers: &[R]) -> &Self {
                <Self as BusBuffer>::of(numbers)
            }

            /// Views numbers as a buffer of this bus, to write.
            #[inline]
            pub fn of_mut(numbers: &mut [R]) -> &mut Self {
                <Self as BusBuffer>::of_mut(numbers)
            }

            /// Owns numbers as a buffer of this bus (a copy of a bus to call a part on, a
            /// buffer in a test).
            pub fn boxed(numbers: Vec<R>) -> Box<Self> {
                <Self as BusBuffer>::boxed(numbers)
            }

            /// An owned copy of the buffer.
            pub fn to_boxed(&self) -> Box<Self> {
                Self::boxed(self.0.to_vec())
            }

            /// The buffer's numbers.
            #[inline]
            pub fn numbers(&self) -> &[R] {
                &self.0
            }

            /// The buffer's numbers, to write.
            #[inline]
            pub fn numbers_mut(&mut self) -> &mut [R] {
                &mut self.0
            }
        }

        impl<R: Real> fmt::Debug for $name<R> {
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
