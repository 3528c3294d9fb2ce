//! When an accepted state brings something new to an observer that takes discrete updates
//! ([`crate::observer::EdgeObserver::update`]).
//!
//! The engine keeps, on the observer's bus ([`crate::build::UPDATE_MARK`]), what the observer
//! had seen at its last accepted state: how many samples its sampled sensors had taken, and the
//! sending time of the packet its edge held. At the next accepted state the two are compared
//! with what is now, which makes an [`UpdateEvent`]. The marks are part of the run state, so a
//! snapshot restored, or a run stopped and resumed, never takes an update twice.

use crate::clock::SampleClock;
use crate::lane::Real;
use crate::observer::UpdateEvent;

/// The packet time of an edge that no link serves (its messages are continuous: no packets).
pub(crate) const NO_PACKET: f64 = -1.0;

/// Σ (k + 1) over the sampled sensors (periods `periods`), k the index of each one's latest
/// sample at t: it grows exactly when one of them takes a new sample. Exact in an f64.
pub(crate) fn samples_taken(periods: impl Iterator<Item = f64>, t: f64) -> f64 {
    periods.map(|p| (SampleClock::new(p).index_at(t) + 1) as f64).sum()
}

/// The packet mark at x(0), which is computed before the links start: the packet an edge holds
/// at the first step (packet 0, the senders' initial messages) is not a new one.
pub(crate) const PACKET_UNKNOWN: f64 = f64::NAN;

/// What is new since the marks (`mark[0]` the samples taken, `mark[1]` the held packet's
/// sending time), which are then set to what is now. In lanes the marks are the same in every
/// lane (sampling times and packets are the model's), and lane 0's are read.
pub(crate) fn take_event<R: Real>(mark: &mut [R], samples: f64, packet_time: f64) -> UpdateEvent {
    let (seen_samples, seen_packet) = (mark[0].lane(0), mark[1].lane(0));
    let packet = !seen_packet.is_nan() && packet_time != seen_packet;
    let event = UpdateEvent { sample: samples != seen_samples, packet };
    mark[0] = R::splat(samples);
    mark[1] = R::splat(packet_time);
    event
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_event_is_new_samples_or_a_new_packet_once() {
        let mut mark = [0.0; 2];
        // x(0): the first sample of a 30 Hz and a 100 Hz sensor
        take_event(&mut mark, samples_taken([1.0 / 30.0, 0.01].into_iter(), 0.0), PACKET_UNKNOWN);
        assert_eq!(mark[0], 2.0);
        let at = |t: f64| samples_taken([1.0 / 30.0, 0.01].into_iter(), t);
        // the first step's packet is the one held from the start
        assert_eq!(take_event(&mut mark, at(0.0), -1.0), UpdateEvent::default());
        assert_eq!(take_event(&mut mark, at(0.005), -1.0), UpdateEvent::default());
        assert_eq!(take_event(&mut mark, at(0.01), -1.0), UpdateEvent { sample: true, packet: false });
        assert_eq!(take_event(&mut mark, at(0.01), -1.0), UpdateEvent::default(), "once");
        assert_eq!(take_event(&mut mark, at(0.02), 0.015), UpdateEvent { sample: true, packet: true });
        assert_eq!(take_event(&mut mark, at(1.0 / 30.0), 0.015), UpdateEvent { sample: true, packet: false });
        assert_eq!(mark[0], (2 + 4) as f64);
    }
}
