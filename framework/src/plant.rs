//! Plants: the physical systems of the agents.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::body::BodyState;
use crate::build::{BuildContext, short_type_name};
use crate::bus::{AgentBus, MessageBus};
use crate::capability::{Capabilities, Provider};
use crate::error::BuildError;
use crate::lane::{Dual4, F64x4, Real};

/// The spec of a plant, as written in RON (`{"SpatialVehicle": (mass: 1.0, ...)}`).
#[typetag::serde]
pub trait PlantSpec: Debug + Send + Sync {
    /// Checks the spec and builds the plant, declaring the signals it reads and publishes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError>;
}

/// A plant: a continuous-time system ẋ = f(t, x, u) whose state x the engine owns.
///
/// The plant is stateless itself, as a Drake `LeafSystem`: it declares the size of its state
/// and computes from a slice of the network's state vector. Its inputs u are signals on the
/// agent bus that it declared at build (for a vehicle, thrust and torques written by the inner
/// loop).
///
/// In each evaluation of the network the engine calls, for every agent,
/// [`observe`](Plant::observe) first (its body, state-derived messages and self-measurements),
/// and [`derivative`](Plant::derivative) last, once the agent's control has been computed.
///
/// What the laws built around it may know of its model, the plant declares as capabilities
/// ([`provide`](Plant::provide), [`crate::capability`]); its type stays its own.
///
/// **The run's scalar.** `R` is the number the plant computes with ([`crate::lane`]): `f64` for
/// one run (`impl Plant for MyPlant` is `Plant<f64>`), [`F64x4`] for four runs side by side, a
/// dual number for derivatives. A plant written once over any [`Real`]
/// (`impl<R: Real> Plant<R> for MyPlant`) says so with [`in_lanes`](Plant::in_lanes); a plant
/// written for `f64` alone still runs in lanes, one lane at a time ([`crate::by_lane`]). The
/// methods that do not compute (the state's size and labels, x(0), the look, capabilities) are
/// the same for every `R`.
pub trait Plant<R: Real = f64>: Send + Sync + Provider {
    /// The dimension of x.
    fn state_dim(&self) -> usize;

    /// The names of the state's numbers, for errors and dumps (`x`, `y`, `z`, `phi`, ...).
    fn state_labels(&self) -> Vec<String> {
        (0..self.state_dim()).map(|k| format!("x[{k}]")).collect()
    }

    /// Writes x(0) from the agent's initial condition in the spec.
    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError>;

    /// The ground truth at state x (pose and velocities), for sensors and recorders.
    fn body(&self, x: &[R]) -> BodyState<R>;

    /// Publishes the message signals that depend on the state only (for instance the velocity):
    /// they are available to every receiver, whatever the evaluation order.
    fn publish_state(&self, _x: &[R], _body: &BodyState<R>, _message: &mut MessageBus<R>) {}

    /// How the plant looks in a 3D view (by default a small sphere).
    fn visual(&self) -> crate::visual::Visual {
        crate::visual::Visual::default()
    }

    /// Writes on the agent bus what the agent knows exactly of its own state (for a plant that
    /// is its own measurement, such as an integrator chain); available to every part, like a
    /// sensor's measurement. By default nothing.
    fn measure_state(&self, _x: &[R], _agent_bus: &mut AgentBus<R>) {}

    /// The first half of an evaluation in one call: the body (written into `body`, the engine's
    /// own buffer, so that it is not copied on the way), the state-derived message and the
    /// agent's exact knowledge of its own state, in that order. By default it calls
    /// [`body`](Plant::body), [`publish_state`](Plant::publish_state) and
    /// [`measure_state`](Plant::measure_state); a plant overrides it to share work among the
    /// three (a vehicle computes the sines and cosines of its attitude once, for instance, and
    /// may keep them on the agent bus for its [`derivative`](Plant::derivative)).
    fn observe(&self, x: &[R], message: &mut MessageBus<R>, agent_bus: &mut AgentBus<R>, body: &mut BodyState<R>) {
        *body = self.body(x);
        self.publish_state(x, body, message);
        self.measure_state(x, agent_bus);
    }

    /// Computes dx = f(t, x, u) with u read from the agent bus, and publishes the message signals
    /// that depend on the inputs (for instance the acceleration). In an evaluation it is called
    /// after [`observe`](Plant::observe) at the same x, so what that wrote on the agent bus is
    /// there.
    fn derivative(&self, t: f64, x: &[R], agent_bus: &AgentBus<R>, dx: &mut [R], message: &mut MessageBus<R>);

    /// Gives the capabilities the plant provides to the parts built after it (a vehicle's mass,
    /// inertia and thrust axis), which they ask for with
    /// [`BuildContext::capability`](crate::build::BuildContext::capability). By default none.
    fn provide(&self, _capabilities: &mut Capabilities) {}

    /// The plant over four runs side by side, when it is written over any [`Real`]: such a
    /// plant returns `Some(self)`. By default `None`, and a run in lanes calls the `f64` plant
    /// once per lane ([`crate::by_lane::ByLane`]).
    fn in_lanes(&self) -> Option<&dyn Plant<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn Plant<Dual4>> {
        None
    }
}

/// Every plant is a [`Provider`] of what [`Plant::provide`] gives, named by its type.
impl<P: Plant> Provider for P {
    fn capabilities(&self) -> Capabilities {
        let mut capabilities = Capabilities::new(short_type_name::<P>());
        self.provide(&mut capabilities);
        capabilities
    }
}

/// The initial condition of an agent, as a rigid body: plants read what applies to them.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct InitialCondition {
    /// Position in the inertial frame, m.
    pub position: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub euler: [f64; 3],
    /// Velocity in the inertial frame, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity in the body frame, rad/s.
    pub angular_velocity: [f64; 3],
    /// The plant's whole initial state, for plants whose state is not a rigid body's (an
    /// integrator chain: x, ẋ, …); empty for the others.
    pub state: Vec<f64>,
}

impl InitialCondition {
    /// The first number that is NaN or infinite, as (field, index, value).
    pub fn first_non_finite(&self) -> Option<(&'static str, usize, f64)> {
        let fields: [(&'static str, &[f64]); 5] = [
            ("position", &self.position),
            ("euler", &self.euler),
            ("velocity", &self.velocity),
            ("angular_velocity", &self.angular_velocity),
            ("state", &self.state),
        ];
        fields.into_iter().find_map(|(name, v)| v.iter().position(|x| !x.is_finite()).map(|k| (name, k, v[k])))
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.first_non_finite().is_none()
    }
}
