//! Waypoints with a constant attitude, joined in one of two ways (`path`):
//!
//! - `Stop` (the default): minimum-jerk segments that stop at each knot. Between the knots
//!   (t_k, ξ_k) and (t_{k+1}, ξ_{k+1}), ξ_r(t) = ξ_k + (ξ_{k+1} − ξ_k) h(s) with
//!   s = (t − t_k)/(t_{k+1} − t_k) and h(s) = 10s³ − 15s⁴ + 6s⁵, the quintic that starts and ends
//!   at rest (zero velocity and acceleration). C² at the knots: the jerk jumps there.
//! - `Spline`: through the knots without stopping, the minimum-snap septic spline of
//!   [`super::spline`], C⁶ at the interior knots (every derivative a law feeds forward is
//!   continuous), at rest (velocity, acceleration, jerk zero) at the first and last knot.
//!
//! Before the first knot and after the last the reference holds its end position.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use super::spline::SepticSpline;
use super::{Derivatives, MAX_ORDER, ReferenceSignals};

/// Waypoints (t_k, ξ_k) with a constant attitude, held at the end positions outside the knots' times. `path: Stop` (the default) joins them by minimum-jerk segments ξ_r = ξ_k + (ξ_{k+1} − ξ_k)(10s³ − 15s⁴ + 6s⁵), s = (t − t_k)/(t_{k+1} − t_k), at rest at every knot; `path: Spline` passes through them without stopping, on the minimum-snap septic spline (C⁶ at the knots, at rest at the first and last).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointsSpec {
    /// The knots (t_k, ξ_k), at least two: times strictly increasing from t_0 = 0, in s, and positions, m.
    pub knots: Vec<(f64, [f64; 3])>,
    /// The reference's constant roll, pitch, yaw (what a leader's independent angle follows), rad.
    #[serde(default)]
    pub euler: [f64; 3],
    /// How the reference goes from knot to knot: `Stop` (the default) or `Spline`.
    #[serde(default)]
    pub path: WaypointPath,
}

/// How `Waypoints` joins its knots. One reference with a choice, rather than a second plugin:
/// the knots mean the same in both (pass here at this time, hold after the last), and a route
/// that stops at each knot becomes one that flows through them by changing one word.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum WaypointPath {
    /// Stop at each knot: minimum-jerk quintic segments, at rest (zero velocity and
    /// acceleration) at every knot. Continuous to the acceleration; the jerk jumps at each knot,
    /// so the 3rd to 6th derivatives a high-order law feeds forward jump there too.
    #[default]
    Stop,
    /// Through the knots without stopping: the path of least snap energy ∫|ξ⁗|² dt through them,
    /// a septic polynomial per segment with continuous derivatives up to the 6th at every interior
    /// knot (only the 7th, which no law reads, jumps), at rest (zero velocity, acceleration and
    /// jerk) at the first and last knot. Solved once when the reference is built. It may overshoot
    /// between knots that turn sharply, as any interpolating spline does.
    Spline,
}

/// The built reference.
pub struct Waypoints {
    times: Vec<f64>,
    positions: Vec<Vector3<f64>>,
    /// The spline through the knots, for `path: Spline`.
    spline: Option<SepticSpline>,
    signals: ReferenceSignals,
}

