//! Where each agent's external inputs lie ([`crate::build::BuildContext::write_external`]).

use super::Model;

/// An external input of an agent: a signal of its bus that another program sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalInput<'a> {
    /// The signal's name.
    pub name: &'a str,
    /// Where it begins on the agent's bus.
    pub offset: usize,
    /// Its value at t = 0 (its length is the signal's).
    pub initial: &'a [f64],
}

impl Model {
    /// Agent `agent`'s external inputs, in the order its parts declared them.
    pub fn external_inputs(&self, agent: usize) -> impl Iterator<Item = ExternalInput<'_>> + '_ {
        self.kind(agent).ports.iter().filter_map(|port| {
            let initial = port.external.as_deref()?;
            let offset = self.layouts.agent.find(&port.name)?.offset;
            Some(ExternalInput { name: &port.name, offset, initial })
        })
    }
}
