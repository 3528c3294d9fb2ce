//! Consensus of unicycles' hand points: the single-integrator law of Lemma 1 of the paper
//! (its Reference 1, Thm. 3.11: consensus tracking), with formation offsets, realised through the
//! feedback linearisation (U3) of [`crate::hand_point`].
//!
//! With the hand point a single integrator, ṗ_i = u_i by (U2)–(U3), the law is (9) of the paper
//! written for the offsets d_ij = p_i* − p_j* of the formation:
//!
//! ```text
//! u_i = (1/Ξ_i) Σ_j a_ij [ ṗ_j − α (p_i − p_j − d_ij) ]
//!     = (1/Ξ_i) Σ_j a_ij [ ṗ_j + α (R(θ_i) ζ_ij + d_ij) ]                     (H1)
//! (v_i, ω_i) = M(θ_i)⁻¹ u_i                                                   (U3)
//! ```
//!
//! in the horizontal plane (the z components are dropped), where ζ_ij = R(θ_i)ᵀ (p_j − p_i) is
//! the relative position of j in i's body frame (the `relative_position` an edge sensor writes,
//! exact with the paper's `RelativePosition`), d_ij is the engine's `formation_offset`, and ṗ_j
//! is j's velocity: the message `velocity` of the paper's vehicles and references, or
//! `kinematic_velocity` of other unicycles (the spec says which, per agent).
//!
//! The closed loop: with δ_i = p_i − (1/Ξ_i) Σ_j a_ij (p_j + d_ij), the error to the slot the
//! neighbours define (the formation error the engine reports), (H1) gives
//! δ̇_i = ṗ_i − (1/Ξ_i) Σ_j a_ij ṗ_j = −α δ_i on a fixed graph, so
//!
//! ```text
//! |δ_i(t)| = e^{−α t} |δ_i(0)|                                                 (H2)
//! ```
//!
//! whatever the neighbours do, as long as their velocities are exact: on a graph with a
//! directed cycle, some edges deliver a unicycle's `kinematic_velocity` (input-derived) one step
//! late (see ARCHITECTURE.md), and (H2) holds only approximately. An agent with no neighbour
//! stops (u_i = 0).

use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use cohort::build::FORMATION_OFFSET;
use cohort::prelude::*;
use cohort_plugins::signals::{RELATIVE_POSITION, ROTATION, VELOCITY};

use crate::hand_point::inputs_for;
use crate::signals::{KINEMATIC_VELOCITY, UNICYCLE_INPUT};
use crate::unicycle::HandOffset;

/// Which message carries the velocities ṗ_j of the agents a unicycle receives from (its
/// reference, if it has one, always sends `velocity`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum NeighborVelocity {
    /// `velocity`: the neighbours are the paper's vehicles (or anything else that publishes its
    /// velocity from its state).
    #[default]
    Velocity,
    /// `kinematic_velocity`: the neighbours are unicycles.
    KinematicVelocity,
}

impl NeighborVelocity {
    /// The message's name.
    pub fn signal(self) -> &'static str {
        match self {
            NeighborVelocity::Velocity => VELOCITY,
            NeighborVelocity::KinematicVelocity => KINEMATIC_VELOCITY,
        }
    }
}

/// Formation consensus of a unicycle's hand point, u_i = (1/Ξ_i) Σ_j a_ij [ṗ_j − α (p_i − p_j − d_ij)]
/// (Lemma 1 of the paper, with offsets, in the horizontal plane), realised by the feedback
/// linearisation (v_i, ω_i) = M(θ_i)⁻¹ u_i. Needs a `Unicycle` plant, the `Attitude` sensor and
/// a `relative_position` on every edge; writes `unicycle_input`.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HandPointConsensusSpec {
    /// α > 0, the rate at which the error to the neighbours' slot decays, 1/s.
    pub alpha: f64,
    /// Which message carries the velocities ṗ_j of the agents the unicycle receives from (all of
    /// them must publish it), m/s.
    #[serde(default)]
    pub neighbor_velocity: NeighborVelocity,
}

/// The built law.
pub struct HandPointConsensus {
    alpha: f64,
    hand_offset: f64,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    relative_position: Signal<Vector3<f64>, EdgeBus>,
    offset: Signal<Vector3<f64>, EdgeBus>,
    agent_velocity: Signal<Vector3<f64>, MessageBus>,
    reference_velocity: Signal<Vector3<f64>, MessageBus>,
    input: Signal<[f64; 2], AgentBus>,
}

