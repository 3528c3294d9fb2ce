//! Actuator limits: saturation between an inner loop and the plant.
//!
//! `ActuatorLimits` wraps an inner loop that writes a vehicle's `actuation` (F, τ_φ, τ_θ, τ_ψ)
//! and limits what it demands before the plant reads it. With the demand (F_d, τ_d):
//!
//! - thrust bounds: F_c = clamp(F_d, F_min, F_max), each bound in newtons or as a multiple of the
//!   vehicle's weight m |g|;
//! - torque bounds: τ_k = clamp(τ_d,k, −τ_max,k, τ_max,k) on each body axis;
//! - a thrust rate bound r: the applied thrust is an actuator state s (appended to the wrapped
//!   loop's states) with ṡ = clamp((F_c − s)/τ_a, −r, r) and s(0) = F_c(0). Within the rate
//!   bound the actuator is a first-order lag with the time constant τ_a; on it the thrust ramps
//!   at exactly r. RK4 follows the lag only with steps h ≪ τ_a (h ≤ τ_a/10 is accurate; beyond
//!   h ≈ 2.8 τ_a it is unstable).
//!
//! Without a rate bound the wrapper has no state and changes no number within the bounds: a run
//! whose demands stay within its limits is bit-identical to the run without them.
//!
//! It records `actuator_saturated` (a flag, 1 while a bound holds the demand back; the summary
//! reports when, and for how long) and `actuator_excess` (the peaks of how far the demand went
//! beyond each bound: `thrust_excess` in N, `torque_excess` in N m, `thrust_lag` in N).
//!
//! The wrapped loop computes as if its demand were met: an `AttitudeCascade` with `desired_rate:
//! Exact` publishes a jerk computed from its own thrust, which is wrong while the thrust is held.

use serde::{Deserialize, Serialize};

use cohort::prelude::*;

use crate::signals;
use crate::vehicle::VehicleParams;

/// A thrust bound.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Thrust {
    /// A thrust in newtons.
    Newtons(f64),
    /// A multiple k of the vehicle's weight m |g| (a `SpatialVehicle`'s mass, the world's
    /// gravity): `Weight(1.5)` is a thrust-to-weight ratio of 1.5, 1.5 times the hover thrust of
    /// a vehicle without buoyancy.
    Weight(f64),
}

/// Thrust bounds, torque bounds and a thrust rate bound applied to the `actuation` an inner loop
/// demands, before the plant reads it. Every limit is optional; the rate bound adds one state
/// (the applied thrust) and makes the actuator a first-order lag of time constant
/// `rate_time_constant` (RK4 needs a step much smaller than it). Records `actuator_saturated`
/// and the peaks of `actuator_excess`.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActuatorLimitsSpec {
    /// The inner loop whose demand is limited (it must write `actuation`), `{"AttitudeCascade": (...)}`.
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub inner: Box<dyn InnerLoopSpec>,
    /// The smallest thrust, `Newtons(f)` or `Weight(k)` (no bound if absent).
    #[serde(default)]
    pub thrust_min: Option<Thrust>,
    /// The largest thrust, `Newtons(f)` or `Weight(k)`, positive and above `thrust_min` (no bound
    /// if absent).
    #[serde(default)]
    pub thrust_max: Option<Thrust>,
    /// The largest |τ| about each body axis (x, y, z), N m, each positive (no bound if absent).
    #[serde(default)]
    pub torque_max: Option<[f64; 3]>,
    /// The largest |Ḟ|, N/s, positive (no bound and no state if absent).
    #[serde(default)]
    pub thrust_rate_max: Option<f64>,
    /// τ_a of the rate-limited actuator, s, positive; only with `thrust_rate_max` (default
    /// 0.01 s, ten of the paper's 1 ms steps).
    #[serde(default)]
    pub rate_time_constant: Option<f64>,
}

