//! Noise-free on-board sensors: the agent's own attitude, angular rate and body velocity, and,
//! on edges, the bearing of a neighbour or the exact relative position of a reference.

mod angular_rate;
mod attitude;
mod bearing;
mod body_velocity;
mod relative_position;

pub use angular_rate::{AngularRate, AngularRateSpec};
pub use attitude::{Attitude, AttitudeSpec};
pub use bearing::{Bearing, BearingSpec};
pub use body_velocity::{BodyVelocity, BodyVelocitySpec};
pub use relative_position::{RelativePosition, RelativePositionSpec};
