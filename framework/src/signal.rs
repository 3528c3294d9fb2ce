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

use nalgebra::{Matrix3, SVector};

pub use crate::bus::{AgentBus, Bus, BusBuffer, EdgeBus, MessageBus};
use crate::lane::{Lane, Real};
use crate::metric::Metric;

/// A value that travels on a bus as a fixed number of `f64`.
pub trait SignalValue: Sized + 'static {
    /// How many `f64` the value takes.
    const DIM: usize;
    /// A short name of the type, for error messages ("vector", "f64", ...).
    const TYPE_NAME: &'static str;
    /// Reads the value from exactly `DIM` numbers.
    fn read(src: &[f64]) -> Self;
    /// Writes the value into exactly `DIM` numbers.
    fn write(&self, dst: &mut [f64]);
}

/// A [`SignalValue`] that also travels over any scalar of a run ([`Real`]): `f64`, vectors,
/// matrices and arrays, whose [`LaneValue::Of`] over `R` is the same shape of `R`
/// (`Vector3<f64>` is `Vector3<R>`). Parts written once over `R` read and write such signals
/// with [`Signal::load`] and [`Signal::store`].
pub trait LaneValue: SignalValue {
    /// The value over the scalar `R` (`Self` for `f64`).
    type Of<R: Real>: Copy;
    /// Reads the value over `R` from exactly `DIM` numbers.
    fn load<R: Real>(src: &[R]) -> Self::Of<R>;
    /// Writes the value over `R` into exactly `DIM` numbers.
    fn store<R: Real>(value: &Self::Of<R>, dst: &mut [R]);
}

impl SignalValue for f64 {
    const DIM: usize = 1;
    const TYPE_NAME: &'static str = "f64";
    #[inline]
    fn read(src: &[f64]) -> Self {
        src[0]
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[0] = *self;
    }
}

impl LaneValue for f64 {
    type Of<R: Real> = R;
    #[inline]
    fn load<R: Real>(src: &[R]) -> R {
        src[0]
    }
    #[inline]
    fn store<R: Real>(value: &R, dst: &mut [R]) {
        dst[0] = *value;
    }
}

impl SignalValue for Matrix3<f64> {
    const DIM: usize = 9;
    const TYPE_NAME: &'static str = "Matrix3";
    #[inline]
    fn read(src: &[f64]) -> Self {
        Matrix3::from_column_slice(&src[..9])
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..9].copy_from_slice(self.as_slice());
    }
}

impl LaneValue for Matrix3<f64> {
    type Of<R: Real> = Matrix3<R>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> Matrix3<R> {
        Matrix3::from_column_slice(&src[..9])
    }
    #[inline]
    fn store<R: Real>(value: &Matrix3<R>, dst: &mut [R]) {
        dst[..9].copy_from_slice(value.as_slice());
    }
}

impl<const N: usize> SignalValue for [f64; N] {
    const DIM: usize = N;
    const TYPE_NAME: &'static str = "array";
    #[inline]
    fn read(src: &[f64]) -> Self {
        let mut out = [0.0; N];
        out.copy_from_slice(&src[..N]);
        out
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..N].copy_from_slice(self);
    }
}

impl<const N: usize> LaneValue for [f64; N] {
    type Of<R: Real> = [R; N];
    #[inline]
    fn load<R: Real>(src: &[R]) -> [R; N] {
        std::array::from_fn(|k| src[k])
    }
    #[inline]
    fn store<R: Real>(value: &[R; N], dst: &mut [R]) {
        dst[..N].copy_from_slice(value);
    }
}

/// Column vectors, `Vector3<f64>` among them.
impl<const N: usize> SignalValue for SVector<f64, N> {
    const DIM: usize = N;
    const TYPE_NAME: &'static str = "vector";
    #[inline]
    fn read(src: &[f64]) -> Self {
        SVector::<f64, N>::from_column_slice(&src[..N])
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        dst[..N].copy_from_slice(self.as_slice());
    }
}

impl<const N: usize> LaneValue for SVector<f64, N> {
    type Of<R: Real> = SVector<R, N>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> SVector<R, N> {
        SVector::<R, N>::from_column_slice(&src[..N])
    }
    #[inline]
    fn store<R: Real>(value: &SVector<R, N>, dst: &mut [R]) {
        dst[..N].copy_from_slice(value.as_slice());
    }
}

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

/// A read-only view of one sender's message, as one receiver may see it.
///
/// Along an edge whose sender was evaluated earlier in the current stage (`fresh`), every signal
/// is the sender's current one. Along any other edge, state-derived signals are current and
/// input-derived signals are the ones the sender published at the first stage of the previous
/// step (see [`crate::network`]).
///
/// Over a run of another scalar (`R`, four runs side by side), the view reads that scalar.
pub struct MessageView<'a, R = f64> {
    state: &'a [R],
    input: &'a [R],
    input_index: InputIndex<'a>,
    fresh: bool,
    sent: Option<f64>,
}

