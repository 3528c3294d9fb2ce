//! Communication links: how the messages of the edges between agents travel (sent at a rate,
//! delayed, lost), as a spec (`topology: (link: (...))`) and as the draws of one packet.
//!
//! Sender j sends its message (every signal it publishes) at t_m: the start of every step, or
//! m / rate with a `rate`. On the edge i←j the packet m arrives at t_m + d_m, or never when it is
//! lost; the receiver uses the newest packet that has arrived (so a late packet never replaces a
//! newer one), and holds it while newer ones are lost. Its age t − t_m is on the edge bus
//! (`message_age`) for the laws and the recording. The engine's side is `network/links.rs`.
//!
//! Loss models (per edge, per packet):
//! - Bernoulli(p): each packet is lost with probability p, independently.
//! - Gilbert–Elliott: a two-state Markov chain per edge, moved once per packet (good → bad with
//!   probability `enter_bad`, bad → good with `leave_bad`); a packet is lost with probability
//!   `loss_good` or `loss_bad` in the state it finds. With `loss_good = 0` and `loss_bad = 1`,
//!   the stationary loss rate is enter_bad / (enter_bad + leave_bad) and the bursts of losses
//!   last 1 / leave_bad packets on average.
//!
//! Draws are counter-based ([`crate::random::uniform_at`]) on the edge's key (its two ends'
//! names and the run's seed) and the packet's number: the same seed gives the same losses and
//! delays on any number of threads.

use serde::{Deserialize, Serialize};

use crate::random::uniform_at;

/// How the messages of every edge between agents travel. The default is the ideal link: a
/// message on every evaluation, no delay, no loss (and then the engine takes its exact path).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Packets per second, Hz (default: one at the start of every step).
    #[serde(default)]
    pub rate: Option<f64>,
    /// The delay of a packet.
    #[serde(default)]
    pub delay: Delay,
    /// Which packets are lost.
    #[serde(default)]
    pub loss: Loss,
}

/// The delay of a packet, s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Delay {
    /// Every packet takes this long.
    Constant(f64),
    /// Each packet takes a time drawn uniformly in [min, max].
    Uniform {
        /// s
        min: f64,
        /// s
        max: f64,
    },
}

impl Default for Delay {
    fn default() -> Self {
        Delay::Constant(0.0)
    }
}

/// Which packets are lost.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Loss {
    /// None.
    #[default]
    None,
    /// Each with probability p, independently.
    Bernoulli(f64),
    /// In bursts: a Gilbert–Elliott channel per edge (see the module documentation).
    GilbertElliott {
        /// P(good → bad) per packet.
        enter_bad: f64,
        /// P(bad → good) per packet.
        leave_bad: f64,
        /// P(lost) in the good state.
        #[serde(default)]
        loss_good: f64,
        /// P(lost) in the bad state.
        #[serde(default = "one")]
        loss_bad: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// The largest delay a link may have, s (its packets are kept until they arrive).
pub const MAX_DELAY: f64 = 10.0;
/// The highest packet rate, Hz.
pub const MAX_RATE: f64 = 1e6;

impl LinkSpec {
    /// Whether the link is the ideal one (no rate, delay or loss).
    pub fn is_ideal(&self) -> bool {
        *self == LinkSpec::default()
    }

    /// Checks the numbers: the field at fault and what would be valid.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |field: &str, what: String| Err((field.to_string(), what));
        if let Some(r) = self.rate
            && !(r.is_finite() && r > 0.0 && r <= MAX_RATE)
        {
            return bad("rate", format!("must be a number of packets per second in (0, 10^6], got {r}"));
        }
        let delay_ok = |d: f64| d.is_finite() && (0.0..=MAX_DELAY).contains(&d);
        match self.delay {
            Delay::Constant(d) if !delay_ok(d) => {
                return bad("delay", format!("must be a time in [0, {MAX_DELAY}] s, got {d}"));
            }
            Delay::Uniform { min, max } if !(delay_ok(min) && delay_ok(max) && min <= max) => {
                return bad("delay", format!("needs 0 ≤ min ≤ max ≤ {MAX_DELAY} s, got min {min}, max {max}"));
            }
            _ => {}
        }
        let p_ok = |p: f64| (0.0..=1.0).contains(&p);
        match self.loss {
            Loss::Bernoulli(p) if !p_ok(p) => bad("loss", format!("a probability must be in [0, 1], got {p}")),
            Loss::GilbertElliott { enter_bad, leave_bad, loss_good, loss_bad }
                if ![enter_bad, leave_bad, loss_good, loss_bad].iter().all(|p| p_ok(*p)) =>
            {
                bad(
                    "loss",
                    format!(
                        "probabilities must be in [0, 1], got enter_bad {enter_bad}, leave_bad {leave_bad}, loss_good {loss_good}, loss_bad {loss_bad}"
                    ),
                )
            }
            _ => Ok(()),
        }
    }

    /// The largest delay of a packet, s.
    pub fn max_delay(&self) -> f64 {
        match self.delay {
            Delay::Constant(d) => d,
            Delay::Uniform { max, .. } => max,
        }
    }

    /// The delay of packet m on the edge of key `key`, s.
    pub fn delay_of(&self, key: u64, m: u64) -> f64 {
        match self.delay {
            Delay::Constant(d) => d,
            Delay::Uniform { min, max } => min + (max - min) * uniform_at(key, m, LANE_DELAY),
        }
    }

    /// Whether packet m on the edge of key `key` is lost, moving the edge's Gilbert–Elliott
    /// state `bad` (call once per packet, in order).
    pub fn lost(&self, key: u64, m: u64, bad: &mut bool) -> bool {
        match self.loss {
            Loss::None => false,
            Loss::Bernoulli(p) => uniform_at(key, m, LANE_LOSS) < p,
            Loss::GilbertElliott { enter_bad, leave_bad, loss_good, loss_bad } => {
                let u = uniform_at(key, m, LANE_STATE);
                *bad = if *bad { u >= leave_bad } else { u < enter_bad };
                uniform_at(key, m, LANE_LOSS) < if *bad { loss_bad } else { loss_good }
            }
        }
    }
}