#[cohort::plugin("Waypoints", contract = super::REFERENCE_SIGNALS)]
impl ReferenceSpec for WaypointsSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Reference>, BuildError> {
        if self.knots.len() < 2 {
            return Err(BuildError::field(
                "knots",
                format!("must hold at least two knots (time, position), got {}", self.knots.len()),
            ));
        }
        for (k, &(time, position)) in self.knots.iter().enumerate() {
            let field = format!("knots[{k}]");
            if !time.is_finite() || !position.iter().all(|v| v.is_finite()) {
                return Err(BuildError::field(
                    field,
                    format!("must be a finite time, s, and three finite coordinates, m, got ({time}, {position:?})"),
                ));
            }
            if k == 0 && time != 0.0 {
                return Err(BuildError::field(field, format!("is the first knot: its time must be 0 s, got {time}")));
            }
            if k > 0 && time <= self.knots[k - 1].0 {
                return Err(BuildError::field(
                    field,
                    format!(
                        "has time {time} s, which must be greater than the previous knot's {} s (times strictly increase)",
                        self.knots[k - 1].0
                    ),
                ));
            }
        }
        ensure_all_finite("euler", &self.euler)?;
        let times: Vec<f64> = self.knots.iter().map(|k| k.0).collect();
        let positions: Vec<Vector3<f64>> = self.knots.iter().map(|k| Vector3::from(k.1)).collect();
        let spline = match self.path {
            WaypointPath::Stop => None,
            WaypointPath::Spline => Some(SepticSpline::through(&times, &positions)),
        };
        Ok(Box::new(Waypoints { times, positions, spline, signals: ReferenceSignals::declare(ctx, self.euler)? }))
    }
}

/// h(s) = 10s³ − 15s⁴ + 6s⁵ and its derivatives in s, order 0 to [`MAX_ORDER`], factored so that
/// the rest conditions h'(0) = h''(0) = h'(1) = h''(1) = 0 and h(1) = 1 hold exactly.
fn minimum_jerk(s: f64) -> [f64; MAX_ORDER + 1] {
    let r = 1.0 - s;
    [
        s * s * s * (10.0 + s * (6.0 * s - 15.0)),
        30.0 * s * s * r * r,
        60.0 * s * r * (1.0 - 2.0 * s),
        60.0 * (1.0 + 6.0 * s * (s - 1.0)),
        360.0 * (2.0 * s - 1.0),
        720.0,
        0.0,
    ]
}