/// Where a view finds its input-derived signals.
#[derive(Clone, Copy)]
enum InputIndex<'a> {
    /// In a buffer of the whole layout, at their own offsets; the mask marks them.
    Mask(&'a [bool]),
    /// Packed ([`BusLayout::packed_input_derived`]).
    Packed(&'a [u32]),
}

impl<R> Clone for MessageView<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for MessageView<'_, R> {}

impl<'a, R: Real> MessageView<'a, R> {
    /// A view of a sender's current and delayed message buffers (each of the whole layout);
    /// `input_derived` marks the numbers of input-derived signals
    /// ([`BusLayout::input_derived_mask`]).
    pub fn new(current: &'a [R], delayed: &'a [R], input_derived: &'a [bool], fresh: bool) -> Self {
        MessageView {
            state: current,
            input: if fresh { current } else { delayed },
            input_index: InputIndex::Mask(input_derived),
            fresh,
            sent: None,
        }
    }

    /// A view whose state-derived signals are read from `state` (of the whole layout) and
    /// input-derived ones from `input`, packed by `index` (the sender's current ones if `fresh`,
    /// else its delayed ones).
    pub(crate) fn packed(state: &'a [R], input: &'a [R], index: &'a [u32], fresh: bool) -> Self {
        MessageView { state, input, input_index: InputIndex::Packed(index), fresh, sent: None }
    }

    /// The same view of a message that a link delivered as a packet sent at `t`.
    pub(crate) fn sent_at_time(self, t: f64) -> Self {
        MessageView { sent: Some(t), ..self }
    }

    /// The time the sender sent the message, when a link delivered it as a packet (its age is
    /// then t − sent, as `message_age` on the edge bus says), so that an estimator can predict
    /// the sender's state to the present from what it sent. `None` when the message arrives as
    /// it is sent (an ideal link; on an edge that closes a cycle its input-derived signals are
    /// one step old, [`is_fresh`](Self::is_fresh)), and at x(0), which is computed from the
    /// senders' initial messages before any packet is sent.
    pub fn sent_at(&self) -> Option<f64> {
        self.sent
    }

    /// Whether input-derived signals are the sender's current ones.
    pub fn is_fresh(&self) -> bool {
        self.fresh
    }

    /// Where the numbers at `offset` are: the buffer and the offset in it.
    #[inline]
    fn locate(&self, offset: usize) -> (&'a [R], usize) {
        match self.input_index {
            InputIndex::Mask(mask) => (if mask[offset] { self.input } else { self.state }, offset),
            InputIndex::Packed(index) => match index[offset] {
                NOT_PACKED => (self.state, offset),
                k => (self.input, k as usize),
            },
        }
    }

    /// A view of one message whose numbers are all in `message`, as the receiver sees them
    /// (`none` marks no number as input-derived: it is as long as the message, all false).
    pub(crate) fn resolved(message: &'a [R], none: &'a [bool], fresh: bool, sent: Option<f64>) -> Self {
        debug_assert!(none.len() >= message.len() && none.iter().all(|&m| !m));
        MessageView { state: message, input: message, input_index: InputIndex::Mask(none), fresh, sent }
    }

    /// The whole message as the receiver sees it, lane `k` of each number appended to `out`.
    pub(crate) fn resolve_lane(&self, k: usize, out: &mut Vec<f64>)
    where
        R: Lane,
    {
        out.extend((0..self.state.len()).map(|o| {
            let (buffer, at) = self.locate(o);
            buffer[at].lane(k)
        }));
    }

    /// Reads a signal of the sender's message over the run's scalar (parts written once over
    /// [`Real`]).
    #[inline]
    pub fn load<T: LaneValue>(&self, signal: Signal<T, MessageBus>) -> T::Of<R> {
        let (buffer, at) = self.locate(signal.offset as usize);
        T::load(&buffer[at..at + T::DIM])
    }

    /// Reads a run-time-length signal of the sender's message.
    #[inline]
    pub fn slice(&self, signal: SliceSignal<MessageBus>) -> &'a [R] {
        let (buffer, at) = self.locate(signal.offset as usize);
        &buffer[at..at + signal.dim as usize]
    }
}

impl MessageView<'_, f64> {
    /// Reads a signal of the sender's message.
    #[inline]
    pub fn get<T: SignalValue>(&self, signal: Signal<T, MessageBus>) -> T {
        let (buffer, at) = self.locate(signal.offset as usize);
        T::read(&buffer[at..at + T::DIM])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
