//! Observers with discrete updates (`EdgeObserver::update`, `AgentObserver::update`): an update at
//! each new sample and each new packet, at accepted states only, never at x(0) and never twice,
//! the same on any number of threads and across a snapshot restored; checked against the exact
//! solution of a sampled-data loop.

use crate::util;

use cohort::prelude::*;
use serde::{Deserialize, Serialize};

/// An agent observer that holds the last sample of `x` and predicts from it with a constant
/// slope: z⁺ = (x_k, n + 1) at a sample, ż = (slope, 0) between. Writes `x_predicted` = z₀ and
/// `updates` = z₁.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SampleHoldSpec {
    /// The predicted rate of x, 1/s.
    pub slope: f64,
}

struct SampleHold {
    slope: f64,
    x: Signal<f64, AgentBus>,
    predicted: Signal<f64, AgentBus>,
    updates: Signal<f64, AgentBus>,
}

#[cohort::plugin("SampleHold")]
impl AgentObserverSpec for SampleHoldSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn AgentObserver>, BuildError> {
        Ok(Box::new(SampleHold {
            slope: self.slope,
            x: ctx.read("x")?,
            predicted: ctx.write("x_predicted")?,
            updates: ctx.write("updates")?,
        }))
    }
}

impl AgentObserver for SampleHold {
    fn state_dim(&self) -> usize {
        2
    }
    fn init(&self, _t: f64, bus: &AgentBus, z: &mut [f64]) {
        z.copy_from_slice(&[self.x.get(bus), 0.0]);
    }
    fn takes_updates(&self) -> bool {
        true
    }
    fn update(&self, _t: f64, bus: &AgentBus, event: UpdateEvent, z: &mut [f64]) {
        assert!(event.sample && !event.packet, "{event:?}");
        z.copy_from_slice(&[self.x.get(bus), z[1] + 1.0]);
    }
    fn evaluate(&self, _t: f64, bus: &mut AgentBus, z: &[f64], dz: &mut [f64]) {
        dz.copy_from_slice(&[self.slope, 0.0]);
        self.predicted.set(bus, z[0]);
        self.updates.set(bus, z[1]);
    }
}

/// An edge observer that counts its updates: z = (sample updates, packet updates, the x of
/// `relative_position` at the last sample update). Writes them as `edge_updates`, with the time
/// the held message was sent.
#[derive(Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct UpdateCounterSpec {}

struct UpdateCounter {
    relative: Signal<nalgebra::Vector3<f64>, EdgeBus>,
    out: Signal<[f64; 4], EdgeBus>,
}

#[cohort::plugin("UpdateCounter")]
impl ObserverSpec for UpdateCounterSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn EdgeObserver>, BuildError> {
        Ok(Box::new(UpdateCounter {
            relative: ctx.read_edge("relative_position")?,
            out: ctx.write_edge("edge_updates")?,
        }))
    }
}

impl EdgeObserver for UpdateCounter {
    fn state_dim(&self) -> usize {
        3
    }
    fn init(&self, io: &EdgeIo<'_>, z: &mut [f64]) {
        z.copy_from_slice(&[0.0, 0.0, self.relative.get(io.edge_bus).x]);
    }
    fn takes_updates(&self) -> bool {
        true
    }
    fn update(&self, io: &EdgeIo<'_>, event: UpdateEvent, z: &mut [f64]) {
        if event.sample {
            z[0] += 1.0;
            z[2] = self.relative.get(io.edge_bus).x;
        }
        if event.packet {
            z[1] += 1.0;
        }
    }
    fn evaluate(&self, io: &mut EdgeIo<'_>, z: &[f64], dz: &mut [f64]) {
        dz.fill(0.0);
        // x(0) is computed from the initial messages themselves, before the links start
        let sent = io.neighbor.sent_at().unwrap_or_else(|| {
            assert_eq!(io.t, 0.0, "a link delivers every message after x(0)");
            0.0
        });
        self.out.set(io.edge_bus, [z[0], z[1], z[2], sent]);
    }
}

