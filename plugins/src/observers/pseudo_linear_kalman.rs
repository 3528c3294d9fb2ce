//! The pseudo-linear Kalman filter of bearing-only tracking (Lindgren & Gong 1978; Aidala 1979;
//! in the form of Nardone, Lindgren & Gong 1984), per edge i←j, with discrete updates at the
//! camera's frames ([`cohort::observer::EdgeObserver::update`]): the classical baseline against
//! which the paper's range observer (16)–(20) and the other estimators are compared.
//!
//! The state is the inertial relative position q = p_j − p_i and its covariance P.
//!
//! - Between frames (prediction), with the neighbour's velocity from its message and the
//!   agent's own (R ξ̇_B, from its sensors), both known:
//!   (P1) q̇ = v_j − v_i,  (P2) Ṗ = Q = q_c I.
//! - At a frame, the measured bearing σ (body frame) gives g = R σ, and (I − g gᵀ) q = 0 is a
//!   linear constraint on q. With T = [t₁ t₂] an orthonormal basis of the plane normal to g, the
//!   pseudo-measurement is y = Tᵀ q = 0 with noise of covariance ‖q‖² σ_b² I₂ (a bearing error
//!   of σ_b rad moves the constraint by r σ_b), and the update is Kalman's:
//!   (U1) S = Tᵀ P T + ‖q̂‖² σ_b² I₂,  (U2) K = P T S⁻¹,  (U3) q̂⁺ = q̂ − K Tᵀ q̂,
//!   (U4) P⁺ = (I − K Tᵀ) P (I − K Tᵀ)ᵀ + ‖q̂‖² σ_b² K Kᵀ (Joseph's form, symmetric).
//!
//! Its known flaw: T is built from the noisy bearing, so the pseudo-measurement's noise is
//! correlated with its "matrix" Tᵀ and the estimate is biased toward a shorter range as noise
//! grows (Aidala & Nardone 1982); the bias vanishes without noise. Range is observable only
//! while the relative motion turns the bearing: a frame corrects q̂ across its bearing only, so
//! in a rigid formation nothing more is learnt along g and the estimate is carried by the
//! prediction (P1), which is exact when the velocities are.
//!
//! Writes `relative_position` (Rᵀ q̂, body frame, what the laws read), `range_estimate` (‖q̂‖)
//! and `range_std` (√(gᵀ P g), m).

use nalgebra::{Matrix2, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::range_estimate::{InitialRange, RangeOutputs, tangent_plane};
use crate::signals;

/// The pseudo-linear Kalman filter of an edge: relative position and its covariance from
/// bearings sampled at a camera's frames, with the velocities of both ends.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PseudoLinearKalmanSpec {
    /// σ_b > 0, the standard deviation of a bearing's error, rad.
    pub bearing_std: f64,
    /// r̂(0), along the first bearing.
    #[serde(default)]
    pub initial_range: InitialRange,
    /// The standard deviation of r̂(0) along the bearing, m (> 0); across it the first bearing's
    /// error, r̂(0) σ_b.
    pub initial_range_std: f64,
    /// q_c ≥ 0, the intensity of the relative position's process noise, m²/s.
    #[serde(default)]
    pub process_noise: f64,
}

/// The built filter.
pub struct PseudoLinearKalman {
    bearing_var: f64,
    initial_range: InitialRange,
    initial_range_var: f64,
    process_noise: f64,
    bearing: Signal<Vector3<f64>, EdgeBus>,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    offset: Signal<Vector3<f64>, EdgeBus>,
    neighbor_velocity: Signal<Vector3<f64>, MessageBus>,
    outputs: RangeOutputs,
    range_std: Signal<f64, EdgeBus>,
}

#[cohort::plugin("PseudoLinearKalman", contract = PSEUDO_LINEAR_KALMAN_SIGNALS)]
impl ObserverSpec for PseudoLinearKalmanSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError> {
        ensure_positive("bearing_std", self.bearing_std)?;
        ensure_positive("initial_range_std", self.initial_range_std)?;
        ensure_non_negative("process_noise", self.process_noise)?;
        self.initial_range.validate("initial_range")?;
        let outputs = RangeOutputs::declare(ctx)?;
        let range_std = ctx.write_edge(signals::RANGE_STD)?;
        ctx.record(Bus::Edge, signals::RANGE_STD, &["range_std"], Role::RangeStd)?;
        Ok(Box::new(PseudoLinearKalman {
            bearing_var: self.bearing_std * self.bearing_std,
            initial_range: self.initial_range,
            initial_range_var: self.initial_range_std * self.initial_range_std,
            process_noise: self.process_noise,
            bearing: {
                let bearing = ctx.read_edge(signals::BEARING)?;
                ctx.require_sampled(Bus::Edge, signals::BEARING);
                bearing
            },
            rotation: ctx.read(signals::ROTATION)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            offset: ctx.read_edge(cohort::build::FORMATION_OFFSET)?,
            neighbor_velocity: ctx.subscribe(signals::VELOCITY)?,
            outputs,
            range_std,
        }))
    }
}

/// What a `PseudoLinearKalman` reads and writes on each edge i←j.
const PSEUDO_LINEAR_KALMAN_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, signals::BEARING, "unit vector, body frame, sampled"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, cohort::build::FORMATION_OFFSET, "m, inertial (the engine writes it)"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_ESTIMATE, "m"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_STD, "m, √(gᵀ P g)"),
    SignalUse::write::<Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, body frame (Rᵀ q̂)"),
];

