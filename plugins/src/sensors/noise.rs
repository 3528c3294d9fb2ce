//! Noise models of a measured vector: what a `Noisy` sensor adds to one of its outputs at each
//! sample k (see `noisy.rs`).
//!
//! - [`NoiseModel::Gaussian`], for any vector y ∈ Rⁿ (an angular rate, a body velocity, Euler
//!   angles):
//!   ```text
//!   ỹ_k = y(t_k) + b + β_k + σ n_k,     β_k = β_{k−1} + q √T m_k,  β_0 = 0,
//!   ```
//!   with b a constant bias, β a random-walk drift of intensity q (units/√s: after a time t its
//!   standard deviation is q √t), σ the white noise's standard deviation, T the sample period and
//!   n_k, m_k independent standard normal vectors.
//! - [`NoiseModel::Direction`], for a unit vector σ ∈ S² (a bearing): a tangent-plane Gaussian,
//!   renormalised,
//!   ```text
//!   σ̄ = R(b + β_k) σ(t_k),    σ̃_k = (σ̄ + s P n_k) / |σ̄ + s P n_k|,    P = I − σ̄ σ̄ᵀ,
//!   ```
//!   with b a fixed misalignment and β_k a random-walk drift, both rotation vectors (rad), and s
//!   the standard deviation of each of the two tangent components (rad). For small s the angle
//!   between σ̃ and σ̄ is Rayleigh distributed: its mean square is 2 s², its mean s √(π/2).

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;
use cohort::random::normal_at;

/// One noise model (its parameters in the units of the signal it perturbs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum NoiseModel {
    /// Additive Gaussian noise with a bias and a random-walk drift, per component.
    Gaussian {
        /// σ: the standard deviation of the white noise, one number for every component or one
        /// per component.
        #[serde(default)]
        std: Components,
        /// b: a constant bias, one number for every component or one per component.
        #[serde(default)]
        bias: Components,
        /// q: the random walk's intensity, units/√s (its standard deviation after 1 s).
        #[serde(default)]
        drift: f64,
    },
    /// Noise on a unit vector: a tangent-plane Gaussian, renormalised, after a fixed
    /// misalignment and a random-walk drift (rotations).
    Direction {
        /// s: the standard deviation of each tangent component, degrees (the RMS angle is √2 s).
        #[serde(default)]
        std_deg: f64,
        /// b: a fixed misalignment as a rotation vector, degrees.
        #[serde(default)]
        bias_deg: [f64; 3],
        /// q: the drift's intensity, degrees/√s (per axis).
        #[serde(default)]
        drift_deg: f64,
    },
}

/// One number for every component, or one per component.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Components {
    /// The same number for every component.
    All(f64),
    /// One number per component.
    Each(Vec<f64>),
}

impl Default for Components {
    fn default() -> Self {
        Components::All(0.0)
    }
}

impl Components {
    fn expand(&self, dim: usize, field: &str) -> Result<Vec<f64>, BuildError> {
        let v = match self {
            Components::All(x) => vec![*x; dim],
            Components::Each(v) if v.len() == dim => v.clone(),
            Components::Each(v) => {
                return Err(BuildError::Other(format!(
                    "`{field}` has {} numbers, but the signal has {dim}: give one number, or {dim}",
                    v.len()
                )));
            }
        };
        ensure_all_finite(field, &v)?;
        Ok(v)
    }
}

/// A noise model made ready for one signal of `dim` numbers (angles in radians).
#[derive(Clone, Debug)]
pub enum Noise {
    Gaussian { std: Vec<f64>, bias: Vec<f64>, drift: f64 },
    Direction { std: f64, bias: Vector3<f64>, drift: f64 },
}

impl NoiseModel {
    /// Checks the parameters against the signal's length and converts them.
    pub fn prepare(&self, dim: usize) -> Result<Noise, BuildError> {
        match self {
            NoiseModel::Gaussian { std, bias, drift } => {
                let std = std.expand(dim, "std")?;
                if let Some(s) = std.iter().find(|s| **s < 0.0) {
                    return Err(BuildError::field("std", format!("must not be negative, got {s}")));
                }
                ensure_non_negative("drift", *drift)?;
                Ok(Noise::Gaussian { std, bias: bias.expand(dim, "bias")?, drift: *drift })
            }
            NoiseModel::Direction { std_deg, bias_deg, drift_deg } => {
                if dim != 3 {
                    return Err(BuildError::Other(format!(
                        "`Direction` noise perturbs a unit 3-vector, but this signal has {dim} numbers: use `Gaussian`"
                    )));
                }
                ensure_non_negative("std_deg", *std_deg)?;
                ensure_non_negative("drift_deg", *drift_deg)?;
                ensure_all_finite("bias_deg", bias_deg)?;
                Ok(Noise::Direction {
                    std: std_deg.to_radians(),
                    bias: Vector3::from(*bias_deg).map(f64::to_radians),
                    drift: drift_deg.to_radians(),
                })
            }
        }
    }
}

