//! One signal a plugin reads or writes, as its contract declares it ([`crate::contract`]): the
//! data a contract is made of, which the registry keeps for every plugin.

use std::fmt;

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

/// Whether a port writes or reads its signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// The part writes the signal.
    Write,
    /// The part reads the signal.
    Read,
    /// The part changes in place a signal that a part it wraps writes, after the wrapped part
    /// has written it ([`BuildContext::rewrite`]): a limit applied to an inner loop's output. It
    /// is not a second writer; later parts read the changed value.
    Rewrite,
}

/// Which of the nodes an agent receives from a message read applies to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Senders {
    /// Every node: agents and references.
    All,
    /// The other agents only.
    Agents,
    /// The agent's reference only.
    References,
}

impl Senders {
    /// Whether a read applies to a sender of this kind.
    pub fn includes(self, reference: bool) -> bool {
        match self {
            Senders::All => true,
            Senders::Agents => !reference,
            Senders::References => reference,
        }
    }
}

/// One way in which what a part declared when it was built differs from its plugin's contract.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Difference {
    /// The part declared a use of a signal that no entry of the contract is.
    Unlisted {
        /// The signal.
        name: String,
        /// The bus it was declared on.
        bus: Bus,
        /// Read, write or rewrite.
        access: Access,
        /// The type it was declared with.
        ty: &'static str,
        /// Its length.
        dim: usize,
        /// A message write: whether published from the plant's state.
        from_state: bool,
        /// What differs from each contract entry of the same name, in words
        /// (`bus: edge in the contract, agent in build`); empty if no entry has the name.
        differs: Vec<String>,
    },
    /// The contract says the plugin always uses a signal, and the part did not declare it.
    Undeclared {
        /// The signal.
        name: &'static str,
        /// What the contract says the plugin does with it (`writes`, `subscribes`).
        verb: &'static str,
    },
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Difference::Unlisted { name, bus, access, ty, dim, from_state, differs } => {
                write!(
                    f,
                    "declares {} `{name}` on the {bus} bus ({ty} of {dim} numbers{}), which its contract does not list as such",
                    if *access == Access::Write { "a write of" } else { "a read of" },
                    if *from_state { ", from its state" } else { "" }
                )?;
                if !differs.is_empty() {
                    write!(f, " (it lists `{name}` with another {})", differs.join("; another "))?;
                }
                Ok(())
            }
            Difference::Undeclared { name, verb } => {
                write!(f, "does not declare `{name}`, which its contract says it always {verb}")
            }
        }
    }
}
