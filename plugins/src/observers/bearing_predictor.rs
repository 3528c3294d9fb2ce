//! `BearingPredictor`: an inter-sample bearing predictor in front of any edge observer that
//! reads `bearing` (the paper's range observer among them), as `Noisy` is in front of a sensor.
//!
//! A camera gives σ_ij at its frames and the sample-and-hold keeps it still between them, while
//! the true bearing moves by the kinematics (15). The predictor carries its own bearing σ̂ (the
//! receiver's body frame) and, between frames, integrates (15) with the wrapped observer's range
//! estimate r̂ (`range_estimate`):
//!
//! ```text
//! (P1)  dσ̂/dt = −ω_i × σ̂ + (I − σ̂ σ̂ᵀ) ŵ / r̂,     ŵ = R(η_i)ᵀ ξ̇_j − ν_i      (14)–(15)
//! ```
//!
//! with the agent's gyro ω_i, attitude R(η_i) and body velocity ν_i, and the neighbour's
//! velocity ξ̇_j from its message, predicted to the present with its acceleration and age on a
//! link with delays. At each frame σ̂ is corrected toward the measured σ:
//!
//! ```text
//! (P2)  σ̂⁺ = (σ̂⁻ + k (σ − σ̂⁻)) / |σ̂⁻ + k (σ − σ̂⁻)|,     0 < k ≤ 1
//! ```
//!
//! (k = 1, the default, restarts the prediction from each frame; a smaller k averages the
//! frames' noise at the cost of lag). The wrapped observer reads σ̂ where it asks for `bearing`,
//! and σ̂̇ of (P1) where it asks for `bearing_rate` ([`BuildContext::build_wrapped_reading`]):
//! it sees a bearing that moves between frames as the true one does, to first order in the
//! range error and the velocities' errors. (P1) keeps |σ̂| = 1: both of its terms are normal to
//! σ̂.
//!
//! The wrapped observer must read the bearing continuously (not at its samples: it would see
//! no frames) and take no discrete updates of its own, and it must estimate the range
//! (`range_estimate`), which (P1) needs. Where it asks for `bearing_rate`, (P1) needs r̂ before
//! the observer has computed it: the observer is then evaluated twice, the first time for r̂
//! (with the rate of the r̂ it wrote last), the second with the rate of that r̂.
//!
//! State layout: `[σ̂ (3)]`, then the wrapped observer's state.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::range_estimate::NeighborVelocity;
use crate::signals;

/// An inter-sample bearing predictor feeding a wrapped edge observer.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BearingPredictorSpec {
    /// The observer fed with the predicted bearing (`{"RangeObserver": (...)}`).
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub observer: Box<dyn ObserverSpec>,
    /// k of (P2), in (0, 1]: how far each frame moves σ̂ toward the measured bearing; 1 (the
    /// default) restarts the prediction from each frame.
    #[serde(default = "full_correction")]
    pub correction_gain: f64,
    /// Whether the neighbour's velocity is predicted to the present from its message's age with
    /// the acceleration it carries (on a link with delays); on by default.
    #[serde(default = "predict_messages_default")]
    pub predict_messages: bool,
}

fn full_correction() -> f64 {
    1.0
}

fn predict_messages_default() -> bool {
    true
}

/// The built predictor.
pub struct BearingPredictor {
    inner: Box<dyn EdgeObserver>,
    correction_gain: f64,
    bearing: Signal<Vector3<f64>, EdgeBus>,
    predicted: Signal<Vector3<f64>, EdgeBus>,
    predicted_rate: Option<Signal<Vector3<f64>, EdgeBus>>,
    range: Signal<f64, EdgeBus>,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    angular_rate: Signal<Vector3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    neighbor_velocity: NeighborVelocity,
}

/// What the wrapped observer reads in place of the camera's bearing and its rate.
const SERVED: [ServedRead; 2] = [
    ServedRead { bus: Bus::Edge, asked: signals::BEARING, served: signals::PREDICTED_BEARING },
    ServedRead { bus: Bus::Edge, asked: signals::BEARING_RATE, served: signals::PREDICTED_BEARING_RATE },
];

/// The smallest range (P1) divides by, m.
const MIN_RANGE: f64 = 1e-3;

#[cohort::plugin("BearingPredictor", contract = BEARING_PREDICTOR_SIGNALS)]
impl ObserverSpec for BearingPredictorSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError> {
        let k = ensure_positive("correction_gain", self.correction_gain)?;
        if k > 1.0 {
            return Err(BuildError::field(
                "correction_gain",
                format!(
                    "is {k}; a frame moves the prediction at most onto the measured bearing: give a gain in (0, 1]"
                ),
            ));
        }
        let mark = ctx.mark();
        let name = self.observer.typetag_name();
        let inner = ctx
            .build_wrapped_reading(name, &SERVED, |ctx| self.observer.build(ctx))
            .map_err(|e| BuildError::Other(format!("observer ({name}): {e}")))?;
        let served = ctx.served_reads_since(mark);
        let asks = |signal: &str| served.iter().any(|p| p.asked == Some(signal));
        let problem = if !asks(signals::BEARING) {
            Some("does not read `bearing`: there is nothing to predict".to_string())
        } else if let Some(p) = served.iter().find(|p| p.needs_samples) {
            Some(format!(
                "reads `{}` at its samples (it updates at each frame), but the predictor gives it a bearing that moves \
                 between frames: wrap an observer that reads the bearing continuously (RangeObserver), or use {name} alone",
                p.contract_name()
            ))
        } else if inner.takes_updates() {
            Some("takes discrete updates of its own; the predictor feeds only observers that take none".to_string())
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(BuildError::Other(format!("observer ({name}) {problem}")));
        }
        let range = ctx.wrapped_output::<f64, EdgeBus>(signals::RANGE_ESTIMATE).map_err(|_| {
            BuildError::Other(format!(
                "observer ({name}) writes no `range_estimate`, which the prediction (P1) needs: wrap a range estimator"
            ))
        })?;
        let predicted = ctx.write_edge(signals::PREDICTED_BEARING)?;
        ctx.record(
            Bus::Edge,
            signals::PREDICTED_BEARING,
            &["predicted_bearing_x", "predicted_bearing_y", "predicted_bearing_z"],
            Role::Trace,
        )?;
        let predicted_rate =
            if asks(signals::BEARING_RATE) { Some(ctx.write_edge(signals::PREDICTED_BEARING_RATE)?) } else { None };
        let bearing = ctx.read_edge(signals::BEARING)?;
        ctx.require_sampled(Bus::Edge, signals::BEARING);
        Ok(Box::new(BearingPredictor {
            inner,
            correction_gain: k,
            bearing,
            predicted,
            predicted_rate,
            range,
            rotation: ctx.read(signals::ROTATION)?,
            angular_rate: ctx.read(signals::ANGULAR_RATE)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            neighbor_velocity: NeighborVelocity::subscribe(ctx, self.predict_messages)?,
        }))
    }
}

