//! A second-order formation law for the point mass, feeding forward the neighbours'
//! accelerations and the formation's offset derivatives (so that it keeps no steady error under a
//! moving formation, `Rotating` or `Breathing`).
//!
//! With e_ij = p_i − p_j − d_ij and its rate ė_ij = v_i − v_j − ḋ_ij on each edge i←j:
//!
//! ```text
//! a_i = (1/Σ_j a_ij) Σ_j a_ij [ ξ̈_j + d̈_ij − k_v ė_ij − k_p e_ij ],   F_i = m (a_i + c v_i)     (F1)
//! ```
//!
//! With one neighbour, ë_ij = −k_v ė_ij − k_p e_ij whatever the neighbour does; with k_v² = 4 k_p
//! (critically damped, λ = k_v / 2), from rest in a constant formation,
//!
//! ```text
//! e(t) = (e(0) + (ė(0) + λ e(0)) t) e^{−λ t}                                                  (F2)
//! ```
//!
//! Where the law reads what: p_j − p_i from the `RelativePosition` edge sensor (the point mass's
//! body frame is inertial); d_ij, ḋ_ij, d̈_ij from `formation_offset_derivatives`, which the
//! engine writes on every edge (`dim` numbers per order: d at 0..3, ḋ at 3..6, d̈ at 6..9); v_i from
//! the plant's `own_velocity` (`Plant::measure_state`); v_j and ξ̈_j from the neighbours'
//! `velocity` and `acceleration` messages.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::build::FORMATION_OFFSET_DERIVATIVES;
use cohort::formation::MAX_OFFSET_ORDER;
use cohort::prelude::*;
use cohort_plugins::signals::{ACCELERATION, RELATIVE_POSITION, VELOCITY};

use crate::point_mass::PointMassModel;
use crate::signals::{OWN_VELOCITY, POINT_MASS_FORCE};

/// The second-order formation law (F1) for a `PointMass`: the force that makes each edge's error
/// e_ij = p_i − p_j − d_ij obey ë = −k_v ė − k_p e, averaged over the neighbours with their
/// weights, feeding forward their accelerations and the offsets' derivatives.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointMassFormationSpec {
    /// k_p > 0, the position gain, 1/s².
    pub k_p: f64,
    /// k_v > 0, the velocity gain, 1/s.
    pub k_v: f64,
}

/// The built law.
pub struct PointMassFormation {
    k_p: f64,
    k_v: f64,
    mass: f64,
    drag: f64,
    own_velocity: Signal<Vector3<f64>, AgentBus>,
    relative_position: Signal<Vector3<f64>, EdgeBus>,
    offsets: SliceSignal<EdgeBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    force: Signal<Vector3<f64>, AgentBus>,
}

#[cohort::plugin("PointMassFormation", contract = POINT_MASS_FORMATION_SIGNALS)]
impl ProtocolSpec for PointMassFormationSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        ensure_positive("k_p", self.k_p)?;
        ensure_positive("k_v", self.k_v)?;
        let plant = ctx.capability::<PointMassModel>()?;
        Ok(Box::new(PointMassFormation {
            k_p: self.k_p,
            k_v: self.k_v,
            mass: plant.mass,
            drag: plant.drag,
            own_velocity: ctx.read(OWN_VELOCITY)?,
            relative_position: ctx.read_edge(RELATIVE_POSITION)?,
            offsets: ctx.slice::<EdgeBus>(FORMATION_OFFSET_DERIVATIVES, 3 * (MAX_OFFSET_ORDER + 1), Access::Read)?,
            velocity: ctx.subscribe(VELOCITY)?,
            acceleration: ctx.subscribe(ACCELERATION)?,
            force: ctx.write(POINT_MASS_FORCE)?,
        }))
    }
}

/// What the law reads and writes.
const POINT_MASS_FORMATION_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Vector3<f64>>(Bus::Agent, OWN_VELOCITY, "m/s, inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, RELATIVE_POSITION, "m (the body frame is inertial)"),
    SignalUse::read_slice(Bus::Edge, FORMATION_OFFSET_DERIVATIVES, "3 × 7", "m, m/s, m/s², … (the engine writes it)"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, VELOCITY, "m/s, inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, ACCELERATION, "m/s², inertial"),
    SignalUse::write::<Vector3<f64>>(Bus::Agent, POINT_MASS_FORCE, "N, inertial"),
];

/// One neighbour's term of (F1): ξ̈_j + d̈_ij − k_v ė_ij − k_p e_ij, from the relative position
/// p_j − p_i, the velocities and the offset derivatives (d, ḋ, d̈).
pub fn neighbor_term(
    k_p: f64,
    k_v: f64,
    to_neighbor: &Vector3<f64>,
    own_velocity: &Vector3<f64>,
    neighbor: (&Vector3<f64>, &Vector3<f64>),
    offset: [Vector3<f64>; 3],
) -> Vector3<f64> {
    let (v_j, a_j) = neighbor;
    let [d, d_dot, d_ddot] = offset;
    let e = -to_neighbor - d;
    let e_dot = own_velocity - v_j - d_dot;
    a_j + d_ddot - k_v * e_dot - k_p * e
}

impl Protocol for PointMassFormation {
    fn state_dim(&self) -> usize {
        0
    }

    fn init(&self, _t: f64, _agent_bus: &AgentBus, _z: &mut [f64]) {}

    /// (F1).
    fn evaluate(&self, io: &mut ProtocolIo<'_>, _z: &[f64], _dz: &mut [f64]) {
        let v_i = self.own_velocity.get(io.agent_bus);
        let mut sum = Vector3::zeros();
        let mut total = 0.0;
        for n in io.neighbors.iter() {
            let d = self.offsets.get(n.edge_bus);
            let offset = [0, 1, 2].map(|k| Vector3::new(d[3 * k], d[3 * k + 1], d[3 * k + 2]));
            let neighbor = (&n.message.get(self.velocity), &n.message.get(self.acceleration));
            let to_neighbor = self.relative_position.get(n.edge_bus);
            sum += n.weight * neighbor_term(self.k_p, self.k_v, &to_neighbor, &v_i, neighbor, offset);
            total += n.weight;
        }
        let a = if total > 0.0 { sum / total } else { Vector3::zeros() };
        self.force.set(io.agent_bus, self.mass * (a + self.drag * v_i));
    }
}