const LANE_DELAY: u64 = 0;
const LANE_LOSS: u64 = 1;
const LANE_STATE: u64 = 2;

#[cfg(test)]
mod tests {
    use super::*;

    fn loss_rate(link: &LinkSpec, n: u64) -> (f64, f64) {
        let mut bad = false;
        let (mut lost, mut bursts) = (0u64, 0u64);
        let mut previous = false;
        for m in 0..n {
            let l = link.lost(99, m, &mut bad);
            lost += l as u64;
            bursts += (l && !previous) as u64;
            previous = l;
        }
        (lost as f64 / n as f64, lost as f64 / bursts.max(1) as f64)
    }

    /// 10^6 packets: the loss rate is p within 5 standard errors √(p(1−p)/n).
    #[test]
    fn bernoulli_loses_the_given_fraction() {
        for p in [0.05, 0.2, 0.5] {
            let link = LinkSpec { loss: Loss::Bernoulli(p), ..Default::default() };
            let (rate, _) = loss_rate(&link, 1_000_000);
            assert!((rate - p).abs() < 5.0 * (p * (1.0 - p) / 1e6f64).sqrt(), "{rate} vs {p}");
        }
    }

    /// Gilbert–Elliott with loss only in the bad state: the loss rate is b/(b + g) and a burst
    /// lasts 1/g packets on average (within 3 % over 10^6 packets, where bursts number in the
    /// tens of thousands).
    #[test]
    fn gilbert_elliott_loses_in_bursts_of_the_given_length() {
        let (b, g) = (0.02, 0.1);
        let link = LinkSpec {
            loss: Loss::GilbertElliott { enter_bad: b, leave_bad: g, loss_good: 0.0, loss_bad: 1.0 },
            ..Default::default()
        };
        let (rate, burst) = loss_rate(&link, 1_000_000);
        let expected = b / (b + g);
        assert!((rate - expected).abs() < 0.03 * expected, "loss {rate} vs {expected}");
        assert!((burst - 1.0 / g).abs() < 0.03 / g, "burst {burst} vs {}", 1.0 / g);
    }

    /// Uniform delays: mean (min + max)/2 and variance (max − min)²/12, within 5 standard errors.
    #[test]
    fn uniform_delays_have_the_moments_of_their_law() {
        let link = LinkSpec { delay: Delay::Uniform { min: 0.01, max: 0.05 }, ..Default::default() };
        let n = 200_000u64;
        let d: Vec<f64> = (0..n).map(|m| link.delay_of(5, m)).collect();
        let mean = d.iter().sum::<f64>() / n as f64;
        let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let (w, nf) = (0.04f64, n as f64);
        assert!(d.iter().all(|x| (0.01..=0.05).contains(x)));
        assert!((mean - 0.03).abs() < 5.0 * (w * w / 12.0 / nf).sqrt());
        assert!((var - w * w / 12.0).abs() < 5.0 * (w.powi(4) / 180.0 / nf).sqrt());
        assert_eq!(link.max_delay(), 0.05);
    }

    #[test]
    fn bad_numbers_name_their_field() {
        let e = LinkSpec { loss: Loss::Bernoulli(1.5), ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.0, "loss");
        let e = LinkSpec { delay: Delay::Uniform { min: 0.2, max: 0.1 }, ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.0, "delay");
        let e = LinkSpec { rate: Some(0.0), ..Default::default() }.validate().unwrap_err();
        assert_eq!(e.0, "rate");
        assert!(LinkSpec::default().is_ideal());
    }
}
