//! The spatial underactuated vehicle: one thrust along a body axis and three torques.
//!
//! Rigid-body model, (2) and (5), state (ξ, η, ν, ω):
//!
//! ```text
//! ξ̇ = R(η) ν                     η̇ = T(η) ω
//! m ν̇ + ω × (m ν) + D_ν ν = F + R(η)ᵀ G
//! I ω̇ + ω × (I ω) + D_ω ω = τ
//! ```
//!
//! Reduced model, (6) and (7), state (ξ, η, ξ̇, η̇):
//!
//! ```text
//! ξ̈ = R(η) u + G/m − D_ξ(η) ξ̇,   D_ξ = R D_ν Rᵀ / m,   u = F/m
//! η̈ = τ̃ = Ṫ(η) ω − T(η) I⁻¹ [ω × (I ω) + D_ω ω − τ]
//! ```
//!
//! Both are driven by the same physical inputs (thrust F along the thrust axis, torques τ); the
//! reduced model turns τ into τ̃ by the definition after (7). They are the same system in two
//! coordinates, so their trajectories agree to the integrator's accuracy.
//!
//! G = m g − B ĝ is gravity with the buoyancy B (N) opposed to it; the world's gravity vector g
//! comes from the spec's `world`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real, splat_vector, zeros3};
use cohort::prelude::*;
use cohort::visual::{Shape, SignalArrow, Tint, Visual};

use super::euler::{EulerTrig, TrigOf};
use super::immersion::Immersion;
pub use super::params::VehicleParams;
use crate::signals;

/// The body axis along which the thrust acts, which fixes the paper's case and the
/// independently controlled angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Axis {
    /// Case 1 (an AUV): thrust along body x; roll φ is independently controlled.
    X,
    /// Case 2: thrust along body y; pitch θ is independently controlled.
    Y,
    /// Case 3 (a quadrotor): thrust along body z; yaw ψ is independently controlled.
    Z,
}

impl Axis {
    /// 0, 1 or 2: the thrust's body axis, and the index in η of the independent angle.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The unit vector e_k of the axis.
    pub fn unit(self) -> Vector3<f64> {
        let mut e = zeros3();
        e[self.index()] = 1.0;
        e
    }
}

/// Which equations integrate the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum VehicleModel {
    /// The rigid body (2)–(5), state (ξ, η, ν, ω).
    #[default]
    RigidBody,
    /// The reduced model (6)–(7), state (ξ, η, ξ̇, η̇).
    Reduced,
}

/// A 6-DOF rigid body with one thrust along a body axis (x: an AUV, Case 1; y: Case 2; z: a
/// quadrotor, Case 3) and three body torques, integrated as the rigid body (2)–(5) or the reduced
/// model (6)–(7). It reads `actuation` (thrust, torques) and publishes its velocities,
/// accelerations and Euler angles.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpatialVehicleSpec {
    /// m, kg.
    pub mass: f64,
    /// The diagonal of the inertia matrix I, kg m².
    pub inertia: [f64; 3],
    /// The diagonal of D_ν, N s/m.
    #[serde(default)]
    pub linear_damping: [f64; 3],
    /// The diagonal of D_ω, N m s.
    #[serde(default)]
    pub angular_damping: [f64; 3],
    /// The buoyancy force B, N, opposed to gravity.
    #[serde(default)]
    pub buoyancy: f64,
    /// The body axis of the thrust.
    pub thrust_axis: Axis,
    /// The equations that integrate it.
    #[serde(default)]
    pub model: VehicleModel,
    /// The size of the vehicle as drawn in a 3D view (1: a quadrotor 1 m across, a hull 1.6 m
    /// long). Drawing only.
    #[serde(default = "one")]
    pub visual_scale: f64,
    /// The medium it moves through, a name in `world.media` (none: fluid at rest): D_ν then acts on ν − Rᵀ w(t, ξ).
    #[serde(default)]
    pub medium: Option<String>,
}

