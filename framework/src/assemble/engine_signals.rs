//! The signals the engine itself writes on the edge bus: each edge's formation offset and its
//! derivatives, and, with imperfect links, each linked edge's message age and loss flag.

use super::report::Reporter;
use crate::build::{FORMATION_OFFSET, FORMATION_OFFSET_DERIVATIVES, MESSAGE_AGE, PACKET_LOST, UPDATE_MARK};
use crate::error::SpecError;
use crate::formation::{Formation, MAX_OFFSET_ORDER};
use crate::link::LinkSpec;
use crate::model::{AgentKind, FormationSignals, UpdateMarks};
use crate::signal::{Bus, Role, SignalLayouts, SliceSignal};

/// `formation_offset` (the offset's dim numbers) and `formation_offset_derivatives` (the offset
/// and its derivatives up to [`MAX_OFFSET_ORDER`]), if the spec has a formation.
pub(super) fn declare_formation(
    formation: Option<&dyn Formation>,
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<Option<FormationSignals>, SpecError> {
    let Some(f) = formation else { return Ok(None) };
    let mut declare = |name: &str, dim: usize| {
        layouts
            .edge
            .declare(Bus::Edge, name, dim, "slice", None)
            .map(|e| SliceSignal::new(e.offset, dim))
            .map_err(|m| report.invalid("formation", m, &[], "formation"))
    };
    let offset = declare(FORMATION_OFFSET, f.dim())?;
    let derivatives = declare(FORMATION_OFFSET_DERIVATIVES, f.dim() * (MAX_OFFSET_ORDER + 1))?;
    Ok(Some((offset, derivatives)))
}

/// The offsets of `message_age` and `packet_lost` on the edge bus, recorded as traces, if some
/// link is not ideal.
pub(super) fn declare_link_signals(
    link: &LinkSpec,
    edge_links: &[((usize, usize), LinkSpec)],
    layouts: &mut SignalLayouts,
    report: &Reporter<'_>,
) -> Result<Option<(usize, usize)>, SpecError> {
    if link.is_ideal() && edge_links.iter().all(|(_, l)| l.is_ideal()) {
        return Ok(None);
    }
    let mut declare = |name: &str| {
        let offset = layouts
            .edge
            .declare(Bus::Edge, name, 1, "f64", None)
            .map_err(|m| report.invalid("topology.link", m, &[], "link"))?
            .offset;
        layouts
            .edge
            .set_record(name, vec![name.to_string()], Role::Trace)
            .map_err(|m| report.invalid("topology.link", m, &[], "link"))?;
        Ok::<usize, SpecError>(offset)
    };
    Ok(Some((declare(MESSAGE_AGE)?, declare(PACKET_LOST)?)))
}

/// [`UPDATE_MARK`] on the agent bus if some agent observer takes discrete updates, and on the
/// edge bus if some edge observer does.
pub(super) fn declare_update_marks(kinds: &[AgentKind], layouts: &mut SignalLayouts) -> UpdateMarks {
    let agent = kinds.iter().any(|k| k.agent_observer.as_ref().is_some_and(|o| o.takes_updates()));
    let edge = kinds
        .iter()
        .any(|k| [&k.edge_observer, &k.reference_observer].into_iter().flatten().any(|o| o.takes_updates()));
    let mut declare = |bus: Bus| {
        let layout = if bus == Bus::Agent { &mut layouts.agent } else { &mut layouts.edge };
        layout.declare(bus, UPDATE_MARK, 2, "array", None).expect("a name no part may declare").offset
    };
    UpdateMarks { agent: agent.then(|| declare(Bus::Agent)), edge: edge.then(|| declare(Bus::Edge)) }
}
