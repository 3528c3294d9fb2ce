//! How much an edge's range observer has been excited (Remark 1 and Proposition 1).
//!
//! The observer's error obeys dr̃/dt = −γ sign(ΦᵀΦ r̃): r̃ moves towards zero at speed γ whenever
//! the regressor Φ is non-zero, and not at all while Φ = 0 (an edge whose agents move along
//! their line of sight is the classic case). So r̃ reaches zero once the time spent excited
//! exceeds |r̃(0)|/γ, the interval excitation of Remark 1. The monitor integrates, beside the
//! observer:
//!
//! ```text
//! Ė = ΦᵀΦ                          E, the running integral of ΦᵀΦ (1/s)
//! Ẇ = ΦᵀΦ − W / T                  W, the same over a window with exponential forgetting of
//!                                    time constant T (≈ ∫_{t−T}^t ΦᵀΦ for a steady ΦᵀΦ)
//! τ̇ = sign(δ ΦᵀΦ)                  τ, the time spent excited, weighted by the observer's sign
//! ```
//!
//! and writes C = γ τ (m). While |r̃| ≥ δ (`resolution`), the observer's correction
//! γ |sign(ΦᵀΦ r̃)| is at least γ sign(δ ΦᵀΦ), the sign being odd and increasing: so C is a
//! guaranteed lower bound on the range error removed so far, and once C ≥ |r̃(0)| the error is
//! within δ. With the discontinuous sign τ is exactly the time with ΦᵀΦ > 0 and the bound is
//! Proposition 1's, sharp; with the paper's tanh(k x), τ̇ = tanh(k δ ΦᵀΦ) counts a weak
//! excitation in part.

use cohort::lane::Real;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::sign::Sign;

/// The monitor's settings (`excitation: Some((window: 1.0, resolution: 0.01))`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExcitationMonitorSpec {
    /// T > 0, the time constant of the forgetting window, s.
    #[serde(default = "one_second")]
    pub window: f64,
    /// δ > 0, the range error down to which the capacity is guaranteed, m.
    #[serde(default = "one_centimetre")]
    pub resolution: f64,
}

fn one_second() -> f64 {
    1.0
}

fn one_centimetre() -> f64 {
    0.01
}

/// The built monitor: three states (E, W, τ) after the observer's own.
#[derive(Clone, Copy, Debug)]
pub struct ExcitationMonitor {
    window: f64,
    resolution: f64,
    sign: Sign,
}

/// The number of states of a monitor.
pub const MONITOR_STATES: usize = 3;

impl ExcitationMonitor {
    /// Checks the settings; `sign` is the observer's.
    pub fn build(spec: &ExcitationMonitorSpec, sign: Sign) -> Result<Self, BuildError> {
        ensure_positive("excitation.window", spec.window)?;
        ensure_positive("excitation.resolution", spec.resolution)?;
        Ok(ExcitationMonitor { window: spec.window, resolution: spec.resolution, sign })
    }

    /// (Ė, Ẇ, τ̇) from ΦᵀΦ and the monitor's state (E, W, τ).
    #[inline]
    pub fn derivative<R: Real>(&self, phi_squared: R, state: &[R], d: &mut [R]) {
        d[0] = phi_squared;
        d[1] = phi_squared - state[1] / self.window;
        d[2] = self.sign.apply(phi_squared * self.resolution);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_excited_counts_a_weak_excitation_by_the_tanh_it_meets_at_the_resolution() {
        let spec = ExcitationMonitorSpec { window: 1.0, resolution: 0.01 };
        let m = ExcitationMonitor::build(&spec, Sign::Tanh(1000.0)).unwrap();
        let mut d = [0.0; 3];
        // k δ ΦᵀΦ = 1000 · 0.01 · 0.1 = 1: the observer corrects at least at tanh(1) of γ
        m.derivative(0.1, &[0.0; 3], &mut d);
        assert!((d[2] - 1f64.tanh()).abs() < 1e-6);
        m.derivative(0.0, &[0.0; 3], &mut d);
        assert_eq!(d[2], 0.0);
        // the discontinuous sign counts every ΦᵀΦ > 0 in full (Proposition 1)
        let m = ExcitationMonitor::build(&spec, Sign::Discontinuous).unwrap();
        m.derivative(1e-9, &[0.0; 3], &mut d);
        assert_eq!(d[2], 1.0);
    }

    #[test]
    fn a_steady_excitation_fills_the_window_to_its_integral_over_t() {
        // W' = c − W/T: W → c T, the integral of c over a window of length T
        let m = ExcitationMonitor::build(&ExcitationMonitorSpec { window: 0.5, resolution: 0.01 }, Sign::Discontinuous)
            .unwrap();
        let (mut s, mut d, h) = ([0.0; 3], [0.0; 3], 1e-4);
        for _ in 0..100_000 {
            m.derivative(4.0, &s, &mut d);
            for k in 0..3 {
                s[k] += h * d[k];
            }
        }
        assert!((s[0] - 40.0).abs() < 1e-9 && (s[1] - 2.0).abs() < 1e-6 && (s[2] - 10.0).abs() < 1e-9, "{s:?}");
    }
}
