//! The bearing sensor (a camera): the direction of neighbour j in i's body frame,
//! σ_ij = ζ_ij / |ζ_ij| with ζ_ij = R(η_i)ᵀ (ξ_j − ξ_i), (11)–(12).
//!
//! When a later part needs it (the exact derivative of the desired attitude), it also gives
//! the bearing rate of (15): σ̇_ij = −ω_i × σ_ij + (I − σ_ij σ_ijᵀ) w_ij / r_ij with
//! w_ij = R(η_i)ᵀ (ξ̇_j − ξ̇_i).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real, choose, identity3, norm, zeros3};
use cohort::prelude::*;

use crate::signals;

/// Measures the bearing of the neighbour (noise-free). At zero range the bearing is undefined
/// and the sensor writes zero.
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {}

/// The built sensor.
pub struct Bearing {
    bearing: Signal<Vector3<f64>, EdgeBus>,
    rate: Option<Signal<Vector3<f64>, EdgeBus>>,
}

#[cohort::plugin("Bearing", contract = BEARING_SIGNALS)]
impl EdgeSensorSpec for BearingSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError> {
        let rate = if ctx.is_read(Bus::Edge, signals::BEARING_RATE) {
            Some(ctx.write_edge(signals::BEARING_RATE)?)
        } else {
            None
        };
        let bearing = ctx.write_edge(signals::BEARING)?;
        ctx.record(Bus::Edge, signals::BEARING, &["bearing_x", "bearing_y", "bearing_z"], Role::Direction)?;
        Ok(Box::new(Bearing { bearing, rate }))
    }
}

/// What a `Bearing` sensor writes on each edge.
const BEARING_SIGNALS: &[SignalUse] = &[
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Edge, signals::BEARING, "unit vector, receiver's body frame"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Edge, signals::BEARING_RATE, "1/s, receiver's body frame")
        .when("if a later part reads it"),
];

impl<R: Real> EdgeSensor<R> for Bearing {
    fn measure(&self, _t: f64, own: &BodyState<R>, other: &BodyState<R>, bus: &mut EdgeBus<R>) {
        R::wide(
            #[inline(always)]
            || {
                let zeta = own.rotation.transpose() * (other.position - own.position);
                let r = norm(&zeta);
                let apart = r.gt(R::zero());
                let sigma = choose(apart, || zeta / r, zeros3);
                self.bearing.store(bus, sigma);
                if let Some(rate) = self.rate {
                    let w = own.rotation.transpose() * (other.velocity - own.velocity);
                    let sigma_dot = choose(
                        apart,
                        || -own.angular_velocity.cross(&sigma) + (identity3() - sigma * sigma.transpose()) * w / r,
                        zeros3,
                    );
                    rate.store(bus, sigma_dot);
                }
            },
        )
    }

    fn in_lanes(&self) -> Option<&dyn EdgeSensor<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn EdgeSensor<Dual4>> {
        Some(self)
    }
}
