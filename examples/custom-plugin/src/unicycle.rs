//! The unicycle: a planar nonholonomic vehicle driven by its speed and turn rate, at a
//! constant altitude.
//!
//! State (x, y, θ): the axle centre and the heading; inputs (v, ω) on the agent-bus signal
//! `unicycle_input`; kinematics (U1) of [`crate::hand_point`]:
//!
//! ```text
//! ẋ = v cos θ,   ẏ = v sin θ,   θ̇ = ω
//! ```
//!
//! The unicycle's position (its body origin: what sensors measure, what the formation places,
//! what `agents.csv` shows, and `initial.position` in a spec) is its hand point
//! p = (x + l cos θ, y + l sin θ, altitude), the point [`crate::HandPointConsensus`] steers.
//!
//! A kinematic vehicle's velocity is its input, not a function of its state. So the unicycle
//! publishes ṗ = M(θ)(v, ω) of (U2) from its inputs, as `kinematic_velocity`, and its body (a
//! function of the state alone) carries zero velocities. From its state it publishes its Euler
//! angles (0, 0, θ) as `euler`, as the paper's vehicles do.

use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;
use cohort::visual::{Shape, SignalArrow, Tint, Visual};
use cohort_plugins::signals::EULER;

use crate::hand_point::{hand_point, hand_point_velocity, heading};
use crate::signals::{KINEMATIC_VELOCITY, UNICYCLE_INPUT};

/// A unicycle in a horizontal plane, ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω, driven by its speed v
/// and turn rate ω (`unicycle_input`), whose position is its hand point
/// p = (x + l cos θ, y + l sin θ) a distance l ahead of the axle. It publishes the hand point's
/// velocity ṗ = M(θ)(v, ω) as `kinematic_velocity` and its heading as `euler`.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UnicycleSpec {
    /// l > 0: how far ahead of the axle centre, along the heading, the hand point lies (the
    /// unicycle's position for sensors, the formation and the output), m.
    pub hand_offset: f64,
    /// The height of the plane the unicycle drives in, m.
    #[serde(default)]
    pub altitude: f64,
}

/// What a law needs of a unicycle's model ([`cohort::capability`]): the distance ℓ of its hand
/// point ahead of the axle, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandOffset(pub f64);

impl Capability for HandOffset {
    const NAME: &'static str = "HandOffset";
}

/// The built unicycle.
pub struct Unicycle {
    hand_offset: f64,
    altitude: f64,
    input: Signal<[f64; 2], AgentBus>,
    euler: Signal<Vector3<f64>, MessageBus>,
    kinematic_velocity: Signal<Vector3<f64>, MessageBus>,
}

#[cohort::plugin("Unicycle", contract = UNICYCLE_SIGNALS)]
impl PlantSpec for UnicycleSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        ensure_positive("hand_offset", self.hand_offset)?;
        ensure_finite("altitude", self.altitude)?;
        let input = ctx.read(UNICYCLE_INPUT)?;
        ctx.record(Bus::Agent, UNICYCLE_INPUT, &["v", "omega"], Role::Input)?;
        Ok(Box::new(Unicycle {
            hand_offset: self.hand_offset,
            altitude: self.altitude,
            input,
            euler: ctx.publish_state(EULER)?,
            kinematic_velocity: ctx.publish(KINEMATIC_VELOCITY)?,
        }))
    }
}

/// What the unicycle reads and writes: its inputs, its heading from its state, its velocity from
/// its inputs.
const UNICYCLE_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<[f64; 2]>(Bus::Agent, UNICYCLE_INPUT, "m/s (v), rad/s (ω)"),
    SignalUse::write::<Vector3<f64>>(Bus::Message, EULER, "rad (0, 0, θ)").from_state(),
    SignalUse::write::<Vector3<f64>>(Bus::Message, KINEMATIC_VELOCITY, "m/s, inertial (ṗ of (U2))"),
];

/// The rotation about the vertical axis that turns body x onto the heading e.
fn yaw_rotation(e: &Vector2<f64>) -> Matrix3<f64> {
    Matrix3::new(e.x, -e.y, 0.0, e.y, e.x, 0.0, 0.0, 0.0, 1.0)
}

impl Plant for Unicycle {
    fn provide(&self, capabilities: &mut Capabilities) {
        capabilities.provide(HandOffset(self.hand_offset));
    }

    fn state_dim(&self) -> usize {
        3
    }

