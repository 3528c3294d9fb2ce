//! An external input: a signal of the agent's bus that another program sets while the run is
//! stopped (a Python loop, a learning agent's action, a test) and the engine holds between
//! settings, zero-order, as a sampled sensor holds its samples.
//!
//! `{"External": (signal: "command_offset", initial: [0.0, 0.0, 0.0])}` in an agent's `sensors`
//! declares `command_offset`, three numbers, zero at t = 0; `Simulation::set_input(agent,
//! "command_offset", &[…])` sets it from the run's time on. The part computes nothing: the value
//! lies on the agent bus of the run state ([`BuildContext::write_external`]), so snapshots carry
//! it and a reset returns it to `initial`. A part of the agent reads it like any signal (the
//! [`CommandOffset`](crate::protocols::CommandOffset) law, for instance, adds it to the
//! formation law's command).

use serde::{Deserialize, Serialize};

use cohort::prelude::*;

/// An agent-bus signal set from outside the run.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExternalSpec {
    /// The signal's name on the agent bus.
    pub signal: String,
    /// Its value at t = 0, which also gives its length (at least one number).
    pub initial: Vec<f64>,
    /// Whether the value goes into the recorded time histories (`agents.csv`, the plots).
    #[serde(default = "yes")]
    pub record: bool,
}

fn yes() -> bool {
    true
}

/// The built input: nothing to compute.
pub struct External;

#[cohort::plugin("External", contract = EXTERNAL_SIGNALS)]
impl SensorSpec for ExternalSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        if self.signal.trim().is_empty() {
            return Err(BuildError::field("signal", "must name the agent-bus signal the input sets"));
        }
        if self.initial.is_empty() {
            return Err(BuildError::field("initial", "must hold the input's value at t = 0 (at least one number)"));
        }
        ensure_all_finite("initial", &self.initial)?;
        ctx.write_external(&self.signal, &self.initial)?;
        if self.record {
            let labels: Vec<String> = if self.initial.len() == 1 {
                vec![self.signal.clone()]
            } else {
                (0..self.initial.len()).map(|k| format!("{}_{k}", self.signal)).collect()
            };
            let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
            ctx.record(Bus::Agent, &self.signal, &labels, Role::Trace)?;
        }
        Ok(Box::new(External))
    }
}

/// What an `External` input writes: the signal its spec names.
const EXTERNAL_SIGNALS: &[SignalUse] = &[SignalUse::wrapped(
    Bus::Agent,
    Access::Write,
    "the signal `signal` names, as many numbers as `initial`, set from outside the run and held by the engine",
)];

impl Sensor for External {
    fn measure(&self, _t: f64, _body: &BodyState, _bus: &mut AgentBus) {}
}