/// The lanes of one sample's draws: the white noise takes lanes from 0, the drift's
/// increments from `DRIFT_LANES`.
const DRIFT_LANES: u64 = 1 << 20;

impl Noise {
    /// Whether the model changes nothing (then the sensor's values are left bit for bit).
    pub fn is_zero(&self) -> bool {
        match self {
            Noise::Gaussian { std, bias, drift } => {
                std.iter().all(|s| *s == 0.0) && bias.iter().all(|b| *b == 0.0) && *drift == 0.0
            }
            Noise::Direction { std, bias, drift } => *std == 0.0 && *bias == Vector3::zeros() && *drift == 0.0,
        }
    }

    /// The length of the drift's state (kept between samples).
    pub fn drift_dim(&self) -> usize {
        match self {
            Noise::Gaussian { std, drift, .. } if *drift > 0.0 => std.len(),
            Noise::Direction { drift, .. } if *drift > 0.0 => 3,
            _ => 0,
        }
    }

    /// Advances the drift β from sample `from` to sample `to` (> from) of period T:
    /// β += q √T m_k for k = from + 1 ..= to.
    pub fn advance_drift(&self, key: u64, from: u64, to: u64, period: f64, beta: &mut [f64]) {
        let q = match self {
            Noise::Gaussian { drift, .. } | Noise::Direction { drift, .. } => *drift,
        };
        if beta.is_empty() {
            return;
        }
        let scale = q * period.sqrt();
        for k in from + 1..=to {
            for (c, b) in beta.iter_mut().enumerate() {
                *b += scale * normal_at(key, k, DRIFT_LANES + c as u64);
            }
        }
    }

