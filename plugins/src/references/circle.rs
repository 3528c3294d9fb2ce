//! A circle in a horizontal plane at constant angular rate, with a constant attitude:
//! ξ_r(t) = c + ρ (cos(ωt + φ_0), sin(ωt + φ_0), 0).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER, ReferenceSignals};
use cohort::math::{quarter_turns, sin_cos};

/// A horizontal circle ξ_r = c + ρ (cos(ωt + φ_0), sin(ωt + φ_0), 0), with a constant attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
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
    path: CirclePath,
    signals: ReferenceSignals,
}

/// The path ξ(t) = c + ρ (cos θ, sin θ, 0), θ = ωt + φ_0, shared by `Circle` and `Helix`.
pub(crate) struct CirclePath {
    center: Vector3<f64>,
    radius: f64,
    rate: f64,
    phase: f64,
}

impl CirclePath {
    /// The path, its fields checked (named as in the specs).
    pub(crate) fn new(center: [f64; 3], radius: f64, rate: f64, phase: f64) -> Result<Self, BuildError> {
        ensure_all_finite("center", &center)?;
        ensure_positive("radius", radius)?;
        ensure_finite("angular_rate", rate)?;
        ensure_finite("phase", phase)?;
        Ok(CirclePath { center: Vector3::from(center), radius, rate, phase })
    }

    /// ξ and its derivatives at t: d^k/dt^k of ρ (cos θ, sin θ) is ρ ω^k (cos(θ + kπ/2),
    /// sin(θ + kπ/2)).
    pub(crate) fn derivatives(&self, t: f64) -> Derivatives {
        let trig = sin_cos(self.rate * t + self.phase);
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        let mut amplitude = self.radius;
        for (k, dk) in d.iter_mut().enumerate() {
            let (sin, cos) = quarter_turns(trig, k);
            *dk = Vector3::new(amplitude * cos, amplitude * sin, 0.0);
            amplitude *= self.rate;
        }
        d[0] += self.center;
        d
    }
}

#[cohort::plugin("Circle", contract = super::REFERENCE_SIGNALS)]
impl ReferenceSpec for CircleSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        let path = CirclePath::new(self.center, self.radius, self.angular_rate, self.phase)?;
        ensure_all_finite("euler", &self.euler)?;
        Ok(Box::new(Circle { path, signals: ReferenceSignals::declare(ctx, self.euler)? }))
    }
}

impl Reference for Circle {
    fn evaluate(&self, t: f64, message: &mut MessageBus) -> BodyState {
        self.signals.publish(message, &self.path.derivatives(t))
    }
}
