//! What a vehicle's controllers may know of it: its mass, inertia, damping, weight and thrust
//! axis, and the dynamics (5)–(7) they invert, over the run's scalar.

use nalgebra::{Matrix3, Vector3};

use cohort::lane::{Real, splat_vector, zeros3};

use super::euler::EulerTrig;
use super::spatial_vehicle::Axis;

/// The physical parameters of a vehicle, as its controllers need them.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// m, kg.
    pub mass: f64,
    /// diag(I), kg m².
    pub inertia: Vector3<f64>,
    /// diag(D_ν).
    pub linear_damping: Vector3<f64>,
    /// diag(D_ω).
    pub angular_damping: Vector3<f64>,
    /// G = m g − B ĝ, N (inertial).
    pub weight: Vector3<f64>,
    /// The thrust axis.
    pub thrust_axis: Axis,
}

impl VehicleParams {
    /// D_ξ(η) = R D_ν Rᵀ / m of (6).
    #[inline]
    pub fn inertial_damping<R: Real>(&self, r: &Matrix3<R>) -> Matrix3<R> {
        r * Matrix3::from_diagonal(&splat_vector(&self.linear_damping)) * r.transpose() / R::splat(self.mass)
    }

    /// D_ξ(η) ξ̇ = R D_ν ν / m for the body velocity ν = Rᵀ ξ̇, without forming D_ξ (zero when
    /// the vehicle has no linear damping). Inlined into the wide code that calls it: out of line
    /// it ran two-wide.
    #[inline(always)]
    pub fn damping_acceleration<R: Real>(&self, r: &Matrix3<R>, body_velocity: &Vector3<R>) -> Vector3<R> {
        if self.linear_damping == zeros3() {
            return zeros3();
        }
        r * splat_vector(&self.linear_damping).component_mul(body_velocity) / R::splat(self.mass)
    }

    /// τ from τ̃ (the definition after (7), solved for τ):
    /// τ = ω × (I ω) + D_ω ω + I T(η)⁻¹ (τ̃ − Ṫ(η) ω).
    ///
    /// Inlined into its caller's wide code (the attitude cascade's): as a call of its own, its
    /// arguments and result went through memory.
    #[inline(always)]
    pub fn torque_for<R: Real>(
        &self,
        trig: &EulerTrig<R>,
        eta_dot: &Vector3<R>,
        omega: &Vector3<R>,
        tau_tilde: &Vector3<R>,
    ) -> Vector3<R> {
        let (inertia, damping) = (splat_vector(&self.inertia), splat_vector(&self.angular_damping));
        let i_omega = inertia.component_mul(omega);
        let t_dot_omega = trig.rate_matrix_derivative_times(eta_dot, omega);
        omega.cross(&i_omega)
            + damping.component_mul(omega)
            + inertia.component_mul(&(trig.rate_matrix_inverse() * (tau_tilde - t_dot_omega)))
    }

    /// τ̃ = Ṫ(η) ω − T(η) I⁻¹ [ω × (I ω) + D_ω ω − τ], the definition after (7).
    pub fn euler_acceleration_for<R: Real>(
        &self,
        trig: &EulerTrig<R>,
        eta_dot: &Vector3<R>,
        omega: &Vector3<R>,
        tau: &Vector3<R>,
    ) -> Vector3<R> {
        let inertia = splat_vector(&self.inertia);
        let i_omega = inertia.component_mul(omega);
        let rhs = omega.cross(&i_omega) + splat_vector(&self.angular_damping).component_mul(omega) - tau;
        trig.rate_matrix_derivative_times(eta_dot, omega) - trig.euler_rate(&rhs.component_div(&inertia))
    }

    /// The inertial acceleration (6) under thrust acceleration u (m/s²) along the thrust axis.
    #[inline]
    pub fn acceleration<R: Real>(&self, r: &Matrix3<R>, thrust_accel: R, velocity: &Vector3<R>) -> Vector3<R> {
        r.column(self.thrust_axis.index()) * thrust_accel + splat_vector(&(self.weight / self.mass))
            - self.damping_acceleration(r, &(r.transpose() * velocity))
    }
}
