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
//!        F = [−ρ (gᵀu I + g uᵀ)   ρ′ (I − g gᵀ) u]     G = [ρ (I − g gᵀ)]
//!            [c′ uᵀ               (dc′/dc) gᵀu   ],         [c′ gᵀ       ],
//!        dc′/dc = −2ρ for c = ρ, −ρ for c = ln r.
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

use nalgebra::{Matrix2, Matrix3, Matrix3x4, Matrix4, Matrix4x2, Matrix4x3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::range_estimate::{InitialRange, NeighborVelocity, RangeOutputs, tangent_plane};
use crate::signals;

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
}

fn predict_messages_default() -> bool {
    true
}

/// The coordinate c in which the filter carries the range r (its error is Gaussian in c).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum RangeCoordinate {
    /// c = ln r (logarithmic polar coordinates: Mallick et al. compare both).
    #[default]
    LogRange,
    /// c = ρ = 1/r (Aidala & Hammel's modified spherical coordinates).
    InverseRange,
}

impl RangeCoordinate {
    /// c of a range r.
    fn of_range(self, r: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => 1.0 / r,
            RangeCoordinate::LogRange => r.ln(),
        }
    }

    /// ρ(c), kept at or above the smallest inverse range.
    fn inverse_range(self, c: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => c,
            RangeCoordinate::LogRange => (-c).exp(),
        }
        .max(MIN_INVERSE_RANGE)
    }

    /// c, or the c of the smallest inverse range if c is beyond it.
    fn clamp(self, c: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => c.max(MIN_INVERSE_RANGE),
            RangeCoordinate::LogRange => c.min(-MIN_INVERSE_RANGE.ln()),
        }
    }

    /// dc/dr at ρ: −ρ² or ρ. Then ċ = (dc/dr) gᵀu, and σ_r = σ_c / |dc/dr|.
    fn per_range(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => -rho * rho,
            RangeCoordinate::LogRange => rho,
        }
    }

    /// dρ/dc at ρ: 1 or −ρ.
    fn inverse_range_per_c(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => 1.0,
            RangeCoordinate::LogRange => -rho,
        }
    }

    /// ∂ċ/∂c for ċ = (dc/dr)(ρ) gᵀu: −2ρ gᵀu or −ρ gᵀu (the factor of gᵀu).
    fn rate_per_c(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => -2.0 * rho,
            RangeCoordinate::LogRange => -rho,
        }
    }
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
    SignalUse::read::<Vector3<f64>>(Bus::Edge, cohort::build::FORMATION_OFFSET, "m, inertial (the engine writes it)"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial")
        .when("with `predict_messages` (the default)"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_ESTIMATE, "m, 1/ρ(c)"),
    SignalUse::write::<f64>(Bus::Edge, signals::RANGE_STD, "m, σ_c/|dc/dr|"),
    SignalUse::write::<Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, body frame (Rᵀ g/ρ)"),
    SignalUse::write::<Matrix3<f64>>(Bus::Edge, signals::RELATIVE_POSITION_COVARIANCE, "m², body frame"),
];

/// z = (g (3), c, the upper triangle of P (10), row by row).
const DIM: usize = 14;

/// The smallest inverse range an update may leave (1 km).
const MIN_INVERSE_RANGE: f64 = 1e-3;

/// The filter's state unpacked: the bearing, the range's coordinate c and the covariance of
/// (δg, δc).
#[derive(Clone, Copy)]
struct Estimate {
    g: Vector3<f64>,
    c: f64,
    p: Matrix4<f64>,
    coordinate: RangeCoordinate,
}

impl Estimate {
    fn load(z: &[f64], coordinate: RangeCoordinate) -> Self {
        let g = Vector3::new(z[0], z[1], z[2]);
        let n = g.norm();
        let mut p = Matrix4::zeros();
        let mut k = 4;
        for r in 0..4 {
            for c in r..4 {
                p[(r, c)] = z[k];
                p[(c, r)] = z[k];
                k += 1;
            }
        }
        Estimate { g: if n > 0.0 { g / n } else { g }, c: z[3], p, coordinate }
    }

