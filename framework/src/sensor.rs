//! Sensors: measurements made on board from the true world.

use std::fmt::Debug;

use crate::body::BodyState;
use crate::build::BuildContext;
use crate::bus::{AgentBus, EdgeBus};
use crate::error::BuildError;
use crate::lane::{Dual4, F64x4, Real};

/// The spec of an on-board sensor (`{"Attitude": ()}`).
#[typetag::serde]
pub trait SensorSpec: Debug + Send + Sync {
    /// Checks the spec and builds the sensor, declaring the agent-bus signals it writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError>;
}

/// When a sensor measures, and for whom. `K` holds a key per lane: `u64` for one run, `[u64; 4]`
/// for four runs side by side ([`Real::Keys`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasureContext<K = u64> {
    /// Simulated time, s.
    pub t: f64,
    /// Whether the state measured is one the run accepts: the first stage of an RK4 step, x(0),
    /// or the state at a switch. A sampled sensor takes its samples only then and holds them
    /// through the other stages, so that the integrator sees a piecewise-smooth signal and no
    /// draw depends on a stage.
    pub accepted: bool,
    /// The key of the agent that measures ([`RunSeed::node_key`](crate::random::RunSeed::node_key)),
    /// for the draws of a noisy sensor.
    pub own: K,
    /// For an edge sensor, the key of the node measured; 0 for an on-board sensor.
    pub other: K,
}

/// A sensor that measures its own agent: y = h(t, body), written on the agent bus.
///
/// An ideal sensor implements [`measure`](Sensor::measure). A sensor that samples on a clock or
/// draws noise implements [`measure_in`](Sensor::measure_in), which knows the agent and whether
/// the state is an accepted one, and [`sample_period`](Sensor::sample_period), so that the run
/// lands on its sampling times; between samples it leaves its outputs on the bus as they are
/// (the engine never clears a bus).
///
/// Over the run's scalar `R` as a [`Plant`](crate::plant::Plant) is: a sensor written once over
/// any [`Real`] returns itself from [`in_lanes`](Sensor::in_lanes).
pub trait Sensor<R: Real = f64>: Send + Sync {
    /// Measures the agent's true body state.
    fn measure(&self, t: f64, body: &BodyState<R>, agent_bus: &mut AgentBus<R>);

    /// Measures in a context (the engine calls this; by default it is `measure`).
    #[inline]
    fn measure_in(&self, at: &MeasureContext<R::Keys>, body: &BodyState<R>, agent_bus: &mut AgentBus<R>) {
        self.measure(at.t, body, agent_bus);
    }

    /// The period of the sensor's samples, s, when it samples on a clock.
    fn sample_period(&self) -> Option<f64> {
        None
    }

    /// The sensor over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes measures lane by lane.
    fn in_lanes(&self) -> Option<&dyn Sensor<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn Sensor<Dual4>> {
        None
    }
}

/// The spec of a sensor on an edge i←j (`{"Bearing": ()}`).
#[typetag::serde]
pub trait EdgeSensorSpec: Debug + Send + Sync {
    /// Checks the spec and builds the sensor, declaring the edge-bus signals it writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError>;
}

/// A sensor on board agent i that measures node j: y_ij = h(t, body_i, body_j), written on the
/// bus of the edge i←j (for instance the bearing σ_ij of j in i's body frame).
///
/// As for [`Sensor`], a sampled or noisy edge sensor implements
/// [`measure_in`](EdgeSensor::measure_in) and [`sample_period`](EdgeSensor::sample_period).
pub trait EdgeSensor<R: Real = f64>: Send + Sync {
    /// Measures node `other` from agent `own`.
    fn measure(&self, t: f64, own: &BodyState<R>, other: &BodyState<R>, edge_bus: &mut EdgeBus<R>);

    /// Measures in a context (the engine calls this; by default it is `measure`).
    #[inline]
    fn measure_in(
        &self,
        at: &MeasureContext<R::Keys>,
        own: &BodyState<R>,
        other: &BodyState<R>,
        edge_bus: &mut EdgeBus<R>,
    ) {
        self.measure(at.t, own, other, edge_bus);
    }

    /// The period of the sensor's samples, s, when it samples on a clock.
    fn sample_period(&self) -> Option<f64> {
        None
    }

    /// The sensor over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes measures lane by lane.
    fn in_lanes(&self) -> Option<&dyn EdgeSensor<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn EdgeSensor<Dual4>> {
        None
    }
}