impl Reference for Waypoints {
    /// On the segment [t_a, t_b] with T = t_b − t_a, d^k/dt^k ξ_r = (ξ_b − ξ_a) h^(k)(s) / T^k.
    fn evaluate(&self, t: f64, message: &mut MessageBus) -> BodyState {
        if let Some(spline) = &self.spline {
            return self.signals.publish(message, &spline.derivatives(t));
        }
        let mut d: Derivatives = [Vector3::zeros(); MAX_ORDER + 1];
        // the number of knots at or before t: the segment starts at the last of them
        let b = self.times.partition_point(|&tk| tk <= t);
        if b == 0 {
            d[0] = self.positions[0];
        } else if b == self.times.len() {
            d[0] = self.positions[b - 1];
        } else {
            let (ta, tb) = (self.times[b - 1], self.times[b]);
            let (pa, delta) = (self.positions[b - 1], self.positions[b] - self.positions[b - 1]);
            let duration = tb - ta;
            let h = minimum_jerk((t - ta) / duration);
            let mut scale = 1.0;
            for (dk, hk) in d.iter_mut().zip(h) {
                *dk = delta * (hk * scale);
                scale /= duration;
            }
            d[0] += pa;
        }
        self.signals.publish(message, &d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::references::probe::{Probe, rejection};
    use proptest::prelude::*;
    use proptest::sample::Index;

    /// 2 to 6 knots from t = 0, segments 0.2 s to 10 s long, positions within ±50 m.
    fn knots() -> impl Strategy<Value = Vec<(f64, [f64; 3])>> {
        proptest::collection::vec((0.2f64..10.0, proptest::array::uniform3(-50.0f64..50.0)), 2..7).prop_map(|v| {
            let mut t = 0.0;
            v.into_iter()
                .enumerate()
                .map(|(k, (dt, p))| {
                    if k > 0 {
                        t += dt;
                    }
                    (t, p)
                })
                .collect()
        })
    }

    fn probe(knots: &[(f64, [f64; 3])]) -> Probe {
        Probe::new(&WaypointsSpec { knots: knots.to_vec(), euler: [0.0, 0.0, 0.5], path: WaypointPath::Stop }).unwrap()
    }

    /// Segment k: its start time, duration, start position and displacement.
    fn segment(knots: &[(f64, [f64; 3])], k: usize) -> (f64, f64, Vector3<f64>, Vector3<f64>) {
        let (a, b) = (knots[k], knots[k + 1]);
        (a.0, b.0 - a.0, Vector3::from(a.1), Vector3::from(b.1) - Vector3::from(a.1))
    }

    /// max |h^(j)| on [0, 1], j = 0..8.
    const H_MAX: [f64; 9] = [1.0, 1.875, 5.773_502_691_896_258, 60.0, 360.0, 720.0, 0.0, 0.0, 0.0];
    /// Bounds of the sums of |coefficients| of h^(j), which bound its rounding error over ε.
    const H_COEFFS: [f64; 7] = [31.0, 120.0, 360.0, 780.0, 1080.0, 720.0, 0.0];

    fn field_of(knots: Vec<(f64, [f64; 3])>) -> (String, String) {
        rejection(&WaypointsSpec { knots, euler: [0.0; 3], path: WaypointPath::Stop })
    }

    proptest! {
        /// Inside a segment every derivative k = 1..6 is the central difference
        /// (x^(k−1)(t+h) − x^(k−1)(t−h)) / 2h of the one below, h = 10⁻³ T. In units of |Δp|/T^k,
        /// the truncation error is at most (h/T)² max|h^(k+2)| / 6, and the rounding error of
        /// x^(k−1) is about ε (the coefficients of h^(k−1) + max|h^(k)| (|t| + |t_a| + T)/T) (the
        /// polynomial and s), plus ε (|p_a| + |Δp|) for the position; the difference divides it by
        /// h. The position is also the expanded quintic.
        #[test]
        fn derivatives_match_finite_differences(knots in knots(), which in any::<Index>(), s in 0.01f64..0.99) {
            let mut p = probe(&knots);
            let (ta, duration, pa, delta) = segment(&knots, which.index(knots.len() - 1));
            let t = ta + s * duration;
            let h = 1e-3 * duration;
            let (tp, tm) = (t + h, t - h);
            let (dp, dm, d) = (p.at(tp), p.at(tm), p.at(t));
            let s = (t - ta) / duration;
            let expected = pa + delta * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            prop_assert!((d[0] - expected).norm() <= 1e-13 * (pa.norm() + delta.norm()), "{} vs {}", d[0], expected);
            let spread = (t.abs() + ta.abs() + duration) / duration;
            for k in 1..=MAX_ORDER {
                let fd = (dp[k - 1] - dm[k - 1]) / (tp - tm);
                let unit = delta.norm() / duration.powi(k as i32);
                let offset = if k == 1 { pa.norm() + delta.norm() } else { 0.0 };
                let tol = unit * (h / duration).powi(2) / 3.0 * H_MAX[k + 2]
                    + 8.0 * f64::EPSILON / h
                        * (unit * duration * (H_COEFFS[k - 1] + H_MAX[k] * spread) + offset);
                prop_assert!((fd - d[k]).norm() <= tol, "k = {}: {} vs {} (tolerance {:e})", k, d[k], fd, tol);
            }
        }

        /// The trajectory is at each knot at its time, at rest (zero velocity and acceleration),
        /// and its position, velocity and acceleration are continuous there.
        #[test]
        fn passes_through_the_knots_at_rest_continuously(knots in knots()) {
            let mut p = probe(&knots);
            for (k, &(tk, pk)) in knots.iter().enumerate() {
                let d = p.at(tk);
                prop_assert_eq!(d[0], Vector3::from(pk), "knot {}", k);
                prop_assert_eq!(d[1], Vector3::zeros(), "knot {}", k);
                prop_assert_eq!(d[2], Vector3::zeros(), "knot {}", k);
                // the one-sided limits, from the neighbouring segments (or the holds)
                let short = [k.checked_sub(1), (k + 1 < knots.len()).then_some(k)]
                    .into_iter()
                    .flatten()
                    .map(|j| segment(&knots, j).1)
                    .fold(f64::INFINITY, f64::min);
                let eta = 1e-9 * short;
                let (left, right) = (p.at(tk - eta), p.at(tk + eta));
                let pos = Vector3::from(pk).norm();
                for j in 0..3 {
                    let scale = [k.checked_sub(1), (k + 1 < knots.len()).then_some(k)]
                        .into_iter()
                        .flatten()
                        .map(|i| { let (_, dt, _, delta) = segment(&knots, i); delta.norm() / dt.powi(j as i32) })
                        .fold(0.0, f64::max);
                    let tol = 1e-6 * scale + if j == 0 { 1e-14 * pos } else { 0.0 };
                    prop_assert!((left[j] - right[j]).norm() <= tol, "knot {}, order {}: {} vs {}", k, j, left[j], right[j]);
                    prop_assert!((left[j] - d[j]).norm() <= tol, "knot {}, order {}: {} vs {}", k, j, left[j], d[j]);
                }
            }
        }

        /// Before the first knot and after the last the reference holds the end position, at rest.
        #[test]
        fn holds_before_and_after(knots in knots(), before in 1e-9f64..100.0, after in 1e-9f64..100.0) {
            let mut p = probe(&knots);
            let last = knots[knots.len() - 1];
            for (t, position) in [(-before, knots[0].1), (last.0 + after, last.1)] {
                let d = p.at(t);
                prop_assert_eq!(d[0], Vector3::from(position), "t = {}", t);
                for dk in &d[1..] {
                    prop_assert_eq!(*dk, Vector3::zeros(), "t = {}", t);
                }
            }
        }

        /// On each segment the speed peaks at mid-segment at 1.875 |Δp| / Δt, along Δp.
        #[test]
        fn peak_speed_is_1_875_mean_speed(knots in knots()) {
            let mut p = probe(&knots);
            for k in 0..knots.len() - 1 {
                let (ta, duration, _, delta) = segment(&knots, k);
                let peak = 1.875 * delta.norm() / duration;
                let mid = p.at(ta + 0.5 * duration)[1];
                prop_assert!((mid.norm() - peak).abs() <= 1e-12 * peak, "segment {}: {} vs {}", k, mid.norm(), peak);
                prop_assert!((mid - delta * (1.875 / duration)).norm() <= 1e-12 * peak, "segment {}: {}", k, mid);
                for i in 0..=1000 {
                    let speed = p.at(ta + duration * i as f64 / 1000.0)[1].norm();
                    prop_assert!(speed <= peak * (1.0 + 1e-12), "segment {}, s = {}: {} > {}", k, i as f64 / 1000.0, speed, peak);
                }
            }
        }
    }

    #[test]
    fn rejects_bad_specs_naming_the_knot() {
        let p = [1.0, 2.0, 3.0];
        assert!(
            Probe::new(&WaypointsSpec { knots: vec![(0.0, p), (1.0, p)], euler: [0.0; 3], path: WaypointPath::Stop })
                .is_ok()
        );
        assert_eq!(field_of(vec![]).0, "knots");
        assert_eq!(field_of(vec![(0.0, p)]).0, "knots");
        let (field, message) = field_of(vec![(0.5, p), (1.0, p)]);
        assert_eq!(field, "knots[0]");
        assert!(message.contains("must be 0"), "{message}");
        let (field, message) = field_of(vec![(0.0, p), (2.0, p), (2.0, p)]);
        assert_eq!(field, "knots[2]");
        assert!(message.contains("greater than"), "{message}");
        assert_eq!(field_of(vec![(0.0, p), (2.0, p), (1.0, p)]).0, "knots[2]");
        assert_eq!(field_of(vec![(0.0, p), (f64::NAN, p)]).0, "knots[1]");
        assert_eq!(field_of(vec![(0.0, p), (1.0, p), (2.0, [0.0, f64::INFINITY, 0.0])]).0, "knots[2]");
        assert_eq!(field_of(vec![(f64::NEG_INFINITY, p), (1.0, p)]).0, "knots[0]");
        match Probe::new(&WaypointsSpec {
            knots: vec![(0.0, p), (1.0, p)],
            euler: [f64::NAN, 0.0, 0.0],
            path: WaypointPath::Stop,
        }) {
            Err(BuildError::Field { field, .. }) => assert_eq!(field, "euler"),
            _ => panic!("a NaN euler should have been rejected"),
        }
    }
}
