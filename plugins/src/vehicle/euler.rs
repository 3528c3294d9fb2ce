//! Euler-angle kinematics: the rotation R(η) of (3) and the rate matrix T(η) of (4), with
//! η = (φ, θ, ψ) roll, pitch, yaw in the ZYX convention, so that ξ̇ = R(η) ν and η̇ = T(η) ω (2).
//!
//! T(η) is singular at θ = ±π/2; the paper restricts |θ| < π/2.

use nalgebra::{Matrix3, Vector3};

use cohort::lane::{Blend, Real, choose};
use cohort::signal::{LaneValue, SignalValue};

/// Sines, cosines and the tangent of one set of Euler angles, computed once, over the run's
/// scalar `R` (`f64` unless said).
#[derive(Clone, Copy, Debug)]
pub struct EulerTrig<R = f64> {
    /// sin φ, cos φ
    pub sphi: R,
    /// cos φ
    pub cphi: R,
    /// sin θ
    pub stheta: R,
    /// cos θ
    pub ctheta: R,
    /// sin ψ
    pub spsi: R,
    /// cos ψ
    pub cpsi: R,
}

impl<R: Real> EulerTrig<R> {
    /// The trigonometry of η.
    #[inline]
    pub fn new(eta: &Vector3<R>) -> Self {
        // three sine-cosine kernels: called out of line, so wide on its own
        R::wide(
            #[inline(always)]
            || Self::here(eta),
        )
    }

    /// [`new`](Self::new)'s body, for a caller already in wide code (a call of its own from
    /// there costs a spill of every live wide register).
    #[inline(always)]
    pub fn here(eta: &Vector3<R>) -> Self {
        let (sphi, cphi) = eta.x.sin_cos();
        let (stheta, ctheta) = eta.y.sin_cos();
        let (spsi, cpsi) = eta.z.sin_cos();
        EulerTrig { sphi, cphi, stheta, ctheta, spsi, cpsi }
    }

    /// R(η) of (3): body to inertial.
    #[inline]
    pub fn rotation(&self) -> Matrix3<R> {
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
    pub fn rate_matrix(&self) -> Matrix3<R> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let sec = R::one() / ctheta;
        let ttheta = stheta * sec;
        let (zero, one) = (R::zero(), R::one());
        Matrix3::new(one, sphi * ttheta, cphi * ttheta, zero, cphi, -sphi, zero, sphi * sec, cphi * sec)
    }

    /// η̇ = T(η) ω, without forming T.
    #[inline]
    pub fn euler_rate(&self, omega: &Vector3<R>) -> Vector3<R> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let sec = R::one() / ctheta;
        let turn = sphi * omega.y + cphi * omega.z; // sφ ω_y + cφ ω_z
        Vector3::new(omega.x + stheta * sec * turn, cphi * omega.y - sphi * omega.z, sec * turn)
    }

    /// T(η)⁻¹: ω = T(η)⁻¹ η̇ (defined for every θ).
    #[inline]
    pub fn rate_matrix_inverse(&self) -> Matrix3<R> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let (zero, one) = (R::zero(), R::one());
        Matrix3::new(one, zero, -stheta, zero, cphi, sphi * ctheta, zero, -sphi, cphi * ctheta)
    }

    /// Ṫ(η, η̇) = dT(η(t))/dt.
    #[inline]
    pub fn rate_matrix_derivative(&self, eta_dot: &Vector3<R>) -> Matrix3<R> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let (dphi, dtheta) = (eta_dot.x, eta_dot.y);
        let sec = R::one() / ctheta;
        let ttheta = stheta * sec;
        let sec2 = sec * sec;
        let zero = R::zero();
        Matrix3::new(
            zero,
            cphi * dphi * ttheta + sphi * sec2 * dtheta,
            -sphi * dphi * ttheta + cphi * sec2 * dtheta,
            zero,
            -sphi * dphi,
            -cphi * dphi,
            zero,
            (cphi * dphi + sphi * ttheta * dtheta) * sec,
            (-sphi * dphi + cphi * ttheta * dtheta) * sec,
        )
    }

    /// Ṫ(η, η̇) ω, without forming Ṫ (inlined into the wide code that calls it).
    #[inline(always)]
    pub fn rate_matrix_derivative_times(&self, eta_dot: &Vector3<R>, omega: &Vector3<R>) -> Vector3<R> {
        let EulerTrig { sphi, cphi, stheta, ctheta, .. } = *self;
        let (dphi, dtheta) = (eta_dot.x, eta_dot.y);
        let sec = R::one() / ctheta;
        let ttheta = stheta * sec;
        // with a = sφ ω_y + cφ ω_z (the turn rate about the tilted axis) and b = cφ ω_y − sφ ω_z
        let a = sphi * omega.y + cphi * omega.z;
        let b = cphi * omega.y - sphi * omega.z;
        Vector3::new(dphi * ttheta * b + sec * sec * dtheta * a, -dphi * a, sec * (dphi * b + ttheta * dtheta * a))
    }
}

