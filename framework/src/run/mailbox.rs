//! The messages of a network as one receiver sees them during its evaluation.

use super::links::{LinkView, NOT_LINKED};
use super::shared::SharedRead;
use crate::lane::Real;
use crate::signal::MessageView;

/// Every node's message, as one receiver may read it: state-derived signals are current;
/// input-derived ones are current along a fresh edge (the sender is done) and the previous
/// step's along any other.
///
/// While a view of a fresh sender lives, that sender's part of `input` must not be written: the
/// engine makes a receiver's mailbox only once its fresh senders are done.
pub struct Mailbox<'a, R = f64> {
    /// Every node's message, `stride` numbers each.
    pub(crate) state: &'a [R],
    /// Every node's current input-derived signals, packed by `input_index`
    /// ([`BusLayout::packed_input_derived`](crate::signal::BusLayout::packed_input_derived)),
    /// `input_stride` numbers each.
    pub(crate) input: SharedRead<'a, R>,
    /// The same, as published at the first stage of the previous step.
    pub(crate) delayed: &'a [R],
    pub(crate) input_index: &'a [u32],
    pub(crate) stride: usize,
    pub(crate) input_stride: usize,
    /// The node whose mailbox this is.
    pub(crate) receiver: usize,
    /// With links, an edge that a link serves delivers the message it holds instead.
    pub(crate) links: Option<&'a LinkView<'a, R>>,
}

impl<R> Clone for Mailbox<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R> Copy for Mailbox<'_, R> {}

impl<'a, R: Real> Mailbox<'a, R> {
    /// The message of node `sender` as the receiver sees it along network edge `edge`: what
    /// the edge's link holds when a link serves it, and otherwise [`view`](Mailbox::view).
    #[inline(always)]
    pub fn view_edge(&self, edge: usize, sender: usize, fresh: bool) -> MessageView<'a, R> {
        if let Some(links) = self.links {
            let r = links.row[edge];
            if r != NOT_LINKED {
                let (state, input) = links.held(r as usize);
                return MessageView::packed(state, input, self.input_index, true)
                    .sent_at_time(links.held_time[r as usize]);
            }
        }
        self.view(sender, fresh)
    }

    /// The message of node `sender` as the receiver sees it.
    #[inline]
    pub fn view(&self, sender: usize, fresh: bool) -> MessageView<'a, R> {
        debug_assert!(sender != self.receiver, "an agent does not receive from itself");
        let r = sender * self.input_stride..(sender + 1) * self.input_stride;
        let input = if fresh {
            // SAFETY: a fresh sender has finished its evaluation, and no thread writes its
            // input-derived message until the next evaluation (see `Mailbox`).
            unsafe { self.input.part(r) }
        } else {
            &self.delayed[r]
        };
        let state = &self.state[sender * self.stride..(sender + 1) * self.stride];
        MessageView::packed(state, input, self.input_index, fresh)
    }
}