/// One agent, ẋ = −d x(t_k) with x sampled at 10 Hz (u = −d x reads the held sample), and the
/// sample-and-hold observer.
fn sampled_loop(step: f64, integrator: &str) -> String {
    format!(
        "(time: (step: {step:?}, duration: 1.0, sample_period: {step:?}, integrator: {integrator}),
          world: (gravity: (0.0, 0.0, 0.0)),
          agents: [(name: \"a0\", plant: {{\"ToyIntegrator\": (x0: 2.0)}},
                    sensors: [{{\"Noisy\": (sensor: {{\"ToyPosition\": ()}}, rate: 10.0)}}],
                    agent_observer: {{\"SampleHold\": (slope: 0.3)}},
                    protocol: {{\"ToyConsensus\": (damping: 0.5, feedforward: 0.0)}})],
          topology: (schedule: {{\"Fixed\": (graph: (name: \"G\", receives: {{}}))}}))"
    )
}

/// (t, x, x_predicted, updates) at every multiple of `every` up to 1 s.
fn trace(sim: &mut Simulation, every: f64) -> Vec<(f64, f64, f64, f64)> {
    let layouts = sim.view().layouts().agent.clone();
    let at = |name: &str| layouts.find(name).unwrap().offset;
    let (predicted, updates) = (at("x_predicted"), at("updates"));
    let mut out = Vec::new();
    let steps = (1.0 / every).round() as usize;
    for k in 0..=steps {
        let t = k as f64 * every;
        if k > 0 {
            sim.advance(t).unwrap();
        } else {
            sim.advance(0.0).unwrap();
        }
        let view = sim.view();
        let bus = view.agent_bus(0);
        out.push((view.t(), view.x()[0], bus[predicted], bus[updates]));
    }
    out
}

#[test]
fn an_agent_observer_updates_at_each_new_sample_and_predicts_between() {
    // x_{k+1} = (1 − d T) x_k exactly (the input is held), and z = x_k + 0.3 (t − t_k) with one
    // update per sample after the first
    for integrator in ["Rk4", "DormandPrince(rtol: 1e-9, atol: 1e-12)"] {
        let loaded = util::parse(&sampled_loop(0.003, integrator));
        let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
        let rows = trace(&mut sim, 0.01);
        assert_eq!(rows.len(), 101);
        let mut worst: f64 = 0.0;
        for &(t, x, z, n) in &rows {
            let k = (t * 10.0 + 1e-9).floor();
            let x_k = 2.0 * (1.0f64 - 0.05).powi(k as i32);
            let exact_x = x_k * (1.0 - 0.5 * (t - k / 10.0));
            let exact_z = x_k + 0.3 * (t - k / 10.0);
            assert_eq!(n, k, "{integrator}: updates by t = {t}");
            worst = worst.max((x - exact_x).abs()).max((z - exact_z).abs());
        }
        assert!(worst < 1e-9, "{integrator}: largest error {worst:e}");
    }
}

#[test]
fn updates_are_the_same_on_any_number_of_threads_and_after_a_restore() {
    let text = sampled_loop(0.003, "Rk4");
    let loaded = util::parse(&text);
    let run = |threads: usize| {
        let mut sim = Simulation::with_threads(
            Model::assemble(&loaded).unwrap(),
            loaded.spec.time.clone(),
            Threads::Exactly(threads),
        )
        .unwrap();
        sim.run(&mut [], |_| {}).unwrap();
        sim.state().iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
    };
    let one = run(1);
    assert_eq!(one, run(2));

    // a snapshot just after a sample, restored and run again: no update is taken twice
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    sim.advance(0.3).unwrap();
    let snapshot = sim.snapshot();
    sim.run(&mut [], |_| {}).unwrap();
    assert_eq!(sim.state().iter().map(|v| v.to_bits()).collect::<Vec<u64>>(), one);
    sim.restore(snapshot).unwrap();
    sim.run(&mut [], |_| {}).unwrap();
    assert_eq!(sim.state().iter().map(|v| v.to_bits()).collect::<Vec<u64>>(), one);
    let layouts = sim.view().layouts().agent.clone();
    assert_eq!(sim.view().agent_bus(0)[layouts.find("updates").unwrap().offset], 10.0);
}

#[test]
fn an_edge_observer_updates_at_each_sample_and_each_packet() {
    // a0 receives from a1 through a link: 20 packets a second, 20 ms late; the relative position
    // is sampled at 25 Hz
    let text = "(time: (step: 0.001, duration: 1.0, sample_period: 0.001), world: (gravity: (0.0, 0.0, 0.0)),
        agents: [
          (name: \"a0\", plant: {\"ToyIntegrator\": (x0: 0.0)}, sensors: [{\"ToyPosition\": ()}],
           edge_sensors: [{\"Noisy\": (sensor: {\"RelativePosition\": ()}, rate: 25.0)}],
           observer: {\"UpdateCounter\": ()},
           protocol: {\"ToyConsensus\": (damping: 0.0, feedforward: 0.0)}),
          (name: \"a1\", plant: {\"ToyIntegrator\": (x0: 1.0)}, sensors: [{\"ToyPosition\": ()}],
           protocol: {\"ToyConsensus\": (damping: 1.0, feedforward: 0.0)})],
        topology: (schedule: {\"Fixed\": (graph: (name: \"G\", receives: {\"a0\": [(\"a1\", 1.0)]}))},
                   link: (rate: 20.0, delay: Constant(0.02))))";
    let loaded = util::parse(&text);
    let mut sim = Simulation::new(Model::assemble(&loaded).unwrap(), loaded.spec.time.clone());
    let edge = sim.view().layouts().edge.clone();
    let (out, age) = (edge.find("edge_updates").unwrap().offset, edge.find("message_age").unwrap().offset);
    let mut held = Vec::new();
    let mut last = [0.0; 3];
    let mut at_sample = f64::NAN;
    for k in 0..=1000 {
        sim.advance(k as f64 * 0.001).unwrap();
        let view = sim.view();
        let bus = view.edge_bus(0);
        let sent = view.t() - bus[age];
        if held.last().is_none_or(|&h: &f64| (h - sent).abs() > 1e-9) {
            held.push(sent);
        }
        last = [bus[out], bus[out + 1], bus[out + 2]];
        assert!((bus[out + 3] - sent).abs() < 1e-12, "the view's sending time at t = {}", view.t());
        // at each 25 Hz sample the observer takes p₁ − p₀ of the bodies there, and holds it
        if k % 40 == 0 {
            at_sample = view.body(1).position.x - view.body(0).position.x;
        }
        assert_eq!(last[2], at_sample, "t = {}", view.t());
        assert_eq!(last[0], (k / 40) as f64, "sample updates by t = {}", view.t());
    }
    // 25 samples after x(0)'s, and one packet update per packet the edge came to hold after x(0)'s
    assert_eq!(last[0], 25.0);
    // packets k = 1, 2, … are sent at k/20 s and arrive 20 ms later: k = 1..=19 arrive by 1 s
    assert_eq!(held.len() - 1, 19, "packets held: {held:?}");
    assert_eq!(last[1], 19.0, "one packet update per new packet");
}
