//! The message buffers of a network as one receiver sees them during its evaluation.

use crate::signal::MessageView;

/// An edge of the current graph into one agent, resolved when the network is assembled.
#[derive(Clone, Copy, Debug)]
pub struct ActiveEdge {
    /// The edge's index in the network (its bus and observer state).
    pub edge: u32,
    /// The sending node (an agent, or a reference after the agents).
    pub sender: u32,
    /// The weight a_ij.
    pub weight: f64,
    /// Whether the sender is evaluated before the receiver in the current order.
    pub fresh: bool,
    /// Whether the sender is a reference.
    pub reference: bool,
}

/// Every node's message but the receiver's own (which it is writing), and the delayed copies.
#[derive(Clone, Copy)]
pub struct Mailbox<'a> {
    before: &'a [f64],
    after: &'a [f64],
    receiver: usize,
    delayed: &'a [f64],
    input_derived: &'a [bool],
    stride: usize,
}

impl<'a> Mailbox<'a> {
    /// `before` holds nodes `0..receiver`, `after` nodes `receiver+1..`.
    pub(crate) fn new(
        before: &'a [f64],
        after: &'a [f64],
        receiver: usize,
        delayed: &'a [f64],
        input_derived: &'a [bool],
        stride: usize,
    ) -> Self {
        Mailbox { before, after, receiver, delayed, input_derived, stride }
    }

    /// The receiving agent.
    pub fn receiver(&self) -> usize {
        self.receiver
    }

    /// The message of node `sender` as the receiver sees it.
    #[inline]
    pub fn view(&self, sender: usize, fresh: bool) -> MessageView<'a> {
        let s = self.stride;
        let current = if sender < self.receiver {
            &self.before[sender * s..(sender + 1) * s]
        } else {
            debug_assert!(sender != self.receiver, "an agent does not receive from itself");
            let k = sender - self.receiver - 1;
            &self.after[k * s..(k + 1) * s]
        };
        MessageView::new(current, &self.delayed[sender * s..(sender + 1) * s], self.input_derived, fresh)
    }
}
