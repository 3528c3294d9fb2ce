//! Inner loops: the attitude cascade of Section 4, and actuator limits between an inner loop and
//! the plant.

mod actuator_limits;
mod attitude_cascade;
pub mod attitude_resolution;
pub mod attitude_tracking;
mod demand_check;

pub use actuator_limits::{ActuatorLimits, ActuatorLimitsSpec, DEFAULT_RATE_TIME_CONSTANT, Thrust};
pub use attitude_cascade::{AttitudeCascade, AttitudeCascadeSpec, DesiredRate};
