//! External inputs: agent-bus signals that no part computes, set from outside the run (a
//! Python program, a learning agent, a test) while the run is stopped, and held by the engine
//! between settings, zero-order, as a sampled sensor holds its samples.
//!
//! A part declares one with [`BuildContext::write_external`] and its initial value; the value
//! lives on the agent bus of the run state ([`crate::run::RunState`]), so a snapshot carries it
//! and a reset returns it to the initial value. Another program sets it with
//! [`Simulation::set_input`](crate::simulate::Simulation::set_input).

use super::{Access, BuildContext, ExternalDecl};
use crate::bus::AgentBus;
use crate::error::BuildError;
use crate::signal::{Bus, SliceSignal};

impl BuildContext<'_> {
    /// Declares `name` on the agent bus as an external input with `initial` as its value at
    /// t = 0 (its length is the signal's): the engine writes it there when a run starts and
    /// whenever another program sets it, and the part itself never does.
    pub fn write_external(&mut self, name: &str, initial: &[f64]) -> Result<SliceSignal<AgentBus>, BuildError> {
        self.declare_external(name, initial, None)
    }

    /// Declares `name` as an external input that the sampled law named `driver` sets
    /// ([`SampledLaw`](crate::simulate::SampledLaw)): a protocol slot that a law computed
    /// outside the engine fills, for instance (a Python law). [`Model::external_inputs`] says
    /// which law drives which input, so that the program attaching the law finds its agents.
    ///
    /// [`Model::external_inputs`]: crate::model::Model::external_inputs
    pub fn write_driven(
        &mut self,
        name: &str,
        initial: &[f64],
        driver: &str,
    ) -> Result<SliceSignal<AgentBus>, BuildError> {
        self.declare_external(name, initial, Some(driver))
    }

    fn declare_external(
        &mut self,
        name: &str,
        initial: &[f64],
        driver: Option<&str>,
    ) -> Result<SliceSignal<AgentBus>, BuildError> {
        if initial.is_empty() || initial.iter().any(|v| !v.is_finite()) {
            return Err(BuildError::Signal {
                bus: Bus::Agent,
                name: name.to_string(),
                message: format!("an external input needs an initial value of finite numbers, got {initial:?}"),
            });
        }
        if self.wrapped.is_some() {
            return Err(BuildError::Signal {
                bus: Bus::Agent,
                name: name.to_string(),
                message:
                    "an external input cannot be built inside another part, which would write over the value set (a \
                          `Noisy` adds its noise at every sample): list it in `sensors` on its own"
                        .into(),
            });
        }
        let signal = self.slice::<AgentBus>(name, initial.len(), Access::Write)?;
        if let Some(port) = self.ports.last_mut() {
            port.external = Some(ExternalDecl { initial: initial.to_vec(), driver: driver.map(str::to_string) });
        }
        Ok(signal)
    }
}