impl<R: Real> Blend<R> for EulerTrig<R> {
    #[inline(always)]
    fn blend(mask: R::Mask, a: Self, b: Self) -> Self {
        let pick = |x: R, y: R| R::select(mask, x, y);
        EulerTrig {
            sphi: pick(a.sphi, b.sphi),
            cphi: pick(a.cphi, b.cphi),
            stheta: pick(a.stheta, b.stheta),
            ctheta: pick(a.ctheta, b.ctheta),
            spsi: pick(a.spsi, b.spsi),
            cpsi: pick(a.cpsi, b.cpsi),
        }
    }
}

/// On a bus as six numbers: sin φ, cos φ, sin θ, cos θ, sin ψ, cos ψ.
impl SignalValue for EulerTrig {
    const DIM: usize = 6;
    const TYPE_NAME: &'static str = "EulerTrig";
    #[inline]
    fn read(src: &[f64]) -> Self {
        Self::load(src)
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        Self::store(self, dst)
    }
}

impl LaneValue for EulerTrig {
    type Of<R: Real> = EulerTrig<R>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> EulerTrig<R> {
        let s = &src[..6];
        EulerTrig { sphi: s[0], cphi: s[1], stheta: s[2], ctheta: s[3], spsi: s[4], cpsi: s[5] }
    }
    #[inline]
    fn store<R: Real>(value: &EulerTrig<R>, dst: &mut [R]) {
        dst[..6].copy_from_slice(&[value.sphi, value.cphi, value.stheta, value.ctheta, value.spsi, value.cpsi]);
    }
}

/// Euler angles with their trigonometry, as a vehicle keeps them on its agent bus: nine numbers,
/// η then the six of [`EulerTrig`]. A reader checks that η is the one it needs before it uses the
/// sines and cosines ([`TrigOf::trig_of`]).
#[derive(Clone, Copy, Debug)]
pub struct TrigOf<R = f64> {
    /// η = (φ, θ, ψ), rad.
    pub eta: Vector3<R>,
    /// The trigonometry of η.
    pub trig: EulerTrig<R>,
}

impl<R: Real> TrigOf<R> {
    /// η with its trigonometry, computed.
    #[inline]
    pub fn new(eta: Vector3<R>) -> Self {
        TrigOf { eta, trig: EulerTrig::new(&eta) }
    }

    /// The trigonometry of `eta`: the kept one if it is of exactly these angles, else computed
    /// (lane by lane). (No angle has a cosine of exactly 0 in floating point, so a bus never
    /// written, all zeros, is never taken for a kept value.)
    #[inline(always)]
    pub fn trig_of(&self, eta: &Vector3<R>) -> EulerTrig<R> {
        let equal = |a: R, b: R| a.le(b) & a.ge(b);
        let zero = R::zero();
        let kept = equal(self.eta.x, eta.x)
            & equal(self.eta.y, eta.y)
            & equal(self.eta.z, eta.z)
            & !equal(self.trig.ctheta, zero);
        choose(kept, || self.trig, || EulerTrig::new(eta))
    }
}

impl SignalValue for TrigOf {
    const DIM: usize = 9;
    const TYPE_NAME: &'static str = "TrigOf";
    #[inline]
    fn read(src: &[f64]) -> Self {
        Self::load(src)
    }
    #[inline]
    fn write(&self, dst: &mut [f64]) {
        Self::store(self, dst)
    }
}

impl LaneValue for TrigOf {
    type Of<R: Real> = TrigOf<R>;
    #[inline]
    fn load<R: Real>(src: &[R]) -> TrigOf<R> {
        TrigOf { eta: Vector3::new(src[0], src[1], src[2]), trig: EulerTrig::load(&src[3..9]) }
    }
    #[inline]
    fn store<R: Real>(value: &TrigOf<R>, dst: &mut [R]) {
        dst[..3].copy_from_slice(value.eta.as_slice());
        EulerTrig::store(&value.trig, &mut dst[3..9]);
    }
}

/// The skew-symmetric matrix a× of (1): a× b = a × b.
#[inline]
pub fn skew<R: Real>(a: &Vector3<R>) -> Matrix3<R> {
    let zero = R::zero();
    Matrix3::new(zero, -a.z, a.y, a.z, zero, -a.x, -a.y, a.x, zero)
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
        fn the_products_agree_with_the_matrices(eta in eta_strategy(), d in proptest::array::uniform3(-2.0f64..2.0), w in proptest::array::uniform3(-2.0f64..2.0)) {
            let (d, w) = (Vector3::from(d), Vector3::from(w));
            let trig = EulerTrig::new(&eta);
            let scale = 1.0 + trig.rate_matrix().norm() * w.norm();
            prop_assert!((trig.euler_rate(&w) - trig.rate_matrix() * w).norm() < 1e-12 * scale);
            let scale = 1.0 + trig.rate_matrix_derivative(&d).norm() * w.norm();
            prop_assert!((trig.rate_matrix_derivative_times(&d, &w) - trig.rate_matrix_derivative(&d) * w).norm() < 1e-12 * scale);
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
