//! The exact relative position ζ_ij = R(η_i)ᵀ (ξ_j − ξ_i) of (11), in i's body frame: what the
//! paper's leader knows of its reference ("relative position known exactly, no observer").
//!
//! When a later part needs it, also dζ_ij/dt = −ω_i × ζ_ij + R(η_i)ᵀ (ξ̇_j − ξ̇_i).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real};
use cohort::prelude::*;

use crate::signals;

/// Measures the exact relative position of the other node.
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RelativePositionSpec {}

/// The built sensor.
pub struct RelativePosition {
    position: Signal<Vector3<f64>, EdgeBus>,
    rate: Option<Signal<Vector3<f64>, EdgeBus>>,
}

#[cohort::plugin("RelativePosition", contract = RELATIVE_POSITION_SIGNALS)]
impl EdgeSensorSpec for RelativePositionSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError> {
        let rate = if ctx.is_read(Bus::Edge, signals::RELATIVE_POSITION_RATE) {
            Some(ctx.write_edge(signals::RELATIVE_POSITION_RATE)?)
        } else {
            None
        };
        Ok(Box::new(RelativePosition { position: ctx.write_edge(signals::RELATIVE_POSITION)?, rate }))
    }
}

/// What a `RelativePosition` sensor writes on each edge.
const RELATIVE_POSITION_SIGNALS: &[SignalUse] = &[
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, receiver's body frame"),
    SignalUse::write::<nalgebra::Vector3<f64>>(
        Bus::Edge,
        signals::RELATIVE_POSITION_RATE,
        "m/s, receiver's body frame",
    )
    .when("if a later part reads it"),
];

impl<R: Real> EdgeSensor<R> for RelativePosition {
    fn measure(&self, _t: f64, own: &BodyState<R>, other: &BodyState<R>, bus: &mut EdgeBus<R>) {
        let rt = own.rotation.transpose();
        let zeta = rt * (other.position - own.position);
        self.position.store(bus, zeta);
        if let Some(rate) = self.rate {
            let zeta_dot: Vector3<R> = -own.angular_velocity.cross(&zeta) + rt * (other.velocity - own.velocity);
            rate.store(bus, zeta_dot);
        }
    }

    fn in_lanes(&self) -> Option<&dyn EdgeSensor<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn EdgeSensor<Dual4>> {
        Some(self)
    }
}
