//! The ground truth of one node: where it is, how it is turned and how it moves.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The true pose and velocities of a node, computed by its plant (or reference) from its state.
///
/// Sensors measure from it, recorders draw it; control laws never read it directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Position in the inertial frame, m.
    pub position: Vector3<f64>,
    /// Rotation from the body frame to the inertial frame.
    pub rotation: Matrix3<f64>,
    /// Roll, pitch and yaw (rad) as the node carries them: yaw is not wrapped, so a vehicle
    /// that keeps turning shows its yaw growing.
    pub euler: Vector3<f64>,
    /// Velocity in the inertial frame, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity in the body frame, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl Default for BodyState {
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

impl BodyState {
    /// The attitude as a unit quaternion (for drawing).
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.rotation))
    }

    /// The velocity in the body frame.
    pub fn body_velocity(&self) -> Vector3<f64> {
        self.rotation.transpose() * self.velocity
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
