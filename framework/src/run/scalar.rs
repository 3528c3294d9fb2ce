//! The scalars a run is computed in, and how the engine reaches a part over each.
//!
//! The engine is written once over [`RunScalar`]: `f64` for one run, [`F64x4`] for four runs of
//! one model side by side. A model's parts are built for `f64` (`Box<dyn Plant>`); over
//! [`F64x4`] the engine calls a part's own lane form when it has one (`in_lanes`, a part
//! written once over any [`Real`](crate::lane::Real)) and otherwise the part itself, lane by
//! lane ([`ByLane`]).

use super::stage_state::{rk4_update, rk4_update_flat, stage_state, stage_state_flat};
use crate::body::BodyState;
use crate::bus::MessageBus;
use crate::by_lane::ByLane;
use crate::inner_loop::InnerLoop;
use crate::lane::{Dual4, F64x4, Real};
use crate::observer::{AgentObserver, EdgeObserver};
use crate::plant::Plant;
use crate::protocol::Protocol;
use crate::reference::Reference;
use crate::sensor::{EdgeSensor, Sensor};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for crate::lane::F64x4 {}
    impl Sealed for crate::lane::Dual4 {}
}

/// A scalar the engine runs a model in: `f64` (one run), [`F64x4`] (four runs side by side) or
/// [`Dual4`] (one run with its derivatives with respect to four parameters). Each `with_*` hands
/// `f` the part over this scalar.
pub trait RunScalar: Real + sealed::Sealed {
    /// The plant over this scalar.
    fn with_plant<T>(p: &dyn Plant, f: impl FnOnce(&dyn Plant<Self>) -> T) -> T;
    /// An on-board sensor over this scalar.
    fn with_sensor<T>(s: &dyn Sensor, f: impl FnOnce(&dyn Sensor<Self>) -> T) -> T;
    /// An edge sensor over this scalar.
    fn with_edge_sensor<T>(s: &dyn EdgeSensor, f: impl FnOnce(&dyn EdgeSensor<Self>) -> T) -> T;
    /// An edge observer over this scalar.
    fn with_edge_observer<T>(o: &dyn EdgeObserver, f: impl FnOnce(&dyn EdgeObserver<Self>) -> T) -> T;
    /// An agent observer over this scalar.
    fn with_agent_observer<T>(o: &dyn AgentObserver, f: impl FnOnce(&dyn AgentObserver<Self>) -> T) -> T;
    /// A protocol over this scalar.
    fn with_protocol<T>(p: &dyn Protocol, f: impl FnOnce(&dyn Protocol<Self>) -> T) -> T;
    /// An inner loop over this scalar.
    fn with_inner_loop<T>(l: &dyn InnerLoop, f: impl FnOnce(&dyn InnerLoop<Self>) -> T) -> T;
    /// A reference at t (the model's, the same in every lane), its message and body over this
    /// scalar.
    fn evaluate_reference(r: &dyn Reference, t: f64, message: &mut MessageBus<Self>) -> BodyState<Self>;

    /// An agent's stage state and RK4 sum ([`stage_state`]): over lanes, compiled four-wide
    /// (phases 1 and 2 call it out of the evaluation's wide closure); for one run, the loop
    /// itself.
    #[inline(always)]
    fn stage_state(y: &mut [Self], sum: &mut [Self], x: &[Self], k: &[Self], ch: f64, weight: f64, restart: bool) {
        stage_state(y, sum, x, k, ch, weight, restart)
    }

    /// The last update of an RK4 step on an agent's block ([`rk4_update`]): over lanes, compiled
    /// four-wide (phase 2 calls it out of the evaluation's wide closure); for one run, the loop.
    #[inline(always)]
    fn rk4_update(x: &mut [Self], sum: &[Self], k: &[Self], h6: f64) {
        rk4_update(x, sum, k, h6)
    }
}

impl RunScalar for f64 {
    #[inline(always)]
    fn with_plant<T>(p: &dyn Plant, f: impl FnOnce(&dyn Plant) -> T) -> T {
        f(p)
    }
    #[inline(always)]
    fn with_sensor<T>(s: &dyn Sensor, f: impl FnOnce(&dyn Sensor) -> T) -> T {
        f(s)
    }
    #[inline(always)]
    fn with_edge_sensor<T>(s: &dyn EdgeSensor, f: impl FnOnce(&dyn EdgeSensor) -> T) -> T {
        f(s)
    }
    #[inline(always)]
    fn with_edge_observer<T>(o: &dyn EdgeObserver, f: impl FnOnce(&dyn EdgeObserver) -> T) -> T {
        f(o)
    }
    #[inline(always)]
    fn with_agent_observer<T>(o: &dyn AgentObserver, f: impl FnOnce(&dyn AgentObserver) -> T) -> T {
        f(o)
    }
    #[inline(always)]
    fn with_protocol<T>(p: &dyn Protocol, f: impl FnOnce(&dyn Protocol) -> T) -> T {
        f(p)
    }
    #[inline(always)]
    fn with_inner_loop<T>(l: &dyn InnerLoop, f: impl FnOnce(&dyn InnerLoop) -> T) -> T {
        f(l)
    }
    #[inline(always)]
    fn evaluate_reference(r: &dyn Reference, t: f64, message: &mut MessageBus) -> BodyState {
        r.evaluate(t, message)
    }
}

