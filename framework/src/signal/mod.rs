//! Signals: named, typed values that the parts of a network exchange over three buses.
//!
//! Every part (plant, sensor, observer, protocol, inner loop, reference) declares, when it is
//! built, the signals it writes and reads, by name and type. The engine lays each bus out once,
//! network-wide, and hands every part a [`Signal`] handle: a fixed offset into a flat `f64`
//! buffer. Reading and writing a signal in the hot loop is then a slice copy, with no lookup.
//!
//! | bus | one buffer per | written by | read by |
//! |---|---|---|---|
//! | [`Bus::Message`] | node (agent or reference) | the sender's parts | the receivers, along graph edges only |
//! | [`Bus::Agent`] | agent | its sensors, observers, protocol, inner loop | later parts of the same agent |
//! | [`Bus::Edge`] | directed edge i←j | the engine, i's edge sensors and edge observer | i's edge observer and protocol |
//!
//! A message signal is either *state-derived* (written by a plant from its state alone, before
//! any control law runs) or *input-derived* (written while the agent computes its control). The
//! difference matters on edges whose sender is evaluated after the receiver; see
//! [`crate::network`] for the evaluation order.

use std::fmt;
use std::marker::PhantomData;

pub use crate::bus::{AgentBus, Bus, BusBuffer, EdgeBus, MessageBus};
use crate::metric::Metric;

mod message_view;
mod value;

pub use message_view::MessageView;
pub use value::{LaneValue, SignalValue};

/// A handle to one typed signal on one bus `B` ([`AgentBus`], [`EdgeBus`] or [`MessageBus`]):
/// where it lies in that bus's buffers. It reads and writes only buffers of its bus
/// ([`crate::bus`]).
///
/// Handles are made when a network is assembled ([`crate::build::BuildContext`]); using one is a
/// bounds-checked slice copy.
pub struct Signal<T, B: ?Sized> {
    offset: u32,
    _type: PhantomData<fn(&B) -> T>,
}

impl<T, B: ?Sized> Clone for Signal<T, B> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T, B: ?Sized> Copy for Signal<T, B> {}

impl<T, B: ?Sized> fmt::Debug for Signal<T, B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Signal@{}", self.offset)
    }
}

impl<T, B: ?Sized> Signal<T, B> {
    pub(crate) fn new(offset: usize) -> Self {
        Signal { offset: offset as u32, _type: PhantomData }
    }

    /// The signal's offset in its bus buffer.
    pub fn offset(&self) -> usize {
        self.offset as usize
    }
}

impl<T: SignalValue, B: BusBuffer<Number = f64> + ?Sized> Signal<T, B> {
    /// Reads the signal from a buffer of its bus.
    #[inline]
    pub fn get(&self, bus: &B) -> T {
        let o = self.offset as usize;
        T::read(&bus.numbers()[o..o + T::DIM])
    }

    /// Writes the signal into a buffer of its bus.
    #[inline]
    pub fn set(&self, bus: &mut B, value: T) {
        let o = self.offset as usize;
        value.write(&mut bus.numbers_mut()[o..o + T::DIM]);
    }
}

impl<T: LaneValue, B: BusBuffer<Number = f64> + ?Sized> Signal<T, B> {
    /// Reads the signal from a buffer of its bus over any scalar: a `Vector3<f64>` signal gives
    /// a `Vector3<F64x4>` from an `AgentBus<F64x4>` (and what [`get`](Self::get) gives from an
    /// `AgentBus`). Parts written once over [`Real`] read with it.
    #[inline]
    pub fn load<Buf: BusBuffer<Handle = B> + ?Sized>(&self, bus: &Buf) -> T::Of<Buf::Number> {
        let o = self.offset as usize;
        T::load(&bus.numbers()[o..o + T::DIM])
    }

    /// Writes the signal into a buffer of its bus over any scalar.
    #[inline]
    pub fn store<Buf: BusBuffer<Handle = B> + ?Sized>(&self, bus: &mut Buf, value: T::Of<Buf::Number>) {
        let o = self.offset as usize;
        T::store(&value, &mut bus.numbers_mut()[o..o + T::DIM]);
    }
}

/// A handle to a signal on bus `B` whose length is known only when the network is assembled
/// (for instance an `n`-dimensional consensus variable).
pub struct SliceSignal<B: ?Sized> {
    offset: u32,
    dim: u32,
    _bus: PhantomData<fn(&B)>,
}

