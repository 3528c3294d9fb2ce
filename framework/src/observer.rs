//! Observers: estimators with state of their own, per directed edge or per agent.
//!
//! An observer is a hybrid system, as Drake's discrete-update events make one: between events its
//! state follows a prediction ż = f(t, z, y, m), integrated with the network; at an accepted state
//! where something new has come, a new sample of one of the sampled sensors it reads or a new
//! packet on its edge, it may jump, z⁺ = h(z⁻, y_k) ([`EdgeObserver::update`]). Updates happen at
//! accepted states only (the start of each step, where the run lands on every sample and every
//! packet; at x(0) `init` takes the first sample instead), never at an RK4 or Dormand–Prince
//! trial stage, so a run stays
//! deterministic and the same on any number of threads. An observer that takes no updates (the
//! default) is a continuous observer, as the paper's are.

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

use crate::build::BuildContext;
use crate::bus::{AgentBus, EdgeBus};
use crate::error::BuildError;
use crate::lane::{Dual4, F64x4, Real};
use crate::signal::MessageView;

/// The spec of an edge observer (`{"RangeObserver": (alpha: 5.0, gamma: 5.0, ...)}`).
#[typetag::serde]
pub trait ObserverSpec: Debug + Send + Sync {
    /// Checks the spec and builds the observer, declaring the signals it reads and writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError>;
}

/// What an edge observer sees of its edge i←j at one evaluation, over the run's scalar `R`.
pub struct EdgeIo<'a, R = f64> {
    /// Simulated time, s.
    pub t: f64,
    /// The agent bus of the receiver i (its own measurements).
    pub agent_bus: &'a AgentBus<R>,
    /// The bus of the edge i←j (its measurements; the observer writes its estimates here).
    pub edge_bus: &'a mut EdgeBus<R>,
    /// The sender's message.
    pub neighbor: MessageView<'a, R>,
}

/// An estimator on board agent i for one directed edge i←j: ż = g(t, z, y_ij, y_i, m_j), with
/// outputs written on the edge bus.
///
/// Which edges carry a running observer is the network's [`InactiveEdgePolicy`].
///
/// Over the run's scalar `R` as a [`Plant`](crate::plant::Plant) is: an observer written once
/// over any [`Real`] returns itself from [`in_lanes`](EdgeObserver::in_lanes).
pub trait EdgeObserver<R: Real = f64>: Send + Sync {
    /// The dimension of z.
    fn state_dim(&self) -> usize;

    /// Writes z(0); the edge's measurements at t = 0 are on its bus.
    fn init(&self, io: &EdgeIo<'_, R>, z: &mut [R]);

    /// Resets z when the edge becomes active again under [`InactiveEdgePolicy::Freeze`]; by
    /// default as at t = 0.
    fn restart(&self, io: &EdgeIo<'_, R>, z: &mut [R]) {
        self.init(io, z);
    }

    /// Computes ż and writes the estimates on the edge bus.
    fn evaluate(&self, io: &mut EdgeIo<'_, R>, z: &[R], dz: &mut [R]);

    /// Whether the observer takes discrete updates ([`update`](EdgeObserver::update)). By
    /// default not, and the engine never calls `update`.
    fn takes_updates(&self) -> bool {
        false
    }

    /// The discrete update z⁺ = h(z⁻, y_k) at an accepted state where `event` says what is new:
    /// the edge's sensors have just measured (a new sample is on the bus), or the sender's
    /// message is a new packet. It runs after the sensors and before
    /// [`evaluate`](EdgeObserver::evaluate) at the same state, which then predicts from z⁺. At
    /// x(0) there is no update: [`init`](EdgeObserver::init) takes the first sample. A held
    /// observer ([`InactiveEdgePolicy::Freeze`]) takes none.
    fn update(&self, _io: &EdgeIo<'_, R>, _event: UpdateEvent, _z: &mut [R]) {}

    /// The observer over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes calls it lane by lane.
    fn in_lanes(&self) -> Option<&dyn EdgeObserver<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn EdgeObserver<Dual4>> {
        None
    }
}

/// What is new at an accepted state for an observer that takes discrete updates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateEvent {
    /// A sampled sensor the observer reads (on its edge, or the agent's own for an agent
    /// observer) took a new sample.
    pub sample: bool,
    /// A new packet from the sender arrived on the edge (never on an ideal link, whose messages
    /// are continuous, nor for an agent observer).
    pub packet: bool,
}

impl UpdateEvent {
    /// Whether anything is new.
    pub fn any(&self) -> bool {
        self.sample || self.packet
    }
}

/// What happens to the observer of an edge that is not in the current graph.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum InactiveEdgePolicy {
    /// Every observer of an edge that appears in some graph of the schedule runs all the time:
    /// the sender's message reaches it along the union of the graphs (the control laws still use
    /// the current graph only).
    #[default]
    Run,
    /// The observer holds its state while its edge is inactive and is restarted
    /// (`EdgeObserver::restart`) when the edge becomes active again.
    Freeze,
}

/// The spec of an agent observer.
#[typetag::serde]
pub trait AgentObserverSpec: Debug + Send + Sync {
    /// Checks the spec and builds the observer.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn AgentObserver>, BuildError>;
}

/// An estimator of the agent's own quantities: ż = g(t, z, y_i), reading the agent's
/// measurements and writing its estimates on the agent bus. It runs after the sensors and before
/// the edge observers. Over the run's scalar `R` as an [`EdgeObserver`] is.
pub trait AgentObserver<R: Real = f64>: Send + Sync {
    /// The dimension of z.
    fn state_dim(&self) -> usize;
    /// Writes z(0); the agent's measurements at t = 0 are on its bus.
    fn init(&self, t: f64, agent_bus: &AgentBus<R>, z: &mut [R]);
    /// Computes ż and writes the estimates on the agent bus.
    fn evaluate(&self, t: f64, agent_bus: &mut AgentBus<R>, z: &[R], dz: &mut [R]);

    /// Whether the observer takes discrete updates, as an edge observer may
    /// ([`EdgeObserver::takes_updates`]). By default not.
    fn takes_updates(&self) -> bool {
        false
    }

    /// z⁺ = h(z⁻, y_k) at an accepted state where one of the agent's sampled sensors took a new
    /// sample, after the sensors and before [`evaluate`](AgentObserver::evaluate); none at x(0).
    fn update(&self, _t: f64, _agent_bus: &AgentBus<R>, _event: UpdateEvent, _z: &mut [R]) {}

    /// The observer over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes calls it lane by lane.
    fn in_lanes(&self) -> Option<&dyn AgentObserver<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn AgentObserver<Dual4>> {
        None
    }
}