#[cohort::plugin("HandPointConsensus", contract = HAND_POINT_CONSENSUS_SIGNALS)]
impl ProtocolSpec for HandPointConsensusSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        ensure_positive("alpha", self.alpha)?;
        let HandOffset(hand_offset) = ctx.capability::<HandOffset>()?;
        Ok(Box::new(HandPointConsensus {
            alpha: self.alpha,
            hand_offset,
            rotation: ctx.read(ROTATION)?,
            relative_position: ctx.read_edge(RELATIVE_POSITION)?,
            offset: ctx.read_edge(FORMATION_OFFSET)?,
            agent_velocity: ctx.subscribe_from(self.neighbor_velocity.signal(), Senders::Agents)?,
            reference_velocity: ctx.subscribe_from(VELOCITY, Senders::References)?,
            input: ctx.write(UNICYCLE_INPUT)?,
        }))
    }
}

/// What the law reads and writes. The agents' velocity has the name `neighbor_velocity` chooses,
/// so the contract lists both names, each with its condition.
const HAND_POINT_CONSENSUS_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<Matrix3<f64>>(Bus::Agent, ROTATION, "R(θ_i), body to inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, RELATIVE_POSITION, "m, body frame"),
    SignalUse::read::<Vector3<f64>>(Bus::Edge, FORMATION_OFFSET, "m, inertial (the engine writes it)"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, VELOCITY, "m/s, inertial")
        .from(Senders::Agents)
        .when("with `neighbor_velocity: Velocity`"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, KINEMATIC_VELOCITY, "m/s, inertial")
        .from(Senders::Agents)
        .when("with `neighbor_velocity: KinematicVelocity`"),
    SignalUse::read::<Vector3<f64>>(Bus::Message, VELOCITY, "m/s, inertial").from(Senders::References),
    SignalUse::write::<[f64; 2]>(Bus::Agent, UNICYCLE_INPUT, "m/s (v), rad/s (ω)"),
];

/// One neighbour's term of (H1), a_ij [ṗ_j + α (R ζ_ij + d_ij)], in the horizontal plane:
/// `to_neighbor` is R ζ_ij = p_j − p_i (inertial), m; `velocity` is ṗ_j, m/s; `offset` is d_ij, m.
#[inline]
pub fn neighbor_term(
    weight: f64,
    alpha: f64,
    velocity: &Vector3<f64>,
    to_neighbor: &Vector3<f64>,
    offset: &Vector3<f64>,
) -> Vector2<f64> {
    weight * (velocity + alpha * (to_neighbor + offset)).xy()
}

impl Protocol for HandPointConsensus {
    fn state_dim(&self) -> usize {
        0
    }

    fn init(&self, _t: f64, _agent_bus: &AgentBus, _z: &mut [f64]) {}

