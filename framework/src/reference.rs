//! References: trajectories that a leader follows, acting as a virtual neighbour.

use std::fmt::Debug;

use crate::body::BodyState;
use crate::build::BuildContext;
use crate::bus::MessageBus;
use crate::error::BuildError;

/// The spec of a reference (`{"Circle": (center: (0, 0, 10), radius: 1.0, ...)}`).
#[typetag::serde]
pub trait ReferenceSpec: Debug + Send + Sync {
    /// Checks the spec and builds the reference, declaring the message signals it publishes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError>;
}

/// A reference r(t): a node without state whose message and body are functions of time. An
/// agent that follows it receives from it like from a neighbour, with weight 1.
pub trait Reference: Send + Sync {
    /// Writes the message at time t and returns the reference's body (its pose and velocity).
    fn evaluate(&self, t: f64, message: &mut MessageBus) -> BodyState;
}
