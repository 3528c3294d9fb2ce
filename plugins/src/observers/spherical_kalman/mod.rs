//! A continuous–discrete extended Kalman filter per edge i←j in spherical coordinates: the unit
//! bearing and a coordinate of the range, either the inverse range of modified spherical
//! coordinates (Aidala & Hammel 1983; in 3-D, Mallick et al., Sensors 2022) or the log-range of
//! log-polar coordinates, with discrete updates at the camera's frames
//! ([`cohort::observer::EdgeObserver::update`]).
//!
//! The state is the inertial bearing g = q/|q| ∈ S² of the relative position q = ξ_j − ξ_i, a
//! coordinate c of its range r = |q| (c = ρ = 1/r, or c = ln r; below ρ = 1/r whichever c is),
//! and the covariance P (4×4) of the error (δg, δc), with δg in the plane tangent to g. The relative velocity u = ξ̇_j − ξ̇_i is an input: the agent's own
//! R ξ̇_B from its sensors and the neighbour's from its message, predicted to the present from
//! its age a = t − t_sent (`MessageView::sent_at`) with the acceleration the message carries,
//! v_j(t) ≈ v_j + a v̇_j.
//!
//! - Between frames (prediction), the kinematics (15) in the inertial frame and their
//!   linearisation, with white velocity noise of intensity q_v (m²/s) on u, written with
//!   c′ = dc/dr (−ρ² for c = ρ, ρ for c = ln r) and ρ′ = dρ/dc (1, or −ρ):
//!   (S1) ġ = ρ (I − g gᵀ) u,  (S2) ċ = c′ gᵀu  (ρ̇ = −ρ² gᵀu; d(ln r)/dt = ρ gᵀu),
//!   (S3) Ṗ = F P + P Fᵀ + q_v G Gᵀ, with
//!
//!   ```text
//!   F = [−ρ (gᵀu I + g uᵀ)   ρ′ (I − g gᵀ) u]     G = [ρ (I − g gᵀ)]
//!       [c′ uᵀ               (dc′/dc) gᵀu   ],         [c′ gᵀ       ],
//!   dc′/dc = −2ρ for c = ρ, −ρ for c = ln r.
//!   ```
//!
//!   The flow keeps g on the sphere and δg in its tangent plane (gᵀ F_gg δg = −ġᵀ δg).
//! - At a frame, the measured bearing σ (body frame) gives g_m = R σ, and its components in an
//!   orthonormal basis T = [t₁ t₂] of the plane tangent to g are the innovation; the update is
//!   Kalman's in that plane, with H = [Tᵀ 0] and the bearing's noise σ_b² I₂:
//!   (U1) y = Tᵀ g_m,  (U2) S = H P Hᵀ + σ_b² I₂,  (U3) K = P Hᵀ S⁻¹,
//!   (U4) g⁺ = (g + K_g y)/|g + K_g y|,  c⁺ = c + K_c y,
//!   (U5) P⁺ = Π [(I − K H) P (I − K H)ᵀ + σ_b² K Kᵀ] Πᵀ, Π = diag(I − g⁺g⁺ᵀ, 1)
//!   (Joseph's form, then carried to the tangent plane of g⁺).
//!
//! Why these coordinates: a frame tells the bearing, never the range, so in the Cartesian
//! filters the unobservable range couples into every component. Here the bearing's error is
//! corrected by each frame whatever the range, and c learns only through the cross-covariance
//! P_gc that the motion builds up in (S3) (through F_gc = ρ′ (I − g gᵀ) u, which vanishes when
//! the relative velocity is along the bearing or zero). In a rigid formation u = 0: P_gc stops
//! growing, the gain in the range direction shrinks with it, and c is held, not driven; its
//! variance grows only by q_v c′² per second. The filter carries no bias from the noise into
//! its measurement matrix (unlike the pseudo-linear filter).
//!
//! Which c: a Gaussian in ρ = 1/r with σ_ρ a good part of ρ (a prior range wrong by metres)
//! puts weight near ρ = 0, r = ∞, and an early frame's linear step can take r̂ there: in one of
//! 20 seeded runs of the paper's scenario with a 30 Hz, 0.5° camera, r̂ jumps from 8.7 m to 30 m
//! at t = 0.27 s and the law flips a quadrotor. A Gaussian in ln r is a factor of uncertainty
//! on the range, and the same 20 runs all form (docs/estimators.md): ln r is the default.
//!
//! Writes `relative_position` (Rᵀ g/ρ, body frame, what the laws read), `range_estimate` (1/ρ),
//! `range_std` (σ_c/|c′|, m) and `relative_position_covariance` (Rᵀ J P Jᵀ R, body frame, m²,
//! with J = [I/ρ  −ρ′ g/ρ²] the Jacobian of q = g/ρ(c)).
//!
//! Files: the estimate and (S1)–(S3), (U1)–(U5) in `estimate.rs`; the range's coordinate in
//! `range_coordinate.rs`; frames that arrive late, fused at the time they were taken from a
//! buffer of the past ((D1)–(D4), `frame_buffer`), in `frame_buffer.rs`.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::range_estimate::{InitialRange, NeighborVelocity, RangeOutputs};
use crate::signals;

