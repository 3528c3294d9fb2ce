//! One signal a plugin reads or writes, as its contract declares it ([`crate::contract`]): the
//! data a contract is made of, which the registry keeps for every plugin.

use std::fmt;

use crate::build::{Access, Senders};
use crate::signal::{Bus, SignalValue};

/// How many numbers a signal has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// A fixed number (the `DIM` of its Rust type).
    Fixed(usize),
    /// A number that depends on the spec, in words (`"order × dim"`).
    Param(&'static str),
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Dim::Fixed(n) => write!(f, "{n}"),
            Dim::Param(p) => f.write_str(p),
        }
    }
}

/// One signal a plugin reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SignalUse {
    /// The bus: on [`Bus::Message`] a read is a subscription to the senders' messages and a write
    /// a publication to the receivers.
    pub bus: Bus,
    /// Read or write.
    pub access: Access,
    /// The signal's name.
    pub name: &'static str,
    /// Its type ([`SignalValue::TYPE_NAME`], or `slice` for a length known at build time).
    pub ty: &'static str,
    /// Its length in numbers.
    pub dim: Dim,
    /// Its unit (and frame), in words.
    pub unit: &'static str,
    /// A message read: from which senders (agents, the reference, or both).
    pub from: Senders,
    /// A plant's message write: published from its state (`publish_state`) rather than while the
    /// control is computed (`publish`).
    pub from_state: bool,
    /// `None` if the plugin always uses the signal; otherwise when it does, in words.
    pub when: Option<&'static str>,
}

impl SignalUse {
    const fn new(bus: Bus, access: Access, name: &'static str, ty: &'static str, dim: Dim, unit: &'static str) -> Self {
        SignalUse { bus, access, name, ty, dim, unit, from: Senders::All, from_state: false, when: None }
    }

    /// Reads a signal of type `T` (a subscription on the message bus).
    pub const fn read<T: SignalValue>(bus: Bus, name: &'static str, unit: &'static str) -> Self {
        Self::new(bus, Access::Read, name, T::TYPE_NAME, Dim::Fixed(T::DIM), unit)
    }

    /// Writes a signal of type `T` (a publication on the message bus).
    pub const fn write<T: SignalValue>(bus: Bus, name: &'static str, unit: &'static str) -> Self {
        Self::new(bus, Access::Write, name, T::TYPE_NAME, Dim::Fixed(T::DIM), unit)
    }

    /// Rewrites a signal of type `T` that a part the plugin wraps writes
    /// ([`crate::build::BuildContext::rewrite`]).
    pub const fn rewrite<T: SignalValue>(bus: Bus, name: &'static str, unit: &'static str) -> Self {
        Self::new(bus, Access::Rewrite, name, T::TYPE_NAME, Dim::Fixed(T::DIM), unit)
    }

    /// Reads a signal whose length depends on the spec.
    pub const fn read_slice(bus: Bus, name: &'static str, dim: &'static str, unit: &'static str) -> Self {
        Self::new(bus, Access::Read, name, "slice", Dim::Param(dim), unit)
    }

    /// Writes a signal whose length depends on the spec.
    pub const fn write_slice(bus: Bus, name: &'static str, dim: &'static str, unit: &'static str) -> Self {
        Self::new(bus, Access::Write, name, "slice", Dim::Param(dim), unit)
    }

    /// Every signal of one access on one bus that a *wrapped* part declares (a noise wrapper
    /// around any sensor writes whatever the sensor writes), with `what` saying which. Its name
    /// is `*`.
    pub const fn wrapped(bus: Bus, access: Access, what: &'static str) -> Self {
        Self::new(bus, access, WRAPPED, "any", Dim::Param("any"), what)
    }

    /// A message read from some senders only ([`crate::build::BuildContext::subscribe_from`]).
    pub const fn from(mut self, from: Senders) -> Self {
        self.from = from;
        self
    }

    /// A plant's message published from its state ([`crate::build::BuildContext::publish_state`]).
    pub const fn from_state(mut self) -> Self {
        self.from_state = true;
        self
    }

    /// A signal the plugin uses only sometimes, and when.
    pub const fn when(mut self, condition: &'static str) -> Self {
        self.when = Some(condition);
        self
    }

    /// What the plugin does with the signal, in words (`subscribes`, `writes on the edge bus`…).
    pub fn verb(&self) -> &'static str {
        match (self.bus, self.access) {
            (Bus::Message, Access::Read) => "subscribes",
            (Bus::Message, Access::Write) => "publishes",
            (Bus::Agent, Access::Read) => "reads",
            (Bus::Agent, Access::Write) => "writes",
            (Bus::Edge, Access::Read) => "reads edge",
            (Bus::Edge, Access::Write) => "writes edge",
            (Bus::Message, Access::Rewrite) => "rewrites its publication",
            (Bus::Agent, Access::Rewrite) => "rewrites",
            (Bus::Edge, Access::Rewrite) => "rewrites edge",
        }
    }

    /// `vector[3]`, `slice[order × dim]`.
    pub fn type_text(&self) -> String {
        format!("{}[{}]", self.ty, self.dim)
    }
}

/// The name of a contract entry that stands for a wrapped part's signals ([`SignalUse::wrapped`]).
pub const WRAPPED: &str = "*";
