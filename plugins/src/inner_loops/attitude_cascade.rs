//! The attitude cascade: from the protocol's virtual input ν_i (25) and τ̃ of the independent
//! angle (45) to the vehicle's physical thrust and torques.
//!
//! 1. μ_i = D_ξ(η_i) ξ̇_i + ν_i − G_i/m_i, and the attitude resolution (26)–(34) gives the thrust
//!    acceleration u = |μ_i| (thrust F = m u) and the desired attitude η_d.
//! 2. The dependent angles track η_d with the sliding-mode laws (46)–(47): the first dependent
//!    angle in (φ, θ, ψ) order with (λ_1, k_3), the second with (λ_2, k_4) (Case 1: θ, ψ; Case 2:
//!    φ, ψ; Case 3: φ, θ). They need η̇_d, taken
//!    - from a dirty-derivative filter (distributed, the default): q̇ = (η_d − q)/τ_f,
//!      η̇_d ≈ (η_d − q)/τ_f, angle differences wrapped, q(0) = η_d(0); or
//!    - exactly along the closed loop, from ν̇_i = A − B ξ̈_i of the protocol (which needs the
//!      neighbours' jerks, so it is centralised in effect): μ̇ = Ḋ_ξ ξ̇ + D_ξ ξ̈ + ν̇, then
//!      η̇_d by differentiating the resolution. The agent then publishes its own jerk
//!      ξ⃛ = R (ω × e_k) u + R e_k u̇ − Ḋ_ξ ξ̇ − D_ξ ξ̈.
//! 3. τ̃ = η̈ (the independent angle's from the protocol, the dependent ones from 2.) becomes the
//!    physical torque τ = ω × (I ω) + D_ω ω + I T(η)⁻¹ (τ̃ − Ṫ(η) ω), the definition after (7).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::angle::wrap;
use cohort::inner_loop::{Demand, DemandIssue};
use cohort::lane::{Dual4, F64x4, Real, splat_vector, zeros3};
use cohort::prelude::*;

use super::attitude_resolution::{ResolutionBounds, resolve_bounded, resolve_rate_with};
use super::attitude_tracking::SlidingModeTracking;
use crate::sign::Sign;
use crate::signals;
use crate::vehicle::VehicleParams;
use crate::vehicle::euler::{EulerTrig, skew};

/// How the inner loop obtains η̇_d.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum DesiredRate {
    /// A dirty-derivative filter with time constant τ_f > 0, s.
    DirtyDerivative {
        /// τ_f, s.
        time_constant: f64,
    },
    /// The exact derivative along the closed-loop vector field.
    Exact,
}

/// Attitude resolution (26)–(34) and sliding-mode attitude tracking (46)–(47): from the
/// virtual acceleration to the thrust and body torques of a `SpatialVehicle`.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AttitudeCascadeSpec {
    /// λ_1 > 0 of (46), for the first dependent angle.
    pub lambda_1: f64,
    /// k_3 > 0 of (46).
    pub k_3: f64,
    /// λ_2 > 0 of (47), for the second dependent angle.
    pub lambda_2: f64,
    /// k_4 > 0 of (47).
    pub k_4: f64,
    /// sign(·) of (46)–(47), or its approximation.
    pub sign: Sign,
    /// How η̇_d is obtained.
    pub desired_rate: DesiredRate,
    /// The largest tilt of the desired attitude θ_max, rad, in (0, π/2): |θ_d| (Case 1), |φ_d|
    /// (Case 2), |φ_d| and |θ_d| (Case 3) stay within it, and the thrust becomes μ's part along
    /// the thrust axis while a bound holds (no bound if absent; not with `desired_rate: Exact`).
    #[serde(default)]
    pub max_tilt: Option<f64>,
    /// Whether the thrust may be negative (a propeller that runs backwards): of the two attitudes
    /// that realise μ, with the thrust along μ or against it, the one nearer the current attitude
    /// is taken (default false, the paper's u = |μ|; not with `desired_rate: Exact`).
    #[serde(default)]
    pub reversible_thrust: bool,
}