/// z = (q, the upper triangle of P: xx, xy, xz, yy, yz, zz).
const DIM: usize = 9;

fn covariance(z: &[f64]) -> Matrix3<f64> {
    Matrix3::new(z[3], z[4], z[5], z[4], z[6], z[7], z[5], z[7], z[8])
}

fn store(q: &Vector3<f64>, p: &Matrix3<f64>, z: &mut [f64]) {
    z[..3].copy_from_slice(q.as_slice());
    z[3..].copy_from_slice(&[p[(0, 0)], p[(0, 1)], p[(0, 2)], p[(1, 1)], p[(1, 2)], p[(2, 2)]]);
}

impl PseudoLinearKalman {
    /// g = R σ, the measured bearing in the inertial frame.
    fn inertial_bearing(&self, io: &EdgeIo<'_>) -> Vector3<f64> {
        (self.rotation.get(io.agent_bus) * self.bearing.get(io.edge_bus)).normalize()
    }
}

/// (U1)–(U4): the estimate and covariance after a frame whose inertial bearing is g, for a
/// bearing error of variance `bearing_var`.
fn correct(g: &Vector3<f64>, q: &Vector3<f64>, p: &Matrix3<f64>, bearing_var: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let t = tangent_plane(g);
    let noise = q.norm_squared() * bearing_var;
    let s = t.transpose() * p * t + Matrix2::identity() * noise;
    let Some(s_inv) = s.try_inverse() else { return (*q, *p) };
    let k = p * t * s_inv;
    let q_plus = q - k * (t.transpose() * q);
    let a = Matrix3::identity() - k * t.transpose();
    let p_plus = a * p * a.transpose() + k * k.transpose() * noise;
    (q_plus, 0.5 * (p_plus + p_plus.transpose()))
}

impl EdgeObserver for PseudoLinearKalman {
    fn state_dim(&self) -> usize {
        DIM
    }

    /// q̂(0) = r̂(0) g(0); P(0) = σ_r² g gᵀ + (r̂(0) σ_b)² (I − g gᵀ).
    fn init(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        let r0 = self.initial_range.at(&self.offset.get(io.edge_bus));
        let g = self.inertial_bearing(io);
        let along = g * g.transpose();
        let p = along * self.initial_range_var + (Matrix3::identity() - along) * (r0 * r0 * self.bearing_var);
        store(&(g * r0), &p, z);
    }

    fn takes_updates(&self) -> bool {
        true
    }

    fn update(&self, io: &EdgeIo<'_>, event: UpdateEvent, z: &mut [f64]) {
        if !event.sample {
            return;
        }
        let q = Vector3::new(z[0], z[1], z[2]);
        let (q, p) = correct(&self.inertial_bearing(io), &q, &covariance(z), self.bearing_var);
        store(&q, &p, z);
    }

    /// (P1), (P2), and the outputs.
    fn evaluate(&self, io: &mut EdgeIo<'_>, z: &[f64], dz: &mut [f64]) {
        let r = self.rotation.get(io.agent_bus);
        let q = Vector3::new(z[0], z[1], z[2]);
        let q_dot = io.neighbor.get(self.neighbor_velocity) - r * self.body_velocity.get(io.agent_bus);
        dz[..3].copy_from_slice(q_dot.as_slice());
        let qc = self.process_noise;
        dz[3..].copy_from_slice(&[qc, 0.0, 0.0, qc, 0.0, qc]);
        let range = q.norm();
        let g = if range > 0.0 { q / range } else { Vector3::zeros() };
        self.outputs.write(io.edge_bus, r.transpose() * q, range);
        self.range_std.set(io.edge_bus, (g.transpose() * covariance(z) * g)[0].max(0.0).sqrt());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_removes_the_error_across_the_bearing_and_keeps_p_symmetric_and_positive() {
        // the truth at (3, 4, 0); the estimate 1 m off across the bearing and 0.5 m along it,
        // P = 4 I. With P isotropic, K = 4 T / (4 + n), n = ‖q̂‖² σ_b², so (U3) leaves the error
        // across the bearing n / (4 + n) of what it was and the error along it as it was, and
        // (U4) leaves gᵀ P g = 4 and makes the variance across 4 n / (4 + n)
        let truth = Vector3::new(3.0, 4.0, 0.0);
        let g = truth.normalize();
        let q = truth + Vector3::new(-0.8, 0.6, 0.0) + g * 0.5;
        let p = Matrix3::identity() * 4.0;
        let bearing_var = 1e-6;
        let n = q.norm_squared() * bearing_var;
        let (q_plus, p_plus) = correct(&g, &q, &p, bearing_var);
        let across = (Matrix3::identity() - g * g.transpose()) * (q_plus - truth);
        assert!((across.norm() - n / (4.0 + n)).abs() < 1e-12, "{across}");
        assert!((g.dot(&(q_plus - truth)) - 0.5).abs() < 1e-12);
        assert!((p_plus - p_plus.transpose()).norm() < 1e-15);
        assert!(((g.transpose() * p_plus * g)[0] - 4.0).abs() < 1e-12, "the range's variance stays");
        let t1 = g.cross(&Vector3::z());
        assert!(((t1.transpose() * p_plus * t1)[0] - 4.0 * n / (4.0 + n)).abs() < 1e-12);
        let plane = tangent_plane(&g);
        assert!((plane.transpose() * plane - Matrix2::identity()).norm() < 1e-15);
        assert!((plane.transpose() * g).norm() < 1e-15);
    }
}
