//! Frozen turbulence: a seeded sum of random Fourier modes with a von Kármán spectrum,
//! u'(x) = Σ_n a_n cos(k_n·x + φ_n) + b_n sin(k_n·x + φ_n), a smooth (entire) function of x.
//!
//! Construction (Kraichnan's random-mode method, arranged so that the realisation, not only the
//! ensemble, has the asked variance):
//!
//! - `SHELLS` wavenumbers κ_m = a k_m L, log-spaced over [`KAPPA_MIN`, `KAPPA_MAX`] (each drawn
//!   in its bin), with a = 1.339, so that L is the integral length scale of the von Kármán
//!   energy spectrum E(κ) ∝ κ⁴ / (1 + κ²)^(17/6); shell m carries the share w_m ∝ E(κ_m) Δκ_m
//!   of the variance (Σ w_m = 1).
//! - Each shell has a random rotation Q_m (uniform on SO(3)) and three modes, with wave vectors
//!   k_m Q_m e_j (j = 1, 2, 3) and amplitudes a = A_m Q_m e_{j+1}, b = A_m Q_m e_{j+2}
//!   (perpendicular to the wave vector: the field is divergence-free, as an incompressible
//!   flow's), A_m = σ √w_m, and a random phase.
//!
//! Over all of space, cos² and sin² average to ½ and the cross terms of distinct wave vectors to
//! 0, so the variance of component i is Σ_m A_m²/2 Σ_j ((Q e_{j+1})_i² + (Q e_{j+2})_i²) =
//! Σ_m A_m² = σ² exactly ([`Turbulence::variance`]), the same for every component, and the mean
//! is 0. Draws are counter-based ([`crate::random::uniform_at`]): the field depends on its key only.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::math::sin_cos;
use crate::random::uniform_at;

/// How many wavenumber shells (three modes each).
pub const SHELLS: usize = 32;
/// The smallest a k L: wavelengths up to 2π a L / κ_min ≈ 170 L.
pub const KAPPA_MIN: f64 = 0.05;
/// The largest a k L: the smallest wavelength is 2π a L / κ_max ≈ L / 6.
pub const KAPPA_MAX: f64 = 50.0;
/// a of κ = a k L, which makes L the integral length scale of the von Kármán spectrum.
const VON_KARMAN_A: f64 = 1.339;

/// One Fourier mode: a cos(k·x + φ) + b sin(k·x + φ).
#[derive(Clone, Copy, Debug)]
struct Mode {
    wave: Vector3<f64>,
    phase: f64,
    cos_amplitude: Vector3<f64>,
    sin_amplitude: Vector3<f64>,
}

/// A frozen, isotropic, divergence-free turbulent velocity field of zero mean.
#[derive(Clone, Debug)]
pub struct Turbulence {
    modes: Vec<Mode>,
}

/// The von Kármán energy spectrum's shape, E(κ) = κ⁴ / (1 + κ²)^(17/6).
fn von_karman(kappa: f64) -> f64 {
    kappa.powi(4) / (1.0 + kappa * kappa).powf(17.0 / 6.0)
}

impl Turbulence {
    /// The field of standard deviation `intensity` (m/s, per component) and integral length
    /// scale `length_scale` (m), drawn from `key`.
    pub fn new(intensity: f64, length_scale: f64, key: u64) -> Turbulence {
        let (lo, hi) = (KAPPA_MIN.ln(), KAPPA_MAX.ln());
        let width = (hi - lo) / SHELLS as f64;
        let shells: Vec<(f64, f64)> = (0..SHELLS)
            .map(|m| {
                let (a, b) = (lo + width * m as f64, lo + width * (m + 1) as f64);
                let kappa = (a + (b - a) * uniform_at(key, m as u64, 0)).exp();
                (kappa, von_karman(kappa) * (b.exp() - a.exp()))
            })
            .collect();
        let total: f64 = shells.iter().map(|s| s.1).sum();
        let mut modes = Vec::with_capacity(3 * SHELLS);
        for (m, &(kappa, share)) in shells.iter().enumerate() {
            let amplitude = intensity * (share / total).sqrt();
            let k = kappa / (VON_KARMAN_A * length_scale);
            let q = random_rotation([1, 2, 3].map(|lane| uniform_at(key, m as u64, lane)));
            let axes = [Vector3::x(), Vector3::y(), Vector3::z()].map(|e| q * e);
            for j in 0..3 {
                modes.push(Mode {
                    wave: axes[j] * k,
                    phase: std::f64::consts::TAU * uniform_at(key, m as u64, 4 + j as u64),
                    cos_amplitude: axes[(j + 1) % 3] * amplitude,
                    sin_amplitude: axes[(j + 2) % 3] * amplitude,
                });
            }
        }
        Turbulence { modes }
    }