impl<B: ?Sized> Clone for SliceSignal<B> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<B: ?Sized> Copy for SliceSignal<B> {}

impl<B: ?Sized> fmt::Debug for SliceSignal<B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "SliceSignal@{}+{}", self.offset, self.dim)
    }
}

impl<B: ?Sized> SliceSignal<B> {
    pub(crate) fn new(offset: usize, dim: usize) -> Self {
        SliceSignal { offset: offset as u32, dim: dim as u32, _bus: PhantomData }
    }

    /// The signal's offset in its bus buffer.
    pub fn offset(&self) -> usize {
        self.offset as usize
    }

    /// The number of `f64` in the signal.
    pub fn dim(&self) -> usize {
        self.dim as usize
    }
}

impl<B: BusBuffer<Number = f64> + ?Sized> SliceSignal<B> {
    /// The signal's numbers in a buffer of its bus.
    #[inline]
    pub fn get<'a>(&self, bus: &'a B) -> &'a [f64] {
        let o = self.offset as usize;
        &bus.numbers()[o..o + self.dim as usize]
    }

    /// The signal's numbers in a buffer of its bus, to write.
    #[inline]
    pub fn get_mut<'a>(&self, bus: &'a mut B) -> &'a mut [f64] {
        let o = self.offset as usize;
        &mut bus.numbers_mut()[o..o + self.dim as usize]
    }

    /// The signal's numbers in a buffer of its bus over any scalar.
    #[inline]
    pub fn load<'a, Buf: BusBuffer<Handle = B> + ?Sized>(&self, bus: &'a Buf) -> &'a [Buf::Number] {
        let o = self.offset as usize;
        &bus.numbers()[o..o + self.dim as usize]
    }

    /// The signal's numbers in a buffer of its bus over any scalar, to write.
    #[inline]
    pub fn load_mut<'a, Buf: BusBuffer<Handle = B> + ?Sized>(&self, bus: &'a mut Buf) -> &'a mut [Buf::Number] {
        let o = self.offset as usize;
        &mut bus.numbers_mut()[o..o + self.dim as usize]
    }
}

/// What a recorded signal means to a person reading the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A quantity worth plotting (estimates, desired values, internal variables).
    Trace,
    /// A physical input of a plant (thrust, torque): the summary reports its peak per agent.
    Input,
    /// A 0/1 flag raised when something noteworthy happens (a saturation, a clip): the summary
    /// reports when it was first and last raised, at how many samples and for how long.
    Flag,
    /// A quantity whose largest magnitude over the run matters (an arcsin argument near its
    /// singularity): the summary reports it per agent, in `peaks`.
    Peak,
    /// Agent bus: roll, pitch, yaw (rad) that belong next to the agent's own Euler angles in a
    /// plot (a desired attitude, an estimated one).
    Attitude,
    /// Edge bus: an estimate of the edge's range |ξ_j − ξ_i| (m), compared with the true range
    /// in plots and in the summary.
    Range,
    /// Edge bus: a unit vector in the receiver's body frame pointing at the sender (a bearing),
    /// drawn as a ray from the receiver.
    Direction,
    /// Edge bus: the sender's position relative to the receiver in the receiver's body frame (an
    /// estimate), drawn where it puts the sender.
    RelativePosition,
    /// Edge bus: the range error (m) that the edge's excitation so far could have removed (for
    /// a sliding-mode range observer, γ × the time its regressor was exciting, Proposition 1):
    /// the summary reports when it first exceeded the edge's initial range error, and warns of
    /// the edges where it never did.
    Excitation,
    /// Edge bus: the standard deviation σ_r (m) of the [`Role::Range`] estimate, drawn as the
    /// band r̂ ± 2σ_r next to it in the range plots.
    RangeStd,
    /// Edge bus: the covariance (m², 3×3, the receiver's body frame) of the
    /// [`Role::RelativePosition`] estimate, drawn as its 2σ ellipsoid where the estimate puts the
    /// sender.
    PositionCovariance,
}

