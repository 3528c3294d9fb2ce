//! Parts built inside other parts: a wrapper (a noise model around a sensor, a limiter around
//! an inner loop, a predictor in front of an observer) builds the part it wraps in its own
//! context and then finds, changes or feeds what that part declared.
//!
//! Three ways a wrapper reaches into the part it wraps, each declared so that the wiring and
//! both plugins' contracts stay checked:
//! - it finds what the wrapped part writes ([`mark`](BuildContext::mark),
//!   [`written_since`](BuildContext::written_since), [`wrapped_output`](BuildContext::wrapped_output))
//!   to read it once the wrapped part has run;
//! - it changes a signal the wrapped part writes, in place ([`rewrite`](BuildContext::rewrite));
//! - it serves a signal the wrapped part reads with one of its own
//!   ([`build_wrapped_reading`](BuildContext::build_wrapped_reading)): the wrapped part asks for
//!   `bearing` and reads the wrapper's `predicted_bearing`, written by the wrapper before it calls
//!   the wrapped part in the same evaluation.

use super::{Access, BuildContext, Port};
use crate::error::BuildError;
use crate::signal::{Bus, BusBuffer, Signal, SignalValue};

/// A read of a wrapped part served by a signal of the wrapping part
/// ([`BuildContext::build_wrapped_reading`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServedRead {
    /// The bus of both signals.
    pub bus: Bus,
    /// The signal the wrapped part asks for (`bearing`).
    pub asked: &'static str,
    /// The wrapping part's signal it reads instead (`predicted_bearing`).
    pub served: &'static str,
}

impl BuildContext<'_> {
    /// How many signals the part has declared so far: a wrapper builds the part it wraps and
    /// then asks what that part declared after this mark ([`written_since`](Self::written_since)).
    pub fn mark(&self) -> usize {
        self.ports.len()
    }

    /// The signals written on `bus` since `mark`, as (name, offset, length).
    pub fn written_since(&self, mark: usize, bus: Bus) -> Vec<(String, usize, usize)> {
        self.ports[mark.min(self.ports.len())..]
            .iter()
            .filter(|p| p.bus == bus && p.access == Access::Write)
            .filter_map(|p| self.layouts.bus(bus).find(&p.name).map(|e| (p.name.clone(), e.offset, e.dim)))
            .collect()
    }

    /// Builds a part that this part wraps (an inner loop inside a limiter of its outputs) in this
    /// context: what `build` declares is this part's wiring, remembered as the wrapped plugin's
    /// (`plugin`, its registered name, `spec.typetag_name()`), so that each plugin's signals are
    /// checked against its own contract ([`crate::contract::verify`]).
    pub fn build_wrapped<R>(&mut self, plugin: &'static str, build: impl FnOnce(&mut Self) -> R) -> R {
        let outer = self.wrapped.replace(plugin);
        let built = build(self);
        self.wrapped = outer;
        built
    }

    /// Takes over a signal that a part this one wraps writes ([`build_wrapped`](Self::build_wrapped)),
    /// to change it in place after the wrapped part has written it in the same evaluation (a
    /// limit on an inner loop's output). The signal keeps one writer, and later parts read the
    /// changed value.
    pub fn rewrite<T: SignalValue, B: BusBuffer + ?Sized>(&mut self, name: &str) -> Result<Signal<T, B>, BuildError> {
        let none = format!("the {} rewrites only a signal that a part it wraps writes, and none does", self.part);
        let offset = self.wrapped_write::<T>(B::BUS, name, "rewritten", none)?;
        let port = self.port(B::BUS, name, Access::Rewrite, T::TYPE_NAME, T::DIM);
        self.ports.push(port);
        Ok(Signal::new(offset))
    }

    /// The offset of `name` on `bus`, which a part this one wraps must write, as a `T` (`verb`:
    /// how this part uses it, for the error; `none`: the error if no wrapped part writes it).
    fn wrapped_write<T: SignalValue>(
        &self,
        bus: Bus,
        name: &str,
        verb: &str,
        none: String,
    ) -> Result<usize, BuildError> {
        let error = |message: String| BuildError::Signal { bus, name: name.to_string(), message };
        let written = self.ports.iter().any(|p| {
            p.part == self.part && p.wrapped.is_some() && p.bus == bus && p.access == Access::Write && p.name == name
        });
        if !written {
            return Err(error(none));
        }
        let entry = self.layouts.bus(bus).find(name).ok_or_else(|| error("is not laid out".into()))?;
        if entry.dim != T::DIM || (entry.type_name != T::TYPE_NAME && entry.type_name != "slice") {
            return Err(error(format!(
                "{verb} as {} of {} numbers here, but written as {} of {} numbers",
                T::TYPE_NAME,
                T::DIM,
                entry.type_name,
                entry.dim
            )));
        }
        Ok(entry.offset)
    }

    /// Builds a part that this part wraps, as [`build_wrapped`](Self::build_wrapped) does, with
    /// some of its reads served by signals of this part: where the wrapped part declares a read
    /// of `asked`, it gets a handle to `served`, which this part must write (before it calls the
    /// wrapped part, in the same evaluation). The wrapped part is checked against its contract
    /// under the names it asked for; assembly does not look for an earlier writer of a served
    /// read. A read the wrapped part requires at its samples
    /// ([`require_sampled`](Self::require_sampled)) is kept so marked, and the wrapper decides
    /// whether it can serve it ([`served_reads_since`](Self::served_reads_since)).
    pub fn build_wrapped_reading<R>(
        &mut self,
        plugin: &'static str,
        served: &[ServedRead],
        build: impl FnOnce(&mut Self) -> R,
    ) -> R {
        let outer = std::mem::replace(&mut self.served, served.to_vec());
        let built = self.build_wrapped(plugin, build);
        self.served = outer;
        built
    }

    /// The reads of parts this one wraps, declared since `mark`, that this part serves
    /// ([`build_wrapped_reading`](Self::build_wrapped_reading)).
    pub fn served_reads_since(&self, mark: usize) -> Vec<Port> {
        self.ports[mark.min(self.ports.len())..]
            .iter()
            .filter(|p| p.part == self.part && p.wrapped.is_some() && p.asked.is_some())
            .cloned()
            .collect()
    }

    /// The signal served for a read of `name` declared now, and the name asked, if it is served.
    pub(super) fn served_for(&self, bus: Bus, name: &str) -> Option<(&'static str, &'static str)> {
        self.served.iter().find(|s| s.bus == bus && s.asked == name).map(|s| (s.served, s.asked))
    }

    /// A handle to a signal that a part this one wraps writes, for this part to read after the
    /// wrapped part has written it in the same evaluation (a predictor reads the range its
    /// observer estimates). It declares nothing: the signal belongs to the wrapped part's
    /// contract.
    pub fn wrapped_output<T: SignalValue, B: BusBuffer + ?Sized>(
        &self,
        name: &str,
    ) -> Result<Signal<T, B>, BuildError> {
        let none = format!("the {} reads it from the part it wraps, which does not write it", self.part);
        Ok(Signal::new(self.wrapped_write::<T>(B::BUS, name, "read", none)?))
    }
}
