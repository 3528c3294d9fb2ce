//! The finite-time sliding-mode range observer of Section 3, Proposition 1.
//!
//! On the edge i←j it estimates the range r_ij = |ζ_ij| from the bearing σ_ij (12), the
//! receiver's angular rate ω_i and body velocity ν_i, and the sender's inertial velocity ξ̇_j
//! (communicated), through w_ij = R(η_i)ᵀ ξ̇_j − ν_i of (14).
//!
//! Filters (the states of G_1 = αs/(s+α) and G_2 = 1/(s+α), Lemma 2):
//!
//! ```text
//! ẏ = α (σ − y)                      y = α/(s+α)[σ],     G_1[σ] = α (σ − y)
//! ṗ = −α p + ω × σ                   p = G_2[ω × σ]
//! ȧ = −α a + (σᵀ w) Φ                a = G_2[σᵀ w Φ]
//! ḃ = −α b + (I − σ σᵀ) w            b = G_2[(I − σσᵀ) w]
//! Φ = G_1[σ] + α G_2[ω × σ] = α (σ − y) + α p                         (after (18))
//! ```
//!
//! Observer (19) and output (20):
//!
//! ```text
//! dr̂/dt = σᵀ w − γ sign(Φᵀ (Φ r̂ − a − α b))        ζ̂ = σ r̂
//! ```
//!
//! With y(0) = σ(0) and the other filter states zero, (18) holds exactly from t = 0: the
//! residual e = r Φ − a − α b obeys ė = −α e with e(0) = 0 (ERRATA.md). Then (19) is
//! dr̃/dt = −γ sign(ΦᵀΦ r̃), which reaches r̃ = 0 in finite time wherever ΦᵀΦ > 0: the time
//! spent with ΦᵀΦ > 0 before convergence is |r̃(0)|/γ (Proposition 1, with the errata's reading of
//! its proof). With sign replaced by tanh(k·), the approach is exponential near zero at rate
//! γ k ΦᵀΦ.
//!
//! State layout: `[r̂, y (3), p (3), a (3), b (3)]`, then the three states of the optional
//! [`ExcitationMonitor`] (∫ΦᵀΦ, its window, the time excited).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real, norm_squared};
use cohort::prelude::*;

use super::excitation_monitor::{ExcitationMonitor, ExcitationMonitorSpec, MONITOR_STATES};
use super::range_estimate::{InitialRange, RangeOutputs};
use crate::sign::Sign;
use crate::signals;

/// The finite-time sliding-mode range observer (16)–(20) of an edge: the range to the
/// neighbour from its bearing, the agent's rates and velocity and the neighbour's velocity.
/// Writes `relative_position` (ζ̂ = σ r̂) and `range_estimate`.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RangeObserverSpec {
    /// α > 0, the filters' pole, 1/s.
    pub alpha: f64,
    /// γ > 0, the sliding gain, m/s: the convergence time is at most |r̃(0)|/γ of excitation.
    pub gamma: f64,
    /// sign(·) in (19), or its approximation.
    pub sign: Sign,
    /// r̂(0).
    #[serde(default)]
    pub initial_range: InitialRange,
    /// An excitation monitor (Remark 1): ∫ΦᵀΦ, its window and γ × the time excited on the edge
    /// bus, in `edges.csv` and the summary. None by default.
    #[serde(default)]
    pub excitation: Option<ExcitationMonitorSpec>,
}

/// The built observer.
pub struct RangeObserver {
    alpha: f64,
    gamma: f64,
    sign: Sign,
    initial_range: InitialRange,
    bearing: Signal<Vector3<f64>, EdgeBus>,
    bearing_rate: Option<Signal<Vector3<f64>, EdgeBus>>,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    angular_rate: Signal<Vector3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    offset: Signal<Vector3<f64>, EdgeBus>,
    neighbor_velocity: Signal<Vector3<f64>, MessageBus>,
    outputs: RangeOutputs,
    relative_position_rate: Option<Signal<Vector3<f64>, EdgeBus>>,
    monitor: Option<Monitor>,
}