/// The built inner loop.
pub struct AttitudeCascade {
    params: VehicleParams,
    bounds: ResolutionBounds,
    dependent: [usize; 2],
    tracking: [SlidingModeTracking; 2],
    rate: RateSource,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    euler: Signal<Vector3<f64>, AgentBus>,
    trig: Signal<EulerTrig, AgentBus>,
    angular_rate: Signal<Vector3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    virtual_acceleration: Signal<Vector3<f64>, AgentBus>,
    independent: Signal<f64, AgentBus>,
    actuation: Signal<[f64; 4], AgentBus>,
    desired: Signal<Vector3<f64>, AgentBus>,
    desired_rate: Signal<Vector3<f64>, AgentBus>,
    command: Signal<Vector3<f64>, AgentBus>,
    clipped: Signal<f64, AgentBus>,
    asin_argument: Signal<f64, AgentBus>,
}

#[cohort::plugin("AttitudeCascade", contract = ATTITUDE_CASCADE_SIGNALS)]
impl InnerLoopSpec for AttitudeCascadeSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn InnerLoop>, BuildError> {
        for (name, v) in
            [("lambda_1", self.lambda_1), ("k_3", self.k_3), ("lambda_2", self.lambda_2), ("k_4", self.k_4)]
        {
            ensure_positive(name, v)?;
        }
        self.sign.validate("sign")?;
        if let DesiredRate::DirtyDerivative { time_constant } = self.desired_rate {
            ensure_positive("desired_rate.time_constant", time_constant)?;
        }
        if let Some(max_tilt) = self.max_tilt
            && !(max_tilt > 0.0 && max_tilt < std::f64::consts::FRAC_PI_2)
        {
            return Err(BuildError::field(
                "max_tilt",
                format!("must lie between 0 and π/2 rad (1.5708), got {max_tilt}"),
            ));
        }
        let bounds = ResolutionBounds { max_tilt: self.max_tilt, reversible: self.reversible_thrust };
        if !bounds.is_none() && self.desired_rate == DesiredRate::Exact {
            return Err(BuildError::field(
                if self.max_tilt.is_some() { "max_tilt" } else { "reversible_thrust" },
                "cannot go with `desired_rate: Exact`, which differentiates the unbounded resolution: use `desired_rate: DirtyDerivative(time_constant: 0.01)`",
            ));
        }
        let params = ctx.capability::<VehicleParams>()?;
        let chi = params.thrust_axis.index();
        let dependent = match chi {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        };
        let rate = match self.desired_rate {
            DesiredRate::DirtyDerivative { time_constant } => RateSource::Dirty { time_constant },
            DesiredRate::Exact => RateSource::Exact {
                virtual_rate: ctx.read(signals::VIRTUAL_ACCELERATION_RATE)?,
                jerk: ctx.publish(signals::JERK)?,
            },
        };
        let actuation = ctx.write(signals::ACTUATION)?;
        let desired = ctx.write(signals::DESIRED_ATTITUDE)?;
        ctx.record(Bus::Agent, signals::DESIRED_ATTITUDE, &["phi_d", "theta_d", "psi_d"], Role::Attitude)?;
        let desired_rate = ctx.write(signals::DESIRED_ATTITUDE_RATE)?;
        ctx.record(
            Bus::Agent,
            signals::DESIRED_ATTITUDE_RATE,
            &["phi_d_dot", "theta_d_dot", "psi_d_dot"],
            Role::Trace,
        )?;
        let command = ctx.write(signals::EULER_ACCELERATION_COMMAND)?;
        ctx.record(
            Bus::Agent,
            signals::EULER_ACCELERATION_COMMAND,
            &["tau_tilde_phi", "tau_tilde_theta", "tau_tilde_psi"],
            Role::Trace,
        )?;
        let clipped = ctx.write(signals::ATTITUDE_CLIPPED)?;
        ctx.record(Bus::Agent, signals::ATTITUDE_CLIPPED, &["attitude_clipped"], Role::Flag)?;
        let asin_argument = ctx.write(signals::ASIN_ARGUMENT)?;
        ctx.record(Bus::Agent, signals::ASIN_ARGUMENT, &["asin_argument"], Role::Peak)?;
        Ok(Box::new(AttitudeCascade {
            params,
            bounds,
            dependent,
            tracking: [
                SlidingModeTracking { lambda: self.lambda_1, k: self.k_3, sign: self.sign },
                SlidingModeTracking { lambda: self.lambda_2, k: self.k_4, sign: self.sign },
            ],
            rate,
            rotation: ctx.read(signals::ROTATION)?,
            euler: ctx.read(signals::ATTITUDE_EULER)?,
            trig: ctx.read(signals::ATTITUDE_TRIG)?,
            angular_rate: ctx.read(signals::ANGULAR_RATE)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            virtual_acceleration: ctx.read(signals::VIRTUAL_ACCELERATION)?,
            independent: ctx.read(signals::INDEPENDENT_ANGLE_ACCELERATION)?,
            actuation,
            desired,
            desired_rate,
            command,
            clipped,
            asin_argument,
        }))
    }
}

