//! The state of `SphericalKalman` and its equations: the estimate (g, c, P), the prediction
//! (S1)–(S3) between frames and the update (U1)–(U5) at a frame (see `mod.rs`).

use nalgebra::{Matrix2, Matrix2x4, Matrix3, Matrix3x4, Matrix4, Matrix4x2, Matrix4x3, Vector2, Vector3, Vector4};

use super::range_coordinate::RangeCoordinate;
use crate::observers::range_estimate::tangent_plane;

/// The filter's state unpacked: the bearing, the range's coordinate c and the covariance of
/// (δg, δc).
#[derive(Clone, Copy)]
pub(super) struct Estimate {
    pub(super) g: Vector3<f64>,
    pub(super) c: f64,
    pub(super) p: Matrix4<f64>,
    pub(super) coordinate: RangeCoordinate,
}

impl Estimate {
    pub(super) fn load(z: &[f64], coordinate: RangeCoordinate) -> Self {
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
    pub(super) fn rho(&self) -> f64 {
        self.coordinate.inverse_range(self.c)
    }

    /// σ_r = σ_c / |dc/dr|, m.
    pub(super) fn range_std(&self) -> f64 {
        self.p[(3, 3)].max(0.0).sqrt() / self.coordinate.per_range(self.rho()).abs()
    }

    pub(super) fn store(&self, z: &mut [f64]) {
        z[..3].copy_from_slice(self.g.as_slice());
        z[3] = self.c;
        store_symmetric(&self.p, &mut z[4..]);
    }

    /// q = g/ρ and its covariance J P Jᵀ, both inertial, with J = [I/ρ  −g (dρ/dc)/ρ²].
    pub(super) fn relative_position(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let j = self.position_jacobian();
        (self.g / self.rho(), j * self.p * j.transpose())
    }

    /// J = ∂q/∂(δg, δc) = [I/ρ  −g (dρ/dc)/ρ²], q = g/ρ(c).
    pub(super) fn position_jacobian(&self) -> Matrix3x4<f64> {
        let rho = self.rho();
        let mut j = Matrix3x4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() / rho));
        j.set_column(3, &(-self.g * (self.coordinate.inverse_range_per_c(rho) / (rho * rho))));
        j
    }
}

pub(super) fn store_symmetric(p: &Matrix4<f64>, out: &mut [f64]) {
    let mut k = 0;
    for r in 0..4 {
        for c in r..4 {
            out[k] = 0.5 * (p[(r, c)] + p[(c, r)]);
            k += 1;
        }
    }
}

/// Π = diag(I − g gᵀ, 1): carries a covariance to the tangent plane of g.
pub(super) fn tangent_projection(g: &Vector3<f64>) -> Matrix4<f64> {
    let mut pi = Matrix4::identity();
    pi.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() - g * g.transpose()));
    pi
}

/// (S1)–(S3): the time derivative of the estimate and of P for the relative velocity u, in
/// the range coordinate c (ċ = c′ gᵀu with c′ = dc/dr, −ρ² for c = ρ, ρ for c = ln r).
pub(super) fn predict(e: &Estimate, u: &Vector3<f64>, velocity_noise: f64) -> (Vector3<f64>, f64, Matrix4<f64>) {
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
pub(super) fn correct(e: &Estimate, measured: &Vector3<f64>, bearing_var: f64) -> Estimate {
    let t = tangent_plane(&e.g);
    let y = t.transpose() * measured;
    let mut h = Matrix2x4::zeros();
    h.fixed_view_mut::<2, 3>(0, 0).copy_from(&t.transpose());
    kalman_step(e, &h, &y, bearing_var)
}

/// (U2)–(U5) for an innovation `y` in a tangent plane, its matrix H on (δg, δc) and the
/// variance `noise_var` of each of its components.
pub(super) fn kalman_step(e: &Estimate, h: &Matrix2x4<f64>, y: &Vector2<f64>, noise_var: f64) -> Estimate {
    let s = h * e.p * h.transpose() + Matrix2::identity() * noise_var;
    let Some(s_inv) = s.try_inverse() else {
        return *e;
    };
    let k: Matrix4x2<f64> = e.p * h.transpose() * s_inv;
    let dx: Vector4<f64> = k * y;
    let g = (e.g + dx.fixed_rows::<3>(0)).normalize();
    let c = e.coordinate.clamp(e.c + dx[3]);
    let a = Matrix4::identity() - k * h;
    let p = a * e.p * a.transpose() + k * k.transpose() * noise_var;
    let pi = tangent_projection(&g);
    Estimate { g, c, p: pi * p * pi.transpose(), coordinate: e.coordinate }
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
