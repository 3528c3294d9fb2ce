//! The capabilities the paper's plants provide to the laws built around them
//! ([`cohort::capability`]): a law asks for what it needs of its plant's model, never for the
//! plant's type.
//!
//! | capability | provided by | asked for by |
//! |---|---|---|
//! | [`VehicleParams`] (m, diag(I), D_ν, D_ω, G, the thrust axis) | `SpatialVehicle` | `AttitudeCascade`, `ActuatorLimits` (`Weight(k)`), `SlotineLiFormation` (its angle χ by default) |
//! | [`ChainShape`] (m, n) | `IntegratorChain` | `GeneralizedSlotineLi` |

use cohort::capability::Capability;

pub use crate::vehicle::VehicleParams;

impl Capability for VehicleParams {
    const NAME: &'static str = "VehicleParams";
}

/// The shape of an integrator chain x^(m) = u, x ∈ Rⁿ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainShape {
    /// m, the order.
    pub order: usize,
    /// n, the dimension of x.
    pub dim: usize,
}

impl Capability for ChainShape {
    const NAME: &'static str = "ChainShape";
}
