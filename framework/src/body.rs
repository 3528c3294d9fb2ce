//! The ground truth of one node: where it is, how it is turned and how it moves.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use crate::lane::Real;

/// The true pose and velocities of a node, computed by its plant (or reference) from its state.
///
/// Sensors measure from it, recorders draw it; control laws never read it directly.
///
/// Over the run's scalar `R` ([`Real`]), `f64` unless said: a `BodyState<F64x4>` is one node in
/// four runs side by side ([`crate::lane`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState<R = f64> {
    /// Position in the inertial frame, m.
    pub position: Vector3<R>,
    /// Rotation from the body frame to the inertial frame.
    pub rotation: Matrix3<R>,
    /// Roll, pitch and yaw (rad) as the node carries them: yaw is not wrapped, so a vehicle
    /// that keeps turning shows its yaw growing.
    pub euler: Vector3<R>,
    /// Velocity in the inertial frame, m/s.
    pub velocity: Vector3<R>,
    /// Angular velocity in the body frame, rad/s.
    pub angular_velocity: Vector3<R>,
}

impl<R: Real> Default for BodyState<R> {
    fn default() -> Self {
        BodyState {
            position: Vector3::zeros(),
            rotation: Matrix3::identity(),
            euler: Vector3::zeros(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

impl<R: Real> BodyState<R> {
    /// The `f64` body in every lane (with no derivative, for a dual number).
    pub fn splat(body: &BodyState) -> Self {
        BodyState {
            position: body.position.map(R::splat),
            rotation: body.rotation.map(R::splat),
            euler: body.euler.map(R::splat),
            velocity: body.velocity.map(R::splat),
            angular_velocity: body.angular_velocity.map(R::splat),
        }
    }
    /// The velocity in the body frame.
    pub fn body_velocity(&self) -> Vector3<R> {
        self.rotation.transpose() * self.velocity
    }
    /// Lane `k` of the body (its value, for a dual number).
    pub fn lane(&self, k: usize) -> BodyState {
        BodyState {
            position: self.position.map(|v| v.lane(k)),
            rotation: self.rotation.map(|v| v.lane(k)),
            euler: self.euler.map(|v| v.lane(k)),
            velocity: self.velocity.map(|v| v.lane(k)),
            angular_velocity: self.angular_velocity.map(|v| v.lane(k)),
        }
    }
}

impl BodyState {
    /// The attitude as a unit quaternion (for drawing).
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation))
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.rotation.iter().all(|v| v.is_finite())
            && self.euler.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.angular_velocity.iter().all(|v| v.is_finite())
    }
}