fn one() -> f64 {
    1.0
}

/// The built vehicle.
pub struct SpatialVehicle {
    params: VehicleParams,
    model: VehicleModel,
    visual_scale: f64,
    actuation: Signal<[f64; 4], AgentBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    euler: Signal<Vector3<f64>, MessageBus>,
    euler_rate: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    euler_acceleration: Signal<Vector3<f64>, MessageBus>,
    attitude: Signal<TrigOf, AgentBus>,
    fluid: Immersion,
    /// 1/m and diag(I)⁻¹, for the equations of motion.
    inverse_mass: f64,
    inverse_inertia: Vector3<f64>,
}

impl SpatialVehicle {
    /// The vehicle's parameters (for the controllers that need its model).
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// The model that integrates it.
    pub fn model(&self) -> VehicleModel {
        self.model
    }

    fn body_with<R: Real>(&self, x: &[R], trig: &EulerTrig<R>) -> BodyState<R> {
        // called out of line: wide on its own
        R::wide(
            #[inline(always)]
            || self.body_here(x, trig),
        )
    }

    /// [`body_with`](Self::body_with)'s body.
    #[inline(always)]
    fn body_here<R: Real>(&self, x: &[R], trig: &EulerTrig<R>) -> BodyState<R> {
        let rotation = trig.rotation();
        let (velocity, angular_velocity) = match self.model {
            VehicleModel::RigidBody => (rotation * v3(x, 6), v3(x, 9)),
            VehicleModel::Reduced => (v3(x, 6), trig.rate_matrix_inverse() * v3(x, 9)),
        };
        BodyState { position: v3(x, 0), rotation, euler: v3(x, 3), velocity, angular_velocity }
    }

    #[inline(always)]
    fn publish_with<R: Real>(&self, x: &[R], body: &BodyState<R>, trig: &EulerTrig<R>, message: &mut MessageBus<R>) {
        self.velocity.store(message, body.velocity);
        self.euler.store(message, body.euler);
        let eta_dot = match self.model {
            VehicleModel::RigidBody => trig.euler_rate(&v3(x, 9)),
            VehicleModel::Reduced => v3(x, 9),
        };
        self.euler_rate.store(message, eta_dot);
    }
}

#[cohort::plugin("SpatialVehicle", contract = SPATIAL_VEHICLE_SIGNALS)]
impl PlantSpec for SpatialVehicleSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        ensure_positive("mass", self.mass)?;
        for (k, v) in self.inertia.iter().enumerate() {
            ensure_positive(&format!("inertia[{k}]"), *v)?;
        }
        for (k, v) in self.linear_damping.iter().enumerate() {
            ensure_non_negative(&format!("linear_damping[{k}]"), *v)?;
        }
        for (k, v) in self.angular_damping.iter().enumerate() {
            ensure_non_negative(&format!("angular_damping[{k}]"), *v)?;
        }
        ensure_non_negative("buoyancy", self.buoyancy)?;
        ensure_positive("visual_scale", self.visual_scale)?;
        let g = ctx.world().gravity;
        let up = if g.norm() > 0.0 { -g / g.norm() } else { zeros3() };
        if self.buoyancy > 0.0 && g.norm() == 0.0 {
            return Err(BuildError::field("buoyancy", "needs a gravity to oppose; `world.gravity` is zero"));
        }
        let params = VehicleParams {
            mass: self.mass,
            inertia: Vector3::from(self.inertia),
            linear_damping: Vector3::from(self.linear_damping),
            angular_damping: Vector3::from(self.angular_damping),
            weight: self.mass * g + self.buoyancy * up,
            thrust_axis: self.thrust_axis,
        };
        let actuation = ctx.read(signals::ACTUATION)?;
        ctx.record(Bus::Agent, signals::ACTUATION, &["thrust", "tau_phi", "tau_theta", "tau_psi"], Role::Input)?;
        let vehicle = SpatialVehicle {
            inverse_mass: 1.0 / params.mass,
            inverse_inertia: params.inertia.map(|v| 1.0 / v),
            fluid: Immersion::new(&ctx.world().media, self.medium.as_deref(), self.linear_damping)?,
            params,
            model: self.model,
            visual_scale: self.visual_scale,
            actuation,
            velocity: ctx.publish_state(signals::VELOCITY)?,
            euler: ctx.publish_state(signals::EULER)?,
            euler_rate: ctx.publish_state(signals::EULER_RATE)?,
            acceleration: ctx.publish(signals::ACCELERATION)?,
            euler_acceleration: ctx.publish(signals::EULER_ACCELERATION)?,
            attitude: ctx.write(signals::VEHICLE_ATTITUDE)?,
        };
        // what the summary says of each vehicle: how far it tilted, and how it ended
        for metric in [
            Metric::max_abs("max_abs_roll", 0, "max|phi|"),
            Metric::max_abs("max_abs_pitch", 1, "max|theta|"),
            Metric::final_value("final_euler", 0..3, &["phi(T)", "theta(T)", "psi(T)"]),
        ] {
            ctx.summarize(Bus::Message, signals::EULER, metric.with_unit("angles in rad"))?;
        }
        Ok(Box::new(vehicle))
    }
}

