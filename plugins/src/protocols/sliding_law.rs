//! The law that brings the sliding variable s = ẋ − z of the generalized Slotine–Li construction
//! to zero (Remark 4).
//!
//! With s^(k) = x^(k+1) − z^(k) and a matched disturbance δ (x^(m) = u + δ), the paper's law
//! (40) is linear,
//!
//! ```text
//! u = z^(m−1) − k_1 s − k_2 ṡ − ⋯ − k_{m−1} s^(m−2)      s^(m−1) + k_{m−1} s^(m−2) + ⋯ + k_1 s = δ
//! ```
//!
//! so s, and with it the consensus of (43), keeps an error of order δ/k_1. Remark 4's sliding
//! law instead drives the surface σ = s^(m−2) + k_{m−2} s^(m−3) + ⋯ + k_1 s to zero in finite time:
//!
//! ```text
//! u = z^(m−1) − k_1 ṡ − ⋯ − k_{m−2} s^(m−2) − K sign(σ)          σ̇ = δ − K sign(σ)
//! ```
//!
//! with K = k_{m−1} the switching gain (for m = 2: σ = s and u = ż − K sign(s), the remark's law).
//! For |δ| ≤ δ_max < K, σ reaches zero by |σ(0)| / (K − δ_max) and stays there, and on σ = 0
//! s obeys s^(m−2) + ⋯ + k_1 s = 0, which A(k_1, …, k_{m−2}) Hurwitz brings to zero: the
//! disturbance is rejected exactly (with the discontinuous sign; tanh(k σ) leaves a boundary
//! layer of width about δ/(K k)).

use serde::{Deserialize, Serialize};

use cohort::lane::Real;

use crate::sign::Sign;

/// How s is brought to zero (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum SlidingLaw {
    /// u = z^(m−1) − k_1 s − ⋯ − k_{m−1} s^(m−2), the paper's (40) and (44).
    #[default]
    Linear,
    /// u = z^(m−1) − k_1 ṡ − ⋯ − k_{m−2} s^(m−2) − k_{m−1} sign(σ): finite-time sliding, robust to a
    /// matched disturbance below k_{m−1}.
    Sign(Sign),
}

impl SlidingLaw {
    /// Whether this is the paper's linear law.
    pub fn is_linear(&self) -> bool {
        matches!(self, SlidingLaw::Linear)
    }

    /// The feedback −(k_1 s + ⋯ + k_{m−1} s^(m−2)) or −(k_1 ṡ + ⋯ + k_{m−2} s^(m−2) + k_{m−1} sign(σ)),
    /// from s^(0), …, s^(m−2) (`s(j)` gives s^(j)) and the gains k_1, …, k_{m−1}.
    #[inline]
    pub fn feedback<R: Real>(&self, k: &[R], s: impl Fn(usize) -> R) -> R {
        match self {
            SlidingLaw::Linear => -sum(k.iter().enumerate().map(|(j, &kj)| kj * s(j))),
            SlidingLaw::Sign(sign) => {
                let Some((&switching, surface)) = k.split_last() else { return R::zero() };
                let top = surface.len();
                // σ = s^(m−2) + k_{m−2} s^(m−3) + ⋯ + k_1 s and Σ_j k_j s^(j) for j = 1 … m − 2
                let sigma = s(top) + sum(surface.iter().enumerate().map(|(j, &kj)| kj * s(j)));
                let damping = sum(surface.iter().enumerate().map(|(j, &kj)| kj * s(j + 1)));
                -damping - switching * sign.apply(sigma)
            }
        }
    }
}

/// Σ of the terms in order, from −0 as `f64`'s `Sum` starts, so that an `f64` law keeps its bits.
#[inline]
pub(crate) fn sum<R: Real>(terms: impl Iterator<Item = R>) -> R {
    terms.fold(R::splat(-0.0), |a, b| a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_linear_law_is_40() {
        let s = [0.5, -2.0];
        assert_eq!(SlidingLaw::Linear.feedback(&[3.0, 4.0], |j| s[j]), -(1.5 - 8.0));
    }

    #[test]
    fn for_order_2_the_sign_law_is_remark_4s() {
        let law = SlidingLaw::Sign(Sign::Discontinuous);
        assert_eq!(law.feedback(&[7.0], |_| -0.1), 7.0);
        assert_eq!(law.feedback(&[7.0], |_| 0.0), 0.0);
    }

    /// For m = 3, σ̇ = s̈ + k_1 ṡ = (u − z̈ + δ) + k_1 ṡ: with the law, σ̇ = δ − K sign σ.
    #[test]
    fn for_order_3_the_surface_derivative_is_the_disturbance_minus_the_switching_term() {
        let law = SlidingLaw::Sign(Sign::Discontinuous);
        let (k1, big_k) = (2.0, 5.0);
        let s = [0.3, -0.2];
        let u_minus_top = law.feedback(&[k1, big_k], |j| s[j]);
        let sigma = s[1] + k1 * s[0];
        let delta = 1.5;
        let sigma_dot = u_minus_top + delta + k1 * s[1];
        assert!((sigma_dot - (delta - big_k * sigma.signum())).abs() < 1e-15);
    }
}
