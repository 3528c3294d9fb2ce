//! A drag-damped point mass: a plant whose messages are those of the paper's vehicles, so that a
//! paper quadrotor can receive from it.
//!
//! State (p, v) in R³ × R³; input the force F (`point_mass_force`, N); dynamics
//!
//! ```text
//! ṗ = v,   m v̇ = F − m c v                                                     (P1)
//! ```
//!
//! with drag c ≥ 0 (1/s). `SlotineLiFormation` subscribes `velocity`, `acceleration`, `euler`,
//! `euler_rate` and `euler_acceleration`, and `RangeObserver` subscribes `velocity` (their
//! contracts, in `cohort list-plugins`): the point mass publishes all five, its velocity and
//! attitude from its state (`publish_state`, as the paper's vehicles do), its acceleration from
//! its input. Its attitude is constant: its body frame is the inertial frame, and its Euler
//! angles and their rates are zero.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;
use cohort::visual::Visual;
use cohort_plugins::signals::{ACCELERATION, EULER, EULER_ACCELERATION, EULER_RATE, VELOCITY};

use crate::signals::{OWN_VELOCITY, POINT_MASS_FORCE};

/// A point mass with linear drag, m v̇ = F − m c v, driven by a force F (`point_mass_force`). It
/// publishes what the paper's vehicles publish (`velocity`, `euler`, `euler_rate` from its state,
/// `acceleration`, `euler_acceleration` from its input; zero angles), so that the paper's
/// quadrotors can follow it, and writes its own velocity on the agent bus (`own_velocity`).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// m > 0, the mass, kg.
    pub mass: f64,
    /// c ≥ 0, the drag per unit mass, 1/s.
    #[serde(default)]
    pub drag: f64,
}

/// What a law needs of a point mass's model ([`cohort::capability`]): m and c of
/// m v̇ = F − m c v.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMassModel {
    /// m, kg.
    pub mass: f64,
    /// c, 1/s.
    pub drag: f64,
}

impl Capability for PointMassModel {
    const NAME: &'static str = "PointMassModel";
}

/// The built point mass.
pub struct PointMass {
    mass: f64,
    drag: f64,
    force: Signal<Vector3<f64>, AgentBus>,
    own_velocity: Signal<Vector3<f64>, AgentBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    euler: Signal<Vector3<f64>, MessageBus>,
    euler_rate: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    euler_acceleration: Signal<Vector3<f64>, MessageBus>,
}

#[cohort::plugin("PointMass", contract = POINT_MASS_SIGNALS)]
impl PlantSpec for PointMassSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        ensure_positive("mass", self.mass)?;
        ensure_non_negative("drag", self.drag)?;
        let force = ctx.read(POINT_MASS_FORCE)?;
        ctx.record(Bus::Agent, POINT_MASS_FORCE, &["force_x", "force_y", "force_z"], Role::Input)?;
        Ok(Box::new(PointMass {
            mass: self.mass,
            drag: self.drag,
            force,
            own_velocity: ctx.write(OWN_VELOCITY)?,
            velocity: ctx.publish_state(VELOCITY)?,
            euler: ctx.publish_state(EULER)?,
            euler_rate: ctx.publish_state(EULER_RATE)?,
            acceleration: ctx.publish(ACCELERATION)?,
            euler_acceleration: ctx.publish(EULER_ACCELERATION)?,
        }))
    }
}

/// What the point mass reads and writes (checked against `build` each time it is built).
const POINT_MASS_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Vector3<f64>>(Bus::Agent, POINT_MASS_FORCE, "N, inertial"),
    SignalUse::write::<Vector3<f64>>(Bus::Agent, OWN_VELOCITY, "m/s, inertial (exact, from its state)"),
    SignalUse::write::<Vector3<f64>>(Bus::Message, VELOCITY, "m/s, inertial").from_state(),
    SignalUse::write::<Vector3<f64>>(Bus::Message, EULER, "rad (zero)").from_state(),
    SignalUse::write::<Vector3<f64>>(Bus::Message, EULER_RATE, "rad/s (zero)").from_state(),
    SignalUse::write::<Vector3<f64>>(Bus::Message, ACCELERATION, "m/s², inertial"),
    SignalUse::write::<Vector3<f64>>(Bus::Message, EULER_ACCELERATION, "rad/s² (zero)"),
];

impl Plant for PointMass {
    fn provide(&self, capabilities: &mut Capabilities) {
        capabilities.provide(PointMassModel { mass: self.mass, drag: self.drag });
    }

    fn state_dim(&self) -> usize {
        6
    }

    fn state_labels(&self) -> Vec<String> {
        ["x", "y", "z", "vx", "vy", "vz"].map(String::from).to_vec()
    }

    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        if init.euler != [0.0; 3] || init.angular_velocity != [0.0; 3] {
            return Err(BuildError::field("euler", "must be left out: a point mass has no attitude"));
        }
        x[..3].copy_from_slice(&init.position);
        x[3..].copy_from_slice(&init.velocity);
        Ok(())
    }

    fn body(&self, x: &[f64]) -> BodyState {
        BodyState {
            position: Vector3::new(x[0], x[1], x[2]),
            rotation: Matrix3::identity(),
            euler: Vector3::zeros(),
            velocity: Vector3::new(x[3], x[4], x[5]),
            angular_velocity: Vector3::zeros(),
        }
    }

    fn publish_state(&self, _x: &[f64], body: &BodyState, message: &mut MessageBus) {
        self.velocity.set(message, body.velocity);
        self.euler.set(message, Vector3::zeros());
        self.euler_rate.set(message, Vector3::zeros());
    }

    /// The law reads the agent's own velocity from here: exact, before any law runs.
    fn measure_state(&self, x: &[f64], agent_bus: &mut AgentBus) {
        self.own_velocity.set(agent_bus, Vector3::new(x[3], x[4], x[5]));
    }

    fn visual(&self) -> Visual {
        Visual::marker(0.2)
    }

    /// (P1), and the acceleration it gives.
    fn derivative(&self, _t: f64, x: &[f64], agent_bus: &AgentBus, dx: &mut [f64], message: &mut MessageBus) {
        let v = Vector3::new(x[3], x[4], x[5]);
        let a = self.force.get(agent_bus) / self.mass - self.drag * v;
        dx[..3].copy_from_slice(v.as_slice());
        dx[3..].copy_from_slice(a.as_slice());
        self.acceleration.set(message, a);
        self.euler_acceleration.set(message, Vector3::zeros());
    }
}