    fn evaluate(&self, io: &mut ProtocolIo<'_>, _z: &[f64], _dz: &mut [f64]) {
        let r = self.rotation.get(io.agent_bus);
        let mut sum = Vector2::zeros();
        let mut total = 0.0;
        for n in io.neighbors.iter() {
            let velocity = n.message.get(if n.is_reference { self.reference_velocity } else { self.agent_velocity });
            let to_neighbor = r * self.relative_position.get(n.edge_bus);
            sum += neighbor_term(n.weight, self.alpha, &velocity, &to_neighbor, &self.offset.get(n.edge_bus));
            total += n.weight;
        }
        let u = if total > 0.0 { sum / total } else { Vector2::zeros() };
        let heading = Vector2::new(r[(0, 0)], r[(1, 0)]);
        self.input.set(io.agent_bus, inputs_for(&heading, self.hand_offset, &u));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unicycle::UnicycleSpec;
    use cohort::build::Part;
    use cohort::harness::Harness;

    #[test]
    fn a_neighbour_in_its_slot_contributes_its_velocity_only() {
        // p_j − p_i = −d_ij: i is where the formation wants it relative to j
        let d = Vector3::new(2.0, -1.0, -10.0);
        let w = Vector3::new(0.3, -0.7, 0.2);
        assert_eq!(neighbor_term(2.0, 5.0, &w, &(-d), &d), Vector2::new(0.6, -1.4));
        // 1 m short of the slot along x: α m/s more towards it
        let term = neighbor_term(1.0, 0.5, &w, &(-d + Vector3::x()), &d);
        assert!((term - Vector2::new(0.3 + 0.5, -0.7)).norm() < 1e-15);
    }

    fn unicycle(h: &mut Harness) -> Box<dyn Plant> {
        UnicycleSpec { hand_offset: 0.4, altitude: 0.0 }
            .build(&mut h.context("ugv", Part::Plant, None))
            .expect("the unicycle builds")
    }

    #[test]
    fn it_reads_the_edges_and_the_chosen_velocity_and_writes_the_inputs() {
        let mut h = Harness::new([0.0; 3]);
        let plant = unicycle(&mut h);
        let spec = HandPointConsensusSpec { alpha: 1.0, neighbor_velocity: NeighborVelocity::KinematicVelocity };
        spec.build(&mut h.context("ugv", Part::Protocol, Some(&*plant))).expect("the law builds");
        let ports: Vec<(Bus, &str, Access, Senders)> = h
            .ports()
            .iter()
            .filter(|p| p.part == Part::Protocol)
            .map(|p| (p.bus, p.name.as_str(), p.access, p.from))
            .collect();
        assert_eq!(
            ports,
            [
                (Bus::Agent, ROTATION, Access::Read, Senders::All),
                (Bus::Edge, RELATIVE_POSITION, Access::Read, Senders::All),
                (Bus::Edge, FORMATION_OFFSET, Access::Read, Senders::All),
                (Bus::Message, KINEMATIC_VELOCITY, Access::Read, Senders::Agents),
                (Bus::Message, VELOCITY, Access::Read, Senders::References),
                (Bus::Agent, UNICYCLE_INPUT, Access::Write, Senders::All),
            ]
        );
    }

    /// (H1)–(U3) evaluated on hand-made neighbours: an agent 1 m short of its slot along x and
    /// a reference in its slot, weights 1 and 3, give u = (1/4)[ṗ_j + α e_x + 3 ṗ_r].
    #[test]
    fn it_steers_the_hand_point_at_the_weighted_mean_of_its_neighbours_terms() {
        let mut h = Harness::new([0.0; 3]);
        let plant = unicycle(&mut h);
        let spec = HandPointConsensusSpec { alpha: 0.5, neighbor_velocity: NeighborVelocity::KinematicVelocity };
        let law = spec.build(&mut h.context("ugv", Part::Protocol, Some(&*plant))).expect("the law builds");
        let theta = 0.3f64;
        let r = Matrix3::new(theta.cos(), -theta.sin(), 0.0, theta.sin(), theta.cos(), 0.0, 0.0, 0.0, 1.0);
        let edge = |to_neighbor: Vector3<f64>, d: Vector3<f64>| {
            let mut bus = h.bus::<EdgeBus>();
            h.signal::<_, EdgeBus>(RELATIVE_POSITION).expect("read").set(&mut bus, r.transpose() * to_neighbor);
            h.signal::<_, EdgeBus>(FORMATION_OFFSET).expect("read").set(&mut bus, d);
            bus
        };
        let message = |name: &str, v: Vector3<f64>| {
            let mut m = h.bus::<MessageBus>();
            h.signal::<_, MessageBus>(name).expect("declared").set(&mut m, v);
            m
        };
        let (w_j, w_r) = (Vector3::new(0.3, -0.7, 0.0), Vector3::new(1.0, 0.2, 0.0));
        let (d_j, d_r) = (Vector3::new(2.0, -1.0, 0.0), Vector3::new(-1.0, 0.5, 0.0));
        let mut set = h.neighbors();
        set.add(1.0, false, &edge(-d_j + Vector3::<f64>::x(), d_j), &message(KINEMATIC_VELOCITY, w_j));
        set.add(3.0, true, &edge(-d_r, d_r), &message(VELOCITY, w_r));

        let mut agent_bus = h.bus::<AgentBus>();
        h.signal::<_, AgentBus>(ROTATION).expect("read").set(&mut agent_bus, r);
        let mut own = h.bus::<MessageBus>();
        let mut io = ProtocolIo { t: 0.0, agent_bus: &mut agent_bus, neighbors: set.view(), message: &mut own };
        law.evaluate(&mut io, &[], &mut []);

        let u: Vector2<f64> = ((w_j + 0.5 * Vector3::<f64>::x() + 3.0 * w_r) / 4.0).xy();
        let expected = inputs_for(&Vector2::new(theta.cos(), theta.sin()), 0.4, &u);
        let written: [f64; 2] = h.signal::<_, AgentBus>(UNICYCLE_INPUT).expect("written").get(&agent_bus);
        assert!((written[0] - expected[0]).abs() < 1e-14 && (written[1] - expected[1]).abs() < 1e-14);
    }

    #[test]
    fn it_rejects_a_non_positive_gain_and_a_plant_that_is_not_a_unicycle() {
        let mut h = Harness::new([0.0; 3]);
        let plant = unicycle(&mut h);
        let bad = HandPointConsensusSpec { alpha: -1.0, neighbor_velocity: NeighborVelocity::Velocity };
        let err = bad.build(&mut h.context("ugv", Part::Protocol, Some(&*plant))).err().expect("α < 0 is rejected");
        assert!(err.to_string().contains("`alpha`"), "{err}");

        let good = HandPointConsensusSpec { alpha: 1.0, neighbor_velocity: NeighborVelocity::Velocity };
        let err = good.build(&mut h.context("ugv", Part::Protocol, None)).err().expect("no plant is rejected");
        assert!(err.to_string().contains("plant"), "{err}");
    }
}