/// What a `SpatialVehicle` reads and writes: its inputs, and what it publishes for the vehicles
/// that receive from it (what `SlotineLiFormation` and `RangeObserver` subscribe).
const SPATIAL_VEHICLE_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<[f64; 4]>(Bus::Agent, signals::ACTUATION, "N (thrust), N m (body torques)"),
    SignalUse::write::<TrigOf>(Bus::Agent, signals::VEHICLE_ATTITUDE, "rad, and the angles' sines and cosines"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial").from_state(),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER, "rad (roll, pitch, yaw)").from_state(),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_RATE, "rad/s").from_state(),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_ACCELERATION, "rad/s²"),
];

#[inline]
fn v3<R: Real>(x: &[R], at: usize) -> Vector3<R> {
    Vector3::new(x[at], x[at + 1], x[at + 2])
}

#[inline]
fn put<R: Real>(dx: &mut [R], at: usize, v: &Vector3<R>) {
    dx[at..at + 3].copy_from_slice(v.as_slice());
}

/// Written once over the run's scalar: one run, or four side by side.
impl<R: Real> Plant<R> for SpatialVehicle {
    fn in_lanes(&self) -> Option<&dyn Plant<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Plant<Dual4>> {
        Some(self)
    }

    fn provide(&self, capabilities: &mut Capabilities) {
        capabilities.provide(self.params.clone());
    }

    fn state_dim(&self) -> usize {
        12
    }

