//! Integrator chains x^(m) = u in R^n: the plants of Theorem 1.

mod disturbance;
mod integrator_chain;

pub use disturbance::Disturbance;
pub use integrator_chain::{IntegratorChain, IntegratorChainSpec, MAX_CHAIN_ORDER};