/// The part's own lane form, or the part lane by lane.
macro_rules! in_lanes_or_by_lane {
    ($part:expr, $f:expr) => {
        match $part.in_lanes() {
            Some(own) => $f(own),
            None => $f(&ByLane($part)),
        }
    };
}

impl RunScalar for F64x4 {
    #[inline]
    fn with_plant<T>(p: &dyn Plant, f: impl FnOnce(&dyn Plant<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(p, f)
    }
    #[inline]
    fn with_sensor<T>(s: &dyn Sensor, f: impl FnOnce(&dyn Sensor<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(s, f)
    }
    #[inline]
    fn with_edge_sensor<T>(s: &dyn EdgeSensor, f: impl FnOnce(&dyn EdgeSensor<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(s, f)
    }
    #[inline]
    fn with_edge_observer<T>(o: &dyn EdgeObserver, f: impl FnOnce(&dyn EdgeObserver<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(o, f)
    }
    #[inline]
    fn with_agent_observer<T>(o: &dyn AgentObserver, f: impl FnOnce(&dyn AgentObserver<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(o, f)
    }
    #[inline]
    fn with_protocol<T>(p: &dyn Protocol, f: impl FnOnce(&dyn Protocol<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(p, f)
    }
    #[inline]
    fn with_inner_loop<T>(l: &dyn InnerLoop, f: impl FnOnce(&dyn InnerLoop<F64x4>) -> T) -> T {
        in_lanes_or_by_lane!(l, f)
    }
    fn evaluate_reference(r: &dyn Reference, t: f64, message: &mut MessageBus<F64x4>) -> BodyState<F64x4> {
        crate::by_lane::reference_in_lanes(r, t, message)
    }
    /// Over the lanes' doubles laid flat ([`F64x4::flat`]): each double takes the operations of
    /// its run's `f64`, in a loop the compiler packs four-wide and unrolls (a loop over the values,
    /// one per iteration, took more instructions than four runs alone).
    #[inline]
    fn stage_state(y: &mut [Self], sum: &mut [Self], x: &[Self], k: &[Self], ch: f64, weight: f64, restart: bool) {
        let (y, sum, x, k) = (F64x4::flat_mut(y), F64x4::flat_mut(sum), F64x4::flat(x), F64x4::flat(k));
        Self::wide(
            #[inline(always)]
            || stage_state_flat(y, sum, x, k, ch, weight, restart),
        )
    }
    /// Over the lanes' doubles laid flat, as [`stage_state`](RunScalar::stage_state).
    #[inline]
    fn rk4_update(x: &mut [Self], sum: &[Self], k: &[Self], h6: f64) {
        let (x, sum, k) = (F64x4::flat_mut(x), F64x4::flat(sum), F64x4::flat(k));
        Self::wide(
            #[inline(always)]
            || rk4_update_flat(x, sum, k, h6),
        )
    }
}

/// The part's own dual form. A sensitivity run checks that every part has one before it starts
/// ([`crate::model::Model::part_without_duals`]), so the `None` arm is never reached from a spec.
macro_rules! in_duals {
    ($part:expr, $f:expr) => {
        match $part.in_duals() {
            Some(own) => $f(own),
            None => panic!("{}", NO_DUAL_FORM),
        }
    };
}

const NO_DUAL_FORM: &str = "a part without a dual form reached a sensitivity run: \
    `Model::part_without_duals` is checked before one starts";

impl RunScalar for Dual4 {
    #[inline]
    fn with_plant<T>(p: &dyn Plant, f: impl FnOnce(&dyn Plant<Dual4>) -> T) -> T {
        in_duals!(p, f)
    }
    #[inline]
    fn with_sensor<T>(s: &dyn Sensor, f: impl FnOnce(&dyn Sensor<Dual4>) -> T) -> T {
        in_duals!(s, f)
    }
    #[inline]
    fn with_edge_sensor<T>(s: &dyn EdgeSensor, f: impl FnOnce(&dyn EdgeSensor<Dual4>) -> T) -> T {
        in_duals!(s, f)
    }
    #[inline]
    fn with_edge_observer<T>(o: &dyn EdgeObserver, f: impl FnOnce(&dyn EdgeObserver<Dual4>) -> T) -> T {
        in_duals!(o, f)
    }
    #[inline]
    fn with_agent_observer<T>(o: &dyn AgentObserver, f: impl FnOnce(&dyn AgentObserver<Dual4>) -> T) -> T {
        in_duals!(o, f)
    }
    #[inline]
    fn with_protocol<T>(p: &dyn Protocol, f: impl FnOnce(&dyn Protocol<Dual4>) -> T) -> T {
        in_duals!(p, f)
    }
    #[inline]
    fn with_inner_loop<T>(l: &dyn InnerLoop, f: impl FnOnce(&dyn InnerLoop<Dual4>) -> T) -> T {
        in_duals!(l, f)
    }
    /// The reference carries no derivative: its message and body are constants.
    fn evaluate_reference(r: &dyn Reference, t: f64, message: &mut MessageBus<Dual4>) -> BodyState<Dual4> {
        crate::by_lane::with_scratch(|s| {
            s.message.clear();
            s.message.extend(message.numbers().iter().map(|d| d.value));
            let body = r.evaluate(t, MessageBus::of_mut(&mut s.message));
            for (d, &v) in message.numbers_mut().iter_mut().zip(&s.message) {
                *d = Dual4::constant(v);
            }
            BodyState::splat(&body)
        })
    }
}
