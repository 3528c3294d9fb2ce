//! The m-th order integrator chain x^(m) = u, x ∈ R^n, of Theorem 1.
//!
//! State (x, ẋ, …, x^(m−1)), m·n numbers; input u = x^(m) on the agent-bus signal
//! `chain_input`. The chain is its own exact measurement: it writes its state on the agent bus
//! (`chain_state`) for its own protocol and publishes it (`chain_state`, state-derived) with its
//! input (`chain_top`, input-derived) for its neighbours. In a 3D view its first three
//! coordinates are its position.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::lane::{Dual4, F64x4, Real, identity3, zeros3};
use cohort::prelude::*;

use super::disturbance::Disturbance;
use crate::signals;

/// The highest order m of a chain (the references give derivatives up to 6).
pub const MAX_CHAIN_ORDER: usize = 6;

/// The largest dimension n of a chain's x (a chain's state holds m n numbers).
pub const MAX_CHAIN_DIM: usize = 10_000;

/// An m-th order integrator chain x^(m) = u in R^n (Theorem 1's agent), with state
/// (x, ẋ, …, x^(m−1)). Its initial state is the agent's `initial.state` (m·n numbers, x first),
/// or else x(0) from `initial.position` and ẋ(0) from `initial.velocity` (n ≤ 3), higher
/// derivatives zero.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IntegratorChainSpec {
    /// m, the order of the chain, 1 to 6.
    pub order: usize,
    /// n, the dimension of x.
    pub dim: usize,
    /// A matched disturbance δ(t): x^(m) = u + δ (none by default).
    #[serde(default)]
    pub disturbance: Option<Disturbance>,
}

/// The built chain.
pub struct IntegratorChain {
    order: usize,
    dim: usize,
    input: SliceSignal<AgentBus>,
    own_state: SliceSignal<AgentBus>,
    state: SliceSignal<MessageBus>,
    top: SliceSignal<MessageBus>,
    disturbance: Option<Disturbance>,
}

impl IntegratorChain {
    /// m.
    pub fn order(&self) -> usize {
        self.order
    }

    /// n.
    pub fn dim(&self) -> usize {
        self.dim
    }
}

#[cohort::plugin("IntegratorChain", contract = INTEGRATOR_CHAIN_SIGNALS)]
impl PlantSpec for IntegratorChainSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Plant>, BuildError> {
        if !(1..=MAX_CHAIN_ORDER).contains(&self.order) {
            return Err(BuildError::field("order", format!("must be 1 to {MAX_CHAIN_ORDER}, got {}", self.order)));
        }
        if !(1..=MAX_CHAIN_DIM).contains(&self.dim) {
            return Err(BuildError::field("dim", format!("must be 1 to {MAX_CHAIN_DIM}, got {}", self.dim)));
        }
        let (m, n) = (self.order, self.dim);
        if let Some(d) = &self.disturbance {
            d.validate(n)?;
        }
        let input = ctx.slice::<AgentBus>(signals::CHAIN_INPUT, n, Access::Read)?;
        let labels: Vec<String> = (0..n).map(|k| format!("u{k}")).collect();
        let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
        ctx.record(Bus::Agent, signals::CHAIN_INPUT, &labels, Role::Input)?;
        Ok(Box::new(IntegratorChain {
            order: m,
            dim: n,
            input,
            own_state: ctx.slice::<AgentBus>(signals::CHAIN_STATE, m * n, Access::Write)?,
            state: ctx.publish_state_slice(signals::CHAIN_STATE, m * n)?,
            top: ctx.slice::<MessageBus>(signals::CHAIN_TOP, n, Access::Write)?,
            disturbance: self.disturbance.clone(),
        }))
    }
}

/// What an `IntegratorChain` reads and writes (n = `dim`, m = `order`).
const INTEGRATOR_CHAIN_SIGNALS: &[SignalUse] = &[
    SignalUse::read_slice(Bus::Agent, signals::CHAIN_INPUT, "dim", "the unit of x per s^order"),
    SignalUse::write_slice(Bus::Agent, signals::CHAIN_STATE, "order × dim", "x, ẋ, …, x^(m−1)"),
    SignalUse::write_slice(Bus::Message, signals::CHAIN_STATE, "order × dim", "x, ẋ, …, x^(m−1)").from_state(),
    SignalUse::write_slice(Bus::Message, signals::CHAIN_TOP, "dim", "x^(m) = u + δ"),
];

