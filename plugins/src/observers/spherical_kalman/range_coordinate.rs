//! The coordinate c in which `SphericalKalman` carries the range r: ln r or ρ = 1/r, with the
//! derivatives its prediction (S1)–(S3) and its Jacobians need.

use serde::{Deserialize, Serialize};

/// The coordinate c in which the filter carries the range r (its error is Gaussian in c).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum RangeCoordinate {
    /// c = ln r (logarithmic polar coordinates: Mallick et al. compare both).
    #[default]
    LogRange,
    /// c = ρ = 1/r (Aidala & Hammel's modified spherical coordinates).
    InverseRange,
}

impl RangeCoordinate {
    /// c of a range r.
    pub(super) fn of_range(self, r: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => 1.0 / r,
            RangeCoordinate::LogRange => r.ln(),
        }
    }

    /// ρ(c), kept at or above the smallest inverse range.
    pub(super) fn inverse_range(self, c: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => c,
            RangeCoordinate::LogRange => (-c).exp(),
        }
        .max(MIN_INVERSE_RANGE)
    }

    /// c, or the c of the smallest inverse range if c is beyond it.
    pub(super) fn clamp(self, c: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => c.max(MIN_INVERSE_RANGE),
            RangeCoordinate::LogRange => c.min(-MIN_INVERSE_RANGE.ln()),
        }
    }

    /// dc/dr at ρ: −ρ² or ρ. Then ċ = (dc/dr) gᵀu, and σ_r = σ_c / |dc/dr|.
    pub(super) fn per_range(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => -rho * rho,
            RangeCoordinate::LogRange => rho,
        }
    }

    /// dρ/dc at ρ: 1 or −ρ.
    pub(super) fn inverse_range_per_c(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => 1.0,
            RangeCoordinate::LogRange => -rho,
        }
    }

    /// ∂ċ/∂c for ċ = (dc/dr)(ρ) gᵀu: −2ρ gᵀu or −ρ gᵀu (the factor of gᵀu).
    pub(super) fn rate_per_c(self, rho: f64) -> f64 {
        match self {
            RangeCoordinate::InverseRange => -2.0 * rho,
            RangeCoordinate::LogRange => -rho,
        }
    }
}

/// The smallest inverse range an update may leave (1 km).
pub(super) const MIN_INVERSE_RANGE: f64 = 1e-3;
