//! A circle in a horizontal plane at constant angular rate, with a constant attitude:
//! ξ_r(t) = c + ρ (cos(ωt + φ_0), sin(ωt + φ_0), 0).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER, ReferenceSignals};

/// A horizontal circle ξ_r = c + ρ (cos(ωt + φ_0), sin(ωt + φ_0), 0), with a constant attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename = "Circle", deny_unknown_fields)]
pub struct CircleSpec {
    /// c, m.
    pub center: [f64; 3],
    /// ρ > 0, m.
    pub radius: f64,
    /// ω, rad/s (positive: counter-clockwise seen from +z).
    pub angular_rate: f64,
    /// φ_0, rad.
    #[serde(default)]
    pub phase: f64,
    /// The reference's constant roll, pitch, yaw (what a leader's independent angle follows), rad.
    #[serde(default)]
    pub euler: [f64; 3],
}

/// The built reference.
pub struct Circle {
    center: Vector3<f64>,
    radius: f64,
    rate: f64,
    phase: f64,
    euler: Vector3<f64>,
    signals: ReferenceSignals,
}

#[typetag::serde(name = "Circle")]
impl ReferenceSpec for CircleSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        ensure_positive("radius", self.radius)?;
        ensure_finite("angular_rate", self.angular_rate)?;
        ensure_finite("phase", self.phase)?;
        if !self.center.iter().chain(self.euler.iter()).all(|v| v.is_finite()) {
            return Err(BuildError::field("center", "center and euler must be finite numbers"));
        }
        Ok(Box::new(Circle {
            center: Vector3::from(self.center),
            radius: self.radius,
            rate: self.angular_rate,
            phase: self.phase,
            euler: Vector3::from(self.euler),
            signals: ReferenceSignals::declare(ctx)?,
        }))
    }
}

cohort::register_plugin!(Reference, "Circle", CircleSpec);

impl Reference for Circle {
    /// d^k/dt^k of ρ (cos θ, sin θ) with θ = ωt + φ_0 is ρ ω^k (cos(θ + kπ/2), sin(θ + kπ/2)).
    fn evaluate(&self, t: f64, message: &mut [f64]) -> BodyState {
        let theta = self.rate * t + self.phase;
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        for (k, dk) in d.iter_mut().enumerate() {
            let (s, c) = (theta + k as f64 * std::f64::consts::FRAC_PI_2).sin_cos();
            let a = self.radius * self.rate.powi(k as i32);
            *dk = Vector3::new(a * c, a * s, 0.0);
        }
        d[0] += self.center;
        self.signals.publish(message, &d, self.euler)
    }
}
