//! Where a blow-up began: after a step whose result is not finite, the step is taken again
//! from its start one RK4 stage at a time, and the first number that is not finite is named by
//! the part that wrote it.
//!
//! The order of the search is that of an evaluation: each agent's signals on its own bus (every
//! one, not only the recorded ones), then the derivative F(t, x) of the stage, then the next
//! stage's state. The first one found is where the non-finite number entered the run; the
//! state vector after the step is NaN almost everywhere in the agent by then.

use super::engine::Engine;
use crate::build::Access;
use crate::integrate::OdeSystem;
use crate::signal::Bus;

/// The index of the first number of `x` that is not finite, if one is not.
///
/// Every step checks its whole state, so the common case (all finite) is a branch-free scan:
/// v − v is 0 for a finite v and NaN for an infinite or NaN one, and four running sums of it
/// stay 0 exactly when every number is finite (the compiler keeps the four sums in one SIMD
/// register). Only then is the state searched for the first culprit.
#[inline]
#[allow(clippy::eq_op)] // v − v is the point: 0 for a finite v, NaN otherwise
pub(crate) fn first_non_finite(x: &[f64]) -> Option<usize> {
    let mut sums = [0.0f64; 4];
    let chunks = x.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..4 {
            sums[k] += c[k] - c[k];
        }
    }
    for (k, v) in rest.iter().enumerate() {
        sums[k] += v - v;
    }
    if sums.iter().all(|s| *s == 0.0) { None } else { x.iter().position(|v| !v.is_finite()) }
}

impl Engine<'_> {
    /// Retakes the RK4 step of length h from (t, x0), whose result was not finite, and names
    /// the first non-finite number: `RK4 stage 2 of the step from t = 11.87 s: signal
    /// `desired_attitude` of agent `auv5`, written by its inner_loop`. `None` if the retaken
    /// step stays finite (it should not: a run is deterministic).
    pub fn locate_blow_up(&mut self, t: f64, h: f64, x0: &[f64]) -> Option<String> {
        let n = x0.len();
        let mut x = x0.to_vec();
        let mut k = vec![0.0; n];
        let stages = [(0.0, 0.0), (0.5, 0.5), (0.5, 0.5), (1.0, 1.0)];
        for (s, &(ct, cx)) in stages.iter().enumerate() {
            if s > 0 {
                for ((xi, x0i), ki) in x.iter_mut().zip(x0).zip(&k) {
                    *xi = x0i + cx * h * ki;
                }
                if let Some(j) = first_non_finite(&x) {
                    return Some(format!(
                        "RK4 stage {} of the step from t = {} s: {} became {}",
                        s + 1,
                        seconds(t),
                        self.describe_state_index(j),
                        x[j]
                    ));
                }
            }
            self.derivative(t + ct * h, &x, &mut k);
            if let Some(what) = self.first_non_finite_signal() {
                return Some(format!("RK4 stage {} of the step from t = {} s: {what}", s + 1, seconds(t)));
            }
            if let Some(j) = first_non_finite(&k) {
                return Some(format!(
                    "RK4 stage {} of the step from t = {} s: the derivative of {} became {}",
                    s + 1,
                    seconds(t),
                    self.describe_state_index(j),
                    k[j]
                ));
            }
        }
        None
    }

    /// The first non-finite number on an agent's bus, in agent order, with the part that wrote it.
    fn first_non_finite_signal(&self) -> Option<String> {
        let model = self.model;
        let stride = model.layouts.agent.stride();
        for i in 0..model.agent_count() {
            let bus = &self.state.agent_bus[i * stride..(i + 1) * stride];
            for entry in model.layouts.agent.entries() {
                let Some(v) = bus[entry.offset..entry.offset + entry.dim].iter().find(|v| !v.is_finite()) else {
                    continue;
                };
                let writer = model
                    .ports(i)
                    .iter()
                    .find(|p| p.bus == Bus::Agent && p.access == Access::Write && p.name == entry.name)
                    .map(|p| format!(", written by its {}", p.part))
                    .unwrap_or_default();
                return Some(format!(
                    "signal `{}` of agent `{}`{writer}, became {v}",
                    entry.name, model.agent_names[i]
                ));
            }
        }
        None
    }
}

/// A time rounded to the nanosecond for people.
fn seconds(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

#[cfg(test)]
mod first_non_finite_tests {
    use super::first_non_finite;

    #[test]
    fn it_finds_the_first_number_that_is_not_finite() {
        for n in 0..11 {
            let x: Vec<f64> = (0..n).map(|k| k as f64 * 1e300).collect();
            assert_eq!(first_non_finite(&x), None, "n = {n}");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for at in 0..n {
                    let mut y = x.clone();
                    y[at] = bad;
                    if at + 1 < n {
                        y[n - 1] = f64::NAN;
                    }
                    assert_eq!(first_non_finite(&y), Some(at), "n = {n}, {bad} at {at}");
                }
            }
        }
        assert_eq!(first_non_finite(&[f64::MAX, -f64::MAX, f64::MIN_POSITIVE, -0.0]), None);
    }
}
