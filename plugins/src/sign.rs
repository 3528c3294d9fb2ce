//! The signum function of the sliding-mode laws, and its smooth approximation.

use serde::{Deserialize, Serialize};

use cohort::error::BuildError;
use cohort::lane::Real;

/// sign(x) as a sliding-mode law uses it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Sign {
    /// The discontinuous sign(x) (with sign(0) = 0).
    Discontinuous,
    /// tanh(k x) with slope k > 0, which the paper uses "to avoid excessive chattering"
    /// ([`cohort::math::tanh`]).
    Tanh(f64),
}

impl Sign {
    /// sign(x), or its approximation.
    #[inline(always)]
    pub fn apply<R: Real>(&self, x: R) -> R {
        match *self {
            Sign::Discontinuous => {
                let (zero, one) = (R::zero(), R::one());
                R::select(x.gt(zero), one, R::select(x.lt(zero), -one, zero))
            }
            Sign::Tanh(k) => (x * k).tanh(),
        }
    }

    pub fn validate(&self, field: &str) -> Result<(), BuildError> {
        match self {
            Sign::Tanh(k) if !(k.is_finite() && *k > 0.0) => {
                Err(BuildError::field(field, format!("Tanh slope must be a positive number, got {k}")))
            }
            _ => Ok(()),
        }
    }
}
