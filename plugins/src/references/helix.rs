//! A helix: the horizontal circle of `Circle` climbing at a constant vertical speed, with a
//! constant attitude: ξ_r(t) = c + (ρ cos(ωt + φ_0), ρ sin(ωt + φ_0), v_z t).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER, ReferenceSignals};

/// A helix ξ_r = c + (ρ cos(ωt + φ_0), ρ sin(ωt + φ_0), v_z t) about a vertical axis, with a constant attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename = "Helix", deny_unknown_fields)]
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
    center: Vector3<f64>,
    radius: f64,
    rate: f64,
    phase: f64,
    climb_rate: f64,
    euler: Vector3<f64>,
    signals: ReferenceSignals,
}

#[typetag::serde(name = "Helix")]
impl ReferenceSpec for HelixSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        ensure_positive("radius", self.radius)?;
        ensure_finite("angular_rate", self.angular_rate)?;
        ensure_finite("phase", self.phase)?;
        ensure_finite("climb_rate", self.climb_rate)?;
        if !self.center.iter().all(|v| v.is_finite()) {
            return Err(BuildError::field("center", format!("must be three finite numbers, got {:?}", self.center)));
        }
        if !self.euler.iter().all(|v| v.is_finite()) {
            return Err(BuildError::field("euler", format!("must be three finite numbers, got {:?}", self.euler)));
        }
        Ok(Box::new(Helix {
            center: Vector3::from(self.center),
            radius: self.radius,
            rate: self.angular_rate,
            phase: self.phase,
            climb_rate: self.climb_rate,
            euler: Vector3::from(self.euler),
            signals: ReferenceSignals::declare(ctx)?,
        }))
    }
}

cohort::register_plugin!(Reference, "Helix", HelixSpec);

/// sin(θ + kπ/2) from (sin θ, cos θ), exactly.
fn quarter_turns(sin: f64, cos: f64, k: usize) -> f64 {
    match k % 4 {
        0 => sin,
        1 => cos,
        2 => -sin,
        _ => -cos,
    }
}

impl Reference for Helix {
    /// d^k/dt^k of ρ (cos θ, sin θ) with θ = ωt + φ_0 is ρ ω^k (cos(θ + kπ/2), sin(θ + kπ/2));
    /// the vertical part c_z + v_z t has the derivative v_z and no higher one.
    fn evaluate(&self, t: f64, message: &mut [f64]) -> BodyState {
        let (sin, cos) = (self.rate * t + self.phase).sin_cos();
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        let mut amplitude = self.radius;
        for (k, dk) in d.iter_mut().enumerate() {
            *dk = Vector3::new(amplitude * quarter_turns(sin, cos, k + 1), amplitude * quarter_turns(sin, cos, k), 0.0);
            amplitude *= self.rate;
        }
        d[0] += self.center;
        d[0].z += self.climb_rate * t;
        d[1].z = self.climb_rate;
        self.signals.publish(message, &d, self.euler)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::references::CircleSpec;
    use crate::signals;
    use cohort::harness::Harness;
    use proptest::prelude::*;

    /// A built reference with its message buffer, read back through the harness's layout.
    struct Probe {
        reference: Box<dyn Reference>,
        derivatives: Signal<[f64; 3 * (MAX_ORDER + 1)]>,
        velocity: Signal<Vector3<f64>>,
        acceleration: Signal<Vector3<f64>>,
        jerk: Signal<Vector3<f64>>,
        message: Vec<f64>,
    }

    impl Probe {
        fn new(spec: &dyn ReferenceSpec) -> Result<Probe, BuildError> {
            let mut h = Harness::new([0.0, 0.0, -9.81]);
            let reference = spec.build(&mut h.context("r", Part::Reference, None))?;
            Ok(Probe {
                reference,
                derivatives: h.signal(Bus::Message, signals::POSITION_DERIVATIVES).unwrap(),
                velocity: h.signal(Bus::Message, signals::VELOCITY).unwrap(),
                acceleration: h.signal(Bus::Message, signals::ACCELERATION).unwrap(),
                jerk: h.signal(Bus::Message, signals::JERK).unwrap(),
                message: h.buffer(Bus::Message),
            })
        }

        /// ξ_r^(0..=MAX_ORDER) at t, checking that the named signals and the body agree.
        fn at(&mut self, t: f64) -> Derivatives {
            let body = self.reference.evaluate(t, &mut self.message);
            let flat = self.derivatives.get(&self.message);
            let d: Derivatives = std::array::from_fn(|k| Vector3::new(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]));
            assert_eq!(body.position, d[0]);
            assert_eq!(body.velocity, d[1]);
            assert_eq!(self.velocity.get(&self.message), d[1]);
            assert_eq!(self.acceleration.get(&self.message), d[2]);
            assert_eq!(self.jerk.get(&self.message), d[3]);
            d
        }
    }

    fn spec(center: [f64; 3], radius: f64, angular_rate: f64, phase: f64, climb_rate: f64) -> HelixSpec {
        HelixSpec { center, radius, angular_rate, phase, climb_rate, euler: [0.1, -0.2, 0.3] }
    }

    fn field_of(spec: &HelixSpec) -> String {
        match Probe::new(spec) {
            Err(BuildError::Field { field, .. }) => field,
            Err(e) => panic!("expected a field error, got {e}"),
            Ok(_) => panic!("{spec:?} should have been rejected"),
        }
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
