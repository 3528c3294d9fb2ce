//! The observer-based generalized Slotine–Li formation law of Section 4.3: (44) for the
//! position chain ξ_i and (45) for the independently controlled angle χ_i (φ in Case 1, θ in
//! Case 2, ψ in Case 3).
//!
//! Position, (44) with the errata's reading (z_1i is an integrated state):
//!
//! ```text
//! ż_1i = (1/Ξ_i) Σ_j a_ij [ ξ̈_j − (α_1 + 1)(ξ̇_i − ξ̇_j) + α_1 (R(η_i) ζ̂_ij + d_ij) ]
//! s_1i = ξ̇_i − z_1i,        ν_i = ż_1i − k_1i s_1i
//! ```
//!
//! where ζ̂_ij is the observer's estimate (20) (or the exact relative position, for a leader's
//! reference), so that R(η_i) ζ̂_ij + d_ij ≈ −(ξ_i − ξ_j − d_ij), and ν_i is the virtual input
//! of (25), the desired acceleration. For a time-varying formation (the paper's closing remark)
//! the offsets' derivatives enter as they do for the integrator chains of (40): ξ̈_j becomes
//! ξ̈_j + d̈_ij and ξ̇_i − ξ̇_j becomes ξ̇_i − ξ̇_j − ḋ_ij (both terms vanish for constant offsets).
//! Independent angle, (45):
//!
//! ```text
//! ż_2i = (1/Ξ_i) Σ_j a_ij [ χ̈_j − (α_2 + 1)(χ̇_i − χ̇_j) − α_2 (χ_i − χ_j) ]
//! s_2i = χ̇_i − z_2i,        τ̃_χi = ż_2i − k_2i s_2i
//! ```
//!
//! with angle differences wrapped to (−π, π]. On the sliding manifolds these are the
//! first-order consensus (43) of q = ẋ + α x, which switching directed graphs with a spanning
//! tree do not upset (Theorem 1). z_1i(0) = ξ̇_i(0) and z_2i(0) = χ̇_i(0) (s(0) = 0; both zero
//! for a vehicle at rest). An agent with no neighbour at some time holds its references
//! (ż = 0) and damps its velocity (ν = −k_1 s_1).
//!
//! When the inner loop asks for it (exact derivative of the desired attitude), the law also
//! gives ν̇_i = A − B ξ̈_i, affine in the agent's own acceleration (which the inner loop knows),
//! from differentiating (44):
//!
//! ```text
//! A = (1/Ξ_i) Σ_j a_ij [ξ⃛_j + d⃛_ij + (α_1 + 1)(ξ̈_j + d̈_ij) + α_1 (d/dt(R(η_i) ζ̂_ij) + ḋ_ij)] + k_1 ż_1i
//! B = α_1 + 1 + k_1
//! ```
//!
//! `feedforward: Commanded` adds to ν_i what the agent neighbours have been commanded but do not
//! yet realise, (1/Ξ_i) Σ_j a_ij (ν_j − ξ̈_j), with ν_j published by j (a reference has no such
//! gap). Once j's attitude tracks its demand (the paper's setting) the term vanishes and the law
//! is (44). While j lags, it matters for long chains. With ξ̈_j alone, for vehicles whose inner
//! loop realises L(s) ν and C(s) = (α_1 + 1 + k_1) s + α_1 + k_1 (α_1 + 1) + α_1 k_1 / s, a
//! follower's position answers its neighbour's as
//!
//! ```text
//! X_i / X_j = T(s) = L (s² + C) / (s² + L C),
//! ```
//!
//! and |T(jω)| > 1 on a band of frequencies for any lag in L: each hop amplifies a pulse (the
//! chain is *string unstable*), which over the hundred hops of a large grid turns centimetres
//! at the leader into a flip. With the gap fed forward, ν_i − ν_j depends on the disagreement
//! alone, so for vehicles with the same L the disagreement e = ξ_i − ξ_j − d_ij obeys
//! s² e = −L C e whatever j does: T = 1, and a pulse travels down the chain without growing.
//! `docs/performance.md` (target 6) shows both on `specs/swarm_10k.ron`.
//!
//! Remark 4's variants of the position loop (the angle loop (45) stays linear): `consensus`
//! replaces the first-order law inside ż_1i by ψ of the local disagreement of q = ξ̇ + α_1 ξ
//! (see [`ConsensusLaw`]),
//!
//! ```text
//! ε_i  = (1/Ξ_i) Σ_j a_ij [ (ξ̇_i − ξ̇_j − ḋ_ij) − α_1 (R(η_i) ζ̂_ij + d_ij) ]
//! ż_1i = (1/Ξ_i) Σ_j a_ij [ ξ̈_j + d̈_ij − α_1 (ξ̇_i − ξ̇_j − ḋ_ij) ] − ψ(ε_i)
//! ```
//!
//! (ψ(ε) = ε is (44)), and `sliding: Sign` makes ν_i = ż_1i − k_1 sign(s_1i) (see
//! [`SlidingLaw`]). Neither is differentiable everywhere, so neither goes with the exact
//! derivative of ν.
//!
//! Heterogeneous networks: (45) takes χ_j, the neighbour's angle of the same index as χ_i. A
//! quadrotor controls its yaw; an AUV's yaw is resolved from its course by (28) and winds
//! without bound as it turns. The differences are wrapped, so the consensus lives on the circle,
//! but a quadrotor hearing an AUV still follows a yaw nobody regulates (turn by turn: its yaw
//! reaches −30 rad). `angle_neighbors: SameAngle` (see [`AngleNeighbors`]) takes into (45) only
//! the references and the neighbours that control the same angle, as each publishes
//! (`independent_angle`), with Ξ_i over those; with none, ż_2i = 0.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::angle::wrap;
use cohort::build::FORMATION_OFFSET_DERIVATIVES;
use cohort::formation::MAX_OFFSET_ORDER;
use cohort::lane::{Dual4, F64x4, Real, zeros3};
use cohort::parameter::Parameter;
use cohort::prelude::*;
use cohort::protocol::AngleConsensus;

