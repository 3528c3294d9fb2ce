//! A built reference under test: what it publishes, read back through the harness's layout.

use nalgebra::Vector3;

use cohort::harness::Harness;
use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER};
use crate::signals;

/// A built reference with its message buffer.
pub(crate) struct Probe {
    reference: Box<dyn Reference>,
    derivatives: Signal<[f64; 3 * (MAX_ORDER + 1)], MessageBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    jerk: Signal<Vector3<f64>, MessageBus>,
    message: Box<MessageBus>,
}

impl Probe {
    /// Builds `spec` as a reference named `r`.
    pub(crate) fn new(spec: &dyn ReferenceSpec) -> Result<Probe, BuildError> {
        let mut h = Harness::new([0.0, 0.0, -9.81]);
        let reference = spec.build(&mut h.context("r", Part::Reference, None))?;
        Ok(Probe {
            reference,
            derivatives: h.signal(signals::POSITION_DERIVATIVES).unwrap(),
            velocity: h.signal(signals::VELOCITY).unwrap(),
            acceleration: h.signal(signals::ACCELERATION).unwrap(),
            jerk: h.signal(signals::JERK).unwrap(),
            message: h.bus::<MessageBus>(),
        })
    }

    /// ξ_r^(0..=MAX_ORDER) at t, checking that the body and the signals published by name
    /// (velocity, acceleration, jerk) agree with `position_derivatives`.
    pub(crate) fn at(&mut self, t: f64) -> Derivatives {
        let message = &mut *self.message;
        let body = self.reference.evaluate(t, message);
        let flat = self.derivatives.get(message);
        let d: Derivatives = std::array::from_fn(|k| Vector3::new(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]));
        assert_eq!(body.position, d[0]);
        assert_eq!(body.velocity, d[1]);
        assert_eq!(self.velocity.get(message), d[1]);
        assert_eq!(self.acceleration.get(message), d[2]);
        assert_eq!(self.jerk.get(message), d[3]);
        d
    }
}

/// The field and message of the error that building `spec` must give.
pub(crate) fn rejection(spec: &dyn ReferenceSpec) -> (String, String) {
    match Probe::new(spec) {
        Err(BuildError::Field { field, message }) => (field, message),
        Err(e) => panic!("expected a field error, got {e}"),
        Ok(_) => panic!("the spec should have been rejected"),
    }
}
