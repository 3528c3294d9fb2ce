//! `Noisy`: any sensor, sampled on a clock and held between samples (zero-order hold), with
//! noise added to the outputs named (see `noise.rs` for the models).
//!
//! ```ron
//! sensors: [{"Noisy": (sensor: {"AngularRate": ()}, rate: 500.0,
//!            noise: [(signal: "angular_rate", model: Gaussian(std: 0.002, bias: 0.01))])}],
//! edge_sensors: [{"Noisy": (sensor: {"Bearing": ()}, rate: 30.0,
//!            noise: [(signal: "bearing", model: Direction(std_deg: 0.5))])}],
//! ```
//!
//! Sample k is taken at t_k = k / rate, from the state the run accepted there (the run lands on
//! every t_k; the RK4 stages in between see the held value, so the integrator sees a
//! piecewise-smooth signal). The noise of sample k is a counter-based draw of the run's seed,
//! the agent's name (and on an edge, the neighbour's), the signal's name and k
//! ([`cohort::random`]): the same seed gives the same noise on any number of threads, and
//! adding an agent or a noise source changes no other draw. An edge that gets a new sender, or
//! that was not measured at the last sample time, is sampled at once.
//!
//! Noise on the Euler angles of an `Attitude` sensor also perturbs its rotation matrix and the
//! sines and cosines it writes, which are recomputed from the noisy angles, so that the laws
//! see one consistent noisy attitude. A model whose parameters are all zero changes nothing
//! (the wrapped sensor's values are left bit for bit); without a `rate`, the sensor is measured
//! at every evaluation, as if unwrapped, and then only zero noise is allowed.
//!
//! With a rate, every output has beside it the time its sample was taken (`<signal>_taken`);
//! `latency_frames: n` delivers sample k at sample k + n, a camera's pipeline
//! (`frame_pipeline.rs`).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use cohort::prelude::*;
use cohort::random::purpose_key;

use super::frame_pipeline::FramePipeline;
use super::noise::{Noise, NoiseModel};
use crate::signals;
use crate::vehicle::euler::EulerTrig;

/// The spec of a noisy sensor on board (`sensors`).
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoisySpec {
    /// The sensor sampled.
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub sensor: Box<dyn SensorSpec>,
    /// Samples per second (Hz). Without it the sensor measures continuously.
    #[serde(default)]
    pub rate: Option<f64>,
    /// The noise added to each output signal named.
    #[serde(default)]
    pub noise: Vec<SignalNoise>,
    /// n: each sample is delivered n samples after it was taken (a camera's pipeline), and
    /// `<signal>_taken` says when it was taken; 0 (the default) delivers it at once. Needs a
    /// `rate`.
    #[serde(default)]
    pub latency_frames: u32,
}

/// The spec of a noisy sensor on edges (`edge_sensors`, `reference_sensors`).
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoisyEdgeSpec {
    /// The edge sensor sampled.
    #[schemars(schema_with = "cohort::registry::plugin_field")]
    pub sensor: Box<dyn EdgeSensorSpec>,
    /// Samples per second (Hz). Without it the sensor measures continuously.
    #[serde(default)]
    pub rate: Option<f64>,
    /// The noise added to each output signal named.
    #[serde(default)]
    pub noise: Vec<SignalNoise>,
    /// n: each sample is delivered n samples after it was taken (a camera's pipeline), and
    /// `<signal>_taken` says when it was taken; 0 (the default) delivers it at once. Needs a
    /// `rate`.
    #[serde(default)]
    pub latency_frames: u32,
}

/// The noise of one output signal.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SignalNoise {
    /// The name of a signal the wrapped sensor writes (`bearing`, `angular_rate`, `euler`).
    pub signal: String,
    /// Its noise.
    pub model: NoiseModel,
}

/// One output that gets noise.
struct Perturbed {
    name: String,
    offset: usize,
    dim: usize,
    noise: Noise,
    /// Where its drift β lies on the bus (empty: no drift).
    drift: std::ops::Range<usize>,
}

/// What a noisy sensor does around the sensor it wraps.
struct Sampler {
    clock: Option<SampleClock>,
    outputs: Vec<Perturbed>,
    /// Two numbers on the bus: k + 1 of the last sample (0: none yet), and a tag of the node
    /// it measured (for an edge whose sender changes).
    book: usize,
    /// For noisy Euler angles: (euler, rotation, trig) offsets to recompute the last two.
    attitude: Option<(usize, Option<usize>, Option<usize>)>,
    /// With a rate: where `<signal>_taken` of every output lies.
    taken: Vec<usize>,
    /// With `latency_frames` > 0: the frames in flight.
    pipeline: Option<FramePipeline>,
}