use super::consensus_law::ConsensusLaw;
use super::sliding_law::SlidingLaw;
use crate::signals;
use crate::vehicle::VehicleParams;
use crate::vehicle::euler::EulerTrig;

/// An Euler angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Angle {
    /// φ
    Roll,
    /// θ
    Pitch,
    /// ψ
    Yaw,
}

impl Angle {
    fn index(self) -> usize {
        match self {
            Angle::Roll => 0,
            Angle::Pitch => 1,
            Angle::Yaw => 2,
        }
    }
}

/// The observer-based generalized Slotine–Li formation law: (44) for the position, with the
/// observers' relative positions and the formation offsets, and (45) for the independently
/// controlled angle. Writes the virtual acceleration ν of (25) and τ̃ of the independent angle.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SlotineLiFormationSpec {
    /// α_1 > 0 of (44).
    pub alpha_1: Parameter,
    /// k_1 > 0 of (44).
    pub k_1: Parameter,
    /// α_2 > 0 of (45).
    pub alpha_2: Parameter,
    /// k_2 > 0 of (45).
    pub k_2: Parameter,
    /// The independently controlled angle; by default the one the `SpatialVehicle`'s thrust
    /// axis fixes (x: roll, y: pitch, z: yaw).
    #[serde(default)]
    pub angle: Option<Angle>,
    /// The first-order consensus law inside ż_1 of the position loop: the paper's `Linear`, or
    /// Remark 4's `FiniteTime` and `Bounded`.
    #[serde(default)]
    pub consensus: ConsensusLaw,
    /// The law of s_1 = ξ̇ − z_1: the paper's `Linear` (ν = ż_1 − k_1 s_1), or Remark 4's `Sign`
    /// (ν = ż_1 − k_1 sign(s_1), k_1 the switching gain).
    #[serde(default)]
    pub sliding: SlidingLaw,
    /// What of the neighbours' accelerations ν_i feeds forward: the paper's `Measured` ξ̈_j, or
    /// `Commanded`, which also adds the part of an agent neighbour's commanded ν_j it has not
    /// realised yet (ν_j − ξ̈_j), and keeps long chains of lagging vehicles string stable (see
    /// the module's documentation).
    #[serde(default)]
    pub feedforward: Feedforward,
    /// Which neighbours enter the angle consensus (45): `All` (the paper's), or `SameAngle`,
    /// only the references and the agents that control the same angle (every agent heard must
    /// then publish which angle it controls: give them all `SameAngle`).
    #[serde(default)]
    pub angle_neighbors: AngleNeighbors,
}