/// What `AttitudeCascade` reads and writes: from the protocol's virtual input to the vehicle's
/// `actuation`.
const ATTITUDE_CASCADE_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<nalgebra::Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ATTITUDE_EULER, "rad"),
    SignalUse::read::<EulerTrig>(Bus::Agent, signals::ATTITUDE_TRIG, "sin, cos of φ, θ, ψ"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ANGULAR_RATE, "rad/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::VIRTUAL_ACCELERATION, "m/s², inertial"),
    SignalUse::read::<f64>(Bus::Agent, signals::INDEPENDENT_ANGLE_ACCELERATION, "rad/s²"),
    SignalUse::read::<[f64; 4]>(Bus::Agent, signals::VIRTUAL_ACCELERATION_RATE, "(A, B) of ν̇ = A − B ξ̈")
        .when("with `desired_rate: Exact`"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::JERK, "m/s³, inertial")
        .when("with `desired_rate: Exact`"),
    SignalUse::write::<[f64; 4]>(Bus::Agent, signals::ACTUATION, "N (thrust), N m (body torques)"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::DESIRED_ATTITUDE, "rad"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::DESIRED_ATTITUDE_RATE, "rad/s"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::EULER_ACCELERATION_COMMAND, "rad/s²"),
    SignalUse::write::<f64>(Bus::Agent, signals::ATTITUDE_CLIPPED, "0 or 1"),
    SignalUse::write::<f64>(Bus::Agent, signals::ASIN_ARGUMENT, "1 (must stay below 1 in magnitude)"),
];

/// Where η̇_d comes from, with the signals that needs.
enum RateSource {
    Dirty { time_constant: f64 },
    Exact { virtual_rate: Signal<[f64; 4], AgentBus>, jerk: Signal<Vector3<f64>, MessageBus> },
}

/// What the cascade computes from the agent bus before any filter state is used.
struct Resolved<R: Real> {
    r: Matrix3<R>,
    trig: EulerTrig<R>,
    eta: Vector3<R>,
    eta_dot: Vector3<R>,
    omega: Vector3<R>,
    xi_dot: Vector3<R>,
    mu: Vector3<R>,
    resolution: super::attitude_resolution::Resolution<R>,
}

impl AttitudeCascade {
    fn resolve<R: Real>(&self, bus: &AgentBus<R>) -> Resolved<R> {
        // called out of line: wide on its own
        R::wide(
            #[inline(always)]
            || self.resolve_here(bus),
        )
    }

    /// [`resolve`](Self::resolve)'s body.
    #[inline(always)]
    fn resolve_here<R: Real>(&self, bus: &AgentBus<R>) -> Resolved<R> {
        let p = &self.params;
        let r = self.rotation.load(bus);
        let eta = self.euler.load(bus);
        let omega = self.angular_rate.load(bus);
        let trig = self.trig.load(bus);
        let xi_dot = r * self.body_velocity.load(bus);
        let mu = p.damping_acceleration(&r, &self.body_velocity.load(bus)) + self.virtual_acceleration.load(bus)
            - splat_vector(&(p.weight / p.mass));
        let resolution = resolve_bounded(p.thrust_axis, &mu, &eta, &trig, &self.bounds);
        Resolved { r, trig, eta, eta_dot: trig.euler_rate(&omega), omega, xi_dot, mu, resolution }
    }

