//! On-board sensors: the agent's own attitude, angular rate and body velocity, and, on edges,
//! the bearing of a neighbour or the exact relative position of a reference; all noise-free,
//! `Noisy`, which samples any of them on a clock and adds noise, and `External`, an input that
//! another program sets while the run is stopped.

mod angular_rate;
mod attitude;
mod bearing;
mod body_velocity;
mod external;
mod frame_pipeline;
mod noise;
mod noisy;
mod relative_position;

pub use angular_rate::{AngularRate, AngularRateSpec};
pub use attitude::{Attitude, AttitudeSpec};
pub use bearing::{Bearing, BearingSpec};
pub use body_velocity::{BodyVelocity, BodyVelocitySpec};
pub use external::{External, ExternalSpec};
pub use noise::{Components, NoiseModel};
pub use noisy::{Noisy, NoisyEdge, NoisyEdgeSpec, NoisySpec, SignalNoise};
pub use relative_position::{RelativePosition, RelativePositionSpec};
