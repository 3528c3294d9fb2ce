//! Observers for `f64` over four lanes.

use super::{ByLane, LANES, Scratch, put_lane, take_lane, with_lanes_of_state, with_scratch};
use crate::bus::{AgentBus, EdgeBus};
use crate::lane::F64x4;
use crate::observer::{AgentObserver, EdgeIo, EdgeObserver, UpdateEvent};
use crate::signal::MessageView;

/// The buffers lane `k` of an edge's io is copied into.
struct LaneIo<'s> {
    agent_bus: &'s mut Vec<f64>,
    edge_bus: &'s mut Vec<f64>,
    message: &'s mut Vec<f64>,
    none: &'s mut Vec<bool>,
}

impl LaneIo<'_> {
    fn of(s: &mut Scratch) -> (LaneIo<'_>, &mut Vec<f64>, &mut Vec<f64>) {
        let Scratch { x, dx, agent_bus, edge_bus, neighbors, none, .. } = s;
        (LaneIo { agent_bus, edge_bus, message: neighbors, none }, x, dx)
    }

    /// Calls `f` with lane `k` of `io`: its buses and the sender's message (as the receiver
    /// sees it) copied into the buffers. The lane's edge bus stays in `edge_bus`.
    fn call(&mut self, io: &EdgeIo<'_, F64x4>, k: usize, f: impl FnOnce(&mut EdgeIo<'_>)) {
        take_lane(io.agent_bus.numbers(), k, self.agent_bus);
        take_lane(io.edge_bus.numbers(), k, self.edge_bus);
        self.message.clear();
        io.neighbor.resolve_lane(k, self.message);
        f(&mut EdgeIo {
            t: io.t,
            agent_bus: AgentBus::of(self.agent_bus),
            edge_bus: EdgeBus::of_mut(self.edge_bus),
            neighbor: MessageView::resolved(
                self.message,
                Scratch::none(self.none, self.message.len()),
                io.neighbor.is_fresh(),
                io.neighbor.sent_at(),
            ),
        });
    }
}

impl EdgeObserver<F64x4> for ByLane<'_, dyn EdgeObserver + '_> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn init(&self, io: &EdgeIo<'_, F64x4>, z: &mut [F64x4]) {
        with_scratch(|s| {
            let (mut lane, zk, _) = LaneIo::of(s);
            for k in 0..LANES {
                take_lane(z, k, zk);
                lane.call(io, k, |io| self.0.init(io, zk));
                put_lane(zk, k, z);
            }
        })
    }

    fn restart(&self, io: &EdgeIo<'_, F64x4>, z: &mut [F64x4]) {
        with_scratch(|s| {
            let (mut lane, zk, _) = LaneIo::of(s);
            for k in 0..LANES {
                take_lane(z, k, zk);
                lane.call(io, k, |io| self.0.restart(io, zk));
                put_lane(zk, k, z);
            }
        })
    }

    fn evaluate(&self, io: &mut EdgeIo<'_, F64x4>, z: &[F64x4], dz: &mut [F64x4]) {
        with_scratch(|s| {
            let (mut lane, zk, dzk) = LaneIo::of(s);
            for k in 0..LANES {
                take_lane(z, k, zk);
                take_lane(dz, k, dzk);
                lane.call(io, k, |io| self.0.evaluate(io, zk, dzk));
                put_lane(dzk, k, dz);
                put_lane(lane.edge_bus, k, io.edge_bus.numbers_mut());
            }
        })
    }

    fn takes_updates(&self) -> bool {
        self.0.takes_updates()
    }

    fn update(&self, io: &EdgeIo<'_, F64x4>, event: UpdateEvent, z: &mut [F64x4]) {
        with_scratch(|s| {
            let (mut lane, zk, _) = LaneIo::of(s);
            for k in 0..LANES {
                take_lane(z, k, zk);
                lane.call(io, k, |io| self.0.update(io, event, zk));
                put_lane(zk, k, z);
            }
        })
    }
}

impl AgentObserver<F64x4> for ByLane<'_, dyn AgentObserver + '_> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn init(&self, t: f64, agent_bus: &AgentBus<F64x4>, z: &mut [F64x4]) {
        with_lanes_of_state(agent_bus, z, |bus, z| self.0.init(t, bus, z))
    }

    fn evaluate(&self, t: f64, agent_bus: &mut AgentBus<F64x4>, z: &[F64x4], dz: &mut [F64x4]) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                take_lane(z, k, &mut s.x);
                take_lane(dz, k, &mut s.dx);
                self.0.evaluate(t, AgentBus::of_mut(&mut s.agent_bus), &s.x, &mut s.dx);
                put_lane(&s.agent_bus, k, agent_bus.numbers_mut());
                put_lane(&s.dx, k, dz);
            }
        })
    }

    fn takes_updates(&self) -> bool {
        self.0.takes_updates()
    }

    fn update(&self, t: f64, agent_bus: &AgentBus<F64x4>, event: UpdateEvent, z: &mut [F64x4]) {
        with_lanes_of_state(agent_bus, z, |bus, z| self.0.update(t, bus, event, z))
    }
}
