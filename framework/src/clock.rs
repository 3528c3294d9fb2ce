//! A sampling clock: the fixed grid t_k = k T on which a sampled part (a camera at 30 Hz, a
//! network that sends at 50 Hz) takes its samples.
//!
//! The run loop lands on every grid time ([`Network::next_sample_time`](crate::network::Network::next_sample_time)),
//! and a part asks the clock which sample a time belongs to. Both use the same rounding, so a
//! time the run landed on (computed as `k as f64 * T`) is sample k even when `t / T` falls a
//! rounding error below k.

/// The grid t_k = k T, k = 0, 1, 2, ...
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleClock {
    period: f64,
}

/// How far below an integer t / T may fall and still count as that sample (in samples).
const INDEX_SLACK: f64 = 1e-6;

impl SampleClock {
    /// A clock of period `period` > 0, s.
    pub fn new(period: f64) -> Self {
        debug_assert!(period > 0.0 && period.is_finite());
        SampleClock { period }
    }

    /// A clock of `rate` samples per second.
    pub fn from_rate(rate: f64) -> Self {
        Self::new(1.0 / rate)
    }

    /// T, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The index k of the latest sample at or before t: t_k ≤ t < t_{k+1}.
    pub fn index_at(&self, t: f64) -> u64 {
        (t / self.period + INDEX_SLACK).floor().max(0.0) as u64
    }

    /// t_k.
    pub fn time_of(&self, k: u64) -> f64 {
        k as f64 * self.period
    }

    /// The first grid time after t (t itself excluded, also when t is a grid time).
    pub fn next_after(&self, t: f64) -> f64 {
        self.time_of(self.index_at(t) + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_times_belong_to_their_own_sample_and_the_next_one_follows() {
        let c = SampleClock::from_rate(30.0);
        for k in [0u64, 1, 2, 3, 29, 30, 31, 299, 300, 3001] {
            let t = c.time_of(k);
            assert_eq!(c.index_at(t), k, "t = {t}");
            assert_eq!(c.index_at(t + 0.5 * c.period()), k);
            assert_eq!(c.next_after(t), c.time_of(k + 1));
        }
        assert_eq!(c.index_at(0.1), 3); // 1/30 · 3 = 0.1 exactly in reals
    }
}