/// One signal of a bus layout.
#[derive(Clone, Debug)]
pub struct SignalEntry {
    /// The signal's name, unique on its bus.
    pub name: String,
    /// Its offset in the bus buffer.
    pub offset: usize,
    /// Its length in `f64`.
    pub dim: usize,
    /// The Rust type it was declared with.
    pub type_name: &'static str,
    /// Message bus: `Some(true)` if written while the control is computed, `Some(false)` if
    /// written from a plant's state, `None` if only references write it (or nobody yet).
    pub input_derived: Option<bool>,
    /// Column names and meaning when the signal is recorded.
    pub record: Option<(Vec<String>, Role)>,
    /// What the run's summary says of it, per agent that writes it ([`crate::metric`]).
    pub metrics: Vec<Metric>,
}

/// The layout of one bus, shared by all its buffers.
#[derive(Clone, Debug, Default)]
pub struct BusLayout {
    entries: Vec<SignalEntry>,
    stride: usize,
}

impl BusLayout {
    /// The number of `f64` in one buffer of this bus.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// All signals, in the order they were first declared.
    pub fn entries(&self) -> &[SignalEntry] {
        &self.entries
    }

    /// For each number of a buffer, whether it belongs to an input-derived signal.
    pub fn input_derived_mask(&self) -> Vec<bool> {
        let mut mask = vec![false; self.stride];
        for e in &self.entries {
            if e.input_derived == Some(true) {
                mask[e.offset..e.offset + e.dim].fill(true);
            }
        }
        mask
    }

    /// The input-derived signals packed into a buffer of their own: for each number of a
    /// buffer of this layout, its place in the packed one ([`NOT_PACKED`] for the numbers of
    /// other signals), and the packed buffer's length.
    pub fn packed_input_derived(&self) -> (Vec<u32>, usize) {
        let mut index = vec![NOT_PACKED; self.stride];
        let mut next = 0;
        for e in self.entries.iter().filter(|e| e.input_derived == Some(true)) {
            for (k, slot) in index[e.offset..e.offset + e.dim].iter_mut().enumerate() {
                *slot = (next + k) as u32;
            }
            next += e.dim;
        }
        (index, next)
    }

    /// The signal with this name.
    pub fn find(&self, name: &str) -> Option<&SignalEntry> {
        self.entries.iter().find(|e| e.name == name)
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.entries.iter().position(|e| e.name == name)
    }

    /// Finds or adds a signal; a second declaration must agree on length and type.
    pub(crate) fn declare(
        &mut self,
        bus: Bus,
        name: &str,
        dim: usize,
        type_name: &'static str,
        input_derived: Option<bool>,
    ) -> Result<&SignalEntry, String> {
        if let Some(i) = self.index(name) {
            let e = &mut self.entries[i];
            let types_differ = e.type_name != type_name && e.type_name != "slice" && type_name != "slice";
            if e.dim != dim || types_differ {
                return Err(format!(
                    "declared as {} of {} numbers here, but as {} of {} numbers elsewhere on the {bus} bus",
                    type_name, dim, e.type_name, e.dim
                ));
            }
            match (e.input_derived, input_derived) {
                (Some(old), Some(new)) if old != new => {
                    let how = |d: bool| {
                        if d { "while the control is computed" } else { "from a plant's state" }
                    };
                    return Err(format!("published {} here, but {} elsewhere", how(new), how(old)));
                }
                (None, Some(new)) => e.input_derived = Some(new),
                _ => {}
            }
            return Ok(&self.entries[i]);
        }
        if dim == 0 {
            return Err("a signal must have at least one number".into());
        }
        self.entries.push(SignalEntry {
            name: name.to_string(),
            offset: self.stride,
            dim,
            type_name,
            input_derived,
            record: None,
            metrics: Vec::new(),
        });
        self.stride += dim;
        Ok(self.entries.last().expect("just pushed"))
    }

    pub(crate) fn set_record(&mut self, name: &str, labels: Vec<String>, role: Role) -> Result<(), String> {
        let Some(i) = self.index(name) else {
            return Err("cannot be recorded before it is declared".into());
        };
        let e = &mut self.entries[i];
        if labels.len() != e.dim {
            return Err(format!("{} column labels given for a signal of {} numbers", labels.len(), e.dim));
        }
        match &e.record {
            Some((old, old_role)) if *old != labels || *old_role != role => {
                Err(format!("recorded as {:?} ({:?}) elsewhere, and as {:?} ({:?}) here", old, old_role, labels, role))
            }
            _ => {
                e.record = Some((labels, role));
                Ok(())
            }
        }
    }
}