/// The monitor and the signals it writes.
struct Monitor {
    monitor: ExcitationMonitor,
    integral: Signal<f64, EdgeBus>,
    window: Signal<f64, EdgeBus>,
    capacity: Signal<f64, EdgeBus>,
}

#[cohort::plugin("RangeObserver", contract = RANGE_OBSERVER_SIGNALS)]
impl ObserverSpec for RangeObserverSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError> {
        ensure_positive("alpha", self.alpha)?;
        ensure_positive("gamma", self.gamma)?;
        self.sign.validate("sign")?;
        self.initial_range.validate("initial_range")?;
        let wants_rate = ctx.is_read(Bus::Edge, signals::RELATIVE_POSITION_RATE);
        let relative_position_rate =
            if wants_rate { Some(ctx.write_edge(signals::RELATIVE_POSITION_RATE)?) } else { None };
        let bearing_rate = if wants_rate { Some(ctx.read_edge(signals::BEARING_RATE)?) } else { None };
        let monitor = match &self.excitation {
            None => None,
            Some(spec) => {
                let monitor = ExcitationMonitor::build(spec, self.sign)?;
                let integral = ctx.write_edge(signals::EXCITATION)?;
                ctx.record(Bus::Edge, signals::EXCITATION, &["excitation"], Role::Trace)?;
                let window = ctx.write_edge(signals::EXCITATION_WINDOW)?;
                ctx.record(Bus::Edge, signals::EXCITATION_WINDOW, &["excitation_window"], Role::Trace)?;
                let capacity = ctx.write_edge(signals::EXCITATION_CAPACITY)?;
                ctx.record(Bus::Edge, signals::EXCITATION_CAPACITY, &["excitation_capacity"], Role::Excitation)?;
                Some(Monitor { monitor, integral, window, capacity })
            }
        };
        let outputs = RangeOutputs::declare(ctx)?;
        Ok(Box::new(RangeObserver {
            alpha: self.alpha,
            gamma: self.gamma,
            sign: self.sign,
            initial_range: self.initial_range,
            bearing: ctx.read_edge(signals::BEARING)?,
            bearing_rate,
            rotation: ctx.read(signals::ROTATION)?,
            angular_rate: ctx.read(signals::ANGULAR_RATE)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            offset: ctx.read_edge(cohort::build::FORMATION_OFFSET)?,
            neighbor_velocity: ctx.subscribe(signals::VELOCITY)?,
            outputs,
            relative_position_rate,
            monitor,
        }))
    }
}

/// What a `RangeObserver` reads and writes on each edge i←j.
const RANGE_OBSERVER_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<nalgebra::Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ANGULAR_RATE, "rad/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Edge, signals::BEARING, "unit vector, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Edge, signals::BEARING_RATE, "1/s, body frame")
        .when("if a later part reads `relative_position_rate`"),
    SignalUse::read::<nalgebra::Vector3<f64>>(
        Bus::Edge,
        cohort::build::FORMATION_OFFSET,
        "m, inertial (the engine writes it)",
    ),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_ESTIMATE, "m"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, body frame (ζ̂ = σ r̂)"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION_RATE, "m/s, body frame")
        .when("if a later part reads it"),
    SignalUse::write::<f64>(Bus::Edge, signals::EXCITATION, "1/s, ∫ΦᵀΦ dt").when("with `excitation`"),
    SignalUse::write::<f64>(Bus::Edge, signals::EXCITATION_WINDOW, "1/s, over the window").when("with `excitation`"),
    SignalUse::write::<f64>(
        Bus::Edge,
        signals::EXCITATION_CAPACITY,
        "m, the range error the excitation is sure to have removed",
    )
    .when("with `excitation`"),
];

#[inline]
fn v3<R: Real>(z: &[R], at: usize) -> Vector3<R> {
    Vector3::new(z[at], z[at + 1], z[at + 2])
}

