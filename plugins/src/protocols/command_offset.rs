//! A formation law's command with an offset added: ν_i = ν_law,i + δ_i, where δ_i is an
//! agent-bus signal (m/s², inertial frame) that another part writes, an
//! [`External`](crate::sensors::External) input above all: a residual policy's action on top
//! of the paper's law (residual reinforcement learning), a test's disturbance, a joystick.
//!
//! The wrapped law is evaluated as it is (its state, its messages, its angle loop unchanged) and
//! only the virtual acceleration it hands the inner loop moves by δ_i. Held between settings, δ_i
//! is piecewise constant, so the derivative ν̇_i the law gives an inner loop that asks for it is
//! unchanged; a jump of δ_i is a step of the demanded acceleration. What the law publishes to
//! its neighbours (`feedforward: Commanded`) is its own ν, without δ_i.
//!
//! Of the paper's law (44): a constant δ_i does not move the formation in steady state. The
//! integrated reference z_1i takes it up: with the neighbours at rest, ν_i = ż_1i − k_1 s_1i + δ_i
//! = 0 and ż_1i = 0 give e_i = 0 and s_1i = δ_i / k_1, so z_1i = ξ̇_i − δ_i / k_1 → −δ_i / k_1.
//! An offset acts on the transient, as an action should.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::signals;

/// A formation law with an offset added to its command.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CommandOffsetSpec {
    /// The law (it writes `virtual_acceleration`).
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub protocol: Box<dyn ProtocolSpec>,
    /// The agent-bus signal of δ_i (three numbers, m/s², inertial frame).
    #[serde(default = "command_offset")]
    pub offset: String,
}

fn command_offset() -> String {
    "command_offset".to_string()
}

/// The built wrapper.
pub struct CommandOffset {
    inner: Box<dyn Protocol>,
    offset: Signal<Vector3<f64>, AgentBus>,
    virtual_acceleration: Signal<Vector3<f64>, AgentBus>,
}

#[cohort::plugin("CommandOffset", contract = COMMAND_OFFSET_SIGNALS)]
impl ProtocolSpec for CommandOffsetSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        let (inner, virtual_acceleration) = super::wrapped_law::build_wrapped_law(ctx, self.protocol.as_ref())?;
        let offset = ctx.read(&self.offset)?;
        Ok(Box::new(CommandOffset { inner, offset, virtual_acceleration }))
    }
}

/// What `CommandOffset` reads and writes besides what the law it wraps does.
const COMMAND_OFFSET_SIGNALS: &[SignalUse] = &[
    SignalUse::rewrite::<Vector3<f64>>(Bus::Agent, signals::VIRTUAL_ACCELERATION, "m/s², the law's plus δ_i"),
    SignalUse::wrapped(Bus::Agent, Access::Read, "δ_i, the signal `offset` names (3 numbers, m/s², inertial frame)"),
];

impl Protocol for CommandOffset {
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
        let nu = self.virtual_acceleration.get(io.agent_bus) + self.offset.get(io.agent_bus);
        self.virtual_acceleration.set(io.agent_bus, nu);
    }
}
