//! The body-velocity sensor: ν_i = R(η_i)ᵀ ξ̇_i (a Doppler velocity log, or visual odometry).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real};
use cohort::prelude::*;

use crate::signals;

/// Measures the agent's velocity in its body frame (noise-free).
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BodyVelocitySpec {}

/// The built sensor.
pub struct BodyVelocity {
    velocity: Signal<Vector3<f64>, AgentBus>,
}

#[cohort::plugin("BodyVelocity", contract = BODY_VELOCITY_SIGNALS)]
impl SensorSpec for BodyVelocitySpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(BodyVelocity { velocity: ctx.write(signals::BODY_VELOCITY)? }))
    }
}

/// What a `BodyVelocity` sensor writes.
const BODY_VELOCITY_SIGNALS: &[SignalUse] =
    &[SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame")];

impl<R: Real> Sensor<R> for BodyVelocity {
    fn measure(&self, _t: f64, body: &BodyState<R>, bus: &mut AgentBus<R>) {
        R::wide(
            #[inline(always)]
            || self.velocity.store(bus, body.body_velocity()),
        );
    }

    fn in_lanes(&self) -> Option<&dyn Sensor<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Sensor<Dual4>> {
        Some(self)
    }
}