mod estimate;
mod frame_buffer;
mod range_coordinate;

use estimate::{Estimate, correct, predict, store_symmetric, tangent_projection};
use frame_buffer::{FrameBuffer, correct_late};
pub use range_coordinate::RangeCoordinate;

/// The modified-spherical-coordinates Kalman filter of an edge: bearing and inverse range with
/// their covariance, from bearings sampled at a camera's frames and the velocities of both ends.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SphericalKalmanSpec {
    /// σ_b > 0, the standard deviation of each tangent component of a bearing's error, rad
    /// (a camera's `Direction(std_deg)`, in radians).
    pub bearing_std: f64,
    /// r̂(0), along the first bearing.
    #[serde(default)]
    pub initial_range: InitialRange,
    /// σ_r > 0, the standard deviation of r̂(0), m; the filter starts with σ_c = |c′| σ_r
    /// (σ_r / r̂(0) in ln r, σ_r / r̂(0)² in ρ).
    pub initial_range_std: f64,
    /// q_v > 0, the intensity of the white noise on the relative velocity u, m²/s (what the
    /// velocities from the sensors and the neighbour's message may miss).
    pub velocity_noise: f64,
    /// The range's coordinate: the log-range ln r of log-polar coordinates (the default), whose
    /// Gaussian is a factor of uncertainty on the range and never reaches r = ∞, or the inverse
    /// range ρ of modified spherical coordinates.
    #[serde(default)]
    pub range_coordinate: RangeCoordinate,
    /// Whether the neighbour's velocity is predicted to the present from its message's age with
    /// the acceleration it carries (on a link with delays); on by default.
    #[serde(default = "predict_messages_default")]
    pub predict_messages: bool,
    /// n: frames delivered up to n samples late (a camera's `latency_frames`) are fused at the
    /// time they were taken, from a buffer of the last n + 1 sample times (13 numbers each:
    /// (D1)–(D4) in `frame_buffer.rs`). 0, the default, fuses each frame as of its delivery,
    /// and assembly rejects a camera whose frames come later than the buffer holds.
    #[serde(default)]
    pub frame_buffer: u32,
}

fn predict_messages_default() -> bool {
    true
}

/// The built filter.
pub struct SphericalKalman {
    bearing_var: f64,
    initial_range: InitialRange,
    initial_range_std: f64,
    velocity_noise: f64,
    coordinate: RangeCoordinate,
    bearing: Signal<Vector3<f64>, EdgeBus>,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    offset: Signal<Vector3<f64>, EdgeBus>,
    neighbor_velocity: NeighborVelocity,
    outputs: RangeOutputs,
    range_std: Signal<f64, EdgeBus>,
    covariance: Signal<Matrix3<f64>, EdgeBus>,
    late: Option<LateFrames>,
}

/// With a `frame_buffer`: the buffer, and when the frame on the bus was taken.
struct LateFrames {
    buffer: FrameBuffer,
    taken: Signal<f64, EdgeBus>,
}

#[cohort::plugin("SphericalKalman", contract = SPHERICAL_KALMAN_SIGNALS)]
impl ObserverSpec for SphericalKalmanSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError> {
        ensure_positive("bearing_std", self.bearing_std)?;
        ensure_positive("initial_range_std", self.initial_range_std)?;
        ensure_positive("velocity_noise", self.velocity_noise)?;
        self.initial_range.validate("initial_range")?;
        let outputs = RangeOutputs::declare(ctx)?;
        let range_std = ctx.write_edge(signals::RANGE_STD)?;
        ctx.record(Bus::Edge, signals::RANGE_STD, &["range_std"], Role::RangeStd)?;
        let covariance = ctx.write_edge(signals::RELATIVE_POSITION_COVARIANCE)?;
        ctx.record(Bus::Edge, signals::RELATIVE_POSITION_COVARIANCE, &COVARIANCE_COLUMNS, Role::PositionCovariance)?;
        let bearing = ctx.read_edge(signals::BEARING)?;
        ctx.require_sampled(Bus::Edge, signals::BEARING);
        ctx.buffer_frames(Bus::Edge, signals::BEARING, self.frame_buffer);
        let late = match self.frame_buffer {
            0 => None,
            n => Some(LateFrames { buffer: FrameBuffer::new(n), taken: ctx.read_edge(signals::BEARING_TAKEN)? }),
        };
        Ok(Box::new(SphericalKalman {
            bearing_var: self.bearing_std * self.bearing_std,
            initial_range: self.initial_range,
            initial_range_std: self.initial_range_std,
            velocity_noise: self.velocity_noise,
            coordinate: self.range_coordinate,
            bearing,
            rotation: ctx.read(signals::ROTATION)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            offset: ctx.read_edge(cohort::build::FORMATION_OFFSET)?,
            neighbor_velocity: NeighborVelocity::subscribe(ctx, self.predict_messages)?,
            outputs,
            range_std,
            covariance,
            late,
        }))
    }
}

