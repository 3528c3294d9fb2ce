//! A reference at rest: a fixed position and attitude.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::{Derivatives, MAX_ORDER, ReferenceSignals};

/// A reference at rest: a fixed position and attitude.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConstantSpec {
    /// The position, m.
    pub position: [f64; 3],
    /// Roll, pitch, yaw, rad.
    #[serde(default)]
    pub euler: [f64; 3],
}

/// The built reference.
pub struct Constant {
    position: Vector3<f64>,
    signals: ReferenceSignals,
}

#[cohort::plugin("Constant", contract = super::REFERENCE_SIGNALS)]
impl ReferenceSpec for ConstantSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        ensure_all_finite("position", &self.position)?;
        ensure_all_finite("euler", &self.euler)?;
        Ok(Box::new(Constant {
            position: Vector3::from(self.position),
            signals: ReferenceSignals::declare(ctx, self.euler)?,
        }))
    }
}

impl Reference for Constant {
    fn evaluate(&self, _t: f64, message: &mut MessageBus) -> BodyState {
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        d[0] = self.position;
        self.signals.publish(message, &d)
    }
}