/// Which neighbours' angles χ_j enter (45).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum AngleNeighbors {
    /// Every neighbour, through its angle of the same index as χ_i, whether it controls that
    /// angle or resolves it from its thrust direction (the paper's (45)).
    #[default]
    All,
    /// The references and the agent neighbours whose independently controlled angle is χ_i's
    /// own: a quadrotor's yaw consensus then ignores an AUV's yaw, which follows its course.
    SameAngle,
}

/// What of an agent neighbour j's acceleration the position law (44) feeds forward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Feedforward {
    /// ξ̈_j, the acceleration j has (the paper's (44)).
    #[default]
    Measured,
    /// ξ̈_j in ż_1 as in (44), and ν_j − ξ̈_j added to ν_i: what j's law commands (its virtual
    /// input (25), which j publishes as `commanded_acceleration`) and its vehicle has not
    /// realised yet.
    Commanded,
}

/// The built law.
pub struct SlotineLiFormation {
    alpha_1: Parameter,
    k_1: Parameter,
    alpha_2: Parameter,
    k_2: Parameter,
    chi: usize,
    consensus: ConsensusLaw,
    sliding: SlidingLaw,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    euler: Signal<Vector3<f64>, AgentBus>,
    trig: Signal<EulerTrig, AgentBus>,
    angular_rate: Signal<Vector3<f64>, AgentBus>,
    relative_position: Signal<Vector3<f64>, EdgeBus>,
    offsets: SliceSignal<EdgeBus>,
    velocity: Signal<Vector3<f64>, MessageBus>,
    acceleration: Signal<Vector3<f64>, MessageBus>,
    /// With `feedforward: Commanded`: the neighbours' ν_j and this agent's own.
    commanded: Option<CommandedSignals>,
    /// With `angle_neighbors: SameAngle`: which angle each neighbour controls, and this agent's.
    same_angle: Option<AngleIndexSignals>,
    neighbor_euler: Signal<Vector3<f64>, MessageBus>,
    neighbor_euler_rate: Signal<Vector3<f64>, MessageBus>,
    neighbor_euler_acceleration: Signal<Vector3<f64>, MessageBus>,
    virtual_acceleration: Signal<Vector3<f64>, AgentBus>,
    angle_acceleration: Signal<f64, AgentBus>,
    rates: Option<Rates>,
}

/// What `feedforward: Commanded` reads and publishes.
struct CommandedSignals {
    /// ν_j in an agent neighbour's message.
    neighbor: Signal<Vector3<f64>, MessageBus>,
    /// ν_i in this agent's message.
    own: Signal<Vector3<f64>, MessageBus>,
}

/// What `angle_neighbors: SameAngle` reads and publishes: the index of the independently
/// controlled angle (0, 1, 2), as a number.
struct AngleIndexSignals {
    neighbor: Signal<f64, MessageBus>,
    own: Signal<f64, MessageBus>,
}

/// What the exact derivative of ν_i needs.
struct Rates {
    jerk: Signal<Vector3<f64>, MessageBus>,
    relative_position_rate: Signal<Vector3<f64>, EdgeBus>,
    out: Signal<[f64; 4], AgentBus>,
}

