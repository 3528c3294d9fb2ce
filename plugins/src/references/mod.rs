//! Leader references.

mod circle;
mod constant;

pub use circle::{Circle, CircleSpec};
pub use constant::{Constant, ConstantSpec};

use nalgebra::Vector3;

use cohort::prelude::*;

use crate::signals;
use crate::vehicle::euler::EulerTrig;

/// The signals a reference publishes as a virtual neighbour: position derivatives and an
/// attitude with zero rates.
pub(crate) struct ReferenceSignals {
    velocity: Signal<Vector3<f64>>,
    acceleration: Signal<Vector3<f64>>,
    jerk: Signal<Vector3<f64>>,
    euler: Signal<Vector3<f64>>,
    euler_rate: Signal<Vector3<f64>>,
    euler_acceleration: Signal<Vector3<f64>>,
}

impl ReferenceSignals {
    pub(crate) fn declare(ctx: &mut BuildContext<'_>) -> Result<Self, BuildError> {
        Ok(ReferenceSignals {
            velocity: ctx.publish(signals::VELOCITY)?,
            acceleration: ctx.publish(signals::ACCELERATION)?,
            jerk: ctx.publish(signals::JERK)?,
            euler: ctx.publish(signals::EULER)?,
            euler_rate: ctx.publish(signals::EULER_RATE)?,
            euler_acceleration: ctx.publish(signals::EULER_ACCELERATION)?,
        })
    }

    /// Publishes ξ_r and its first three derivatives with a constant attitude, and returns the
    /// reference's body.
    pub(crate) fn publish(
        &self,
        message: &mut [f64],
        position: Vector3<f64>,
        derivatives: [Vector3<f64>; 3],
        euler: Vector3<f64>,
    ) -> BodyState {
        let [velocity, acceleration, jerk] = derivatives;
        self.velocity.set(message, velocity);
        self.acceleration.set(message, acceleration);
        self.jerk.set(message, jerk);
        self.euler.set(message, euler);
        self.euler_rate.set(message, Vector3::zeros());
        self.euler_acceleration.set(message, Vector3::zeros());
        BodyState {
            position,
            rotation: EulerTrig::new(&euler).rotation(),
            euler,
            velocity,
            angular_velocity: Vector3::zeros(),
        }
    }
}
