//! What every range estimator of an edge i←j shares: how it chooses r̂(0), and what it writes
//! for the laws, ζ̂ (`relative_position`, the receiver's body frame) and r̂ (`range_estimate`),
//! recorded for the summary, the CSV files and the 3D view; and the neighbour's velocity
//! predicted to the present from its message.

use cohort::lane::{Real, norm};
use nalgebra::{Matrix3x2, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::signals;

/// How r̂(0) is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum InitialRange {
    /// |d_ij|, the desired range of the formation.
    #[default]
    Desired,
    /// A given value, m.
    Value(f64),
}

impl InitialRange {
    /// Checks a given value (field `field`): it must be positive.
    pub fn validate(&self, field: &str) -> Result<(), BuildError> {
        match *self {
            InitialRange::Value(r) => ensure_positive(field, r).map(|_| ()),
            InitialRange::Desired => Ok(()),
        }
    }

    /// r̂(0) on an edge whose formation offset is d_ij.
    pub fn at<R: Real>(&self, offset: &Vector3<R>) -> R {
        match *self {
            InitialRange::Desired => norm(offset),
            InitialRange::Value(r) => R::splat(r),
        }
    }
}

/// The handles of ζ̂ and r̂ on the edge bus.
pub struct RangeOutputs {
    relative_position: Signal<Vector3<f64>, EdgeBus>,
    range_estimate: Signal<f64, EdgeBus>,
}

impl RangeOutputs {
    /// Declares and records `range_estimate` and `relative_position`.
    pub fn declare(ctx: &mut BuildContext<'_>) -> Result<Self, BuildError> {
        let range_estimate = ctx.write_edge(signals::RANGE_ESTIMATE)?;
        ctx.record(Bus::Edge, signals::RANGE_ESTIMATE, &["range_estimate"], Role::Range)?;
        let relative_position = ctx.write_edge(signals::RELATIVE_POSITION)?;
        ctx.record(
            Bus::Edge,
            signals::RELATIVE_POSITION,
            &["zeta_hat_x", "zeta_hat_y", "zeta_hat_z"],
            Role::RelativePosition,
        )?;
        Ok(RangeOutputs { relative_position, range_estimate })
    }

    /// Writes ζ̂ (body frame) and r̂.
    #[inline]
    pub fn write<R: Real>(&self, bus: &mut EdgeBus<R>, relative_position: Vector3<R>, range: R) {
        self.relative_position.store(bus, relative_position);
        self.range_estimate.store(bus, range);
    }
}

/// An orthonormal basis [t₁ t₂] of the plane normal to the unit vector g (where a bearing's
/// error lives), continuous in g except where |g_x| crosses 0.9.
pub fn tangent_plane(g: &Vector3<f64>) -> Matrix3x2<f64> {
    let helper = if g.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = g.cross(&helper).normalize();
    let t2 = g.cross(&t1);
    Matrix3x2::from_columns(&[t1, t2])
}

/// The neighbour's inertial velocity ξ̇_j from its message, predicted to the present from the
/// message's age a = t − t_sent ([`MessageView::sent_at`]) with the acceleration it carries:
/// ξ̇_j(t) ≈ v_j + a v̇_j (on an ideal link a = 0).
pub struct NeighborVelocity {
    velocity: Signal<Vector3<f64>, MessageBus>,
    acceleration: Option<Signal<Vector3<f64>, MessageBus>>,
}

impl NeighborVelocity {
    /// Subscribes to `velocity`, and to `acceleration` if `predict` (the spec's
    /// `predict_messages`).
    pub fn subscribe(ctx: &mut BuildContext<'_>, predict: bool) -> Result<Self, BuildError> {
        let velocity = ctx.subscribe(signals::VELOCITY)?;
        let acceleration = if predict { Some(ctx.subscribe(signals::ACCELERATION)?) } else { None };
        Ok(NeighborVelocity { velocity, acceleration })
    }

    /// ξ̇_j at t, inertial frame, m/s.
    #[inline]
    pub fn at(&self, t: f64, neighbor: &MessageView<'_>) -> Vector3<f64> {
        let v = neighbor.get(self.velocity);
        match (self.acceleration, neighbor.sent_at()) {
            (Some(a), Some(sent)) => v + neighbor.get(a) * (t - sent).max(0.0),
            _ => v,
        }
    }
}