    /// ρ(c).
    fn rho(&self) -> f64 {
        self.coordinate.inverse_range(self.c)
    }

    /// σ_r = σ_c / |dc/dr|, m.
    fn range_std(&self) -> f64 {
        self.p[(3, 3)].max(0.0).sqrt() / self.coordinate.per_range(self.rho()).abs()
    }

    fn store(&self, z: &mut [f64]) {
        z[..3].copy_from_slice(self.g.as_slice());
        z[3] = self.c;
        store_symmetric(&self.p, &mut z[4..]);
    }

    /// q = g/ρ and its covariance J P Jᵀ, both inertial, with J = [I/ρ  −g (dρ/dc)/ρ²].
    fn relative_position(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let rho = self.rho();
        let mut j = Matrix3x4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() / rho));
        j.set_column(3, &(-self.g * (self.coordinate.inverse_range_per_c(rho) / (rho * rho))));
        (self.g / rho, j * self.p * j.transpose())
    }
}

fn store_symmetric(p: &Matrix4<f64>, out: &mut [f64]) {
    let mut k = 0;
    for r in 0..4 {
        for c in r..4 {
            out[k] = 0.5 * (p[(r, c)] + p[(c, r)]);
            k += 1;
        }
    }
}

/// Π = diag(I − g gᵀ, 1): carries a covariance to the tangent plane of g.
fn tangent_projection(g: &Vector3<f64>) -> Matrix4<f64> {
    let mut pi = Matrix4::identity();
    pi.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() - g * g.transpose()));
    pi
}

/// (S1)–(S3): the time derivative of the estimate and of P for the relative velocity u, in
/// the range coordinate c (ċ = c′ gᵀu with c′ = dc/dr, −ρ² for c = ρ, ρ for c = ln r).
fn predict(e: &Estimate, u: &Vector3<f64>, velocity_noise: f64) -> (Vector3<f64>, f64, Matrix4<f64>) {
    let (g, rho, coordinate) = (e.g, e.rho(), e.coordinate);
    let c_per_r = coordinate.per_range(rho);
    let across = Matrix3::identity() - g * g.transpose();
    let gu = g.dot(u);
    let mut f = Matrix4::zeros();
    f.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-(Matrix3::identity() * gu + g * u.transpose()) * rho));
    f.fixed_view_mut::<3, 1>(0, 3).copy_from(&(across * u * coordinate.inverse_range_per_c(rho)));
    f.fixed_view_mut::<1, 3>(3, 0).copy_from(&(u.transpose() * c_per_r));
    f[(3, 3)] = coordinate.rate_per_c(rho) * gu;
    let mut gm = Matrix4x3::zeros();
    gm.fixed_view_mut::<3, 3>(0, 0).copy_from(&(across * rho));
    gm.fixed_view_mut::<1, 3>(3, 0).copy_from(&(g.transpose() * c_per_r));
    let p_dot = f * e.p + e.p * f.transpose() + gm * gm.transpose() * velocity_noise;
    (across * u * rho, c_per_r * gu, p_dot)
}

