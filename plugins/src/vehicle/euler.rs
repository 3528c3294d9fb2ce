//! Euler-angle kinematics: the rotation R(η) of (3) and the rate matrix T(η) of (4), with
//! η = (φ, θ, ψ) roll, pitch, yaw in the ZYX convention, so that ξ̇ = R(η) ν and η̇ = T(η) ω (2).
//!
//! T(η) is singular at θ = ±π/2; the paper restricts |θ| < π/2.

use nalgebra::{Matrix3, Vector3};

/// Sines, cosines and the tangent of one set of Euler angles, computed once.
#[derive(Clone, Copy, Debug)]
pub struct EulerTrig {
    /// sin φ, cos φ
    pub sphi: f64,
    /// cos φ
    pub cphi: f64,
    /// sin θ
    pub stheta: f64,
    /// cos θ
    pub ctheta: f64,
    /// sin ψ
    pub spsi: f64,
    /// cos ψ
    pub cpsi: f64,
}

impl EulerTrig {
    /// The trigonometry of η.
    #[inline]
    pub fn new(eta: &Vector3<f64>) -> Self {
        let (sphi, cphi) = eta.x.sin_cos();
        let (stheta, ctheta) = eta.y.sin_cos();
        let (spsi, cpsi) = eta.z.sin_cos();
        EulerTrig { sphi, cphi, stheta, ctheta, spsi, cpsi }
    }

    /// R(η) of (3): body to inertial.
    #[inline]
    pub fn rotation(&self) -> Matrix3<f64> {
        let EulerTrig { sphi, cphi, stheta, ctheta, spsi, cpsi } = *self;
        Matrix3::new(
            ctheta * cpsi,
            sphi * stheta * cpsi - cphi * spsi,
            cphi * stheta * cpsi + sphi * spsi,
            ctheta * spsi,
            sphi * stheta * spsi + cphi * cpsi,
            cphi * stheta * spsi - sphi * cpsi,
            -stheta,
            sphi * ctheta,
            cphi * ctheta,
        )
    }

    /// T(η) of (4): η̇ = T(η) ω.
    #[inline]
    pub fn rate_matrix(&self) -> Matrix3<f64> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let ttheta = stheta / ctheta;
        Matrix3::new(1.0, sphi * ttheta, cphi * ttheta, 0.0, cphi, -sphi, 0.0, sphi / ctheta, cphi / ctheta)
    }

    /// T(η)⁻¹: ω = T(η)⁻¹ η̇ (defined for every θ).
    #[inline]
    pub fn rate_matrix_inverse(&self) -> Matrix3<f64> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        Matrix3::new(1.0, 0.0, -stheta, 0.0, cphi, sphi * ctheta, 0.0, -sphi, cphi * ctheta)
    }

    /// Ṫ(η, η̇) = dT(η(t))/dt.
    #[inline]
    pub fn rate_matrix_derivative(&self, eta_dot: &Vector3<f64>) -> Matrix3<f64> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let (dphi, dtheta) = (eta_dot.x, eta_dot.y);
        let ttheta = stheta / ctheta;
        let sec2 = 1.0 / (ctheta * ctheta);
        Matrix3::new(
            0.0,
            cphi * dphi * ttheta + sphi * sec2 * dtheta,
            -sphi * dphi * ttheta + cphi * sec2 * dtheta,
            0.0,
            -sphi * dphi,
            -cphi * dphi,
            0.0,
            (cphi * dphi + sphi * ttheta * dtheta) / ctheta,
            (-sphi * dphi + cphi * ttheta * dtheta) / ctheta,
        )
    }
}

/// The skew-symmetric matrix a× of (1): a× b = a × b.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn eta_strategy() -> impl Strategy<Value = Vector3<f64>> {
        (-1.4f64..1.4, -1.4f64..1.4, -6.0f64..6.0).prop_map(|(a, b, c)| Vector3::new(a, b, c))
    }

    proptest! {
        #[test]
        fn rotation_is_orthonormal_and_agrees_with_nalgebra(eta in eta_strategy()) {
            let r = EulerTrig::new(&eta).rotation();
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
            // the same ZYX convention as nalgebra's roll-pitch-yaw
            let n = nalgebra::Rotation3::from_euler_angles(eta.x, eta.y, eta.z);
            prop_assert!((r - n.matrix()).norm() < 1e-12);
        }

        #[test]
        fn rate_matrix_maps_body_rates_to_euler_rates(eta in eta_strategy(), w in proptest::array::uniform3(-2.0f64..2.0)) {
            // Ṙ = R ω× must hold with η̇ = T ω: check by a central difference of R along η̇
            let w = Vector3::from(w);
            let trig = EulerTrig::new(&eta);
            let eta_dot = trig.rate_matrix() * w;
            let h = 1e-6;
            let rp = EulerTrig::new(&(eta + h * eta_dot)).rotation();
            let rm = EulerTrig::new(&(eta - h * eta_dot)).rotation();
            let r_dot = (rp - rm) / (2.0 * h);
            prop_assert!((r_dot - trig.rotation() * skew(&w)).norm() < 1e-6);
            prop_assert!((trig.rate_matrix_inverse() * trig.rate_matrix() - Matrix3::identity()).norm() < 1e-9);
        }

        #[test]
        fn rate_matrix_derivative_matches_a_finite_difference(eta in eta_strategy(), d in proptest::array::uniform3(-2.0f64..2.0)) {
            let d = Vector3::from(d);
            let h = 1e-6;
            let tp = EulerTrig::new(&(eta + h * d)).rate_matrix();
            let tm = EulerTrig::new(&(eta - h * d)).rate_matrix();
            let fd = (tp - tm) / (2.0 * h);
            let exact = EulerTrig::new(&eta).rate_matrix_derivative(&d);
            prop_assert!((fd - exact).norm() < 1e-5 * (1.0 + exact.norm()), "fd {} exact {}", fd, exact);
        }
    }
}
