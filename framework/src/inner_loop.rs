//! Inner loops: the inner half of a cascade controller, which turns the virtual input a
//! protocol computes into the inputs a plant takes.
//!
//! For the paper's underactuated vehicles the inner loop is the attitude cascade: attitude
//! resolution (which attitude and thrust realise a desired acceleration) and attitude tracking
//! (which torques bring the vehicle to that attitude).

use std::fmt::Debug;

use nalgebra::Vector3;

use crate::build::BuildContext;
use crate::bus::{AgentBus, MessageBus};
use crate::error::BuildError;
use crate::lane::{Dual4, F64x4, Real};

/// The spec of an inner loop.
#[typetag::serde]
pub trait InnerLoopSpec: Debug + Send + Sync {
    /// Checks the spec and builds the inner loop, declaring the signals it reads and writes.
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn InnerLoop>, BuildError>;
}

/// An inner loop on board agent i: u_i = k_i(t, w_i, v_i, y_i), ẇ_i = l_i(t, w_i, v_i, y_i),
/// from the virtual input v_i and the measurements y_i on the agent bus to the plant's inputs
/// u_i (also on the agent bus), with states w_i of its own (filters, for instance).
///
/// Over the run's scalar `R` as a [`Plant`](crate::plant::Plant) is: an inner loop written once
/// over any [`Real`] returns itself from [`in_lanes`](InnerLoop::in_lanes).
pub trait InnerLoop<R: Real = f64>: Send + Sync {
    /// The dimension of w.
    fn state_dim(&self) -> usize;

    /// Writes w(0). It is called at t = 0 after the protocol has computed its first virtual
    /// input, so w(0) may depend on it (a filter started at its input's value).
    fn init(&self, t: f64, agent_bus: &AgentBus<R>, w: &mut [R]);

    /// Computes the plant's inputs and ẇ.
    fn evaluate(&self, io: &mut InnerLoopIo<'_, R>, w: &[R], dw: &mut [R]);

    /// Whether the plant can follow a demanded motion (a [`Demand`]: the reference and the
    /// formation's feedforward, without the closed loop), and if not, why and what would let
    /// it. `cohort check` asks along the whole run before any run ([`crate::preflight`]). The
    /// default says nothing.
    fn demand_issue(&self, _demand: &Demand) -> Option<DemandIssue> {
        None
    }

    /// The inner loop over four runs side by side, when it is written over any [`Real`]
    /// (`Some(self)`); by default `None`, and a run in lanes calls it lane by lane.
    fn in_lanes(&self) -> Option<&dyn InnerLoop<F64x4>> {
        None
    }

    /// The part over dual numbers ([`Dual4`]: a value with its derivatives with respect to four
    /// parameters), when it is written over any [`Real`] (`Some(self)`). By default `None`: a
    /// sensitivity run ([`crate::sensitivity`]) refuses a model with such a part, whose outputs
    /// would carry no derivative.
    fn in_duals(&self) -> Option<&dyn InnerLoop<Dual4>> {
        None
    }
}

/// A motion an agent will be asked for: where its reference and its formation slot put it at
/// time t, ξ_d = ξ_r + p_i, with ξ̇_d and ξ̈_d (inertial), and the reference's Euler angles
/// (what an independently controlled angle follows).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Demand {
    /// t, s.
    pub t: f64,
    /// ξ_d, m.
    pub position: Vector3<f64>,
    /// ξ̇_d, m/s.
    pub velocity: Vector3<f64>,
    /// ξ̈_d, m/s².
    pub acceleration: Vector3<f64>,
    /// The reference's roll, pitch and yaw, rad.
    pub euler: Vector3<f64>,
}

/// What a demanded motion asks that a plant cannot give.
#[derive(Clone, Debug, PartialEq)]
pub struct DemandIssue {
    /// What goes wrong, in words ("pitch −89.9°, at the singularity of roll-pitch-yaw").
    pub what: String,
    /// What in the spec would let the plant follow (fields to set, another reference).
    pub remedy: String,
}

/// What an inner loop sees at one evaluation, over the run's scalar `R`.
pub struct InnerLoopIo<'a, R = f64> {
    /// Simulated time, s.
    pub t: f64,
    /// The agent bus (virtual input, measurements; the inner loop writes the plant inputs here).
    pub agent_bus: &'a mut AgentBus<R>,
    /// The agent's own message, to publish in.
    pub message: &'a mut MessageBus<R>,
}