impl Sampler {
    /// The sampler of the signals a sensor wrote on bus `B` since `mark`.
    fn build<B: BusBuffer<Number = f64> + ?Sized>(
        rate: Option<f64>,
        noise: &[SignalNoise],
        latency_frames: u32,
        ctx: &mut BuildContext<'_>,
        mark: usize,
    ) -> Result<Sampler, BuildError> {
        let bus = B::BUS;
        let written = ctx.written_since(mark, bus);
        let clock = match rate {
            Some(r) if !(r.is_finite() && r > 0.0 && r <= 1e6) => {
                return Err(BuildError::field(
                    "rate",
                    format!("must be a number of samples per second in (0, 10^6], got {r}"),
                ));
            }
            Some(r) => Some(SampleClock::from_rate(r)),
            None => None,
        };
        let names: Vec<&str> = written.iter().map(|(n, _, _)| n.as_str()).collect();
        let mut outputs = Vec::new();
        for (k, sn) in noise.iter().enumerate() {
            let Some((name, offset, dim)) = written.iter().find(|(n, _, _)| *n == sn.signal) else {
                return Err(BuildError::Other(format!(
                    "noise[{k}]: the sensor writes no signal `{}`; it writes {}",
                    sn.signal,
                    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                )));
            };
            if outputs.iter().any(|p: &Perturbed| &p.name == name) {
                return Err(BuildError::Other(format!("noise[{k}]: `{name}` has noise twice")));
            }
            let noise = sn.model.prepare(*dim).map_err(|e| BuildError::Other(format!("noise[{k}] (`{name}`): {e}")))?;
            if noise.is_zero() {
                continue;
            }
            if clock.is_none() {
                return Err(BuildError::Other(format!(
                    "noise[{k}] (`{name}`): noise is drawn once per sample; give the sensor a `rate` (Hz)"
                )));
            }
            let drift = match noise.drift_dim() {
                0 => 0..0,
                d => {
                    let s = ctx.slice::<B>(&format!("{name}_drift"), d, Access::Write)?;
                    s.offset()..s.offset() + s.dim()
                }
            };
            outputs.push(Perturbed { name: name.clone(), offset: *offset, dim: *dim, noise, drift });
        }
        let first = names.first().copied().unwrap_or("sensor");
        let book = match clock {
            Some(_) => ctx.slice::<B>(&format!("{first}_sample"), 2, Access::Write)?.offset(),
            None => 0,
        };
        let at = |n: &str| written.iter().find(|(w, _, _)| w == n).map(|(_, o, _)| *o);
        let attitude = outputs
            .iter()
            .find(|p| p.name == signals::ATTITUDE_EULER && bus == Bus::Agent)
            .map(|p| (p.offset, at(signals::ROTATION), at(signals::ATTITUDE_TRIG)));
        if latency_frames > 0 && clock.is_none() {
            return Err(BuildError::field(
                "latency_frames",
                format!("is {latency_frames}, but a sensor measured continuously has no frames: give it a `rate` (Hz)"),
            ));
        }
        let mut taken = Vec::new();
        if clock.is_some() {
            for (name, _, _) in &written {
                taken.push(ctx.slice::<B>(&format!("{name}_taken"), 1, Access::Write)?.offset());
            }
        }
        let pipeline = match latency_frames {
            0 => None,
            n => {
                let width = written.iter().map(|(_, _, d)| d).sum();
                let len = FramePipeline::slots_len(n as usize, width);
                let slots = ctx.slice::<B>(&format!("{first}_pipeline"), len, Access::Write)?.offset();
                let places = written.iter().map(|(_, o, d)| *o..*o + *d).collect();
                Some(FramePipeline::new(n as usize, places, slots))
            }
        };
        Ok(Sampler { clock, outputs, book, attitude, taken, pipeline })
    }

    fn period(&self) -> Option<f64> {
        self.clock.map(|c| c.period())
    }

    /// Measures through `inner` when a sample is due, then adds the noise; holds otherwise.
    fn measure<B: BusBuffer<Number = f64> + ?Sized>(
        &self,
        at: &MeasureContext,
        bus: &mut B,
        inner: impl FnOnce(&mut B),
    ) {
        let Some(clock) = self.clock else {
            inner(bus);
            return;
        };
        let k = clock.index_at(at.t);
        // 53 bits of the node's key: exact in an f64
        let tag = (at.other >> 11) as f64;
        let (last, last_tag) = (bus.numbers()[self.book], bus.numbers()[self.book + 1]);
        let new_node = last == 0.0 || last_tag != tag;
        if !new_node && (!at.accepted || last == (k + 1) as f64) {
            return;
        }
        inner(bus);
        let bus = bus.numbers_mut();
        let from = if new_node { None } else { Some(last as u64 - 1) };
        bus[self.book] = (k + 1) as f64;
        bus[self.book + 1] = tag;
        for p in &self.outputs {
            let key = purpose_key(at.own, at.other, &p.name);
            let beta = &mut bus[p.drift.clone()];
            match from {
                None => beta.fill(0.0),
                Some(from) if from < k => p.noise.advance_drift(key, from, k, clock.period(), beta),
                Some(_) => {}
            }
            let (y, beta) = value_and_drift(bus, p.offset..p.offset + p.dim, p.drift.clone());
            p.noise.apply(key, k, beta, y);
        }
        if let Some((euler, rotation, trig)) = self.attitude {
            let eta = Vector3::new(bus[euler], bus[euler + 1], bus[euler + 2]);
            let t = EulerTrig::new(&eta);
            if let Some(o) = trig {
                t.write(&mut bus[o..o + EulerTrig::DIM]);
            }
            if let Some(o) = rotation {
                let r: Matrix3<f64> = t.rotation();
                r.write(&mut bus[o..o + 9]);
            }
        }
        // a new sender, or a sample missed, starts the pipeline again
        let restart = from.is_none_or(|from| from + 1 < k);
        let taken = match &self.pipeline {
            Some(p) => p.deliver(bus, k, at.t, restart),
            None => at.t,
        };
        for &o in &self.taken {
            bus[o] = taken;
        }
    }
}