#[cohort::plugin("SlotineLiFormation", contract = SLOTINE_LI_FORMATION_SIGNALS)]
impl ProtocolSpec for SlotineLiFormationSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        for (name, v) in [("alpha_1", self.alpha_1), ("k_1", self.k_1), ("alpha_2", self.alpha_2), ("k_2", self.k_2)] {
            ensure_positive(name, v.value())?;
        }
        let chi = match self.angle {
            Some(a) => a.index(),
            None => ctx
                .capability::<VehicleParams>()
                .map_err(|_| {
                    BuildError::field(
                        "angle",
                        "must be given (Roll, Pitch or Yaw) when the plant provides no `VehicleParams` (a SpatialVehicle does)",
                    )
                })?
                .thrust_axis
                .index(),
        };
        self.consensus.validate("consensus")?;
        if let SlidingLaw::Sign(sign) = self.sliding {
            sign.validate("sliding")?;
        }
        let exact_rate = ctx.is_read(Bus::Agent, signals::VIRTUAL_ACCELERATION_RATE);
        if exact_rate && !(self.consensus.is_linear() && self.sliding.is_linear()) {
            let field = if self.consensus.is_linear() { "sliding" } else { "consensus" };
            return Err(BuildError::field(
                field,
                "a nonlinear law is not differentiable everywhere, so the inner loop's `desired_rate: Exact` cannot \
                 differentiate ν; use `desired_rate: DirtyDerivative(time_constant: …)` with it",
            ));
        }
        if exact_rate && self.feedforward == Feedforward::Commanded {
            return Err(BuildError::field(
                "feedforward",
                "`Commanded` adds the neighbours' ν_j − ξ̈_j, whose rate no neighbour publishes, so the inner loop's \
                 `desired_rate: Exact` cannot differentiate ν; use `desired_rate: DirtyDerivative(time_constant: …)` with it",
            ));
        }
        let commanded = match self.feedforward {
            Feedforward::Measured => None,
            Feedforward::Commanded => Some(CommandedSignals {
                neighbor: ctx.subscribe_from(signals::COMMANDED_ACCELERATION, Senders::Agents)?,
                own: ctx.publish(signals::COMMANDED_ACCELERATION)?,
            }),
        };
        let same_angle = match self.angle_neighbors {
            AngleNeighbors::All => None,
            AngleNeighbors::SameAngle => Some(AngleIndexSignals {
                neighbor: ctx.subscribe_from(signals::INDEPENDENT_ANGLE, Senders::Agents)?,
                own: ctx.publish(signals::INDEPENDENT_ANGLE)?,
            }),
        };
        let rates = if exact_rate {
            Some(Rates {
                jerk: ctx.subscribe(signals::JERK)?,
                relative_position_rate: ctx.read_edge(signals::RELATIVE_POSITION_RATE)?,
                out: ctx.write(signals::VIRTUAL_ACCELERATION_RATE)?,
            })
        } else {
            None
        };
        let virtual_acceleration = ctx.write(signals::VIRTUAL_ACCELERATION)?;
        ctx.record(Bus::Agent, signals::VIRTUAL_ACCELERATION, &["nu_x", "nu_y", "nu_z"], Role::Trace)?;
        Ok(Box::new(SlotineLiFormation {
            alpha_1: self.alpha_1,
            k_1: self.k_1,
            alpha_2: self.alpha_2,
            k_2: self.k_2,
            chi,
            consensus: self.consensus,
            sliding: self.sliding,
            rotation: ctx.read(signals::ROTATION)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            euler: ctx.read(signals::ATTITUDE_EULER)?,
            trig: ctx.read(signals::ATTITUDE_TRIG)?,
            angular_rate: ctx.read(signals::ANGULAR_RATE)?,
            relative_position: ctx.read_edge(signals::RELATIVE_POSITION)?,
            offsets: ctx.slice::<EdgeBus>(FORMATION_OFFSET_DERIVATIVES, 3 * (MAX_OFFSET_ORDER + 1), Access::Read)?,
            velocity: ctx.subscribe(signals::VELOCITY)?,
            acceleration: ctx.subscribe(signals::ACCELERATION)?,
            commanded,
            same_angle,
            neighbor_euler: ctx.subscribe(signals::EULER)?,
            neighbor_euler_rate: ctx.subscribe(signals::EULER_RATE)?,
            neighbor_euler_acceleration: ctx.subscribe(signals::EULER_ACCELERATION)?,
            virtual_acceleration,
            angle_acceleration: ctx.write(signals::INDEPENDENT_ANGLE_ACCELERATION)?,
            rates,
        }))
    }
}