/// The first three numbers of a block, as a vector (zero beyond the dimension).
fn first3<R: Real>(block: &[R]) -> Vector3<R> {
    Vector3::new(
        block.first().copied().unwrap_or(R::zero()),
        block.get(1).copied().unwrap_or(R::zero()),
        block.get(2).copied().unwrap_or(R::zero()),
    )
}

impl<R: Real> Plant<R> for IntegratorChain {
    fn provide(&self, capabilities: &mut Capabilities) {
        capabilities.provide(crate::capabilities::ChainShape { order: self.order, dim: self.dim });
    }

    fn state_dim(&self) -> usize {
        self.order * self.dim
    }

    fn state_labels(&self) -> Vec<String> {
        (0..self.order).flat_map(|k| (0..self.dim).map(move |c| format!("x{c}^({k})"))).collect()
    }

    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        let (m, n) = (self.order, self.dim);
        if !init.state.is_empty() {
            if init.state.len() != m * n {
                return Err(BuildError::field(
                    "state",
                    format!("needs m·n = {} numbers (x, then ẋ, …, each of {n}), got {}", m * n, init.state.len()),
                ));
            }
            ensure_all_finite("state", &init.state)?;
            x.copy_from_slice(&init.state);
            return Ok(());
        }
        if n > 3 {
            return Err(BuildError::field("state", format!("a chain of dimension {n} needs its whole initial state")));
        }
        x.fill(0.0);
        x[..n].copy_from_slice(&init.position[..n]);
        if m > 1 {
            x[n..2 * n].copy_from_slice(&init.velocity[..n]);
        }
        Ok(())
    }

    fn body(&self, x: &[R]) -> BodyState<R> {
        let n = self.dim;
        let velocity = if self.order > 1 { first3(&x[n..2 * n]) } else { zeros3() };
        BodyState { position: first3(&x[..n]), rotation: identity3(), velocity, ..Default::default() }
    }

    fn publish_state(&self, x: &[R], _body: &BodyState<R>, message: &mut MessageBus<R>) {
        self.state.load_mut(message).copy_from_slice(x);
    }

    fn measure_state(&self, x: &[R], agent_bus: &mut AgentBus<R>) {
        self.own_state.load_mut(agent_bus).copy_from_slice(x);
    }

    /// d/dt x^(k) = x^(k+1) for k < m − 1, and d/dt x^(m−1) = u + δ(t); the chain publishes
    /// its actual x^(m).
    fn derivative(&self, t: f64, x: &[R], agent_bus: &AgentBus<R>, dx: &mut [R], message: &mut MessageBus<R>) {
        let n = self.dim;
        let top = (self.order - 1) * n;
        dx[..top].copy_from_slice(&x[n..]);
        let u = self.input.load(agent_bus);
        dx[top..].copy_from_slice(u);
        if let Some(d) = &self.disturbance {
            for (c, v) in dx[top..].iter_mut().enumerate() {
                *v = *v + d.at(t, c);
            }
        }
        self.top.load_mut(message).copy_from_slice(&dx[top..]);
    }

    fn in_lanes(&self) -> Option<&dyn Plant<F64x4>> {
        Some(self)
    }

    fn in_duals(&self) -> Option<&dyn Plant<Dual4>> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use cohort::harness::Harness;

    use super::*;

    /// Neighbours in a cycle read a sender's state-derived messages fresh and its input-derived
    /// ones one step late: the chain's state must be the former, its top derivative the latter.
    #[test]
    fn the_chain_state_is_published_from_the_state_and_the_top_derivative_from_the_input() {
        let mut h = Harness::new([0.0; 3]);
        let spec = IntegratorChainSpec { order: 3, dim: 2, disturbance: None };
        let plant = spec.build(&mut h.context("a", Part::Plant, None)).expect("the chain builds");
        assert_eq!(plant.state_dim(), 6);
        let message = h.layout(Bus::Message);
        let state = message.find(signals::CHAIN_STATE).expect("chain_state is published");
        let top = message.find(signals::CHAIN_TOP).expect("chain_top is published");
        assert_eq!((state.dim, state.input_derived), (6, Some(false)));
        assert_eq!((top.dim, top.input_derived), (2, Some(true)));
    }
}