    /// η̇_d exactly, and the jerk to publish.
    fn exact_rate<R: Real>(&self, s: &Resolved<R>, virtual_rate: [R; 4]) -> (Vector3<R>, Vector3<R>) {
        let p = &self.params;
        let u = s.resolution.thrust;
        let d_xi = p.inertial_damping(&s.r);
        let xi_ddot = p.acceleration(&s.r, u, &s.xi_dot);
        let nu_dot = Vector3::new(virtual_rate[0], virtual_rate[1], virtual_rate[2]) - xi_ddot * virtual_rate[3];
        let r_dot = s.r * skew(&s.omega);
        let damping = Matrix3::from_diagonal(&splat_vector(&p.linear_damping));
        let d_xi_dot = (r_dot * damping * s.r.transpose() + s.r * damping * r_dot.transpose()) / R::splat(p.mass);
        let mu_dot = d_xi_dot * s.xi_dot + d_xi * xi_ddot + nu_dot;
        let u_dot = R::choose(u.gt(R::zero()), || s.mu.dot(&mu_dot) / u, R::zero);
        let e_k = splat_vector(&p.thrust_axis.unit());
        let jerk = s.r * s.omega.cross(&e_k) * u + s.r * e_k * u_dot - d_xi_dot * s.xi_dot - d_xi * xi_ddot;
        (resolve_rate_with(p.thrust_axis, &s.mu, &mu_dot, &s.eta_dot, &s.trig), jerk)
    }
}

/// Written once over the run's scalar: one run, or four side by side, each lane taking its own
/// branches of the resolution (the arcsin clamp, `max_tilt`, the reversed thrust).
impl<R: Real> InnerLoop<R> for AttitudeCascade {
    fn in_lanes(&self) -> Option<&dyn InnerLoop<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn InnerLoop<Dual4>> {
        Some(self)
    }

    /// The resolution of the feedforward alone (see [`super::demand_check`]).
    fn demand_issue(&self, demand: &Demand) -> Option<DemandIssue> {
        super::demand_check::demand_issue(&self.params, &self.bounds, demand)
    }

    fn state_dim(&self) -> usize {
        match self.rate {
            RateSource::Dirty { .. } => 2,
            RateSource::Exact { .. } => 0,
        }
    }

    /// q(0) = η_d(0) for the dependent angles.
    fn init(&self, _t: f64, bus: &AgentBus<R>, q: &mut [R]) {
        if let RateSource::Dirty { .. } = self.rate {
            let s = self.resolve(bus);
            for (k, &idx) in self.dependent.iter().enumerate() {
                q[k] = s.resolution.attitude[idx];
            }
        }
    }

    fn evaluate(&self, io: &mut InnerLoopIo<'_, R>, q: &[R], dq: &mut [R]) {
        R::wide(
            #[inline(always)]
            || {
                let s = self.resolve_here(io.agent_bus);
                let eta_d = s.resolution.attitude;
                let mut eta_d_dot = zeros3();
                match &self.rate {
                    RateSource::Dirty { time_constant } => {
                        for (k, &idx) in self.dependent.iter().enumerate() {
                            let rate = wrap(eta_d[idx] - q[k]) / *time_constant;
                            dq[k] = rate;
                            eta_d_dot[idx] = rate;
                        }
                    }
                    RateSource::Exact { virtual_rate, jerk } => {
                        let (rate, j) = self.exact_rate(&s, virtual_rate.load(io.agent_bus));
                        eta_d_dot = rate;
                        jerk.store(io.message, j);
                    }
                }
                let mut tau_tilde = zeros3();
                tau_tilde[self.params.thrust_axis.index()] = self.independent.load(io.agent_bus);
                for (k, &idx) in self.dependent.iter().enumerate() {
                    let error = wrap(s.eta[idx] - eta_d[idx]);
                    let error_rate = s.eta_dot[idx] - eta_d_dot[idx];
                    tau_tilde[idx] = self.tracking[k].command(error, error_rate);
                }
                let tau = self.params.torque_for(&s.trig, &s.eta_dot, &s.omega, &tau_tilde);
                let thrust = s.resolution.thrust * self.params.mass;
                self.actuation.store(io.agent_bus, [thrust, tau.x, tau.y, tau.z]);
                self.desired.store(io.agent_bus, eta_d);
                eta_d_dot[self.params.thrust_axis.index()] = s.eta_dot[self.params.thrust_axis.index()];
                self.desired_rate.store(io.agent_bus, eta_d_dot);
                self.command.store(io.agent_bus, tau_tilde);
                self.clipped.store(io.agent_bus, R::select(s.resolution.clipped, R::one(), R::zero()));
                self.asin_argument.store(io.agent_bus, s.resolution.asin_argument);
            },
        )
    }
}
