//! A pre-excitation phase (Remark 1): a scripted manoeuvre before the formation law takes over,
//! so that every range observer has been excited enough to converge.
//!
//! Proposition 1: an observer's range error r̃ reaches zero once its regressor has been exciting
//! for |r̃(0)|/γ. An edge whose agents start on their line of sight, with the estimate saying
//! they are in formation, never moves and never gets that excitation: it keeps its range error
//! for ever. During the phase the wrapper replaces the formation law's virtual acceleration by a
//! damped oscillation across a direction,
//!
//! ```text
//! ν_i = a sin(ω t) e − k_d ξ̇_i
//! ```
//!
//! (a bounded sway of amplitude a / (ω √(ω² + k_d²)) about where the vehicle was), and hands over
//! to the wrapped law when the phase ends: at a given time, or once every edge the agent observes
//! has an excitation capacity γ τ ≥ R ([`ExcitationMonitor`](crate::observers::ExcitationMonitor)),
//! that is after at least R/γ of excited time, the time Proposition 1 needs for initial range
//! errors up to R. The wrapped law's state is held during the phase (it starts from it when it
//! takes over, continuous; integrated on estimates still converging it would wind up); the flag
//! `pre_excitation` is 1 during the phase, so the summary says when it ended.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::signals;

/// When the phase ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum PhaseEnd {
    /// At this time, s.
    At(f64),
    /// Once every edge the agent observes could have removed a range error of `range_error`
    /// (m): at least range_error/γ of excitation, read from the observers' excitation monitors.
    Excited {
        /// R > 0, the largest initial range error to remove, m.
        range_error: f64,
    },
}

/// A formation law preceded by a pre-excitation manoeuvre.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreExcitationSpec {
    /// The law that takes over (it writes `virtual_acceleration`).
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub protocol: Box<dyn ProtocolSpec>,
    /// a > 0, the sway's acceleration amplitude, m/s².
    pub amplitude: f64,
    /// ω > 0, rad/s.
    pub angular_rate: f64,
    /// e, the inertial direction of the sway (normalised; across the lines of sight).
    pub direction: [f64; 3],
    /// k_d > 0, the velocity damping during the phase, 1/s.
    #[serde(default = "one")]
    pub damping: f64,
    /// When the formation law takes over.
    pub until: PhaseEnd,
}

fn one() -> f64 {
    1.0
}

/// The built wrapper.
pub struct PreExcitation {
    inner: Box<dyn Protocol>,
    amplitude: f64,
    angular_rate: f64,
    direction: Vector3<f64>,
    damping: f64,
    until: PhaseEnd,
    rotation: Signal<Matrix3<f64>, AgentBus>,
    body_velocity: Signal<Vector3<f64>, AgentBus>,
    virtual_acceleration: Signal<Vector3<f64>, AgentBus>,
    capacity: Option<Signal<f64, EdgeBus>>,
    flag: Signal<f64, AgentBus>,
}

#[cohort::plugin("PreExcitation", contract = PRE_EXCITATION_SIGNALS)]
impl ProtocolSpec for PreExcitationSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        ensure_positive("amplitude", self.amplitude)?;
        ensure_positive("angular_rate", self.angular_rate)?;
        ensure_positive("damping", self.damping)?;
        ensure_all_finite("direction", &self.direction)?;
        let direction = Vector3::from(self.direction);
        if direction.norm() < 1e-9 {
            return Err(BuildError::field("direction", "must be a non-zero vector"));
        }
        let capacity = match self.until {
            PhaseEnd::At(t) => {
                ensure_positive("until.At", t)?;
                None
            }
            PhaseEnd::Excited { range_error } => {
                ensure_positive("until.range_error", range_error)?;
                // nothing writing it is an assembly error that names the observers which do
                Some(ctx.read_edge_from(signals::EXCITATION_CAPACITY, Senders::Agents)?)
            }
        };
        let (inner, virtual_acceleration) = super::wrapped_law::build_wrapped_law(ctx, self.protocol.as_ref())?;
        let flag = ctx.write(signals::PRE_EXCITATION)?;
        ctx.record(Bus::Agent, signals::PRE_EXCITATION, &["pre_excitation"], Role::Flag)?;
        Ok(Box::new(PreExcitation {
            inner,
            amplitude: self.amplitude,
            angular_rate: self.angular_rate,
            direction: direction.normalize(),
            damping: self.damping,
            until: self.until,
            rotation: ctx.read(signals::ROTATION)?,
            body_velocity: ctx.read(signals::BODY_VELOCITY)?,
            virtual_acceleration,
            capacity,
            flag,
        }))
    }
}

/// What `PreExcitation` reads and writes besides what the law it wraps does.
const PRE_EXCITATION_SIGNALS: &[SignalUse] = &[
    SignalUse::rewrite::<Vector3<f64>>(Bus::Agent, signals::VIRTUAL_ACCELERATION, "m/s², the sway during the phase"),
    SignalUse::read::<Matrix3<f64>>(Bus::Agent, signals::ROTATION, "R(η_i), body to inertial"),
    SignalUse::read::<Vector3<f64>>(Bus::Agent, signals::BODY_VELOCITY, "m/s, body frame"),
    SignalUse::read::<f64>(
        Bus::Edge,
        signals::EXCITATION_CAPACITY,
        "m, the range error the excitation is sure to have removed",
    )
    .from(Senders::Agents)
    .when("with `until: Excited(...)`"),
    SignalUse::write::<f64>(Bus::Agent, signals::PRE_EXCITATION, "1 during the phase, else 0"),
];

impl PreExcitation {
    /// Whether the phase still runs at this evaluation.
    fn in_phase(&self, io: &ProtocolIo<'_>) -> bool {
        match (self.until, self.capacity) {
            (PhaseEnd::At(end), _) => io.t < end,
            (PhaseEnd::Excited { range_error }, Some(capacity)) => {
                io.neighbors.iter().any(|n| !n.is_reference && capacity.get(n.edge_bus) < range_error)
            }
            (PhaseEnd::Excited { .. }, None) => false,
        }
    }
}

impl Protocol for PreExcitation {
    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }

    fn angle_consensus(&self) -> Option<cohort::protocol::AngleConsensus> {
        self.inner.angle_consensus()
    }

    fn init(&self, t: f64, agent_bus: &AgentBus, z: &mut [f64]) {
        self.inner.init(t, agent_bus, z);
    }

    fn evaluate(&self, io: &mut ProtocolIo<'_>, z: &[f64], dz: &mut [f64]) {
        self.inner.evaluate(io, z, dz);
        let phase = self.in_phase(io);
        if phase {
            // the law is held: integrating it on estimates that are still converging would hand
            // over a reference velocity wound up by the phase
            dz.fill(0.0);
            let velocity = self.rotation.get(io.agent_bus) * self.body_velocity.get(io.agent_bus);
            let sway = self.amplitude * (self.angular_rate * io.t).sin() * self.direction - self.damping * velocity;
            self.virtual_acceleration.set(io.agent_bus, sway);
        }
        self.flag.set(io.agent_bus, if phase { 1.0 } else { 0.0 });
    }
}
