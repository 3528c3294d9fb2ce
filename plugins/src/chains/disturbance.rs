//! A matched disturbance on an integrator chain: x^(m) = u + δ(t), the bounded disturbance that
//! Remark 4's sliding law rejects and the linear law (40) does not.

use serde::{Deserialize, Serialize};

use cohort::prelude::*;

/// δ(t) ∈ R^n, added to the chain's input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Disturbance {
    /// A constant δ (n numbers).
    Constant(Vec<f64>),
    /// δ_c(t) = a_c sin(ω t + φ_c): amplitudes a (n numbers), ω in rad/s, phases φ (n numbers,
    /// zero by default).
    Sinusoid {
        /// a_c, per coordinate.
        amplitude: Vec<f64>,
        /// ω > 0, rad/s.
        angular_rate: f64,
        /// φ_c, rad, per coordinate.
        #[serde(default)]
        phase: Vec<f64>,
    },
}

impl Disturbance {
    /// Checks the disturbance against a chain of dimension `n`.
    pub fn validate(&self, n: usize) -> Result<(), BuildError> {
        let count = |field: &str, v: &[f64]| {
            if v.len() != n {
                return Err(BuildError::field(field, format!("needs dim = {n} numbers, got {}", v.len())));
            }
            ensure_all_finite(field, v)
        };
        match self {
            Disturbance::Constant(v) => count("disturbance", v),
            Disturbance::Sinusoid { amplitude, angular_rate, phase } => {
                count("disturbance.amplitude", amplitude)?;
                ensure_positive("disturbance.angular_rate", *angular_rate)?;
                if !phase.is_empty() {
                    count("disturbance.phase", phase)?;
                }
                Ok(())
            }
        }
    }

    /// δ_c(t).
    #[inline]
    pub fn at(&self, t: f64, coord: usize) -> f64 {
        match self {
            Disturbance::Constant(v) => v[coord],
            Disturbance::Sinusoid { amplitude, angular_rate, phase } => {
                amplitude[coord] * (angular_rate * t + phase.get(coord).copied().unwrap_or(0.0)).sin()
            }
        }
    }

    /// sup_t |δ_c(t)| over the coordinates.
    pub fn bound(&self) -> f64 {
        let v = match self {
            Disturbance::Constant(v) => v,
            Disturbance::Sinusoid { amplitude, .. } => amplitude,
        };
        v.iter().fold(0.0, |m, x| m.max(x.abs()))
    }
}