/// The value y and the drift β of one output: two distinct signals of one bus.
fn value_and_drift(bus: &mut [f64], y: std::ops::Range<usize>, beta: std::ops::Range<usize>) -> (&mut [f64], &[f64]) {
    if beta.is_empty() {
        return (&mut bus[y], &[]);
    }
    if beta.start >= y.end {
        let (head, tail) = bus.split_at_mut(beta.start);
        (&mut head[y], &tail[..beta.len()])
    } else {
        let (head, tail) = bus.split_at_mut(y.start);
        (&mut tail[..y.len()], &head[beta])
    }
}

/// A built noisy on-board sensor.
pub struct Noisy {
    inner: Box<dyn Sensor>,
    sampler: Sampler,
}

#[cohort::plugin("Noisy", contract = NOISY_SIGNALS)]
impl SensorSpec for NoisySpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Sensor>, BuildError> {
        let mark = ctx.mark();
        let name = self.sensor.typetag_name();
        let inner = ctx.build_wrapped(name, |ctx| self.sensor.build(ctx)).map_err(|e| in_sensor(name, e))?;
        let sampler = Sampler::build::<AgentBus>(self.rate, &self.noise, self.latency_frames, ctx, mark)?;
        if let Some(period) = sampler.period() {
            ctx.mark_sampled(mark, period);
            ctx.mark_late(mark, self.latency_frames);
        }
        Ok(Box::new(Noisy { inner, sampler }))
    }
}

/// A built noisy edge sensor.
pub struct NoisyEdge {
    inner: Box<dyn EdgeSensor>,
    sampler: Sampler,
}

#[cohort::plugin("Noisy", contract = NOISY_EDGE_SIGNALS)]
impl EdgeSensorSpec for NoisyEdgeSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeSensor>, BuildError> {
        let mark = ctx.mark();
        let name = self.sensor.typetag_name();
        let inner = ctx.build_wrapped(name, |ctx| self.sensor.build(ctx)).map_err(|e| in_sensor(name, e))?;
        let sampler = Sampler::build::<EdgeBus>(self.rate, &self.noise, self.latency_frames, ctx, mark)?;
        if let Some(period) = sampler.period() {
            ctx.mark_sampled(mark, period);
            ctx.mark_late(mark, self.latency_frames);
        }
        Ok(Box::new(NoisyEdge { inner, sampler }))
    }
}

fn in_sensor(name: &str, e: BuildError) -> BuildError {
    BuildError::Other(format!("sensor ({name}): {e}"))
}

/// What `Noisy` adds to the wrapped sensor's signals (checked against that sensor's own
/// contract): its bookkeeping, named after the signals.
const NOISY_SIGNALS: &[SignalUse] = &[SignalUse::wrapped(
    Bus::Agent,
    Access::Write,
    "`<first output>_sample` (2 numbers: the last sample, its node) and `<signal>_taken` (s) with a `rate`; \
     `<signal>_drift` with a drift; `<first output>_pipeline` with `latency_frames`",
)
.when("with a rate")];

const NOISY_EDGE_SIGNALS: &[SignalUse] = &[SignalUse::wrapped(
    Bus::Edge,
    Access::Write,
    "`<first output>_sample` (2 numbers: the last sample, its node) and `<signal>_taken` (s) with a `rate`; \
     `<signal>_drift` with a drift; `<first output>_pipeline` with `latency_frames`",
)
.when("with a rate")];

impl Sensor for Noisy {
    fn measure(&self, t: f64, body: &BodyState, bus: &mut AgentBus) {
        let at = MeasureContext { t, accepted: true, own: 0, other: 0 };
        self.measure_in(&at, body, bus);
    }

    fn measure_in(&self, at: &MeasureContext, body: &BodyState, bus: &mut AgentBus) {
        self.sampler.measure(at, bus, |bus| self.inner.measure_in(at, body, bus));
    }

    fn sample_period(&self) -> Option<f64> {
        self.sampler.period()
    }
}

impl EdgeSensor for NoisyEdge {
    fn measure(&self, t: f64, own: &BodyState, other: &BodyState, bus: &mut EdgeBus) {
        let at = MeasureContext { t, accepted: true, own: 0, other: 0 };
        self.measure_in(&at, own, other, bus);
    }

    fn measure_in(&self, at: &MeasureContext, own: &BodyState, other: &BodyState, bus: &mut EdgeBus) {
        self.sampler.measure(at, bus, |bus| self.inner.measure_in(at, own, other, bus));
    }

    fn sample_period(&self) -> Option<f64> {
        self.sampler.period()
    }
}