/// What `SlotineLiFormation` reads and writes: the agent's measurements, each edge's relative
/// position and offsets, and the neighbours' velocities, accelerations and attitudes.
const SLOTINE_LI_FORMATION_SIGNALS: &[SignalUse] = &[
    SignalUse::read::<nalgebra::Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ATTITUDE_EULER, "rad"),
    SignalUse::read::<EulerTrig>(Bus::Agent, signals::ATTITUDE_TRIG, "sin, cos of φ, θ, ψ"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Agent, signals::ANGULAR_RATE, "rad/s, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION, "m, body frame"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Edge, signals::RELATIVE_POSITION_RATE, "m/s, body frame")
        .when("with `desired_rate: Exact` in the inner loop"),
    SignalUse::read_slice(Bus::Edge, FORMATION_OFFSET_DERIVATIVES, "3 × 7", "m, m/s, …, m/s⁶ (the engine writes it)"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::VELOCITY, "m/s, inertial"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::ACCELERATION, "m/s², inertial"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::COMMANDED_ACCELERATION, "m/s², inertial (ν_j)")
        .from(Senders::Agents)
        .when("with `feedforward: Commanded`"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Message, signals::COMMANDED_ACCELERATION, "m/s², inertial (ν_i)")
        .when("with `feedforward: Commanded`"),
    SignalUse::read::<f64>(Bus::Message, signals::INDEPENDENT_ANGLE, "0 roll, 1 pitch, 2 yaw")
        .from(Senders::Agents)
        .when("with `angle_neighbors: SameAngle`"),
    SignalUse::write::<f64>(Bus::Message, signals::INDEPENDENT_ANGLE, "0 roll, 1 pitch, 2 yaw (χ_i's index)")
        .when("with `angle_neighbors: SameAngle`"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::JERK, "m/s³, inertial")
        .when("with `desired_rate: Exact` in the inner loop"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER, "rad"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_RATE, "rad/s"),
    SignalUse::read::<nalgebra::Vector3<f64>>(Bus::Message, signals::EULER_ACCELERATION, "rad/s²"),
    SignalUse::write::<nalgebra::Vector3<f64>>(Bus::Agent, signals::VIRTUAL_ACCELERATION, "m/s², inertial (ν of (25))"),
    SignalUse::write::<f64>(Bus::Agent, signals::INDEPENDENT_ANGLE_ACCELERATION, "rad/s²"),
    SignalUse::write::<[f64; 4]>(Bus::Agent, signals::VIRTUAL_ACCELERATION_RATE, "(A, B) of ν̇ = A − B ξ̈")
        .when("with `desired_rate: Exact` in the inner loop"),
];

impl SlotineLiFormation {
    /// ξ̇_i and η̇_i from the on-board measurements (inlined into the wide code that calls it).
    #[inline(always)]
    fn own_rates<R: Real>(&self, bus: &AgentBus<R>) -> (Vector3<R>, Vector3<R>) {
        let r = self.rotation.load(bus);
        let eta_dot = self.trig.load(bus).euler_rate(&self.angular_rate.load(bus));
        (r * self.body_velocity.load(bus), eta_dot)
    }
}

/// Written once over the run's scalar: one run, or four side by side. A gain g multiplies a
/// vector v as v g, the same bits as g v.
impl<R: Real> Protocol<R> for SlotineLiFormation {
    fn in_lanes(&self) -> Option<&dyn Protocol<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Protocol<Dual4>> {
        Some(self)
    }

    fn state_dim(&self) -> usize {
        4
    }

    fn angle_consensus(&self) -> Option<AngleConsensus> {
        Some(AngleConsensus { angle: self.chi, same_angle_only: self.same_angle.is_some() })
    }

    fn init(&self, _t: f64, bus: &AgentBus<R>, z: &mut [R]) {
        let (xi_dot, eta_dot) = self.own_rates(bus);
        z[..3].copy_from_slice(xi_dot.as_slice());
        z[3] = eta_dot[self.chi];
    }

