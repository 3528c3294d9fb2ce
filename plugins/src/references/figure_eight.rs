//! A figure eight in a horizontal plane, the lemniscate of Gerono, with a constant attitude:
//! ξ_r(t) = c + (a sin θ, b sin θ cos θ, 0) = c + (a sin θ, (b/2) sin 2θ, 0), θ = ωt + φ_0.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER, ReferenceSignals};
use cohort::math::{quarter_turns, sin_cos};

/// A horizontal figure eight (lemniscate of Gerono) ξ_r = c + (a sin θ, (b/2) sin 2θ, 0) with θ = ωt + φ_0, with a constant attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FigureEightSpec {
    /// c, the crossing point of the eight, m.
    pub center: [f64; 3],
    /// a > 0, the half width along x, m.
    pub a: f64,
    /// b > 0 (y = (b/2) sin 2θ, so each lobe spans ±b/2 along y), m.
    pub b: f64,
    /// ω, rad/s (the eight is run once every 2π/|ω| s).
    pub angular_rate: f64,
    /// φ_0, rad.
    #[serde(default)]
    pub phase: f64,
    /// The reference's constant roll, pitch, yaw (what a leader's independent angle follows), rad.
    #[serde(default)]
    pub euler: [f64; 3],
}

/// The built reference.
pub struct FigureEight {
    center: Vector3<f64>,
    a: f64,
    b: f64,
    rate: f64,
    phase: f64,
    signals: ReferenceSignals,
}

#[cohort::plugin("FigureEight", contract = super::REFERENCE_SIGNALS)]
impl ReferenceSpec for FigureEightSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        ensure_positive("a", self.a)?;
        ensure_positive("b", self.b)?;
        ensure_finite("angular_rate", self.angular_rate)?;
        ensure_finite("phase", self.phase)?;
        ensure_all_finite("center", &self.center)?;
        ensure_all_finite("euler", &self.euler)?;
        Ok(Box::new(FigureEight {
            center: Vector3::from(self.center),
            a: self.a,
            b: self.b,
            rate: self.angular_rate,
            phase: self.phase,
            signals: ReferenceSignals::declare(ctx, self.euler)?,
        }))
    }
}