    fn state_labels(&self) -> Vec<String> {
        let names: [&str; 12] = match self.model {
            VehicleModel::RigidBody => [
                "x",
                "y",
                "z",
                "phi",
                "theta",
                "psi",
                "body_velocity_x",
                "body_velocity_y",
                "body_velocity_z",
                "body_rate_x",
                "body_rate_y",
                "body_rate_z",
            ],
            VehicleModel::Reduced => {
                ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "phi_dot", "theta_dot", "psi_dot"]
            }
        };
        names.iter().map(|s| s.to_string()).collect()
    }

    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        let eta = Vector3::from(init.euler);
        if eta.y.is_nan() || eta.y.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(BuildError::field(
                "euler",
                format!("pitch must lie in (−π/2, π/2) where T(η) of (4) is defined, got {}", eta.y),
            ));
        }
        for (name, v) in [
            ("position", init.position),
            ("euler", init.euler),
            ("velocity", init.velocity),
            ("angular_velocity", init.angular_velocity),
        ] {
            ensure_all_finite(name, &v)?;
        }
        let trig = EulerTrig::new(&eta);
        let velocity = Vector3::from(init.velocity);
        let omega = Vector3::from(init.angular_velocity);
        put(x, 0, &Vector3::from(init.position));
        put(x, 3, &eta);
        match self.model {
            VehicleModel::RigidBody => {
                put(x, 6, &(trig.rotation().transpose() * velocity));
                put(x, 9, &omega);
            }
            VehicleModel::Reduced => {
                put(x, 6, &velocity);
                put(x, 9, &(trig.rate_matrix() * omega));
            }
        }
        Ok(())
    }

    fn body(&self, x: &[R]) -> BodyState<R> {
        self.body_with(x, &EulerTrig::new(&v3(x, 3)))
    }

    fn publish_state(&self, x: &[R], body: &BodyState<R>, message: &mut MessageBus<R>) {
        self.publish_with(x, body, &EulerTrig::new(&body.euler), message);
    }

    /// The body and the state-derived message from one computation of the attitude's
    /// trigonometry, kept on the agent bus for [`derivative`](Plant::derivative).
    fn observe(&self, x: &[R], message: &mut MessageBus<R>, agent_bus: &mut AgentBus<R>, body: &mut BodyState<R>) {
        // the body is built inside the wide code, straight into the engine's buffer (returned
        // from it, it was copied twice on the way)
        R::wide(
            #[inline(always)]
            || {
                let eta = v3(x, 3);
                let attitude = TrigOf { eta, trig: EulerTrig::here(&eta) };
                *body = self.body_here(x, &attitude.trig);
                self.publish_with(x, body, &attitude.trig, message);
                self.attitude.store(agent_bus, attitude);
            },
        )
    }

    /// A quadrotor (thrust along z: a hub, two arms, four rotors) or a hull along the thrust
    /// axis (x or y) with a darker nose; an arrow shows the thrust, one body length per
    /// twice the vehicle's weight.
    fn visual(&self) -> Visual {
        let s = self.visual_scale;
        let axis = self.params.thrust_axis;
        let rotor = Tint::Rgb(70, 70, 70);
        let shapes = match axis {
            Axis::Z => {
                let l = 0.5 * s;
                let mut shapes = vec![
                    Shape::Box { center: [0.0; 3], half_size: [0.1 * s, 0.1 * s, 0.04 * s], tint: Tint::Agent },
                    Shape::Box { center: [0.0; 3], half_size: [l, 0.025 * s, 0.015 * s], tint: Tint::Agent },
                    Shape::Box { center: [0.0; 3], half_size: [0.025 * s, l, 0.015 * s], tint: Tint::Agent },
                ];
                for (x, y) in [(l, 0.0), (-l, 0.0), (0.0, l), (0.0, -l)] {
                    shapes.push(Shape::Ellipsoid {
                        center: [x, y, 0.03 * s],
                        half_size: [0.18 * s, 0.18 * s, 0.01 * s],
                        tint: rotor,
                    });
                }
                shapes
            }
            Axis::X | Axis::Y => {
                let along = |long: f64, short: f64| {
                    let mut h = [short; 3];
                    h[axis.index()] = long;
                    h
                };
                let mut nose = [0.0; 3];
                nose[axis.index()] = 0.62 * s;
                let mut fin = [0.0; 3];
                fin[axis.index()] = -0.65 * s;
                fin[2] = 0.15 * s;
                vec![
                    Shape::Ellipsoid { center: [0.0; 3], half_size: along(0.8 * s, 0.18 * s), tint: Tint::Agent },
                    Shape::Ellipsoid { center: nose, half_size: along(0.2 * s, 0.1 * s), tint: rotor },
                    Shape::Box {
                        center: fin,
                        half_size: along(0.1 * s, 0.01 * s).map(|v| v.max(0.01 * s)),
                        tint: rotor,
                    },
                ]
            }
        };
        let weight = self.params.weight.norm().max(self.params.mass);
        Visual {
            shapes,
            axis_length: 0.8 * s,
            arrows: vec![SignalArrow {
                signal: signals::ACTUATION.to_string(),
                component: 0,
                direction: axis.unit().into(),
                scale: s / (2.0 * weight),
                label: "thrust".into(),
            }],
        }
    }

    fn derivative(&self, t: f64, x: &[R], agent_bus: &AgentBus<R>, dx: &mut [R], message: &mut MessageBus<R>) {
        R::wide(
            #[inline(always)]
            || {
                let [thrust, tx, ty, tz] = self.actuation.load(agent_bus);
                let tau = Vector3::new(tx, ty, tz);
                let p = &self.params;
                let trig = self.attitude.load(agent_bus).trig_of(&v3(x, 3));
                let r = trig.rotation();
                let (accel, eta_ddot) = match self.model {
                    VehicleModel::RigidBody => {
                        let nu = v3(x, 6);
                        let omega = v3(x, 9);
                        let relative = self.fluid.body_relative(t, x, &r, &nu);
                        let mut force = r.transpose() * splat_vector(&p.weight)
                            - splat_vector(&p.linear_damping).component_mul(&relative);
                        force[p.thrust_axis.index()] += thrust;
                        let nu_dot = force * R::splat(self.inverse_mass) - omega.cross(&nu);
                        let i_omega = splat_vector(&p.inertia).component_mul(&omega);
                        let omega_dot =
                            (tau - omega.cross(&i_omega) - splat_vector(&p.angular_damping).component_mul(&omega))
                                .component_mul(&splat_vector(&self.inverse_inertia));
                        let eta_dot = trig.euler_rate(&omega);
                        put(dx, 0, &(r * nu));
                        put(dx, 3, &eta_dot);
                        put(dx, 6, &nu_dot);
                        put(dx, 9, &omega_dot);
                        let eta_ddot =
                            trig.rate_matrix_derivative_times(&eta_dot, &omega) + trig.euler_rate(&omega_dot);
                        (r * (nu_dot + omega.cross(&nu)), eta_ddot)
                    }
                    VehicleModel::Reduced => {
                        let velocity = v3(x, 6);
                        let eta_dot = v3(x, 9);
                        let omega = trig.rate_matrix_inverse() * eta_dot;
                        let accel =
                            p.acceleration(&r, thrust / R::splat(p.mass), &self.fluid.relative(t, x, &velocity));
                        let eta_ddot = p.euler_acceleration_for(&trig, &eta_dot, &omega, &tau);
                        put(dx, 0, &velocity);
                        put(dx, 3, &eta_dot);
                        put(dx, 6, &accel);
                        put(dx, 9, &eta_ddot);
                        (accel, eta_ddot)
                    }
                };
                self.acceleration.store(message, accel);
                self.euler_acceleration.store(message, eta_ddot);
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cohort::harness::Harness;
    use proptest::prelude::*;

    fn auv_spec(model: VehicleModel) -> SpatialVehicleSpec {
        SpatialVehicleSpec {
            mass: 11.85,
            inertia: [0.26, 2.51, 0.27],
            linear_damping: [0.85, 3.11, 0.24],
            angular_damping: [0.01, 1.61, 1.28],
            buoyancy: 114.2,
            thrust_axis: Axis::X,
            model,
            visual_scale: 1.0,
            medium: None,
        }
    }

    /// Builds the vehicle, applies the physical inputs that realise `tau_tilde` and `thrust`
    /// at the given physical state, and returns the acceleration and η̈ it publishes.
    fn respond(
        model: VehicleModel,
        init: &InitialCondition,
        thrust: f64,
        tau_tilde: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, VehicleParams, BodyState) {
        let mut h = Harness::new([0.0, 0.0, -9.81]);
        let plant = auv_spec(model).build(&mut h.context("auv", Part::Plant, None)).unwrap();
        let p = plant.capabilities().take::<VehicleParams>().expect("a vehicle provides its parameters");
        let mut x = vec![0.0; 12];
        plant.initial_state(init, &mut x).unwrap();
        let body = plant.body(&x);
        let trig = EulerTrig::new(&body.euler);
        let eta_dot = trig.rate_matrix() * body.angular_velocity;
        let tau = p.torque_for(&trig, &eta_dot, &body.angular_velocity, &tau_tilde);
        let mut bus = h.bus::<AgentBus>();
        let mut message = h.bus::<MessageBus>();
        h.signal::<[f64; 4], AgentBus>(signals::ACTUATION).unwrap().set(&mut bus, [thrust, tau.x, tau.y, tau.z]);
        let mut dx = vec![0.0; 12];
        plant.derivative(0.0, &x, &bus, &mut dx, &mut message);
        let accel = h.signal::<Vector3<f64>, MessageBus>(signals::ACCELERATION).unwrap().get(&message);
        let eta_ddot = h.signal::<Vector3<f64>, MessageBus>(signals::EULER_ACCELERATION).unwrap().get(&message);
        (accel, eta_ddot, p, body)
    }

    proptest! {
        /// Driven by the torque computed from τ̃, both models give η̈ = τ̃ (7) and the
        /// acceleration of (6).
        #[test]
        fn physical_torques_reproduce_tau_tilde(
            eta in proptest::array::uniform3(-1.2f64..1.2),
            v in proptest::array::uniform3(-3.0f64..3.0),
            w in proptest::array::uniform3(-2.0f64..2.0),
            tt in proptest::array::uniform3(-20.0f64..20.0),
            thrust in 0.0f64..200.0,
        ) {
            let init = InitialCondition { position: [1.0, 2.0, 3.0], euler: eta, velocity: v, angular_velocity: w, state: Vec::new() };
            let tau_tilde = Vector3::from(tt);
            for model in [VehicleModel::RigidBody, VehicleModel::Reduced] {
                let (accel, eta_ddot, p, body) = respond(model, &init, thrust, tau_tilde);
                prop_assert!((eta_ddot - tau_tilde).norm() < 1e-9 * (1.0 + tau_tilde.norm()), "{:?}: {} vs {}", model, eta_ddot, tau_tilde);
                let expected = p.acceleration(&body.rotation, thrust / p.mass, &body.velocity);
                prop_assert!((accel - expected).norm() < 1e-10 * (1.0 + expected.norm()));
            }
        }
    }

    fn params() -> VehicleParams {
        VehicleParams {
            mass: 11.85,
            inertia: Vector3::new(0.26, 2.51, 0.27),
            linear_damping: Vector3::new(0.85, 3.11, 0.24),
            angular_damping: Vector3::new(0.01, 1.61, 1.28),
            weight: Vector3::new(0.0, 0.0, -(11.85 * 9.81 - 114.2)),
            thrust_axis: Axis::X,
        }
    }

    proptest! {
        /// The physical torque computed from τ̃ gives back τ̃ through the definition after (7).
        #[test]
        fn torque_and_euler_acceleration_are_inverse(
            eta in proptest::array::uniform3(-1.2f64..1.2),
            w in proptest::array::uniform3(-2.0f64..2.0),
            tt in proptest::array::uniform3(-20.0f64..20.0),
        ) {
            let p = params();
            let eta = Vector3::from(eta);
            let trig = EulerTrig::new(&eta);
            let omega = Vector3::from(w);
            let eta_dot = trig.rate_matrix() * omega;
            let tau_tilde = Vector3::from(tt);
            let tau = p.torque_for(&trig, &eta_dot, &omega, &tau_tilde);
            let back = p.euler_acceleration_for(&trig, &eta_dot, &omega, &tau);
            prop_assert!((back - tau_tilde).norm() < 1e-9 * (1.0 + tau_tilde.norm()));
        }
    }
}
