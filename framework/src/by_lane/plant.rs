//! A plant for `f64` over four lanes.

use super::{ByLane, LANES, join_bodies, put_lane, take_lane, with_scratch};
use crate::body::BodyState;
use crate::bus::{AgentBus, MessageBus};
use crate::capability::{Capabilities, Provider};
use crate::error::BuildError;
use crate::lane::F64x4;
use crate::plant::{InitialCondition, Plant};

impl Provider for ByLane<'_, dyn Plant + '_> {
    fn capabilities(&self) -> Capabilities {
        self.0.capabilities()
    }
}

impl Plant<F64x4> for ByLane<'_, dyn Plant + '_> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn state_labels(&self) -> Vec<String> {
        self.0.state_labels()
    }

    fn initial_state(&self, init: &InitialCondition, x: &mut [f64]) -> Result<(), BuildError> {
        self.0.initial_state(init, x)
    }

    fn body(&self, x: &[F64x4]) -> BodyState<F64x4> {
        with_scratch(|s| {
            let bodies: [BodyState; LANES] = std::array::from_fn(|k| {
                take_lane(x, k, &mut s.x);
                self.0.body(&s.x)
            });
            join_bodies(&bodies)
        })
    }

    fn publish_state(&self, x: &[F64x4], body: &BodyState<F64x4>, message: &mut MessageBus<F64x4>) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(x, k, &mut s.x);
                take_lane(message.numbers(), k, &mut s.message);
                self.0.publish_state(&s.x, &body.lane(k), MessageBus::of_mut(&mut s.message));
                put_lane(&s.message, k, message.numbers_mut());
            }
        })
    }

    fn visual(&self) -> crate::visual::Visual {
        self.0.visual()
    }

    fn measure_state(&self, x: &[F64x4], agent_bus: &mut AgentBus<F64x4>) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(x, k, &mut s.x);
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                self.0.measure_state(&s.x, AgentBus::of_mut(&mut s.agent_bus));
                put_lane(&s.agent_bus, k, agent_bus.numbers_mut());
            }
        })
    }

    fn observe(
        &self,
        x: &[F64x4],
        message: &mut MessageBus<F64x4>,
        agent_bus: &mut AgentBus<F64x4>,
        body: &mut BodyState<F64x4>,
    ) {
        with_scratch(|s| {
            let bodies: [BodyState; LANES] = std::array::from_fn(|k| {
                take_lane(x, k, &mut s.x);
                take_lane(message.numbers(), k, &mut s.message);
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                let mut body = BodyState::default();
                self.0.observe(&s.x, MessageBus::of_mut(&mut s.message), AgentBus::of_mut(&mut s.agent_bus), &mut body);
                put_lane(&s.message, k, message.numbers_mut());
                put_lane(&s.agent_bus, k, agent_bus.numbers_mut());
                body
            });
            *body = join_bodies(&bodies);
        })
    }

    fn derivative(
        &self,
        t: f64,
        x: &[F64x4],
        agent_bus: &AgentBus<F64x4>,
        dx: &mut [F64x4],
        message: &mut MessageBus<F64x4>,
    ) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(x, k, &mut s.x);
                take_lane(dx, k, &mut s.dx);
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                take_lane(message.numbers(), k, &mut s.message);
                self.0.derivative(t, &s.x, AgentBus::of(&s.agent_bus), &mut s.dx, MessageBus::of_mut(&mut s.message));
                put_lane(&s.dx, k, dx);
                put_lane(&s.message, k, message.numbers_mut());
            }
        })
    }

    fn provide(&self, capabilities: &mut Capabilities) {
        self.0.provide(capabilities)
    }
}
