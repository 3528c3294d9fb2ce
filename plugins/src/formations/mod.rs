//! Formation shapes: given per agent, generated, or moving.

mod offsets;
pub mod shapes;
mod time_varying;

pub use offsets::OffsetsSpec;
pub use shapes::{GridSpec, LineSpec, PyramidSpec, RingSpec};
pub use time_varying::{BreathingSpec, RotatingSpec};
