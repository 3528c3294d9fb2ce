//! The messages of a network as one receiver sees them during its evaluation.

use super::links::{LinkView, NOT_LINKED};
use super::shared::SharedRead;
use crate::signal::MessageView;

/// Every node's message, as one receiver may read it: state-derived signals are current;
/// input-derived ones are current along a fresh edge (the sender is done) and the previous
/// step's along any other.
#[derive(Clone, Copy)]
pub struct Mailbox<'a> {
    state: &'a [f64],
    input: SharedRead<'a, f64>,
    delayed: &'a [f64],
    input_index: &'a [u32],
    stride: usize,
    input_stride: usize,
    receiver: usize,
    links: Option<&'a LinkView<'a>>,
}

impl<'a> Mailbox<'a> {
    /// `state` holds every node's message, `stride` numbers each; `input` and `delayed` hold
    /// their input-derived signals packed by `input_index`
    /// ([`BusLayout::packed_input_derived`](crate::signal::BusLayout::packed_input_derived)),
    /// `input_stride` numbers each. While a view of a fresh sender lives, that sender's part of
    /// `input` must not be written: the engine hands out a receiver's mailbox only once its
    /// fresh senders are done. With `links`, an edge that a link serves delivers the message it
    /// holds instead.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        state: &'a [f64],
        input: SharedRead<'a, f64>,
        delayed: &'a [f64],
        input_index: &'a [u32],
        stride: usize,
        input_stride: usize,
        receiver: usize,
        links: Option<&'a LinkView<'a>>,
    ) -> Self {
        Mailbox { state, input, delayed, input_index, stride, input_stride, receiver, links }
    }

    /// The message of node `sender` as the receiver sees it along network edge `edge`: what
    /// the edge's link holds when a link serves it, and otherwise [`view`](Mailbox::view).
    #[inline(always)]
    pub fn view_edge(&self, edge: usize, sender: usize, fresh: bool) -> MessageView<'a> {
        if let Some(links) = self.links {
            let r = links.row[edge];
            if r != NOT_LINKED {
                let (state, input) = links.held(r as usize);
                return MessageView::packed(state, input, self.input_index, true);
            }
        }
        self.view(sender, fresh)
    }

    /// The message of node `sender` as the receiver sees it.
    #[inline]
    pub fn view(&self, sender: usize, fresh: bool) -> MessageView<'a> {
        debug_assert!(sender != self.receiver, "an agent does not receive from itself");
        let r = sender * self.input_stride..(sender + 1) * self.input_stride;
        let input = if fresh {
            // SAFETY: a fresh sender has finished its evaluation, and no thread writes its
            // input-derived message until the next evaluation (see `Mailbox::new`).
            unsafe { self.input.part(r) }
        } else {
            &self.delayed[r]
        };
        let state = &self.state[sender * self.stride..(sender + 1) * self.stride];
        MessageView::packed(state, input, self.input_index, fresh)
    }
}