    /// Perturbs the value y of sample k in place, with the drift β.
    pub fn apply(&self, key: u64, k: u64, beta: &[f64], y: &mut [f64]) {
        match self {
            Noise::Gaussian { std, bias, .. } => {
                for (c, v) in y.iter_mut().enumerate() {
                    let drift = beta.get(c).copied().unwrap_or(0.0);
                    *v += bias[c] + drift + std[c] * normal_at(key, k, c as u64);
                }
            }
            Noise::Direction { std, bias, .. } => {
                let sigma = Vector3::new(y[0], y[1], y[2]);
                if sigma == Vector3::zeros() {
                    return; // no bearing (zero range): nothing to perturb
                }
                let rotation = match beta {
                    [a, b, c] => bias + Vector3::new(*a, *b, *c),
                    _ => *bias,
                };
                let bar = Rotation3::new(rotation) * sigma;
                let n = Vector3::new(normal_at(key, k, 0), normal_at(key, k, 1), normal_at(key, k, 2));
                let tangent = n - bar * bar.dot(&n);
                let noisy = (bar + *std * tangent).normalize();
                y.copy_from_slice(noisy.as_slice());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian(std: f64, bias: f64, drift: f64) -> Noise {
        NoiseModel::Gaussian { std: Components::All(std), bias: Components::All(bias), drift }.prepare(2).unwrap()
    }

    /// 2·10^5 samples of y = 0: the sample mean is the bias within 5 standard errors σ/√n, the
    /// sample variance σ² within 5 standard errors σ² √(2/n) (a chance below 10^-6 each).
    #[test]
    fn gaussian_noise_has_the_mean_and_variance_of_its_parameters() {
        let (sd, b) = (0.3, 0.05);
        let noise = gaussian(sd, b, 0.0);
        let n = 200_000u64;
        let (mut s, mut ss) = ([0.0; 2], [0.0; 2]);
        for k in 0..n {
            let mut y = [0.0, 0.0];
            noise.apply(42, k, &[], &mut y);
            for c in 0..2 {
                s[c] += y[c];
                ss[c] += y[c] * y[c];
            }
        }
        let nf = n as f64;
        for c in 0..2 {
            let mean = s[c] / nf;
            let var = ss[c] / nf - mean * mean;
            assert!((mean - b).abs() < 5.0 * sd / nf.sqrt(), "mean {mean}");
            assert!((var - sd * sd).abs() < 5.0 * sd * sd * (2.0 / nf).sqrt(), "variance {var}");
        }
    }

    /// The drift is a random walk: over 2000 independent walks of 100 samples of T = 0.01 s, the
    /// variance of β at t = 1 s is q² t within 5 standard errors, and its mean is 0.
    #[test]
    fn drift_is_a_random_walk_of_the_given_intensity() {
        let (q, period, steps, walks) = (0.2, 0.01, 100u64, 2000u64);
        let noise = gaussian(0.0, 0.0, q);
        assert_eq!(noise.drift_dim(), 2);
        let (mut s, mut ss) = (0.0, 0.0);
        for w in 0..walks {
            let mut beta = [0.0, 0.0];
            // in two pieces: advancing 0→40 then 40→100 is advancing 0→100
            noise.advance_drift(w, 0, 40, period, &mut beta);
            noise.advance_drift(w, 40, steps, period, &mut beta);
            s += beta[0];
            ss += beta[0] * beta[0];
        }
        let nf = walks as f64;
        let var = ss / nf - (s / nf).powi(2);
        let expected = q * q * steps as f64 * period;
        assert!((s / nf).abs() < 5.0 * expected.sqrt() / nf.sqrt());
        assert!((var - expected).abs() < 5.0 * expected * (2.0 / nf).sqrt(), "variance {var} vs {expected}");
    }

    /// Direction noise keeps unit length, and the angle θ to the true direction has E[θ²] = 2 s²
    /// (within 5 standard errors; for s = 1° the curvature of the sphere changes it by < 10^-4
    /// relative) and E[θ] = s √(π/2).
    #[test]
    fn direction_noise_has_the_angular_spread_of_its_parameter() {
        let noise = NoiseModel::Direction { std_deg: 1.0, bias_deg: [0.0; 3], drift_deg: 0.0 }.prepare(3).unwrap();
        let Noise::Direction { std: s, .. } = noise else { unreachable!() };
        let truth = Vector3::new(1.0, 2.0, -0.5).normalize();
        let n = 100_000u64;
        let (mut m1, mut m2, mut m4) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let mut y = [truth.x, truth.y, truth.z];
            noise.apply(7, k, &[], &mut y);
            let v = Vector3::from(y);
            assert!((v.norm() - 1.0).abs() < 1e-14);
            let theta = v.dot(&truth).clamp(-1.0, 1.0).acos();
            m1 += theta;
            m2 += theta * theta;
            m4 += theta.powi(4);
        }
        let nf = n as f64;
        let (m1, m2, m4) = (m1 / nf, m2 / nf, m4 / nf);
        let se2 = ((m4 - m2 * m2) / nf).sqrt();
        assert!((m2 - 2.0 * s * s).abs() < 5.0 * se2, "E[θ²] = {m2} vs {}", 2.0 * s * s);
        assert!((m1 - s * (std::f64::consts::PI / 2.0).sqrt()).abs() < 5.0 * (m2 / nf).sqrt(), "E[θ] = {m1}");
    }

    #[test]
    fn a_misalignment_rotates_the_direction_exactly() {
        let noise =
            NoiseModel::Direction { std_deg: 0.0, bias_deg: [0.0, 0.0, 90.0], drift_deg: 0.0 }.prepare(3).unwrap();
        let mut y = [1.0, 0.0, 0.0];
        noise.apply(1, 0, &[], &mut y);
        assert!((Vector3::from(y) - Vector3::y()).norm() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_refused_with_what_would_be_valid() {
        let e = NoiseModel::Gaussian { std: Components::Each(vec![1.0, 2.0]), bias: Components::All(0.0), drift: 0.0 }
            .prepare(3)
            .unwrap_err();
        assert!(e.to_string().contains("give one number, or 3"), "{e}");
        let e = NoiseModel::Direction { std_deg: 1.0, bias_deg: [0.0; 3], drift_deg: 0.0 }.prepare(4).unwrap_err();
        assert!(e.to_string().contains("use `Gaussian`"), "{e}");
        assert!(gaussian(0.0, 0.0, 0.0).is_zero());
        assert!(
            NoiseModel::Gaussian { std: Components::All(-1.0), bias: Components::All(0.0), drift: 0.0 }
                .prepare(1)
                .is_err()
        );
    }
}
