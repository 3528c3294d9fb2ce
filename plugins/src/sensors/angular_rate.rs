//! The gyro: ω_i in the body frame.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real};
use cohort::prelude::*;

use crate::signals;

/// Measures the agent's body angular velocity (noise-free).
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AngularRateSpec {}

/// The built sensor.
pub struct AngularRate {
    rate: Signal<Vector3<f64>, AgentBus>,
}

#[cohort::plugin("AngularRate", contract = ANGULAR_RATE_SIGNALS)]
impl SensorSpec for AngularRateSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(AngularRate { rate: ctx.write(signals::ANGULAR_RATE)? }))
    }
}

/// What an `AngularRate` sensor writes.
const ANGULAR_RATE_SIGNALS: &[SignalUse] =
    &[SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ANGULAR_RATE, "rad/s, body frame")];

impl<R: Real> Sensor<R> for AngularRate {
    fn measure(&self, _t: f64, body: &BodyState<R>, bus: &mut AgentBus<R>) {
        self.rate.store(bus, body.angular_velocity);
    }

    fn in_lanes(&self) -> Option<&dyn Sensor<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Sensor<Dual4>> {
        Some(self)
    }
}
