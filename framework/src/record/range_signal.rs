//! The edge signal that estimates each edge's range, which the summaries compare with the true
//! range |ξ_j − ξ_i|.

use crate::run::RunView;
use crate::signal::{Role, SignalEntry};

/// The edge signal that estimates the range, if some observer records one ([`Role::Range`]).
pub(super) fn range_entry<'a>(net: &RunView<'a>) -> Option<&'a SignalEntry> {
    net.model().layouts().edge.entries().iter().find(|e| matches!(e.record, Some((_, Role::Range))))
}
