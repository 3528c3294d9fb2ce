//! The attitude sensor: η_i and R(η_i), as an attitude and heading reference system gives them,
//! with the sines and cosines of η_i that the laws need for R(η_i) and T(η_i) of (3)–(4), so
//! that no law computes them again.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real};
use cohort::prelude::*;

use crate::signals;
use crate::vehicle::euler::{EulerTrig, TrigOf};

/// Measures the agent's Euler angles and rotation matrix (noise-free), and writes the sines and
/// cosines of the angles.
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AttitudeSpec {}

/// The built sensor.
pub struct Attitude {
    euler: Signal<Vector3<f64>, AgentBus>,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    trig: Signal<EulerTrig, AgentBus>,
    /// The vehicle's own trigonometry of its true attitude, when its plant keeps it: a
    /// noise-free sensor measures exactly those angles, so it copies them.
    vehicle: Option<Signal<TrigOf, AgentBus>>,
}

#[cohort::plugin("Attitude", contract = ATTITUDE_SIGNALS)]
impl SensorSpec for AttitudeSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        let vehicle = if ctx.is_written(Bus::Agent, signals::VEHICLE_ATTITUDE) {
            Some(ctx.read(signals::VEHICLE_ATTITUDE)?)
        } else {
            None
        };
        Ok(Box::new(Attitude {
            euler: ctx.write(signals::ATTITUDE_EULER)?,
            rotation: ctx.write(signals::ROTATION)?,
            trig: ctx.write(signals::ATTITUDE_TRIG)?,
            vehicle,
        }))
    }
}

/// What an `Attitude` sensor reads and writes.
const ATTITUDE_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<TrigOf>(Bus::Agent, signals::VEHICLE_ATTITUDE, "rad, and sines and cosines")
        .when("if the plant writes it, as a `SpatialVehicle` does"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ATTITUDE_EULER, "rad (roll, pitch, yaw)"),
    SignalUse::write::<nalgebra::Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η), body to inertial"),
    SignalUse::write::<EulerTrig>(Bus::Agent, signals::ATTITUDE_TRIG, "sin, cos of φ, θ, ψ"),
];

impl<R: Real> Sensor<R> for Attitude {
    fn measure(&self, _t: f64, body: &BodyState<R>, bus: &mut AgentBus<R>) {
        R::wide(
            #[inline(always)]
            || {
                let trig = match self.vehicle {
                    Some(kept) => kept.load(bus).trig_of(&body.euler),
                    None => EulerTrig::new(&body.euler),
                };
                self.euler.store(bus, body.euler);
                self.rotation.store(bus, body.rotation);
                self.trig.store(bus, trig);
            },
        )
    }

    fn in_lanes(&self) -> Option<&dyn Sensor<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Sensor<Dual4>> {
        Some(self)
    }
}
