//! Inner loops: the attitude cascade of Section 4.

mod attitude_cascade;
pub mod attitude_resolution;
pub mod attitude_tracking;

pub use attitude_cascade::{AttitudeCascade, AttitudeCascadeSpec, DesiredRate};
