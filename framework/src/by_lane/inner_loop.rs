//! An inner loop for `f64` over four lanes.

use super::{ByLane, LANES, Scratch, put_lane, take_lane, with_lanes_of_state, with_scratch};
use crate::bus::{AgentBus, MessageBus};
use crate::inner_loop::{Demand, DemandIssue, InnerLoop, InnerLoopIo};
use crate::lane::F64x4;

impl InnerLoop<F64x4> for ByLane<'_, dyn InnerLoop + '_> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn init(&self, t: f64, agent_bus: &AgentBus<F64x4>, w: &mut [F64x4]) {
        with_lanes_of_state(agent_bus, w, |bus, w| self.0.init(t, bus, w))
    }

    fn evaluate(&self, io: &mut InnerLoopIo<'_, F64x4>, w: &[F64x4], dw: &mut [F64x4]) {
        with_scratch(|s| {
            let Scratch { x, dx, agent_bus, message, .. } = s;
            for k in 0..LANES {
                take_lane(io.agent_bus.numbers(), k, agent_bus);
                take_lane(io.message.numbers(), k, message);
                take_lane(w, k, x);
                take_lane(dw, k, dx);
                self.0.evaluate(
                    &mut InnerLoopIo {
                        t: io.t,
                        agent_bus: AgentBus::of_mut(agent_bus),
                        message: MessageBus::of_mut(message),
                    },
                    x,
                    dx,
                );
                put_lane(agent_bus, k, io.agent_bus.numbers_mut());
                put_lane(message, k, io.message.numbers_mut());
                put_lane(dx, k, dw);
            }
        })
    }

    fn demand_issue(&self, demand: &Demand) -> Option<DemandIssue> {
        self.0.demand_issue(demand)
    }
}