impl BusLayout {
    /// Adds a summary metric to a declared signal; a metric of the same key declared again
    /// must be the same.
    pub(crate) fn add_metric(&mut self, name: &str, metric: Metric) -> Result<(), String> {
        let Some(i) = self.index(name) else {
            return Err("cannot be summarized before it is declared".into());
        };
        let e = &mut self.entries[i];
        metric.check(e.dim)?;
        match e.metrics.iter().find(|m| m.key == metric.key) {
            Some(old) if *old != metric => Err(format!("summarized as {old:?} elsewhere, and as {metric:?} here")),
            Some(_) => Ok(()),
            None => {
                e.metrics.push(metric);
                Ok(())
            }
        }
    }
}

/// The layouts of the three buses of one network.
#[derive(Clone, Debug, Default)]
pub struct SignalLayouts {
    /// The message bus.
    pub message: BusLayout,
    /// The agent bus.
    pub agent: BusLayout,
    /// The edge bus.
    pub edge: BusLayout,
}

impl SignalLayouts {
    /// The layout of one bus.
    pub fn bus(&self, bus: Bus) -> &BusLayout {
        match bus {
            Bus::Message => &self.message,
            Bus::Agent => &self.agent,
            Bus::Edge => &self.edge,
        }
    }

    pub(crate) fn bus_mut(&mut self, bus: Bus) -> &mut BusLayout {
        match bus {
            Bus::Message => &mut self.message,
            Bus::Agent => &mut self.agent,
            Bus::Edge => &mut self.edge,
        }
    }
}

/// The place of a number of a message that is not input-derived, in
/// [`BusLayout::packed_input_derived`].
pub const NOT_PACKED: u32 = u32::MAX;

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use nalgebra::Vector3;

    #[test]
    fn declarations_share_offsets_and_reject_conflicts() {
        let mut layout = BusLayout::default();
        let a = layout.declare(Bus::Agent, "velocity", 3, "vector", None).unwrap().offset;
        let mut message = BusLayout::default();
        message.declare(Bus::Message, "acceleration", 3, "vector", None).unwrap(); // a reference
        message.declare(Bus::Message, "acceleration", 3, "vector", Some(true)).unwrap(); // a protocol
        assert!(message.declare(Bus::Message, "acceleration", 3, "vector", Some(false)).is_err());
        assert_eq!(message.input_derived_mask(), vec![true; 3]);
        let b = layout.declare(Bus::Agent, "mass", 1, "f64", None).unwrap().offset;
        let a2 = layout.declare(Bus::Agent, "velocity", 3, "vector", None).unwrap().offset;
        assert_eq!((a, b, a2, layout.stride()), (0, 3, 0, 4));
        assert!(layout.declare(Bus::Agent, "velocity", 1, "f64", None).is_err());
    }

    #[test]
    fn signals_round_trip_through_a_buffer() {
        let mut buf = vec![0.0; 13];
        let v: Signal<Vector3<f64>, AgentBus> = Signal::new(1);
        let m: Signal<Matrix3<f64>, AgentBus> = Signal::new(4);
        let buf = AgentBus::of_mut(&mut buf);
        let r = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        v.set(buf, Vector3::new(1.0, -2.0, 3.5));
        m.set(buf, r);
        assert_eq!(v.get(buf), Vector3::new(1.0, -2.0, 3.5));
        assert_eq!(m.get(buf), r);
        assert_eq!(buf.numbers()[0], 0.0);
    }

    #[test]
    fn a_stale_view_reads_input_derived_signals_from_the_delayed_buffer() {
        let current = [1.0, 2.0];
        let delayed = [10.0, 20.0];
        let state: Signal<f64, MessageBus> = Signal::new(0);
        let input: Signal<f64, MessageBus> = Signal::new(1);
        let mask = [false, true];
        let stale = MessageView::new(&current, &delayed, &mask, false);
        let fresh = MessageView::new(&current, &delayed, &mask, true);
        assert_eq!((stale.get(state), stale.get(input)), (1.0, 20.0));
        assert_eq!((fresh.get(state), fresh.get(input)), (1.0, 2.0));
    }
}