    fn evaluate(&self, io: &mut ProtocolIo<'_, R>, z: &[R], dz: &mut [R]) {
        R::wide(
            #[inline(always)]
            || {
                let bus = &*io.agent_bus;
                let r = self.rotation.load(bus);
                let omega = self.angular_rate.load(bus);
                let (xi_dot, eta_dot) = self.own_rates(bus);
                let c = self.chi;
                let chi = self.euler.load(bus)[c];
                let chi_dot = eta_dot[c];
                let (a1, a2): (R, R) = (self.alpha_1.get(), self.alpha_2.get());
                let (k1, k2): (R, R) = (self.k_1.get(), self.k_2.get());
                let g = R::splat;

                let linear = self.consensus.is_linear();
                let mut sum_1 = zeros3();
                let mut disagreement = zeros3();
                let mut sum_2 = R::zero();
                let mut total_2 = 0.0;
                let mut sum_rate = zeros3();
                let mut total = 0.0;
                // with `feedforward: Commanded`: Σ a_ij (ν_j − ξ̈_j) over the agent neighbours
                let mut lag = zeros3();
                for n in io.neighbors.iter() {
                    let a = n.weight;
                    total += a;
                    let zeta_hat = self.relative_position.load(n.edge_bus);
                    let od = self.offsets.load(n.edge_bus);
                    let d = |k: usize| Vector3::new(od[3 * k], od[3 * k + 1], od[3 * k + 2]);
                    let xi_dot_j = n.message.load(self.velocity);
                    let xi_ddot_j = n.message.load(self.acceleration);
                    if let Some(commanded) = &self.commanded
                        && !n.is_reference
                    {
                        lag += (n.message.load(commanded.neighbor) - xi_ddot_j) * g(a);
                    }
                    if linear {
                        sum_1 += (xi_ddot_j + d(2) - (xi_dot - xi_dot_j - d(1)) * (a1 + 1.0)
                            + (r * zeta_hat + d(0)) * a1)
                            * g(a);
                    } else {
                        let velocity_error = xi_dot - xi_dot_j - d(1);
                        sum_1 += (xi_ddot_j + d(2) - velocity_error * a1) * g(a);
                        disagreement += (velocity_error - (r * zeta_hat + d(0)) * a1) * g(a);
                    }
                    // which angle a neighbour controls is the model's, the same in every lane
                    let same = match &self.same_angle {
                        Some(index) => n.is_reference || n.message.load(index.neighbor).lane(0) == c as f64,
                        None => true,
                    };
                    if same {
                        let chi_j = n.message.load(self.neighbor_euler)[c];
                        let chi_dot_j = n.message.load(self.neighbor_euler_rate)[c];
                        let chi_ddot_j = n.message.load(self.neighbor_euler_acceleration)[c];
                        sum_2 += (chi_ddot_j - (chi_dot - chi_dot_j) * (a2 + 1.0) - wrap(chi - chi_j) * a2) * a;
                        total_2 += a;
                    }
                    if let Some(rates) = &self.rates {
                        let zeta_hat_dot = rates.relative_position_rate.load(n.edge_bus);
                        let rho_dot = r * (omega.cross(&zeta_hat) + zeta_hat_dot);
                        sum_rate += (n.message.load(rates.jerk)
                            + d(3)
                            + (xi_ddot_j + d(2)) * (a1 + 1.0)
                            + (rho_dot + d(1)) * a1)
                            * g(a);
                    }
                }
                let (mut z1_dot, rate_sum) =
                    if total > 0.0 { (sum_1 / g(total), sum_rate / g(total)) } else { (zeros3(), zeros3()) };
                let z2_dot = if total_2 > 0.0 { sum_2 / total_2 } else { R::zero() };
                if !linear && total > 0.0 {
                    let eps = disagreement / g(total);
                    z1_dot -= eps.map(|e| self.consensus.apply(1.0, e));
                }
                let z1 = Vector3::new(z[0], z[1], z[2]);
                let s1 = xi_dot - z1;
                let mut nu = match self.sliding {
                    SlidingLaw::Linear => z1_dot - s1 * k1,
                    SlidingLaw::Sign(sign) => z1_dot - s1.map(|s| sign.apply(s)) * k1,
                };
                if self.commanded.is_some() && total > 0.0 {
                    nu += lag / g(total);
                }
                let tau_chi = z2_dot - (chi_dot - z[3]) * k2;

                dz[..3].copy_from_slice(z1_dot.as_slice());
                dz[3] = z2_dot;
                self.virtual_acceleration.store(io.agent_bus, nu);
                if let Some(commanded) = &self.commanded {
                    commanded.own.store(io.message, nu);
                }
                if let Some(index) = &self.same_angle {
                    index.own.store(io.message, g(c as f64));
                }
                self.angle_acceleration.store(io.agent_bus, tau_chi);
                if let Some(rates) = &self.rates {
                    let big_a = rate_sum + z1_dot * k1;
                    let big_b = if total > 0.0 { a1 + 1.0 + k1 } else { k1 };
                    rates.out.store(io.agent_bus, [big_a.x, big_a.y, big_a.z, big_b]);
                }
            },
        )
    }
}
