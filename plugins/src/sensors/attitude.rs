//! The attitude sensor: η_i and R(η_i), as an attitude and heading reference system gives them.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::signals;

/// Measures the agent's Euler angles and rotation matrix (noise-free).
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename = "Attitude", deny_unknown_fields)]
pub struct AttitudeSpec {}

/// The built sensor.
pub struct Attitude {
    euler: Signal<Vector3<f64>>,
    rotation: Signal<Matrix3<f64>>,
}

#[typetag::serde(name = "Attitude")]
impl SensorSpec for AttitudeSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        Ok(Box::new(Attitude { euler: ctx.write(signals::ATTITUDE_EULER)?, rotation: ctx.write(signals::ROTATION)? }))
    }
}

cohort::register_plugin!(Sensor, "Attitude", AttitudeSpec);

impl Sensor for Attitude {
    fn measure(&self, _t: f64, body: &BodyState, bus: &mut [f64]) {
        self.euler.set(bus, body.euler);
        self.rotation.set(bus, body.rotation);
    }
}
