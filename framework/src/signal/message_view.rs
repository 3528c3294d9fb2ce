//! What a receiver sees of one sender's message: state-derived signals current, input-derived
//! ones current along a fresh edge and the previous step's along any other.

use super::value::LaneValue;
use super::{NOT_PACKED, Signal, SignalValue, SliceSignal};
use crate::bus::MessageBus;
use crate::lane::{Lane, Real};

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
    /// Packed ([`BusLayout::packed_input_derived`](super::BusLayout::packed_input_derived)).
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
    /// ([`BusLayout::input_derived_mask`](super::BusLayout::input_derived_mask)).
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