/// (U1)–(U5): the estimate after a frame whose inertial bearing is `measured`, for a bearing
/// error of variance `bearing_var` per tangent component.
fn correct(e: &Estimate, measured: &Vector3<f64>, bearing_var: f64) -> Estimate {
    let t = tangent_plane(&e.g);
    let y = t.transpose() * measured;
    let mut h = nalgebra::Matrix2x4::zeros();
    h.fixed_view_mut::<2, 3>(0, 0).copy_from(&t.transpose());
    let s = h * e.p * h.transpose() + Matrix2::identity() * bearing_var;
    let Some(s_inv) = s.try_inverse() else {
        return *e;
    };
    let k: Matrix4x2<f64> = e.p * h.transpose() * s_inv;
    let dx: Vector4<f64> = k * y;
    let g = (e.g + dx.fixed_rows::<3>(0)).normalize();
    let c = e.coordinate.clamp(e.c + dx[3]);
    let a = Matrix4::identity() - k * h;
    let p = a * e.p * a.transpose() + k * k.transpose() * bearing_var;
    let pi = tangent_projection(&g);
    Estimate { g, c, p: pi * p * pi.transpose(), coordinate: e.coordinate }
}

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
        DIM
    }

    /// g(0) = R σ(0), c(0) = c(r̂(0)); P(0) = diag(σ_b² (I − g gᵀ), (c′ σ_r)²), c′ = dc/dr.
    fn init(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        let r0 = self.initial_range.at(&self.offset.get(io.edge_bus));
        let g = self.inertial_bearing(io);
        let mut p = tangent_projection(&g) * self.bearing_var;
        p[(3, 3)] = (self.coordinate.per_range(1.0 / r0) * self.initial_range_std).powi(2);
        Estimate { g, c: self.coordinate.of_range(r0), p, coordinate: self.coordinate }.store(z);
    }

    fn takes_updates(&self) -> bool {
        true
    }

    fn update(&self, io: &EdgeIo<'_>, event: UpdateEvent, z: &mut [f64]) {
        if event.sample {
            correct(&Estimate::load(z, self.coordinate), &self.inertial_bearing(io), self.bearing_var).store(z);
        }
    }

    /// (S1)–(S3), and the outputs.
    fn evaluate(&self, io: &mut EdgeIo<'_>, z: &[f64], dz: &mut [f64]) {
        let e = Estimate::load(z, self.coordinate);
        let (g_dot, rho_dot, p_dot) = predict(&e, &self.relative_velocity(io), self.velocity_noise);
        dz[..3].copy_from_slice(g_dot.as_slice());
        dz[3] = rho_dot;
        store_symmetric(&p_dot, &mut dz[4..]);
        let r = self.rotation.get(io.agent_bus);
        let (q, cov) = e.relative_position();
        self.outputs.write(io.edge_bus, r.transpose() * q, 1.0 / e.rho());
        self.range_std.set(io.edge_bus, e.range_std());
        self.covariance.set(io.edge_bus, r.transpose() * cov * r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(g: Vector3<f64>, rho: f64, bearing_var: f64, rho_var: f64) -> Estimate {
        let mut p = tangent_projection(&g) * bearing_var;
        p[(3, 3)] = rho_var;
        Estimate { g, c: rho, p, coordinate: RangeCoordinate::InverseRange }
    }

    #[test]
    fn a_frame_corrects_the_bearing_and_leaves_an_uncorrelated_range_alone() {
        // P = diag(s² (I − g gᵀ), σ_ρ²) and a measured bearing at a small angle ε from g: the
        // gain across is s²/(s² + σ_b²), the gain along ρ is zero (no cross-covariance yet)
        let g = Vector3::new(3.0, 4.0, 0.0).normalize();
        let e = estimate(g, 0.2, 4e-4, 1e-2);
        let t1 = g.cross(&Vector3::z()).normalize();
        let eps = 1e-3;
        let measured = (g + t1 * eps).normalize();
        let bearing_var = 1e-4;
        let after = correct(&e, &measured, bearing_var);
        let moved = t1.dot(&after.g);
        let gain = 4e-4 / (4e-4 + bearing_var);
        assert!((moved - gain * eps / (1.0 + eps * eps).sqrt()).abs() < 1e-9, "{moved}");
        assert_eq!(after.c, 0.2);
        assert!((after.p[(3, 3)] - 1e-2).abs() < 1e-15);
        let across = (t1.transpose() * after.p.fixed_view::<3, 3>(0, 0) * t1)[0];
        assert!((across - 4e-4 * bearing_var / (4e-4 + bearing_var)).abs() < 1e-9, "{across}");
        assert!((after.p.fixed_view::<3, 3>(0, 0) * after.g).norm() < 1e-12, "P stays tangent");
    }

    #[test]
    fn both_range_coordinates_predict_the_same_range_and_the_same_covariance_of_q() {
        // the same physical belief (r = 4 m, σ_r = 0.5 m) in c = ρ and in c = ln r: the same
        // ṙ = gᵀu from (S2), and, to first order, the same J P Jᵀ
        let g = Vector3::new(0.6, 0.0, 0.8);
        let u = Vector3::new(0.3, -1.0, 0.2);
        let r = 4.0;
        let belief = |coordinate: RangeCoordinate| {
            let rho = 1.0 / r;
            let mut p = tangent_projection(&g) * 1e-4;
            p[(3, 3)] = (coordinate.per_range(rho) * 0.5).powi(2);
            Estimate { g, c: coordinate.of_range(r), p, coordinate }
        };
        let (inverse, log) = (belief(RangeCoordinate::InverseRange), belief(RangeCoordinate::LogRange));
        let (_, c_dot_inverse, _) = predict(&inverse, &u, 0.0);
        let (_, c_dot_log, _) = predict(&log, &u, 0.0);
        let r_dot = g.dot(&u);
        assert!((-c_dot_inverse * r * r - r_dot).abs() < 1e-12, "dr/dt from ρ̇");
        assert!((c_dot_log * r - r_dot).abs() < 1e-12, "dr/dt from d(ln r)/dt");
        assert!((inverse.range_std() - 0.5).abs() < 1e-12 && (log.range_std() - 0.5).abs() < 1e-12);
        let (q_inverse, cov_inverse) = inverse.relative_position();
        let (q_log, cov_log) = log.relative_position();
        assert!((q_inverse - q_log).norm() < 1e-12);
        assert!((cov_inverse - cov_log).norm() < 1e-12, "{cov_inverse} vs {cov_log}");
    }

    #[test]
    fn motion_across_the_bearing_builds_the_cross_covariance_through_which_a_frame_tells_the_range() {
        // u across the bearing: (S3) makes Ṗ_gρ = F_gρ σ_ρ² = u σ_ρ², and a frame then moves ρ
        let g = Vector3::x();
        let e = estimate(g, 0.2, 0.0, 1e-2);
        let u = Vector3::new(0.0, 1.0, 0.0);
        let (g_dot, rho_dot, p_dot) = predict(&e, &u, 0.0);
        assert!((g_dot - Vector3::new(0.0, 0.2, 0.0)).norm() < 1e-15);
        assert_eq!(rho_dot, 0.0);
        assert!((p_dot[(1, 3)] - 1e-2).abs() < 1e-15 && (p_dot[(3, 1)] - 1e-2).abs() < 1e-15);
        assert!(p_dot.row(0).norm() < 1e-15 && p_dot.row(2).norm() < 1e-15);
        // along the bearing the motion tells nothing: F_gρ = 0
        let (_, rho_dot, p_dot) = predict(&e, &Vector3::x(), 0.0);
        assert!((rho_dot + 0.04).abs() < 1e-15);
        assert!(p_dot.fixed_view::<3, 1>(0, 3).norm() < 1e-15);
    }

    #[test]
    fn the_covariance_of_q_is_the_range_variance_along_and_the_bearing_variance_across() {
        // J P Jᵀ = (s²/ρ²)(I − g gᵀ) + (σ_ρ/ρ²)² g gᵀ
        let g = Vector3::new(0.0, 0.6, 0.8);
        let e = estimate(g, 0.25, 1e-4, 4e-4);
        let (q, cov) = e.relative_position();
        assert!((q - g * 4.0).norm() < 1e-15);
        let expect = (Matrix3::identity() - g * g.transpose()) * (1e-4 * 16.0) + g * g.transpose() * (4e-4 * 256.0);
        assert!((cov - expect).norm() < 1e-12, "{cov}");
    }
}