/// The columns of the body-frame covariance in `edges.csv`, row by row.
const COVARIANCE_COLUMNS: [&str; 9] =
    ["cov_xx", "cov_xy", "cov_xz", "cov_yx", "cov_yy", "cov_yz", "cov_zx", "cov_zy", "cov_zz"];

/// What a `SphericalKalman` reads and writes on each edge i←j.
const SPHERICAL_KALMAN_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, signals::BEARING, "unit vector, body frame, sampled"),
    SignalUse::read::<f64>(Bus::Edge, signals::BEARING_TAKEN, "s, when the frame was taken")
        .when("with a `frame_buffer`"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, cohort::build::FORMATION_OFFSET, "m, inertial (the engine writes it)"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial")
        .when("with `predict_messages` (the default)"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_ESTIMATE, "m, 1/ρ(c)"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_STD, "m, σ_c/|dc/dr|"),
    SignalUse::write::<Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, body frame (Rᵀ g/ρ)"),
    SignalUse::write::<Matrix3<f64>>(Bus::Edge, signals::RELATIVE_POSITION_COVARIANCE, "m², body frame"),
];

/// z = (g (3), c, the upper triangle of P (10), row by row), then the frame buffer if any.
const DIM: usize = 14;

impl SphericalKalman {
    /// g_m = R σ, the measured bearing in the inertial frame.
    fn inertial_bearing(&self, io: &EdgeIo<'_>) -> Vector3<f64> {
        (self.rotation.get(io.agent_bus) * self.bearing.get(io.edge_bus)).normalize()
    }

    /// u = v_j − v_i, the neighbour's velocity predicted to the present from its message.
    fn relative_velocity(&self, io: &EdgeIo<'_>) -> Vector3<f64> {
        self.neighbor_velocity.at(io.t, &io.neighbor)
            - self.rotation.get(io.agent_bus) * self.body_velocity.get(io.agent_bus)
    }
}

impl EdgeObserver for SphericalKalman {
    fn state_dim(&self) -> usize {
        DIM + self.late.as_ref().map_or(0, |l| l.buffer.dim())
    }

    /// g(0) = R σ(0), c(0) = c(r̂(0)); P(0) = diag(σ_b² (I − g gᵀ), (c′ σ_r)²), c′ = dc/dr.
    fn init(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        let r0 = self.initial_range.at(&self.offset.get(io.edge_bus));
        let g = self.inertial_bearing(io);
        let mut p = tangent_projection(&g) * self.bearing_var;
        p[(3, 3)] = (self.coordinate.per_range(1.0 / r0) * self.initial_range_std).powi(2);
        Estimate { g, c: self.coordinate.of_range(r0), p, coordinate: self.coordinate }.store(z);
        if let Some(late) = &self.late {
            late.buffer.init(&mut z[DIM..], io.t, &self.rotation.get(io.agent_bus));
        }
    }

    fn takes_updates(&self) -> bool {
        true
    }

    /// (U1)–(U5) at a new frame; with a frame buffer, (D1)–(D4) for the frame on the bus at the
    /// time it was taken.
    fn update(&self, io: &EdgeIo<'_>, event: UpdateEvent, z: &mut [f64]) {
        if !event.sample {
            return;
        }
        let Some(late) = &self.late else {
            correct(&Estimate::load(z, self.coordinate), &self.inertial_bearing(io), self.bearing_var).store(z);
            return;
        };
        let (state, buffer) = z.split_at_mut(DIM);
        late.buffer.shift(buffer, io.t, &self.rotation.get(io.agent_bus));
        let taken = late.taken.get(io.edge_bus);
        if taken <= late.buffer.last_fused(buffer) {
            return;
        }
        // a frame older than the buffer (the first after a restart of the camera's pipeline) is
        // not fused; assembly ensures that the buffer holds the camera's latency
        let Some((displacement, rotation)) = late.buffer.at(buffer, taken) else {
            return;
        };
        let measured = (rotation * self.bearing.get(io.edge_bus)).normalize();
        let e = Estimate::load(state, self.coordinate);
        let age = io.t - taken;
        correct_late(&e, &measured, &displacement, age, self.velocity_noise, self.bearing_var).store(state);
        late.buffer.set_last_fused(buffer, taken);
    }

    /// (S1)–(S3), and the outputs.
    fn evaluate(&self, io: &mut EdgeIo<'_>, z: &[f64], dz: &mut [f64]) {
        let e = Estimate::load(z, self.coordinate);
        let u = self.relative_velocity(io);
        let (g_dot, rho_dot, p_dot) = predict(&e, &u, self.velocity_noise);
        dz[..3].copy_from_slice(g_dot.as_slice());
        dz[3] = rho_dot;
        store_symmetric(&p_dot, &mut dz[4..DIM]);
        if let Some(late) = &self.late {
            late.buffer.derivative(&mut dz[DIM..], &u);
        }
        let r = self.rotation.get(io.agent_bus);
        let (q, cov) = e.relative_position();
        self.outputs.write(io.edge_bus, r.transpose() * q, 1.0 / e.rho());
        self.range_std.set(io.edge_bus, e.range_std());
        self.covariance.set(io.edge_bus, r.transpose() * cov * r);
    }
}