    fn state_labels(&self) -> Vec<String> {
        ["x", "y", "theta"].map(String::from).to_vec()
    }

    /// The hand point starts at `initial.position` (whose z must be the altitude) and the
    /// heading at the yaw of `initial.euler`; the velocities are inputs, so they are not given.
    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        let [px, py, pz] = init.position;
        let [roll, pitch, yaw] = init.euler;
        ensure_all_finite("position", &init.position)?;
        if pz != self.altitude {
            return Err(BuildError::field(
                "position",
                format!("must have z = {} m, the unicycle's altitude (it drives in a plane), got {pz}", self.altitude),
            ));
        }
        if !yaw.is_finite() || roll != 0.0 || pitch != 0.0 {
            return Err(BuildError::field(
                "euler",
                format!(
                    "must be (0, 0, heading) with a finite heading: a unicycle turns about the vertical only, got {:?}",
                    init.euler
                ),
            ));
        }
        if init.velocity != [0.0; 3] {
            return Err(BuildError::field(
                "velocity",
                "must be left out: a unicycle's velocity is its input, not a state",
            ));
        }
        if init.angular_velocity != [0.0; 3] {
            return Err(BuildError::field(
                "angular_velocity",
                "must be left out: a unicycle's turn rate is its input, not a state",
            ));
        }
        if !init.state.is_empty() {
            return Err(BuildError::field(
                "state",
                "must be left out: a unicycle starts from `position` (its hand point) and the yaw of `euler`",
            ));
        }
        let axle = Vector2::new(px, py) - self.hand_offset * heading(yaw);
        x.copy_from_slice(&[axle.x, axle.y, yaw]);
        Ok(())
    }

    /// The hand point at the altitude, turned by the heading; zero velocities (they are inputs).
    fn body(&self, x: &[f64]) -> BodyState {
        let e = heading(x[2]);
        let p = hand_point(&Vector2::new(x[0], x[1]), &e, self.hand_offset);
        BodyState {
            position: Vector3::new(p.x, p.y, self.altitude),
            rotation: yaw_rotation(&e),
            euler: Vector3::new(0.0, 0.0, x[2]),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }

    fn publish_state(&self, _x: &[f64], body: &BodyState, message: &mut MessageBus) {
        self.euler.set(message, body.euler);
    }

    /// A flat box on the ground behind the hand point, with a dark nose, a small sphere at the
    /// hand point, and an arrow along the heading for the speed (0.5 m per m/s).
    fn visual(&self) -> Visual {
        let l = self.hand_offset;
        let (half_length, half_width, half_height) = (0.3, 0.2, 0.075);
        Visual {
            shapes: vec![
                Shape::Box {
                    center: [-l, 0.0, half_height],
                    half_size: [half_length, half_width, half_height],
                    tint: Tint::Agent,
                },
                Shape::Box {
                    center: [-l + half_length, 0.0, half_height],
                    half_size: [0.05, 0.6 * half_width, 0.8 * half_height],
                    tint: Tint::Rgb(60, 60, 60),
                },
                Shape::Ellipsoid { center: [0.0; 3], half_size: [0.05; 3], tint: Tint::Agent },
            ],
            axis_length: 0.5,
            arrows: vec![SignalArrow {
                signal: UNICYCLE_INPUT.to_string(),
                component: 0,
                direction: [1.0, 0.0, 0.0],
                scale: 0.5,
                label: "v".into(),
            }],
        }
    }

    /// (U1), and the hand point's velocity (U2) on `kinematic_velocity`.
    fn derivative(&self, _t: f64, x: &[f64], agent_bus: &AgentBus, dx: &mut [f64], message: &mut MessageBus) {
        let [v, omega] = self.input.get(agent_bus);
        let e = heading(x[2]);
        dx.copy_from_slice(&[v * e.x, v * e.y, omega]);
        let p_dot = hand_point_velocity(&e, self.hand_offset, [v, omega]);
        self.kinematic_velocity.set(message, Vector3::new(p_dot.x, p_dot.y, 0.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cohort::build::Part;
    use cohort::harness::Harness;
    use proptest::prelude::*;

    fn spec() -> UnicycleSpec {
        UnicycleSpec { hand_offset: 0.4, altitude: 0.0 }
    }

    fn built(spec: &UnicycleSpec) -> (Harness, Box<dyn Plant>) {
        let mut h = Harness::new([0.0, 0.0, -9.81]);
        let plant = spec.build(&mut h.context("ugv", Part::Plant, None)).expect("the unicycle builds");
        (h, plant)
    }

    #[test]
    fn it_starts_with_its_hand_point_at_the_initial_position() {
        let (_h, plant) = built(&spec());
        let init = InitialCondition { position: [1.0, -2.0, 0.0], euler: [0.0, 0.0, 0.5], ..Default::default() };
        let mut x = [0.0; 3];
        plant.initial_state(&init, &mut x).expect("a valid initial condition");
        let body = plant.body(&x);
        assert!((body.position - Vector3::new(1.0, -2.0, 0.0)).norm() < 1e-15);
        // the axle is l = 0.4 m behind, along the heading 0.5 rad
        assert!((x[0] - (1.0 - 0.4 * 0.5f64.cos())).abs() < 1e-15);
        assert!((x[1] - (-2.0 - 0.4 * 0.5f64.sin())).abs() < 1e-15);
        assert_eq!(body.euler, Vector3::new(0.0, 0.0, 0.5));
        assert!((body.rotation * Vector3::x() - Vector3::new(0.5f64.cos(), 0.5f64.sin(), 0.0)).norm() < 1e-15);
    }

    #[test]
    fn it_rejects_what_it_cannot_be() {
        let bad = UnicycleSpec { hand_offset: 0.0, ..spec() };
        let mut h = Harness::new([0.0; 3]);
        let err = bad.build(&mut h.context("ugv", Part::Plant, None)).err().expect("l = 0 is rejected");
        assert!(err.to_string().contains("hand_offset"), "{err}");

        let (_h, plant) = built(&spec());
        let mut x = [0.0; 3];
        for (init, field) in [
            (InitialCondition { position: [0.0, 0.0, 1.0], ..Default::default() }, "position"),
            (InitialCondition { euler: [0.1, 0.0, 0.0], ..Default::default() }, "euler"),
            (InitialCondition { velocity: [1.0, 0.0, 0.0], ..Default::default() }, "velocity"),
            (InitialCondition { state: vec![0.0; 3], ..Default::default() }, "state"),
        ] {
            let err = plant.initial_state(&init, &mut x).expect_err("rejected");
            assert!(err.to_string().contains(&format!("`{field}`")), "{err}");
        }
    }

    proptest! {
        /// The derivative is (U1), and the published velocity is the rate of the body's
        /// position along it (central differences of `body` through the flow).
        #[test]
        fn its_published_velocity_is_the_rate_of_its_position(
            x in -10.0..10.0f64, y in -10.0..10.0f64, theta in -7.0..7.0f64,
            v in -3.0..3.0f64, omega in -5.0..5.0f64,
        ) {
            let (h, plant) = built(&spec());
            let input = h.signal::<[f64; 2], AgentBus>(UNICYCLE_INPUT).expect("declared");
            let published = h.signal::<Vector3<f64>, MessageBus>(KINEMATIC_VELOCITY).expect("declared");
            let mut bus = h.bus::<AgentBus>();
            let mut message = h.bus::<MessageBus>();
            input.set(&mut bus, [v, omega]);
            let state = [x, y, theta];
            let mut dx = [0.0; 3];
            plant.derivative(0.0, &state, &bus, &mut dx, &mut message);
            prop_assert_eq!(dx, [v * theta.cos(), v * theta.sin(), omega]);

            // (U1) is exact for constant inputs along the chord of an arc; central differences
            let step = 1e-5;
            let along = |s: f64| {
                let k = if omega == 0.0 { s } else { 2.0 * (omega * s / 2.0).sin() / omega };
                let mid = heading(theta + omega * s / 2.0);
                plant.body(&[x + v * k * mid.x, y + v * k * mid.y, theta + omega * s]).position
            };
            let rate = (along(step) - along(-step)) / (2.0 * step);
            let p_dot = published.get(&message);
            prop_assert!((rate - p_dot).norm() < 1e-7 * (1.0 + p_dot.norm()), "{rate} vs {p_dot}");
        }
    }

    #[test]
    fn it_declares_its_input_and_its_messages() {
        let (h, _plant) = built(&spec());
        let declared: Vec<(Bus, &str, Access)> = h.ports().iter().map(|p| (p.bus, p.name.as_str(), p.access)).collect();
        assert_eq!(
            declared,
            [
                (Bus::Agent, UNICYCLE_INPUT, Access::Read),
                (Bus::Message, EULER, Access::Write),
                (Bus::Message, KINEMATIC_VELOCITY, Access::Write),
            ]
        );
    }
}
