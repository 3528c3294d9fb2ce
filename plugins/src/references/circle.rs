//! A circle in a horizontal plane at constant angular rate, with a constant attitude:
//! ξ_r(t) = c + ρ (cos(ωt + φ_0), sin(ωt + φ_0), 0).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::ReferenceSignals;

/// The circle, as written in a spec.
#[derive(Clone, Debug, Serialize, Deserialize)]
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

impl Reference for Circle {
    fn evaluate(&self, t: f64, message: &mut [f64]) -> BodyState {
        let (s, c) = (self.rate * t + self.phase).sin_cos();
        let (r, w) = (self.radius, self.rate);
        let position = self.center + Vector3::new(r * c, r * s, 0.0);
        let velocity = Vector3::new(-r * w * s, r * w * c, 0.0);
        let acceleration = Vector3::new(-r * w * w * c, -r * w * w * s, 0.0);
        let jerk = Vector3::new(r * w * w * w * s, -r * w * w * w * c, 0.0);
        self.signals.publish(message, position, [velocity, acceleration, jerk], self.euler)
    }
}
