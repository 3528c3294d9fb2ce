//! The first-order consensus law inside the generalized Slotine–Li construction (Remark 4).
//!
//! Theorem 1's proof reduces the closed loop on the sliding manifold s ≡ 0 to the first-order
//! consensus (43) of q_i = x_i^(m−1) + α_{m−1} x_i^(m−2) + ⋯ + α_1 x_i:
//!
//! ```text
//! q̇_i = (1/Ξ_i) Σ_j a_ij [q̇_j − (q_i − q_j)]
//! ```
//!
//! With the agent's local disagreement ε_i = (1/Ξ_i) Σ_j a_ij (q_i − q_j) (offsets included),
//! (43) reads q̇_i = (1/Ξ_i) Σ_j a_ij q̇_j − ψ(ε_i) with ψ(ε) = ε, so that on every interval of a
//! fixed graph each agent's disagreement obeys a scalar equation of its own,
//!
//! ```text
//! ε̇_i = −ψ(ε_i)      (componentwise)
//! ```
//!
//! whatever its neighbours do: this is why switching does not matter. Remark 4 lets any
//! first-order law take the place of (9); here it is the function ψ applied to ε_i, which keeps
//! that property:
//!
//! - `Linear`: ψ(ε) = ε, the paper's (9)/(43) (for a chain of order 1, ψ(ε) = α_1 ε).
//! - `FiniteTime`: ψ(ε) = κ sig(ε)^β = κ |ε|^β sign ε with 0 < β < 1. Then |ε|^{1−β} falls at the
//!   constant rate κ(1 − β), so ε reaches zero at T = |ε(0)|^{1−β} / (κ (1 − β)) and stays there.
//! - `Bounded`: ψ(ε) = U tanh(κ ε / U): slope κ at zero, |ψ| < U. The correction an agent adds to
//!   its neighbours' motion never exceeds U; with a reference at rest an agent at depth h of a
//!   tree (h = 1: it hears the reference) has |u| < h U for a chain of order 1 (u_i is its
//!   neighbour's u plus −ψ), and in any graph |u| < U ((I − W)⁻¹ 1)_i, W the normalised weights
//!   among the followers.
//!
//! Once every ε_i is zero the q's agree (with a spanning tree rooted at the reference, q = W q +
//! (1 − W 1) q_ref has the one solution q_i = q_ref), and a switch to another graph keeps ε = 0:
//! under switching, the finite-time law reaches consensus by t_k + max_i |ε_i(t_k)|^{1−β}/(κ(1−β))
//! for any switching time t_k after which the graph holds that long.

use cohort::lane::Real;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

/// The first-order consensus law ψ of ε̇ = −ψ(ε) (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum ConsensusLaw {
    /// ψ(ε) = ε: the linear law (9) of the paper, exponential at rate 1 in q.
    #[default]
    Linear,
    /// ψ(ε) = κ |ε|^β sign ε: finite-time consensus, settling by |ε(0)|^{1−β} / (κ(1 − β)).
    FiniteTime {
        /// κ > 0, 1/s · (unit of q)^{1−β}.
        gain: f64,
        /// β in (0, 1).
        exponent: f64,
    },
    /// ψ(ε) = U tanh(κ ε / U): the correction never exceeds U.
    Bounded {
        /// κ > 0, the slope at zero, 1/s.
        gain: f64,
        /// U > 0, in the unit of q per second.
        bound: f64,
    },
}

impl ConsensusLaw {
    /// Checks the parameters; `field` names the spec field for the error.
    pub fn validate(&self, field: &str) -> Result<(), BuildError> {
        let positive = |name: &str, v: f64| ensure_positive(&format!("{field}.{name}"), v).map(|_| ());
        match *self {
            ConsensusLaw::Linear => Ok(()),
            ConsensusLaw::FiniteTime { gain, exponent } => {
                positive("gain", gain)?;
                if !(exponent > 0.0 && exponent < 1.0) {
                    return Err(BuildError::field(
                        format!("{field}.exponent"),
                        format!("must lie strictly between 0 and 1 (β = 1 is the linear law), got {exponent}"),
                    ));
                }
                Ok(())
            }
            ConsensusLaw::Bounded { gain, bound } => {
                positive("gain", gain)?;
                positive("bound", bound)
            }
        }
    }

    /// Whether this is the paper's linear law.
    pub fn is_linear(&self) -> bool {
        matches!(self, ConsensusLaw::Linear)
    }

    /// ψ(ε) for one component, the linear law with gain `linear_gain`.
    #[inline]
    pub fn apply<R: Real>(&self, linear_gain: f64, e: R) -> R {
        // g e is e g: a product of two doubles is the same bits in either order
        match *self {
            ConsensusLaw::Linear => e * linear_gain,
            ConsensusLaw::FiniteTime { gain, exponent } => e.abs().powf(exponent).copysign(e) * gain,
            ConsensusLaw::Bounded { gain, bound } => (e * gain / bound).tanh() * bound,
        }
    }

    /// For the finite-time law, the time ε̇ = −ψ(ε) takes to bring ε from `e0` to zero.
    pub fn settling_time(&self, e0: f64) -> Option<f64> {
        match *self {
            ConsensusLaw::FiniteTime { gain, exponent } => {
                Some(e0.abs().powf(1.0 - exponent) / (gain * (1.0 - exponent)))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates ε̇ = −ψ(ε) with small Euler steps, returning the first time |ε| < tol.
    fn time_to_reach(law: ConsensusLaw, e0: f64, tol: f64) -> f64 {
        let (mut e, mut t, h) = (e0, 0.0, 1e-6);
        while e.abs() >= tol {
            e -= h * law.apply(1.0, e);
            t += h;
        }
        t
    }

    #[test]
    fn the_finite_time_law_settles_at_its_bound() {
        let law = ConsensusLaw::FiniteTime { gain: 2.0, exponent: 0.5 };
        // T = |ε0|^{1/2} / (2 · 1/2) = 3 for ε0 = 9
        let bound = law.settling_time(9.0).unwrap();
        assert!((bound - 3.0).abs() < 1e-12);
        let reached = time_to_reach(law, 9.0, 1e-6);
        assert!((reached - bound).abs() < 2e-3, "reached at {reached}, bound {bound}");
    }

    #[test]
    fn the_bounded_law_never_exceeds_its_bound_and_has_slope_gain_at_zero() {
        let law = ConsensusLaw::Bounded { gain: 3.0, bound: 0.5 };
        for e in [-1e6, -10.0, -0.1, 0.0, 1e-3, 2.0, 1e9] {
            assert!(law.apply(1.0, e).abs() <= 0.5);
        }
        assert!((law.apply(1.0, 1e-6) / 1e-6 - 3.0).abs() < 1e-6);
    }

    #[test]
    fn the_linear_law_is_9() {
        assert_eq!(ConsensusLaw::Linear.apply(2.5, 0.4), 1.0);
    }

    #[test]
    fn bad_parameters_are_refused_with_their_field() {
        let e = ConsensusLaw::FiniteTime { gain: 1.0, exponent: 1.0 }.validate("consensus").unwrap_err();
        assert!(e.to_string().contains("consensus.exponent"), "{e}");
        let e = ConsensusLaw::Bounded { gain: 1.0, bound: -1.0 }.validate("consensus").unwrap_err();
        assert!(e.to_string().contains("consensus.bound"), "{e}");
    }
}
