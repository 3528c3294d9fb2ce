//! Sensors for `f64` over four lanes: each lane measures with its own run's keys.

use super::{ByLane, LANES, put_lane, take_lane, with_scratch};
use crate::body::BodyState;
use crate::bus::{AgentBus, EdgeBus};
use crate::lane::F64x4;
use crate::sensor::{EdgeSensor, MeasureContext, Sensor};

/// Lane `k`'s context.
fn lane_context(at: &MeasureContext<[u64; LANES]>, k: usize) -> MeasureContext {
    MeasureContext { t: at.t, accepted: at.accepted, own: at.own[k], other: at.other[k] }
}

impl Sensor<F64x4> for ByLane<'_, dyn Sensor + '_> {
    fn measure(&self, t: f64, body: &BodyState<F64x4>, agent_bus: &mut AgentBus<F64x4>) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                self.0.measure(t, &body.lane(k), AgentBus::of_mut(&mut s.agent_bus));
                put_lane(&s.agent_bus, k, agent_bus.numbers_mut());
            }
        })
    }

    fn measure_in(&self, at: &MeasureContext<[u64; LANES]>, body: &BodyState<F64x4>, agent_bus: &mut AgentBus<F64x4>) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
                self.0.measure_in(&lane_context(at, k), &body.lane(k), AgentBus::of_mut(&mut s.agent_bus));
                put_lane(&s.agent_bus, k, agent_bus.numbers_mut());
            }
        })
    }

    fn sample_period(&self) -> Option<f64> {
        self.0.sample_period()
    }
}

impl EdgeSensor<F64x4> for ByLane<'_, dyn EdgeSensor + '_> {
    fn measure(&self, t: f64, own: &BodyState<F64x4>, other: &BodyState<F64x4>, edge_bus: &mut EdgeBus<F64x4>) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(edge_bus.numbers(), k, &mut s.edge_bus);
                self.0.measure(t, &own.lane(k), &other.lane(k), EdgeBus::of_mut(&mut s.edge_bus));
                put_lane(&s.edge_bus, k, edge_bus.numbers_mut());
            }
        })
    }

    fn measure_in(
        &self,
        at: &MeasureContext<[u64; LANES]>,
        own: &BodyState<F64x4>,
        other: &BodyState<F64x4>,
        edge_bus: &mut EdgeBus<F64x4>,
    ) {
        with_scratch(|s| {
            for k in 0..LANES {
                take_lane(edge_bus.numbers(), k, &mut s.edge_bus);
                self.0.measure_in(&lane_context(at, k), &own.lane(k), &other.lane(k), EdgeBus::of_mut(&mut s.edge_bus));
                put_lane(&s.edge_bus, k, edge_bus.numbers_mut());
            }
        })
    }

    fn sample_period(&self) -> Option<f64> {
        self.0.sample_period()
    }
}
