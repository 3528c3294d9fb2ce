//! A protocol for `f64` over four lanes: each lane sees its own neighbours' numbers.

use super::{ByLane, LANES, Scratch, put_lane, take_lane, with_lanes_of_state, with_scratch};
use crate::bus::{AgentBus, MessageBus};
use crate::lane::F64x4;
use crate::protocol::{AngleConsensus, ListedNeighbor, Neighbors, Protocol, ProtocolIo};

/// Lane `k` of every neighbour in `neighbors`, copied into `numbers` and listed in `listed`.
fn list_lane(neighbors: &Neighbors<'_, F64x4>, k: usize, numbers: &mut Vec<f64>, listed: &mut Vec<ListedNeighbor>) {
    numbers.clear();
    listed.clear();
    for n in neighbors.iter() {
        let edge_start = numbers.len();
        numbers.extend(n.edge_bus.numbers().iter().map(|v| v.0[k]));
        let message_start = numbers.len();
        n.message.resolve_lane(k, numbers);
        listed.push(ListedNeighbor {
            weight: n.weight,
            is_reference: n.is_reference,
            fresh: n.message.is_fresh(),
            sent: n.message.sent_at(),
            edge_bus: (edge_start, message_start - edge_start),
            message: (message_start, numbers.len() - message_start),
        });
    }
}

impl Protocol<F64x4> for ByLane<'_, dyn Protocol + '_> {
    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn init(&self, t: f64, agent_bus: &AgentBus<F64x4>, z: &mut [F64x4]) {
        with_lanes_of_state(agent_bus, z, |bus, z| self.0.init(t, bus, z))
    }

    fn evaluate(&self, io: &mut ProtocolIo<'_, F64x4>, z: &[F64x4], dz: &mut [F64x4]) {
        with_scratch(|s| {
            let Scratch { x, dx, agent_bus, message, neighbors, listed, none, .. } = s;
            for k in 0..LANES {
                take_lane(io.agent_bus.numbers(), k, agent_bus);
                take_lane(io.message.numbers(), k, message);
                take_lane(z, k, x);
                take_lane(dz, k, dx);
                list_lane(&io.neighbors, k, neighbors, listed);
                let longest = listed.iter().map(|n| n.message.1).max().unwrap_or(0);
                let none = Scratch::none(none, longest);
                self.0.evaluate(
                    &mut ProtocolIo {
                        t: io.t,
                        agent_bus: AgentBus::of_mut(agent_bus),
                        neighbors: Neighbors::listed(listed, neighbors, none),
                        message: MessageBus::of_mut(message),
                    },
                    x,
                    dx,
                );
                put_lane(agent_bus, k, io.agent_bus.numbers_mut());
                put_lane(message, k, io.message.numbers_mut());
                put_lane(dx, k, dz);
            }
        })
    }

    fn angle_consensus(&self) -> Option<AngleConsensus> {
        self.0.angle_consensus()
    }
}