    /// u'(x), m/s.
    #[inline]
    pub fn velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let mut u = Vector3::zeros();
        for mode in &self.modes {
            let (sin, cos) = sin_cos(mode.wave.dot(x) + mode.phase);
            u += mode.cos_amplitude * cos + mode.sin_amplitude * sin;
        }
        u
    }

    /// The variance of each component over all of space, Σ_n (a_n,i² + b_n,i²)/2, m²/s²: σ² for
    /// every component, up to rounding.
    pub fn variance(&self) -> Vector3<f64> {
        self.modes.iter().fold(Vector3::zeros(), |v, m| {
            v + (m.cos_amplitude.component_mul(&m.cos_amplitude) + m.sin_amplitude.component_mul(&m.sin_amplitude))
                * 0.5
        })
    }

    /// The divergence ∇·u' at x (zero: each mode's amplitudes are perpendicular to its wave
    /// vector), 1/s.
    pub fn divergence(&self, x: &Vector3<f64>) -> f64 {
        self.modes
            .iter()
            .map(|m| {
                let (sin, cos) = sin_cos(m.wave.dot(x) + m.phase);
                -m.wave.dot(&m.cos_amplitude) * sin + m.wave.dot(&m.sin_amplitude) * cos
            })
            .sum()
    }
}

/// A rotation uniform on SO(3) from three uniform draws (Shoemake's unit quaternion).
fn random_rotation([u1, u2, u3]: [f64; 3]) -> UnitQuaternion<f64> {
    let (r1, r2) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (t1, t2) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
    UnitQuaternion::from_quaternion(Quaternion::new(r2 * t2.cos(), r1 * t1.sin(), r1 * t1.cos(), r2 * t2.sin()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(seed: u64) -> Turbulence {
        Turbulence::new(0.5, 20.0, seed)
    }

    #[test]
    fn every_component_has_the_asked_variance_over_space() {
        for seed in [1, 2, 3] {
            let v = field(seed).variance();
            for i in 0..3 {
                assert!((v[i] - 0.25).abs() < 1e-12, "seed {seed}, component {i}: {}", v[i]);
            }
        }
    }

    #[test]
    fn the_field_is_divergence_free() {
        let f = field(7);
        for k in 0..200 {
            let x = Vector3::new(k as f64 * 3.7, -(k as f64) * 1.3, 0.5 * k as f64);
            assert!(f.divergence(&x).abs() < 1e-12, "at {x}: {}", f.divergence(&x));
        }
    }

    #[test]
    fn sampled_over_space_it_has_zero_mean_and_the_asked_deviation() {
        let f = field(11);
        let n = 100_000;
        let span = 1e4 * 20.0;
        let (mut sum, mut squares) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..n as u64 {
            let x = Vector3::from_fn(|i, _| span * (uniform_at(99, k, i as u64) - 0.5));
            let u = f.velocity(&x);
            sum += u;
            squares += u.component_mul(&u);
        }
        let mean = sum / n as f64;
        let std = (squares / n as f64 - mean.component_mul(&mean)).map(f64::sqrt);
        for i in 0..3 {
            // standard errors: σ/√n = 0.0016 for the mean, σ/√(2n) = 0.0011 for the deviation
            assert!(mean[i].abs() < 0.01, "component {i}: mean {}", mean[i]);
            assert!((std[i] - 0.5).abs() < 0.01, "component {i}: std {}", std[i]);
        }
    }

    #[test]
    fn a_seed_gives_one_field_and_other_seeds_others() {
        let x = Vector3::new(3.0, -4.0, 12.0);
        assert_eq!(field(5).velocity(&x), field(5).velocity(&x));
        let a = field(5).velocity(&x);
        for seed in [6, 7, 8] {
            assert!((field(seed).velocity(&x) - a).norm() > 1e-3, "seed {seed}");
        }
    }

    #[test]
    fn gusts_are_correlated_over_the_length_scale_and_not_far_beyond() {
        // the longitudinal correlation of a von Kármán field is about e^(−r/L)-like: high at
        // r = L/10, low at 10 L
        let f = Turbulence::new(1.0, 5.0, 21);
        let correlation = |r: f64| {
            let n = 20_000;
            let mut c = 0.0;
            for k in 0..n as u64 {
                let x = Vector3::from_fn(|i, _| 1e5 * (uniform_at(5, k, i as u64) - 0.5));
                c += f.velocity(&x).x * f.velocity(&(x + Vector3::new(r, 0.0, 0.0))).x;
            }
            c / n as f64
        };
        let (near, far) = (correlation(0.5), correlation(50.0));
        assert!(near > 0.85, "{near}");
        assert!(far.abs() < 0.15, "{far}");
    }
}
