//! Sensors: measurements made on board from the true world.

use std::fmt::Debug;

use crate::body::BodyState;
use crate::build::BuildContext;
use crate::error::BuildError;

/// The spec of an on-board sensor (`{"Attitude": ()}`).
#[typetag::serde]
pub trait SensorSpec: Debug + Send + Sync {
    /// Checks the spec and builds the sensor, declaring the agent-bus signals it writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError>;
}

/// A sensor that measures its own agent: y = h(t, body), written on the agent bus.
pub trait Sensor: Send + Sync {
    /// Measures the agent's true body state.
    fn measure(&self, t: f64, body: &BodyState, agent_bus: &mut [f64]);
}

/// The spec of a sensor on an edge i←j (`{"Bearing": ()}`).
#[typetag::serde]
pub trait EdgeSensorSpec: Debug + Send + Sync {
    /// Checks the spec and builds the sensor, declaring the edge-bus signals it writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError>;
}

/// A sensor on board agent i that measures node j: y_ij = h(t, body_i, body_j), written on the
/// bus of the edge i←j (for instance the bearing σ_ij of j in i's body frame).
pub trait EdgeSensor: Send + Sync {
    /// Measures node `other` from agent `own`.
    fn measure(&self, t: f64, own: &BodyState, other: &BodyState, edge_bus: &mut [f64]);
}
