//! Setting an external input while the run is stopped ([`crate::build::BuildContext::write_external`]).

use super::Simulation;
use crate::run::engine::Engine;

/// Why an external input could not be set.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InputError {
    /// No agent has the name.
    #[error("no agent is named `{agent}`; the agents are {known}")]
    UnknownAgent {
        /// The name asked for.
        agent: String,
        /// The agents' names, listed.
        known: String,
    },
    /// The agent has no external input of the name.
    #[error("agent `{agent}` has no external input `{input}`; {known}")]
    UnknownInput {
        /// The agent.
        agent: String,
        /// The name asked for.
        input: String,
        /// What it has, in words.
        known: String,
    },
    /// The value has the wrong length.
    #[error("`{input}` of agent `{agent}` takes {expected} numbers, got {got}")]
    WrongLength {
        /// The agent.
        agent: String,
        /// The input.
        input: String,
        /// Its length.
        expected: usize,
        /// The value's length.
        got: usize,
    },
    /// The value holds a NaN or an infinity.
    #[error("`{input}` of agent `{agent}` takes finite numbers, got {value:?}")]
    NonFinite {
        /// The agent.
        agent: String,
        /// The input.
        input: String,
        /// The value.
        value: Vec<f64>,
    },
}

impl Simulation {
    /// Sets `agent`'s external input `input` to `value` from the run's time on, where the engine
    /// holds it until it is set again. F is evaluated again at the current (t, x) with it (so
    /// [`view`](Simulation::view) shows its effect and the next step starts from it); what was
    /// sampled and sent at t stays as it was. The value is part of the run state: a snapshot
    /// carries it, and [`reset`](Simulation::reset) returns it to its initial value.
    pub fn set_input(&mut self, agent: &str, input: &str, value: &[f64]) -> Result<(), InputError> {
        let model = &self.model;
        let Some(i) = model.agent_names().iter().position(|n| n == agent) else {
            let known = model.agent_names().iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
            return Err(InputError::UnknownAgent { agent: agent.to_string(), known });
        };
        let Some(found) = model.external_inputs(i).find(|e| e.name == input) else {
            let names: Vec<String> = model.external_inputs(i).map(|e| format!("`{}`", e.name)).collect();
            let known = if names.is_empty() {
                "it has none (an `External` sensor declares one)".to_string()
            } else {
                format!("it has {}", names.join(", "))
            };
            return Err(InputError::UnknownInput { agent: agent.to_string(), input: input.to_string(), known });
        };
        let (agent, input) = (agent.to_string(), input.to_string());
        if value.len() != found.initial.len() {
            return Err(InputError::WrongLength { agent, input, expected: found.initial.len(), got: value.len() });
        }
        if value.iter().any(|v| !v.is_finite()) {
            return Err(InputError::NonFinite { agent, input, value: value.to_vec() });
        }
        let at = i * model.layouts.agent.stride() + found.offset;
        self.state.agent_bus[at..at + value.len()].copy_from_slice(value);
        // the buses show (t, x) with the new input; where the first stage at t was taken, its
        // k1 is F(t, x) with it (otherwise the next step's first stage computes it)
        Engine::new(&self.model, &mut self.state, &mut self.exec).recompute_first_stage();
        Ok(())
    }
}