/// τ_a of the rate-limited actuator when the spec gives none, s.
pub const DEFAULT_RATE_TIME_CONSTANT: f64 = 0.01;

/// The rate bound of the thrust.
#[derive(Clone, Copy, Debug)]
struct RateLimit {
    /// r, N/s.
    max: f64,
    /// τ_a, s.
    time_constant: f64,
}

/// The built limiter, with the inner loop it wraps.
pub struct ActuatorLimits {
    inner: Box<dyn InnerLoop>,
    inner_dim: usize,
    thrust_min: f64,
    thrust_max: f64,
    torque_max: Option<[f64; 3]>,
    rate: Option<RateLimit>,
    actuation: Signal<[f64; 4], AgentBus>,
    saturated: Signal<f64, AgentBus>,
    excess: Signal<[f64; 3], AgentBus>,
    /// The message's length when the inner loop was built, for its call at `init`.
    message_len: usize,
}

#[cohort::plugin("ActuatorLimits", contract = ACTUATOR_LIMITS_SIGNALS)]
impl InnerLoopSpec for ActuatorLimitsSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn InnerLoop>, BuildError> {
        let weight = |field: &str| -> Result<f64, BuildError> {
            let vehicle = ctx
                .capability::<VehicleParams>()
                .map_err(|e| BuildError::field(field, format!("`Weight(k)` needs the vehicle's mass: {e}")))?;
            let g = ctx.world().gravity.norm();
            if g == 0.0 {
                return Err(BuildError::field(field, "`Weight(k)` needs a gravity; `world.gravity` is zero"));
            }
            Ok(vehicle.mass * g)
        };
        let resolve = |field: &str, bound: Option<Thrust>| -> Result<Option<f64>, BuildError> {
            match bound {
                None => Ok(None),
                Some(Thrust::Newtons(f)) => ensure_finite(field, f).map(Some),
                Some(Thrust::Weight(k)) => Ok(Some(ensure_finite(field, k)? * weight(field)?)),
            }
        };
        let thrust_min = resolve("thrust_min", self.thrust_min)?;
        let thrust_max = resolve("thrust_max", self.thrust_max)?;
        if let Some(max) = thrust_max
            && max <= 0.0
        {
            return Err(BuildError::field("thrust_max", format!("must be a positive thrust, got {max} N")));
        }
        if let (Some(min), Some(max)) = (thrust_min, thrust_max)
            && min >= max
        {
            return Err(BuildError::field("thrust_min", format!("must be below `thrust_max` ({max} N), got {min} N")));
        }
        if let Some(torque) = self.torque_max {
            for (k, v) in torque.iter().enumerate() {
                ensure_positive(&format!("torque_max[{k}]"), *v)?;
            }
        }
        let rate = match (self.thrust_rate_max, self.rate_time_constant) {
            (None, None) => None,
            (None, Some(_)) => {
                return Err(BuildError::field(
                    "rate_time_constant",
                    "applies only with `thrust_rate_max`; remove it or bound the thrust rate",
                ));
            }
            (Some(max), time_constant) => Some(RateLimit {
                max: ensure_positive("thrust_rate_max", max)?,
                time_constant: ensure_positive(
                    "rate_time_constant",
                    time_constant.unwrap_or(DEFAULT_RATE_TIME_CONSTANT),
                )?,
            }),
        };

