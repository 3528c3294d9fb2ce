//! Sliding-mode attitude tracking, (46)–(47), for the two dependent angles.
//!
//! For an angle a with desired value a_d and error ã = a − a_d (wrapped to (−π, π]):
//!
//! ```text
//! s = dã/dt + λ ã,        τ̃_a = −λ dã/dt − k sign(s)
//! ```
//!
//! (the errata's reading of (46), the same form as (47)). Since ä = τ̃_a by (7),
//! ṡ = −k sign(s) − ä_d: the surface s = 0 is reached in finite time when k > sup |ä_d|, and
//! on it ã decays as e^{−λt}.

use crate::sign::Sign;
use cohort::lane::Real;

/// One sliding-mode tracking law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingModeTracking {
    /// λ > 0, 1/s.
    pub lambda: f64,
    /// k > 0, rad/s².
    pub k: f64,
    /// sign(·) or its approximation.
    pub sign: Sign,
}

impl SlidingModeTracking {
    /// τ̃_a for the error ã and its rate.
    ///
    /// Inlined into its caller's wide code (the attitude cascade's): a call of its own from there
    /// spilled the caller's wide registers around a tanh kernel.
    #[inline(always)]
    pub fn command<R: Real>(&self, error: R, error_rate: R) -> R {
        // λ e is e λ: a product of two doubles is the same bits in either order
        let s = error_rate + error * self.lambda;
        error_rate * -self.lambda - self.sign.apply(s) * self.k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the double integrator ä = τ̃ with a constant target, the law reaches s = 0 in finite
    /// time and then ã decays at rate λ.
    #[test]
    fn tracks_a_constant_target_on_a_double_integrator() {
        let law = SlidingModeTracking { lambda: 3.0, k: 20.0, sign: Sign::Discontinuous };
        let (mut a, mut v) = (1.0f64, 0.0f64);
        let h = 1e-5;
        let mut t = 0.0;
        let mut reached = None;
        while t < 3.0 {
            let acc = law.command(a, v);
            v += h * acc;
            a += h * v;
            t += h;
            if reached.is_none() && (v + 3.0 * a).abs() < 1e-3 {
                reached = Some((t, a));
            }
        }
        let (t_s, a_s) = reached.expect("the surface is reached");
        // s(0) = 3 and ṡ = −k on the way: t_s = 3/20
        assert!((t_s - 0.15).abs() < 5e-3, "reached at {t_s}");
        // then ã(t) = ã(t_s) e^{−λ (t − t_s)}, chattering within the step size
        let expected = a_s * (-3.0 * (t - t_s)).exp();
        assert!((a - expected).abs() < 1e-3, "{a} vs {expected}");
    }
}
