//! Parts written for `f64` alone, run in lanes one lane at a time.
//!
//! A run in lanes ([`crate::lane`]) calls each part over [`F64x4`]. A part written once over any
//! [`Real`](crate::lane::Real) gives its own lane form (`in_lanes` of its trait); a part written
//! for `f64` only (a user's plugin from before lanes, or one whose math has no lane form yet) is
//! wrapped in [`ByLane`]: for each of the four lanes, lane k of every number the part reads is
//! copied into `f64` buffers, the part is called as in a run of its own, and what it wrote is
//! copied back into lane k. Each lane thus sees exactly the numbers of its own run, and the
//! result is that run's bit for bit; the copies cost time, not correctness.
//!
//! The buffers are the calling thread's, kept between calls ([`with_scratch`]): after the first
//! evaluation nothing is allocated.

mod inner_loop;
mod observer;
mod plant;
mod protocol;
mod sensor;

#[cfg(test)]
mod tests;

use std::cell::RefCell;

use crate::body::BodyState;
use crate::lane::F64x4;

/// An `f64` part seen as a part over four lanes: `ByLane(part)` implements the part's trait over
/// [`F64x4`] by calling `part` once per lane.
pub struct ByLane<'a, P: ?Sized>(pub &'a P);

/// How many lanes an [`F64x4`] holds.
pub(crate) const LANES: usize = 4;

/// The copies of one call: one lane's numbers in `f64`.
#[derive(Default)]
pub(crate) struct Scratch {
    pub x: Vec<f64>,
    pub dx: Vec<f64>,
    pub agent_bus: Vec<f64>,
    pub edge_bus: Vec<f64>,
    pub message: Vec<f64>,
    /// The neighbours' (or the edge's sender's) numbers, as the receiver sees them.
    pub neighbors: Vec<f64>,
    pub listed: Vec<crate::protocol::ListedNeighbor>,
    /// All false: no number of a resolved message is read elsewhere
    /// (`MessageView::resolved`).
    pub none: Vec<bool>,
}

impl Scratch {
    /// At least `len` falses.
    pub fn none(none: &mut Vec<bool>, len: usize) -> &[bool] {
        if none.len() < len {
            none.resize(len, false);
        }
        none
    }
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch buffers.
pub(crate) fn with_scratch<T>(f: impl FnOnce(&mut Scratch) -> T) -> T {
    SCRATCH.with(|scratch| f(&mut scratch.borrow_mut()))
}

/// For each lane k, `f` with lane k of `agent_bus` (read only) and of `z`, which is written
/// back: the initialisations and discrete updates of the parts with a state of their own.
pub(crate) fn with_lanes_of_state(
    agent_bus: &crate::bus::AgentBus<F64x4>,
    z: &mut [F64x4],
    mut f: impl FnMut(&crate::bus::AgentBus, &mut [f64]),
) {
    with_scratch(|s| {
        for k in 0..LANES {
            take_lane(agent_bus.numbers(), k, &mut s.agent_bus);
            take_lane(z, k, &mut s.x);
            f(crate::bus::AgentBus::of(&s.agent_bus), &mut s.x);
            put_lane(&s.x, k, z);
        }
    })
}

/// Lane `k` of `lanes`, into `out` (emptied first).
#[inline]
pub(crate) fn take_lane(lanes: &[F64x4], k: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend(lanes.iter().map(|v| v.0[k]));
}

/// `numbers` written into lane `k` of `lanes`.
#[inline]
pub(crate) fn put_lane(numbers: &[f64], k: usize, lanes: &mut [F64x4]) {
    debug_assert_eq!(numbers.len(), lanes.len());
    for (lane, &v) in lanes.iter_mut().zip(numbers) {
        lane.0[k] = v;
    }
}

/// A reference (a function of time, the same in every lane) at t: evaluated once, its message
/// and body the same in every lane.
pub(crate) fn reference_in_lanes(
    reference: &dyn crate::reference::Reference,
    t: f64,
    message: &mut crate::bus::MessageBus<F64x4>,
) -> BodyState<F64x4> {
    with_scratch(|s| {
        take_lane(message.numbers(), 0, &mut s.message);
        let body = reference.evaluate(t, crate::bus::MessageBus::of_mut(&mut s.message));
        for (lane, &v) in message.numbers_mut().iter_mut().zip(&s.message) {
            *lane = F64x4::new([v; LANES]);
        }
        // the same body in every lane
        BodyState::splat(&body)
    })
}

/// Four bodies, one per lane, as one body over lanes.
pub(crate) fn join_bodies(bodies: &[BodyState; LANES]) -> BodyState<F64x4> {
    let join = |f: &dyn Fn(&BodyState) -> &[f64], out: &mut [F64x4]| {
        for (k, body) in bodies.iter().enumerate() {
            for (lane, &v) in out.iter_mut().zip(f(body)) {
                lane.0[k] = v;
            }
        }
    };
    let mut body = BodyState::<F64x4>::default();
    join(&|b| b.position.as_slice(), body.position.as_mut_slice());
    join(&|b| b.rotation.as_slice(), body.rotation.as_mut_slice());
    join(&|b| b.euler.as_slice(), body.euler.as_mut_slice());
    join(&|b| b.velocity.as_slice(), body.velocity.as_mut_slice());
    join(&|b| b.angular_velocity.as_slice(), body.angular_velocity.as_mut_slice());
    body
}