        let inner = ctx.build_wrapped(self.inner.typetag_name(), |ctx| self.inner.build(ctx)).map_err(|e| match e {
            BuildError::Field { field, message } => BuildError::Field { field: format!("inner.{field}"), message },
            other => other,
        })?;
        let actuation = ctx.rewrite::<[f64; 4], AgentBus>(signals::ACTUATION).map_err(|_| {
            BuildError::field(
                "inner",
                format!(
                    "must be an inner loop that writes `{}` (thrust and torques); `{}` does not",
                    signals::ACTUATION,
                    self.inner.typetag_name()
                ),
            )
        })?;
        let saturated = ctx.write(signals::ACTUATOR_SATURATED)?;
        ctx.record(Bus::Agent, signals::ACTUATOR_SATURATED, &["actuator_saturated"], Role::Flag)?;
        let excess = ctx.write(signals::ACTUATOR_EXCESS)?;
        ctx.record(
            Bus::Agent,
            signals::ACTUATOR_EXCESS,
            &["thrust_excess", "torque_excess", "thrust_lag"],
            Role::Peak,
        )?;
        Ok(Box::new(ActuatorLimits {
            inner_dim: inner.state_dim(),
            inner,
            thrust_min: thrust_min.unwrap_or(f64::NEG_INFINITY),
            thrust_max: thrust_max.unwrap_or(f64::INFINITY),
            torque_max: self.torque_max,
            rate,
            actuation,
            saturated,
            excess,
            message_len: ctx.laid_out(Bus::Message),
        }))
    }
}

/// What `ActuatorLimits` reads and writes besides what the loop it wraps does (which answers to
/// its own contract).
const ACTUATOR_LIMITS_SIGNALS: &[SignalUse] = &[
    SignalUse::rewrite::<[f64; 4]>(Bus::Agent, signals::ACTUATION, "N (thrust), N m (body torques), within the limits"),
    SignalUse::write::<f64>(Bus::Agent, signals::ACTUATOR_SATURATED, "0 or 1"),
    SignalUse::write::<[f64; 3]>(Bus::Agent, signals::ACTUATOR_EXCESS, "N (thrust), N m (torque), N (thrust lag)"),
];

impl ActuatorLimits {
    /// The demanded thrust within its bounds, and how far beyond them the demand was.
    fn bound_thrust(&self, demand: f64) -> (f64, f64) {
        let bounded = demand.clamp(self.thrust_min, self.thrust_max);
        (bounded, (demand - self.thrust_max).max(self.thrust_min - demand).max(0.0))
    }

    /// ṡ of the rate-limited actuator at s, towards the bounded thrust, and whether the rate
    /// bound holds it.
    fn thrust_rate(rate: &RateLimit, bounded: f64, s: f64) -> (f64, bool) {
        let wanted = (bounded - s) / rate.time_constant;
        (wanted.clamp(-rate.max, rate.max), wanted.abs() > rate.max)
    }
}

impl InnerLoop for ActuatorLimits {
    /// The wrapped loop's answer: the limits bound what the vehicle gives, not what it is asked.
    fn demand_issue(&self, demand: &cohort::inner_loop::Demand) -> Option<cohort::inner_loop::DemandIssue> {
        self.inner.demand_issue(demand)
    }

    fn state_dim(&self) -> usize {
        self.inner_dim + usize::from(self.rate.is_some())
    }

    /// The wrapped loop's states, then s(0) = the bounded thrust it demands at t = 0 (found by
    /// calling it on copies of the buses).
    fn init(&self, t: f64, agent_bus: &AgentBus, w: &mut [f64]) {
        let n = self.inner_dim;
        self.inner.init(t, agent_bus, &mut w[..n]);
        if self.rate.is_some() {
            let mut bus = agent_bus.to_boxed();
            let mut message = MessageBus::boxed(vec![0.0; self.message_len]);
            let mut dw = vec![0.0; n];
            self.inner.evaluate(&mut InnerLoopIo { t, agent_bus: &mut bus, message: &mut message }, &w[..n], &mut dw);
            w[n] = self.bound_thrust(self.actuation.get(&bus)[0]).0;
        }
    }