/// What a `BearingPredictor` reads and writes on each edge i←j (besides its observer's).
const BEARING_PREDICTOR_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Agent, signals::ANGULAR_RATE, "rad/s, body frame"),
    SignalUse::read::<Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, signals::BEARING, "unit vector, body frame, sampled"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial")
        .when("with `predict_messages` (the default)"),
    SignalUse::write::<Vector3<f64>>(Bus::Edge, signals::PREDICTED_BEARING, "unit vector, body frame (σ̂)"),
    SignalUse::write::<Vector3<f64>>(Bus::Edge, signals::PREDICTED_BEARING_RATE, "1/s, body frame, (P1)")
        .when("if the observer reads `bearing_rate`"),
];

impl BearingPredictor {
    /// (P1) at σ̂ with the range r̂.
    fn bearing_rate(&self, io: &EdgeIo<'_>, sigma: &Vector3<f64>, range: f64) -> Vector3<f64> {
        let r = self.rotation.get(io.agent_bus);
        let w = r.transpose() * self.neighbor_velocity.at(io.t, &io.neighbor) - self.body_velocity.get(io.agent_bus);
        let omega = self.angular_rate.get(io.agent_bus);
        let range = if range.is_finite() { range.max(MIN_RANGE) } else { MIN_RANGE };
        -omega.cross(sigma) + (w - sigma * sigma.dot(&w)) / range
    }

    /// Calls the wrapped observer's `init` or `restart` on a copy of the edge bus that carries
    /// σ̂ (these take the bus read-only; once per edge start, never per step).
    fn start_inner(&self, io: &EdgeIo<'_>, z: &mut [f64], start: impl Fn(&dyn EdgeObserver, &EdgeIo<'_>, &mut [f64])) {
        let sigma = self.bearing.get(io.edge_bus);
        z[..3].copy_from_slice(sigma.as_slice());
        let mut bus = io.edge_bus.to_boxed();
        self.predicted.set(&mut *bus, sigma);
        if let Some(rate) = self.predicted_rate {
            rate.set(&mut *bus, Vector3::zeros());
        }
        let inner_io = EdgeIo { t: io.t, agent_bus: io.agent_bus, edge_bus: &mut bus, neighbor: io.neighbor };
        start(self.inner.as_ref(), &inner_io, &mut z[3..]);
    }
}

impl EdgeObserver for BearingPredictor {
    fn state_dim(&self) -> usize {
        3 + self.inner.state_dim()
    }

    /// σ̂(0) = σ(0); the wrapped observer starts from it.
    fn init(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        self.start_inner(io, z, |o, io, z| o.init(io, z));
    }

    fn restart(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        self.start_inner(io, z, |o, io, z| o.restart(io, z));
    }

    fn takes_updates(&self) -> bool {
        true
    }

    /// (P2) at a frame.
    fn update(&self, io: &EdgeIo<'_>, event: UpdateEvent, z: &mut [f64]) {
        if event.sample {
            let before = Vector3::new(z[0], z[1], z[2]);
            let moved = before + (self.bearing.get(io.edge_bus) - before) * self.correction_gain;
            let norm = moved.norm();
            if norm > 0.0 {
                z[..3].copy_from_slice((moved / norm).as_slice());
            }
        }
    }

    /// The wrapped observer at σ̂, then (P1) with the range it estimates.
    fn evaluate(&self, io: &mut EdgeIo<'_>, z: &[f64], dz: &mut [f64]) {
        let raw = Vector3::new(z[0], z[1], z[2]);
        let sigma = raw.try_normalize(0.0).unwrap_or(raw);
        self.predicted.set(io.edge_bus, sigma);
        if let Some(rate) = self.predicted_rate {
            // a first evaluation, for r̂, sees the rate of the r̂ the observer wrote last
            let last = self.range.get(io.edge_bus);
            rate.set(io.edge_bus, self.bearing_rate(io, &sigma, last));
        }
        self.inner.evaluate(io, &z[3..], &mut dz[3..]);
        let sigma_dot = self.bearing_rate(io, &sigma, self.range.get(io.edge_bus));
        if let Some(rate) = self.predicted_rate {
            rate.set(io.edge_bus, sigma_dot);
            self.inner.evaluate(io, &z[3..], &mut dz[3..]);
        }
        dz[..3].copy_from_slice(sigma_dot.as_slice());
    }
}
