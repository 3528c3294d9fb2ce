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
    /// The sampled law that sets it, if one does
    /// ([`write_driven`](crate::build::BuildContext::write_driven)).
    pub driver: Option<&'a str>,
}

impl Model {
    /// Agent `agent`'s external inputs, in the order its parts declared them.
    pub fn external_inputs(&self, agent: usize) -> impl Iterator<Item = ExternalInput<'_>> + '_ {
        self.kind(agent).ports.iter().filter_map(|port| {
            let decl = port.external.as_ref()?;
            let offset = self.layouts.agent.find(&port.name)?.offset;
            Some(ExternalInput { name: &port.name, offset, initial: &decl.initial, driver: decl.driver.as_deref() })
        })
    }
}