    fn evaluate(&self, io: &mut InnerLoopIo<'_>, w: &[f64], dw: &mut [f64]) {
        let n = self.inner_dim;
        self.inner.evaluate(io, &w[..n], &mut dw[..n]);
        let demand = self.actuation.get(io.agent_bus);
        let (bounded, thrust_excess) = self.bound_thrust(demand[0]);
        let mut applied = demand;
        applied[0] = bounded;
        let mut torque_excess: f64 = 0.0;
        if let Some(max) = &self.torque_max {
            for k in 0..3 {
                applied[k + 1] = demand[k + 1].clamp(-max[k], max[k]);
                torque_excess = torque_excess.max(demand[k + 1].abs() - max[k]);
            }
        }
        let mut lag = 0.0;
        if let Some(rate) = &self.rate {
            let s = w[n];
            let (ds, limited) = Self::thrust_rate(rate, bounded, s);
            dw[n] = ds;
            applied[0] = s.clamp(self.thrust_min, self.thrust_max);
            if limited {
                lag = (bounded - s).abs();
            }
        }
        let saturated = thrust_excess > 0.0 || torque_excess > 0.0 || lag > 0.0;
        self.actuation.set(io.agent_bus, applied);
        self.saturated.set(io.agent_bus, if saturated { 1.0 } else { 0.0 });
        self.excess.set(io.agent_bus, [thrust_excess, torque_excess, lag]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::{Axis, SpatialVehicleSpec, VehicleModel};
    use cohort::harness::Harness;

    /// A test inner loop: it demands what the test writes in `test_demand`.
    #[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
    struct DemandSpec {}

    struct Demand {
        demand: Signal<[f64; 4], AgentBus>,
        actuation: Signal<[f64; 4], AgentBus>,
    }

    #[cohort::plugin("TestDemand")]
    impl InnerLoopSpec for DemandSpec {
        fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn InnerLoop>, BuildError> {
            Ok(Box::new(Demand { demand: ctx.read("test_demand")?, actuation: ctx.write(signals::ACTUATION)? }))
        }
    }

    impl InnerLoop for Demand {
        fn state_dim(&self) -> usize {
            0
        }
        fn init(&self, _t: f64, _bus: &AgentBus, _w: &mut [f64]) {}
        fn evaluate(&self, io: &mut InnerLoopIo<'_>, _w: &[f64], _dw: &mut [f64]) {
            self.actuation.set(io.agent_bus, self.demand.get(io.agent_bus));
        }
    }

    /// The paper's quadrotor: m = 1 kg, so its weight is 9.81 N under g = 9.81 m/s².
    fn quadrotor() -> SpatialVehicleSpec {
        SpatialVehicleSpec {
            mass: 1.0,
            inertia: [0.0127, 0.0125, 0.0227],
            linear_damping: [0.0; 3],
            angular_damping: [0.0; 3],
            buoyancy: 0.0,
            thrust_axis: Axis::Z,
            model: VehicleModel::RigidBody,
            visual_scale: 1.0,
            medium: None,
        }
    }

    fn limits() -> ActuatorLimitsSpec {
        ActuatorLimitsSpec {
            inner: Box::new(DemandSpec {}),
            thrust_min: None,
            thrust_max: None,
            torque_max: None,
            thrust_rate_max: None,
            rate_time_constant: None,
        }
    }

    /// A built limiter on a quadrotor, with its harness.
    struct Rig {
        h: Harness,
        part: Box<dyn InnerLoop>,
    }

    impl Rig {
        fn new(spec: &ActuatorLimitsSpec) -> Result<Rig, BuildError> {
            let mut h = Harness::new([0.0, 0.0, -9.81]);
            let plant = quadrotor().build(&mut h.context("q", Part::Plant, None)).unwrap();
            let part = spec.build(&mut h.context("q", Part::InnerLoop, Some(plant.as_ref())))?;
            Ok(Rig { h, part })
        }

        /// (applied actuation, saturated flag, excess, dw) for a demand at state w.
        fn call(&self, demand: [f64; 4], w: &[f64]) -> ([f64; 4], f64, [f64; 3], Vec<f64>) {
            let mut bus = self.h.bus::<AgentBus>();
            let mut message = self.h.bus::<MessageBus>();
            self.h.signal::<[f64; 4], AgentBus>("test_demand").unwrap().set(&mut bus, demand);
            let mut dw = vec![0.0; w.len()];
            self.part.evaluate(&mut InnerLoopIo { t: 0.0, agent_bus: &mut bus, message: &mut message }, w, &mut dw);
            (
                self.h.signal::<[f64; 4], AgentBus>(signals::ACTUATION).unwrap().get(&bus),
                self.h.signal::<f64, AgentBus>(signals::ACTUATOR_SATURATED).unwrap().get(&bus),
                self.h.signal::<[f64; 3], AgentBus>(signals::ACTUATOR_EXCESS).unwrap().get(&bus),
                dw,
            )
        }

        /// w(0) for a demand.
        fn init(&self, demand: [f64; 4]) -> Vec<f64> {
            let mut bus = self.h.bus::<AgentBus>();
            self.h.signal::<[f64; 4], AgentBus>("test_demand").unwrap().set(&mut bus, demand);
            let mut w = vec![0.0; self.part.state_dim()];
            self.part.init(0.0, &bus, &mut w);
            w
        }
    }

    #[test]
    fn thrust_is_clamped_to_its_bounds_in_newtons_and_in_weights() {
        let spec = ActuatorLimitsSpec {
            thrust_min: Some(Thrust::Newtons(1.0)),
            thrust_max: Some(Thrust::Weight(1.5)),
            ..limits()
        };
        let rig = Rig::new(&spec).unwrap();
        assert_eq!(rig.part.state_dim(), 0, "no rate bound, no state");
        // 1.5 m |g| = 14.715 N
        let (u, flag, excess, _) = rig.call([20.0, 0.1, -0.2, 0.3], &[]);
        assert_eq!(u, [1.5 * 9.81, 0.1, -0.2, 0.3]);
        assert_eq!(flag, 1.0);
        assert_eq!(excess, [20.0 - 1.5 * 9.81, 0.0, 0.0]);
        let (u, flag, excess, _) = rig.call([0.25, 0.0, 0.0, 0.0], &[]);
        assert_eq!(u[0], 1.0);
        assert_eq!(flag, 1.0);
        assert_eq!(excess[0], 0.75);
        // within the bounds: the same bits
        let inside = [9.81 * 1.000_000_1, 1e-3, 2e-3, -3e-3];
        let (u, flag, excess, _) = rig.call(inside, &[]);
        assert_eq!(u, inside);
        assert_eq!(flag, 0.0);
        assert_eq!(excess, [0.0; 3]);
        // on a bound is not beyond it
        let (u, flag, _, _) = rig.call([1.5 * 9.81, 0.0, 0.0, 0.0], &[]);
        assert_eq!((u[0], flag), (1.5 * 9.81, 0.0));
    }

    #[test]
    fn torques_are_clamped_per_axis_and_the_largest_excess_is_reported() {
        let spec = ActuatorLimitsSpec { torque_max: Some([0.5, 0.25, 0.125]), ..limits() };
        let rig = Rig::new(&spec).unwrap();
        let (u, flag, excess, _) = rig.call([9.0, -0.75, 0.3, 0.1], &[]);
        assert_eq!(u, [9.0, -0.5, 0.25, 0.1]);
        assert_eq!(flag, 1.0);
        // |−0.75| − 0.5 = 0.25 on x, 0.3 − 0.25 = 0.05 on y: the largest
        assert_eq!(excess, [0.0, 0.25, 0.0]);
        let (u, flag, excess, _) = rig.call([9.0, 0.5, -0.25, 0.125], &[]);
        assert_eq!(u, [9.0, 0.5, -0.25, 0.125]);
        assert_eq!((flag, excess), (0.0, [0.0; 3]));
    }

    /// RK4 of the limiter's state alone under a constant demand, n steps of h.
    fn integrate(rig: &Rig, demand: [f64; 4], w0: &[f64], h: f64, n: usize) -> Vec<f64> {
        let mut w = w0.to_vec();
        let f = |w: &[f64]| rig.call(demand, w).3;
        for _ in 0..n {
            let k1 = f(&w);
            let y2: Vec<f64> = w.iter().zip(&k1).map(|(w, k)| w + 0.5 * h * k).collect();
            let k2 = f(&y2);
            let y3: Vec<f64> = w.iter().zip(&k2).map(|(w, k)| w + 0.5 * h * k).collect();
            let k3 = f(&y3);
            let y4: Vec<f64> = w.iter().zip(&k3).map(|(w, k)| w + h * k).collect();
            let k4 = f(&y4);
            for j in 0..w.len() {
                w[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        w
    }

    #[test]
    fn the_rate_bound_ramps_the_thrust_at_exactly_r() {
        let spec = ActuatorLimitsSpec {
            thrust_max: Some(Thrust::Newtons(20.0)),
            thrust_rate_max: Some(50.0),
            rate_time_constant: Some(0.01),
            ..limits()
        };
        let rig = Rig::new(&spec).unwrap();
        assert_eq!(rig.part.state_dim(), 1);
        // s(0) is the bounded demand at t = 0
        assert_eq!(rig.init([9.81, 0.0, 0.0, 0.0]), vec![9.81]);
        assert_eq!(rig.init([30.0, 0.0, 0.0, 0.0]), vec![20.0]);
        // a step of the demand from 9.81 N to 30 N (bounded to 20 N): while (20 − s)/τ_a > r,
        // i.e. s < 20 − 50 · 0.01 = 19.5 N, ṡ = r exactly, so s(t) = 9.81 + 50 t; the ramp
        // reaches 19.5 N at t = 0.1938 s: after 0.19 s (190 steps of 1 ms) s = 19.31 N
        let demand = [30.0, 0.0, 0.0, 0.0];
        let (u, flag, excess, ds) = rig.call(demand, &[9.81]);
        assert_eq!(u[0], 9.81, "the applied thrust is the actuator's state");
        assert_eq!(ds, vec![50.0]);
        assert_eq!(flag, 1.0);
        assert_eq!(excess, [10.0, 0.0, 20.0 - 9.81]);
        let s = integrate(&rig, demand, &[9.81], 0.001, 190)[0];
        assert!((s - (9.81 + 50.0 * 0.19)).abs() < 1e-11, "s(0.19) = {s}");
        // then the first-order lag takes over: s → 20 N with τ_a, never above it; from 19.5 N
        // the exact lag gives 20 − 0.5 e^{−t/τ_a}, 3.2e-3 N short after a further 0.05 s
        let s_end = integrate(&rig, demand, &[19.5], 0.001, 50)[0];
        let exact = 20.0 - 0.5 * (-0.05f64 / 0.01).exp();
        assert!((s_end - exact).abs() < 1e-6, "{s_end} vs {exact}");
        let (_, flag, excess, _) = rig.call(demand, &[19.9]);
        assert_eq!(flag, 1.0, "the thrust bound still holds the 30 N demand");
        assert_eq!(excess[2], 0.0, "(20 − 19.9)/0.01 = 10 N/s is within the rate bound");
        // down as well: from 20 N to a demand of 5 N, ṡ = −r
        assert_eq!(rig.call([5.0, 0.0, 0.0, 0.0], &[20.0]).3, vec![-50.0]);
        let s = integrate(&rig, [5.0, 0.0, 0.0, 0.0], &[20.0], 0.001, 100)[0];
        assert!((s - 15.0).abs() < 1e-11, "s(0.1) = {s}");
    }

    #[test]
    fn the_rate_state_follows_the_wrapped_loops_states() {
        let spec = ActuatorLimitsSpec { thrust_rate_max: Some(10.0), ..limits() };
        let rig = Rig::new(&spec).unwrap();
        let w = rig.init([4.0, 0.0, 0.0, 0.0]);
        assert_eq!(w, vec![4.0]);
        // 0.05 N below the demand: (0.05/0.01) = 5 N/s, within the bound
        let (u, flag, excess, ds) = rig.call([4.0, 0.0, 0.0, 0.0], &[3.95]);
        assert_eq!(u[0], 3.95);
        assert!((ds[0] - 5.0).abs() < 1e-12);
        assert_eq!((flag, excess), (0.0, [0.0; 3]));
    }

    fn build_error(spec: ActuatorLimitsSpec) -> String {
        match Rig::new(&spec) {
            Ok(_) => panic!("{spec:?} builds"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn wrong_limits_are_refused_with_the_field_and_what_is_valid() {
        let e = build_error(ActuatorLimitsSpec {
            thrust_min: Some(Thrust::Newtons(15.0)),
            thrust_max: Some(Thrust::Weight(1.5)),
            ..limits()
        });
        assert_eq!(e, "field `thrust_min` must be below `thrust_max` (14.715 N), got 15 N");
        let e = build_error(ActuatorLimitsSpec { thrust_max: Some(Thrust::Newtons(0.0)), ..limits() });
        assert_eq!(e, "field `thrust_max` must be a positive thrust, got 0 N");
        let e = build_error(ActuatorLimitsSpec { thrust_max: Some(Thrust::Weight(f64::NAN)), ..limits() });
        assert_eq!(e, "field `thrust_max` must be a finite number, got NaN");
        let e = build_error(ActuatorLimitsSpec { torque_max: Some([1.0, -1.0, 1.0]), ..limits() });
        assert_eq!(e, "field `torque_max[1]` must be a positive number, got -1");
        let e = build_error(ActuatorLimitsSpec { thrust_rate_max: Some(0.0), ..limits() });
        assert_eq!(e, "field `thrust_rate_max` must be a positive number, got 0");
        let e = build_error(ActuatorLimitsSpec {
            thrust_rate_max: Some(10.0),
            rate_time_constant: Some(-0.01),
            ..limits()
        });
        assert_eq!(e, "field `rate_time_constant` must be a positive number, got -0.01");
        let e = build_error(ActuatorLimitsSpec { rate_time_constant: Some(0.01), ..limits() });
        assert!(e.starts_with("field `rate_time_constant` applies only with `thrust_rate_max`"), "{e}");
    }

    #[test]
    fn a_weight_needs_a_vehicle_and_the_wrapped_loop_must_write_actuation() {
        // no plant: Weight cannot be resolved
        let mut h = Harness::new([0.0, 0.0, -9.81]);
        let spec = ActuatorLimitsSpec { thrust_max: Some(Thrust::Weight(1.5)), ..limits() };
        let e = spec.build(&mut h.context("q", Part::InnerLoop, None)).err().expect("refused").to_string();
        assert_eq!(
            e,
            "field `thrust_max` `Weight(k)` needs the vehicle's mass: the inner_loop needs its plant to provide `VehicleParams`, and has no plant"
        );
        // in newtons it needs no plant
        let mut h = Harness::new([0.0, 0.0, -9.81]);
        let spec = ActuatorLimitsSpec { thrust_max: Some(Thrust::Newtons(15.0)), ..limits() };
        assert!(spec.build(&mut h.context("q", Part::InnerLoop, None)).is_ok());
        // the wrapped loop's uses are its own, the limiter's rewrite is the limiter's
        let ports: Vec<(&str, Access, Option<&str>)> =
            h.ports().iter().map(|p| (p.name.as_str(), p.access, p.wrapped)).collect();
        assert_eq!(
            ports,
            [
                ("test_demand", Access::Read, Some("TestDemand")),
                (signals::ACTUATION, Access::Write, Some("TestDemand")),
                (signals::ACTUATION, Access::Rewrite, None),
                (signals::ACTUATOR_SATURATED, Access::Write, None),
                (signals::ACTUATOR_EXCESS, Access::Write, None),
            ]
        );
    }
}
