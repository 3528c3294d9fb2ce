//! A helix: the horizontal circle of `Circle` climbing at a constant vertical speed, with a
//! constant attitude: ξ_r(t) = c + (ρ cos(ωt + φ_0), ρ sin(ωt + φ_0), v_z t).

use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::ReferenceSignals;
use super::circle::CirclePath;

/// A helix ξ_r = c + (ρ cos(ωt + φ_0), ρ sin(ωt + φ_0), v_z t) about a vertical axis, with a constant attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HelixSpec {
    /// c, the position at t = 0 of the helix's axis, m.
    pub center: [f64; 3],
    /// ρ > 0, m.
    pub radius: f64,
    /// ω, rad/s (positive: counter-clockwise seen from +z).
    pub angular_rate: f64,
    /// φ_0, rad.
    #[serde(default)]
    pub phase: f64,
    /// v_z, the constant vertical speed (positive: climbing along +z), m/s.
    pub climb_rate: f64,
    /// The reference's constant roll, pitch, yaw (what a leader's independent angle follows), rad.
    #[serde(default)]
    pub euler: [f64; 3],
}

/// The built reference.
pub struct Helix {
    circle: CirclePath,
    climb_rate: f64,
    signals: ReferenceSignals,
}

#[cohort::plugin("Helix", contract = super::REFERENCE_SIGNALS)]
impl ReferenceSpec for HelixSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        let circle = CirclePath::new(self.center, self.radius, self.angular_rate, self.phase)?;
        ensure_finite("climb_rate", self.climb_rate)?;
        ensure_all_finite("euler", &self.euler)?;
        Ok(Box::new(Helix {
            circle,
            climb_rate: self.climb_rate,
            signals: ReferenceSignals::declare(ctx, self.euler)?,
        }))
    }
}

impl Reference for Helix {
    /// The circle's derivatives, with the vertical part c_z + v_z t, whose derivative is v_z and
    /// has no higher one.
    fn evaluate(&self, t: f64, message: &mut MessageBus) -> BodyState {
        let mut d = self.circle.derivatives(t);
        d[0].z += self.climb_rate * t;
        d[1].z = self.climb_rate;
        self.signals.publish(message, &d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::references::CircleSpec;
    use crate::references::MAX_ORDER;
    use crate::references::probe::{Probe, rejection};
    use nalgebra::Vector3;
    use proptest::prelude::*;

    fn spec(center: [f64; 3], radius: f64, angular_rate: f64, phase: f64, climb_rate: f64) -> HelixSpec {
        HelixSpec { center, radius, angular_rate, phase, climb_rate, euler: [0.1, -0.2, 0.3] }
    }

    fn field_of(spec: &HelixSpec) -> String {
        rejection(spec).0
    }

    proptest! {
        /// Every derivative k = 1..6 is the central difference (x^(k−1)(t+h) − x^(k−1)(t−h)) / 2h
        /// of the one below. With M_j = ρ|ω|^j, the truncation error is at most h² M_{k+2} / 6; the
        /// rounding error of x^(k−1) is about ε M_{k−1} (|θ| + 2) (the argument of sin, cos), plus
        /// ε (|c| + |v_z t|) for the position, and the difference divides it by h.
        #[test]
        fn derivatives_match_finite_differences(
            center in proptest::array::uniform3(-100.0f64..100.0),
            radius in 0.1f64..20.0,
            rate in 0.05f64..3.0,
            clockwise in any::<bool>(),
            phase in -std::f64::consts::PI..std::f64::consts::PI,
            climb_rate in -5.0f64..5.0,
            t in -50.0f64..50.0,
        ) {
            let omega = if clockwise { -rate } else { rate };
            let mut p = Probe::new(&spec(center, radius, omega, phase, climb_rate)).unwrap();
            let h = 1e-3 / rate;
            let (tp, tm) = (t + h, t - h);
            let (dp, dm, d) = (p.at(tp), p.at(tm), p.at(t));
            let m = |j: usize| radius * rate.powi(j as i32);
            let theta = (omega * t).abs() + phase.abs() + 2.0;
            for k in 1..=MAX_ORDER {
                let fd = (dp[k - 1] - dm[k - 1]) / (tp - tm);
                let offset = if k == 1 { Vector3::from(center).norm() + (climb_rate * t).abs() + radius } else { 0.0 };
                let tol = h * h / 3.0 * m(k + 2) + 8.0 * f64::EPSILON * (m(k - 1) * theta + offset) / h;
                prop_assert!((fd - d[k]).norm() <= tol, "k = {}: {} vs {} (tolerance {:e})", k, d[k], fd, tol);
            }
        }

        /// Seen from above the helix is the circle, and its height is c_z + v_z t.
        #[test]
        fn is_the_circle_climbing(
            center in proptest::array::uniform3(-100.0f64..100.0),
            radius in 0.1f64..20.0,
            omega in -3.0f64..3.0,
            phase in -std::f64::consts::PI..std::f64::consts::PI,
            climb_rate in -5.0f64..5.0,
            t in -50.0f64..50.0,
        ) {
            let mut helix = Probe::new(&spec(center, radius, omega, phase, climb_rate)).unwrap();
            let circle = CircleSpec { center, radius, angular_rate: omega, phase, euler: [0.0; 3] };
            let mut circle = Probe::new(&circle).unwrap();
            let (d, c) = (helix.at(t), circle.at(t));
            for k in 0..=MAX_ORDER {
                let scale = radius * omega.abs().max(1e-3).powi(k as i32) + if k == 0 { center[0].abs() + center[1].abs() } else { 0.0 };
                let tol = 1e-13 * scale * (1.0 + (omega * t).abs());
                prop_assert!((d[k].xy() - c[k].xy()).norm() <= tol, "k = {}: {} vs {}", k, d[k], c[k]);
            }
            prop_assert!((d[0].z - (center[2] + climb_rate * t)).abs() <= 1e-14 * (center[2].abs() + (climb_rate * t).abs()));
            prop_assert_eq!(d[1].z, climb_rate);
            for dk in &d[2..] {
                prop_assert_eq!(dk.z, 0.0);
            }
        }
    }

    #[test]
    fn rejects_bad_specs_naming_the_field() {
        let good = spec([0.0, 0.0, 10.0], 2.0, 0.5, 0.0, 0.3);
        assert!(Probe::new(&good).is_ok());
        assert_eq!(field_of(&HelixSpec { radius: 0.0, ..good.clone() }), "radius");
        assert_eq!(field_of(&HelixSpec { radius: -1.0, ..good.clone() }), "radius");
        assert_eq!(field_of(&HelixSpec { angular_rate: f64::NAN, ..good.clone() }), "angular_rate");
        assert_eq!(field_of(&HelixSpec { phase: f64::INFINITY, ..good.clone() }), "phase");
        assert_eq!(field_of(&HelixSpec { climb_rate: f64::NAN, ..good.clone() }), "climb_rate");
        assert_eq!(field_of(&HelixSpec { center: [0.0, f64::NAN, 0.0], ..good.clone() }), "center");
        assert_eq!(field_of(&HelixSpec { euler: [0.0, 0.0, f64::INFINITY], ..good }), "euler");
    }
}
