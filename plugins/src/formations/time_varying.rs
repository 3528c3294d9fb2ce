//! Time-varying formations, the paper's closing remark ("the results can be extended to smooth
//! time-varying formation geometry"): a shape that turns, or that breathes, with every
//! derivative of its offsets exact, so that the laws can feed them forward.

use serde::{Deserialize, Serialize};

use cohort::formation::MAX_OFFSET_ORDER;
use cohort::prelude::*;
use cohort::schedule::Outline;

use cohort::math::{quarter_turns, sin_cos};

/// A formation turning about the vertical at a constant rate: p_i(t) = R_z(ω t) p_i⁰, with
/// d^k/dt^k R_z(ωt) = ω^k R_z(ωt + kπ/2) in the horizontal plane (the height does not move).
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RotatingSpec {
    /// The shape p_i⁰ at t = 0 (another formation).
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub shape: Box<dyn FormationSpec>,
    /// ω, the rate of turn, rad/s (positive: counter-clockwise seen from +z).
    pub rate: f64,
}

/// A formation whose size oscillates: p_i(t) = (1 + a sin(ν t)) p_i⁰.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BreathingSpec {
    /// The shape p_i⁰ (another formation).
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub shape: Box<dyn FormationSpec>,
    /// a, the relative amplitude, below 1.
    pub amplitude: f64,
    /// ν, rad/s.
    pub frequency: f64,
}

/// The built formations: the base offsets and how they move.
struct Moving {
    base: Vec<[f64; 3]>,
    motion: Motion,
}

enum Motion {
    Rotating { rate: f64 },
    Breathing { amplitude: f64, frequency: f64 },
}

fn base_of(shape: &dyn FormationSpec, outline: &Outline<'_>) -> Result<Vec<[f64; 3]>, BuildError> {
    let f = shape.build(outline)?;
    if f.dim() != 3 {
        return Err(BuildError::field("shape", format!("must be a 3D formation, this one has dimension {}", f.dim())));
    }
    Ok((0..outline.agents.len())
        .map(|k| {
            let mut p = [0.0; 3];
            f.offset(k, 0.0, &mut p);
            p
        })
        .collect())
}

#[cohort::plugin("Rotating", contract = &[])]
impl FormationSpec for RotatingSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        ensure_finite("rate", self.rate)?;
        Ok(Box::new(Moving {
            base: base_of(self.shape.as_ref(), outline)?,
            motion: Motion::Rotating { rate: self.rate },
        }))
    }
}

#[cohort::plugin("Breathing", contract = &[])]
impl FormationSpec for BreathingSpec {
    fn build(&self, outline: &Outline<'_>) -> Result<Box<dyn Formation>, BuildError> {
        if !(self.amplitude.is_finite() && self.amplitude.abs() < 1.0) {
            return Err(BuildError::field("amplitude", format!("must lie in (−1, 1), got {}", self.amplitude)));
        }
        ensure_finite("frequency", self.frequency)?;
        Ok(Box::new(Moving {
            base: base_of(self.shape.as_ref(), outline)?,
            motion: Motion::Breathing { amplitude: self.amplitude, frequency: self.frequency },
        }))
    }
}

impl Formation for Moving {
    fn dim(&self) -> usize {
        3
    }

    fn offset(&self, agent: usize, t: f64, out: &mut [f64]) {
        self.offset_derivative(agent, t, 0, out);
    }

    fn offset_derivative(&self, agent: usize, t: f64, k: usize, out: &mut [f64]) {
        let p = self.base[agent];
        debug_assert!(k <= MAX_OFFSET_ORDER);
        match self.motion {
            Motion::Rotating { rate } => {
                let (s, c) = quarter_turns(sin_cos(rate * t), k);
                let w = rate.powi(k as i32);
                out[0] = w * (c * p[0] - s * p[1]);
                out[1] = w * (s * p[0] + c * p[1]);
                out[2] = if k == 0 { p[2] } else { 0.0 };
            }
            Motion::Breathing { amplitude, frequency } => {
                let g = if k == 0 {
                    1.0 + amplitude * (frequency * t).sin()
                } else {
                    amplitude * frequency.powi(k as i32) * quarter_turns(sin_cos(frequency * t), k).0
                };
                for c in 0..3 {
                    out[c] = g * p[c];
                }
            }
        }
    }

    fn is_constant(&self) -> bool {
        match self.motion {
            Motion::Rotating { rate } => rate == 0.0,
            Motion::Breathing { amplitude, frequency } => amplitude == 0.0 || frequency == 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formations::shapes::RingSpec;

    fn moving(spec: &dyn FormationSpec) -> Box<dyn Formation> {
        let agents: Vec<String> = (0..4).map(|k| format!("a{k}")).collect();
        spec.build(&Outline { agents: &agents, leaders: &[0], duration: 1.0, seed: Default::default() }).unwrap()
    }

    /// Every derivative k = 1..6 against a central difference of derivative k − 1.
    fn check_derivatives(f: &dyn Formation) {
        let h = 1e-4;
        for agent in 0..4 {
            for t in [0.0, 0.7, 3.1] {
                for k in 1..=MAX_OFFSET_ORDER {
                    let (mut a, mut b, mut d) = ([0.0; 3], [0.0; 3], [0.0; 3]);
                    f.offset_derivative(agent, t + h, k - 1, &mut a);
                    f.offset_derivative(agent, t - h, k - 1, &mut b);
                    f.offset_derivative(agent, t, k, &mut d);
                    for c in 0..3 {
                        let fd = (a[c] - b[c]) / (2.0 * h);
                        assert!((fd - d[c]).abs() < 1e-5 * (1.0 + d[c].abs()), "k = {k}: {fd} vs {}", d[c]);
                    }
                }
            }
        }
    }

    #[test]
    fn a_rotating_ring_turns_and_its_derivatives_are_exact() {
        let f = moving(&RotatingSpec { shape: Box::new(RingSpec { radius: 2.0, phase: 0.0 }), rate: 0.8 });
        let mut p = [0.0; 3];
        f.offset(0, std::f64::consts::PI / 0.8 / 2.0, &mut p);
        assert!(p[0].abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12, "a quarter turn: {p:?}");
        assert!(!f.is_constant());
        check_derivatives(f.as_ref());
    }

    #[test]
    fn a_breathing_ring_grows_and_shrinks_with_exact_derivatives() {
        let f = moving(&BreathingSpec {
            shape: Box::new(RingSpec { radius: 2.0, phase: 0.0 }),
            amplitude: 0.25,
            frequency: 1.3,
        });
        let mut p = [0.0; 3];
        f.offset(0, std::f64::consts::FRAC_PI_2 / 1.3, &mut p);
        assert!((p[0] - 2.5).abs() < 1e-12);
        check_derivatives(f.as_ref());
    }
}
