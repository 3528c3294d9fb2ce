//! Leader references.

mod circle;
mod constant;
mod figure_eight;
mod helix;
#[cfg(test)]
mod probe;
mod spline;
mod waypoints;

pub use circle::{Circle, CircleSpec};
pub use constant::{Constant, ConstantSpec};
pub use figure_eight::{FigureEight, FigureEightSpec};
pub use helix::{Helix, HelixSpec};
pub use waypoints::{WaypointPath, Waypoints, WaypointsSpec};

use nalgebra::{Matrix3, Vector3};

use cohort::prelude::*;

use crate::signals;
use crate::vehicle::euler::EulerTrig;

/// The highest derivative of its position a reference gives (on `position_derivatives`).
pub const MAX_ORDER: usize = 6;

/// ξ_r(t) and its time derivatives, order 0 to [`MAX_ORDER`].
pub type Derivatives = [Vector3<f64>; MAX_ORDER + 1];

/// What every reference publishes (a function of time, never stale): its position derivatives
/// for integrator chains, and velocity, acceleration, jerk and a constant attitude for vehicles.
pub(crate) const REFERENCE_SIGNALS: &[SignalUse] = &[
    SignalUse::write_slice(Bus::Message, signals::POSITION_DERIVATIVES, "3 × 7", "m, m/s, …, m/s⁶, inertial"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::JERK, "m/s³, inertial"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER, "rad"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_RATE, "rad/s (zero)"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_ACCELERATION, "rad/s² (zero)"),
];

/// The signals a reference publishes as a virtual neighbour: its position derivatives (the
/// first three by name for the vehicles' laws, all of them for integrator chains) and an
/// attitude with zero rates.
pub(crate) struct ReferenceSignals {
    /// The constant attitude, and its rotation (computed once, not at every evaluation).
    attitude: (Vector3<f64>, Matrix3<f64>),
    derivatives: SliceSignal<MessageBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    jerk: Signal<Vector3<f64>, MessageBus>,
    euler: Signal<Vector3<f64>, MessageBus>,
    euler_rate: Signal<Vector3<f64>, MessageBus>,
    euler_acceleration: Signal<Vector3<f64>, MessageBus>,
}

impl ReferenceSignals {
    /// The signals of a reference whose attitude is the constant `euler`.
    pub(crate) fn declare(ctx: &mut BuildContext<'_>, euler: [f64; 3]) -> Result<Self, BuildError> {
        let euler = Vector3::from(euler);
        Ok(ReferenceSignals {
            attitude: (euler, EulerTrig::new(&euler).rotation()),
            derivatives: ctx.slice::<MessageBus>(signals::POSITION_DERIVATIVES, 3 * (MAX_ORDER + 1), Access::Write)?,
            velocity: ctx.publish(signals::VELOCITY)?,
            acceleration: ctx.publish(signals::ACCELERATION)?,
            jerk: ctx.publish(signals::JERK)?,
            euler: ctx.publish(signals::EULER)?,
            euler_rate: ctx.publish(signals::EULER_RATE)?,
            euler_acceleration: ctx.publish(signals::EULER_ACCELERATION)?,
        })
    }

    /// Publishes ξ_r and its derivatives with a constant attitude, and returns the reference's
    /// body.
    pub(crate) fn publish(&self, message: &mut MessageBus, d: &Derivatives) -> BodyState {
        let (euler, rotation) = self.attitude;
        let out = self.derivatives.get_mut(message);
        for (k, v) in d.iter().enumerate() {
            out[3 * k..3 * k + 3].copy_from_slice(v.as_slice());
        }
        let (position, velocity, acceleration, jerk) = (d[0], d[1], d[2], d[3]);
        self.velocity.set(message, velocity);
        self.acceleration.set(message, acceleration);
        self.jerk.set(message, jerk);
        self.euler.set(message, euler);
        self.euler_rate.set(message, Vector3::zeros());
        self.euler_acceleration.set(message, Vector3::zeros());
        BodyState { position, rotation, euler, velocity, angular_velocity: Vector3::zeros() }
    }
}