impl RangeObserver {
    /// w_ij = R(η_i)ᵀ ξ̇_j − ν_i of (14), from what is on board and what j sends (inlined into
    /// the wide code that calls it: out of line it ran two-wide).
    #[inline(always)]
    fn relative_velocity<R: Real>(&self, io: &EdgeIo<'_, R>) -> Vector3<R> {
        let r = self.rotation.load(io.agent_bus);
        r.transpose() * io.neighbor.load(self.neighbor_velocity) - self.body_velocity.load(io.agent_bus)
    }

    fn start_filters<R: Real>(&self, io: &EdgeIo<'_, R>, z: &mut [R]) {
        let sigma = self.bearing.load(io.edge_bus);
        z[1..4].copy_from_slice(sigma.as_slice());
        z[4..13].fill(R::zero());
    }

    fn start_monitor<R: Real>(&self, z: &mut [R]) {
        z[13..].fill(R::zero());
    }
}

/// Written once over the run's scalar: one run, or four side by side.
impl<R: Real> EdgeObserver<R> for RangeObserver {
    fn state_dim(&self) -> usize {
        13 + if self.monitor.is_some() { MONITOR_STATES } else { 0 }
    }

    fn init(&self, io: &EdgeIo<'_, R>, z: &mut [R]) {
        z[0] = self.initial_range.at(&self.offset.load(io.edge_bus));
        self.start_filters(io, z);
        self.start_monitor(z);
    }

    /// Under the freeze policy: the filters restart as at t = 0, r̂ and the monitor are kept.
    fn restart(&self, io: &EdgeIo<'_, R>, z: &mut [R]) {
        self.start_filters(io, z);
    }

    fn in_lanes(&self) -> Option<&dyn EdgeObserver<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn EdgeObserver<Dual4>> {
        Some(self)
    }

    fn evaluate(&self, io: &mut EdgeIo<'_, R>, z: &[R], dz: &mut [R]) {
        R::wide(
            #[inline(always)]
            || {
                // α v is v α: a product of two doubles is the same bits in either order
                let alpha = R::splat(self.alpha);
                let sigma = self.bearing.load(io.edge_bus);
                let omega = self.angular_rate.load(io.agent_bus);
                let w = self.relative_velocity(io);
                let (r_hat, y, p, a, b) = (z[0], v3(z, 1), v3(z, 4), v3(z, 7), v3(z, 10));

                let phi = (sigma - y) * alpha + p * alpha;
                let sw = sigma.dot(&w);
                let projected_w = w - sigma * sw; // (I − σσᵀ) w
                let surface = phi.dot(&(phi * r_hat - a - b * alpha));
                let r_hat_dot = sw - self.sign.apply(surface) * self.gamma;

                dz[0] = r_hat_dot;
                let y_dot = (sigma - y) * alpha;
                let p_dot = p * -alpha + omega.cross(&sigma);
                let a_dot = a * -alpha + phi * sw;
                let b_dot = b * -alpha + projected_w;
                dz[1..4].copy_from_slice(y_dot.as_slice());
                dz[4..7].copy_from_slice(p_dot.as_slice());
                dz[7..10].copy_from_slice(a_dot.as_slice());
                dz[10..13].copy_from_slice(b_dot.as_slice());

                if let Some(m) = &self.monitor {
                    m.monitor.derivative(norm_squared(&phi), &z[13..], &mut dz[13..]);
                    m.integral.store(io.edge_bus, z[13]);
                    m.window.store(io.edge_bus, z[14]);
                    m.capacity.store(io.edge_bus, z[15] * self.gamma);
                }
                self.outputs.write(io.edge_bus, sigma * r_hat, r_hat);
                if let (Some(rate), Some(bearing_rate)) = (self.relative_position_rate, self.bearing_rate) {
                    let sigma_dot = bearing_rate.load(io.edge_bus);
                    rate.store(io.edge_bus, sigma_dot * r_hat + sigma * r_hat_dot);
                }
            },
        )
    }
}
