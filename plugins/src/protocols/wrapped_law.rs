//! Building the formation law a protocol wraps (`PreExcitation`, `CommandOffset`): the law is
//! built inside the wrapper, whose spec names it in `protocol`, and the wrapper takes over the
//! virtual acceleration the law writes.

use nalgebra::Vector3;

use cohort::prelude::*;

use crate::signals;

/// Builds `protocol` inside the wrapper being built (its field errors placed under
/// `protocol.`) and hands the wrapper the law's `virtual_acceleration` to rewrite; a law that
/// does not write it is an error on `protocol`.
pub(crate) fn build_wrapped_law(
    ctx: &mut BuildContext<'_>,
    protocol: &dyn ProtocolSpec,
) -> Result<(Box<dyn Protocol>, Signal<Vector3<f64>, AgentBus>), BuildError> {
    let law = ctx.build_wrapped(protocol.typetag_name(), |ctx| protocol.build(ctx)).map_err(|e| match e {
        BuildError::Field { field, message } => BuildError::Field { field: format!("protocol.{field}"), message },
        other => other,
    })?;
    let virtual_acceleration = ctx.rewrite::<Vector3<f64>, AgentBus>(signals::VIRTUAL_ACCELERATION).map_err(|_| {
        BuildError::field(
            "protocol",
            format!(
                "must be a law that writes `{}` (a vehicle's position loop); `{}` does not",
                signals::VIRTUAL_ACCELERATION,
                protocol.typetag_name()
            ),
        )
    })?;
    Ok((law, virtual_acceleration))
}