impl Reference for FigureEight {
    /// d^k/dt^k of a sin θ is a ω^k sin(θ + kπ/2), and of (b/2) sin 2θ it is
    /// (b/2) (2ω)^k sin(2θ + kπ/2).
    fn evaluate(&self, t: f64, message: &mut MessageBus) -> BodyState {
        let (sin, cos) = sin_cos(self.rate * t + self.phase);
        // sin 2θ and cos 2θ from θ's, so that the curve crosses c exactly where sin θ = 0
        let (sin2, cos2) = (2.0 * sin * cos, (cos - sin) * (cos + sin));
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        let (mut ax, mut ay) = (self.a, 0.5 * self.b);
        for (k, dk) in d.iter_mut().enumerate() {
            *dk = Vector3::new(ax * quarter_turns((sin, cos), k).0, ay * quarter_turns((sin2, cos2), k).0, 0.0);
            ax *= self.rate;
            ay *= 2.0 * self.rate;
        }
        d[0] += self.center;
        self.signals.publish(message, &d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::references::probe::{Probe, rejection};
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn spec(center: [f64; 3], a: f64, b: f64, angular_rate: f64, phase: f64) -> FigureEightSpec {
        FigureEightSpec { center, a, b, angular_rate, phase, euler: [0.0, 0.0, 0.7] }
    }

    fn field_of(spec: &FigureEightSpec) -> String {
        rejection(spec).0
    }

    proptest! {
        /// Every derivative k = 1..6 is the central difference (x^(k−1)(t+h) − x^(k−1)(t−h)) / 2h
        /// of the one below. With M_j = a|ω|^j + (b/2)(2|ω|)^j, the truncation error is at most
        /// h² M_{k+2} / 6; the rounding error of x^(k−1) is about ε M_{k−1} (2|θ| + 4) (the
        /// argument of sin, cos), plus ε |c| for the position, and the difference divides it by h.
        #[test]
        fn derivatives_match_finite_differences(
            center in proptest::array::uniform3(-100.0f64..100.0),
            a in 0.1f64..20.0,
            b in 0.1f64..20.0,
            rate in 0.05f64..3.0,
            clockwise in any::<bool>(),
            phase in -PI..PI,
            t in -50.0f64..50.0,
        ) {
            let omega = if clockwise { -rate } else { rate };
            let mut p = Probe::new(&spec(center, a, b, omega, phase)).unwrap();
            let h = 1e-3 / (2.0 * rate);
            let (tp, tm) = (t + h, t - h);
            let (dp, dm, d) = (p.at(tp), p.at(tm), p.at(t));
            let m = |j: usize| a * rate.powi(j as i32) + 0.5 * b * (2.0 * rate).powi(j as i32);
            let theta = 2.0 * ((omega * t).abs() + phase.abs()) + 4.0;
            for k in 1..=MAX_ORDER {
                let fd = (dp[k - 1] - dm[k - 1]) / (tp - tm);
                let offset = if k == 1 { Vector3::from(center).norm() } else { 0.0 };
                let tol = h * h / 3.0 * m(k + 2) + 8.0 * f64::EPSILON * (m(k - 1) * theta + offset) / h;
                prop_assert!((fd - d[k]).norm() <= tol, "k = {}: {} vs {} (tolerance {:e})", k, d[k], fd, tol);
            }
        }

        /// The eight crosses its centre at θ = 0 with velocity (aω, bω) and at θ = π with
        /// (−aω, bω); it reaches x = a at θ = π/2 (on y = 0), y = ±b/2 at θ = π/4, 3π/4, and stays
        /// in the plane z = c_z.
        #[test]
        fn crosses_the_centre_at_0_and_pi(
            center in proptest::array::uniform3(-100.0f64..100.0),
            a in 0.1f64..20.0,
            b in 0.1f64..20.0,
            rate in 0.05f64..3.0,
            clockwise in any::<bool>(),
            phase in -PI..PI,
        ) {
            let omega = if clockwise { -rate } else { rate };
            let mut p = Probe::new(&spec(center, a, b, omega, phase)).unwrap();
            let c = Vector3::from(center);
            let at_theta = |p: &mut Probe, theta: f64| p.at((theta - phase) / omega);
            let tol = 1e-13 * (a + b + c.norm());
            let (d0, dpi) = (at_theta(&mut p, 0.0), at_theta(&mut p, PI));
            prop_assert!((d0[0] - c).norm() <= tol, "θ = 0: {} vs {}", d0[0], c);
            prop_assert!((dpi[0] - c).norm() <= tol, "θ = π: {} vs {}", dpi[0], c);
            let vtol = 1e-12 * (a + b) * rate;
            prop_assert!((d0[1] - Vector3::new(a * omega, b * omega, 0.0)).norm() <= vtol, "{}", d0[1]);
            prop_assert!((dpi[1] - Vector3::new(-a * omega, b * omega, 0.0)).norm() <= vtol, "{}", dpi[1]);
            let right = at_theta(&mut p, FRAC_PI_2)[0] - c;
            prop_assert!((right - Vector3::new(a, 0.0, 0.0)).norm() <= tol, "{}", right);
            let top = at_theta(&mut p, FRAC_PI_4)[0] - c;
            prop_assert!((top.y - 0.5 * b).abs() <= tol, "{}", top);
            let bottom = at_theta(&mut p, 3.0 * FRAC_PI_4)[0] - c;
            prop_assert!((bottom.y + 0.5 * b).abs() <= tol, "{}", bottom);
            let d = at_theta(&mut p, 1.0);
            prop_assert_eq!(d[0].z, center[2]);
            for dk in &d[1..] {
                prop_assert_eq!(dk.z, 0.0);
            }
        }
    }

    #[test]
    fn rejects_bad_specs_naming_the_field() {
        let good = spec([0.0, 0.0, 10.0], 3.0, 2.0, 0.5, 0.0);
        assert!(Probe::new(&good).is_ok());
        assert_eq!(field_of(&FigureEightSpec { a: 0.0, ..good.clone() }), "a");
        assert_eq!(field_of(&FigureEightSpec { b: -2.0, ..good.clone() }), "b");
        assert_eq!(field_of(&FigureEightSpec { b: f64::NAN, ..good.clone() }), "b");
        assert_eq!(field_of(&FigureEightSpec { angular_rate: f64::INFINITY, ..good.clone() }), "angular_rate");
        assert_eq!(field_of(&FigureEightSpec { phase: f64::NAN, ..good.clone() }), "phase");
        assert_eq!(field_of(&FigureEightSpec { center: [f64::NAN, 0.0, 0.0], ..good.clone() }), "center");
        assert_eq!(field_of(&FigureEightSpec { euler: [0.0, f64::NEG_INFINITY, 0.0], ..good }), "euler");
    }
}
